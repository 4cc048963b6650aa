//! Acceptance against Blender: real files from Blender 5.0.1's own glTF
//! exporter with Blender's evaluated scene beside each (tests/blender/,
//! made by make_fixtures.py there; three.js agrees with every one to 1.1e-6).
//! Each file is opened as a user opens it (no options), sampled at every
//! truth frame, and compared with Blender's world positions and deformed
//! vertices (as point sets: the exporter splits vertices at seams).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::Vec3;
use inbetween::anim::{Document, Interpolation, Pose, Scene};
use inbetween::formats::open::{self, Kind};
use serde::Deserialize;

/// Blender's answer and ours may differ by this much (the 1e-4).
const TOLERANCE: f32 = 1e-4;

#[derive(Deserialize)]
struct Truth {
    fps: f32,
    frames: BTreeMap<String, TruthFrame>,
}

#[derive(Deserialize)]
struct TruthFrame {
    objects: BTreeMap<String, [f32; 3]>,
    #[serde(default)]
    vertices: BTreeMap<String, Vec<[f32; 3]>>,
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/blender")
        .join(name)
}

fn truth(name: &str) -> Truth {
    let text = std::fs::read_to_string(fixture(&format!("{name}.truth.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn opened(name: &str) -> Document {
    opened_file(&format!("{name}.glb"))
}

fn opened_file(file: &str) -> Document {
    let o = open::open(&fixture(file)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.kind, Kind::Imported);
    o.document
}

/// Every truth object's world position at every truth frame, within
/// [`TOLERANCE`]; returns how many were compared.
fn check_objects(name: &str) -> usize {
    let doc = opened(name);
    let truth = truth(name);
    let tl = &doc.timeline;
    assert_eq!(tl.fps(), truth.fps, "{name}: fps");
    let mut pose = Pose::new(tl.scene());
    let mut compared = 0;
    for (frame, want) in &truth.frames {
        let frame: u32 = frame.parse().unwrap();
        pose.update(tl, frame, Interpolation::Linear);
        for (object, at) in &want.objects {
            let i = tl
                .scene()
                .index_of(object)
                .unwrap_or_else(|| panic!("{name}: no node `{object}`"));
            // glTF: a skinned mesh's node does not place it, and Blender's
            // exporter leaves its object's offset out; its vertices are
            // compared instead.
            if pose.skin_of(i).is_some() {
                continue;
            }
            let got = pose.world(i).w_axis.truncate();
            let miss = (got - Vec3::from(*at)).abs().max_element();
            assert!(
                miss < TOLERANCE,
                "{name} frame {frame} `{object}`: {got} vs Blender's {at:?} ({miss:.2e} off)"
            );
            compared += 1;
        }
    }
    compared
}

#[test]
fn blenders_one_action_per_object_all_play_together() {
    // base, arm, tip and orbiter move by three separate glTF animations.
    let compared = check_objects("actions");
    assert!(compared >= 4 * 20, "{compared}");
    let doc = opened("actions");
    let tl = &doc.timeline;
    // Not a statue: the orbiter and the tip move.
    let mut pose = Pose::new(tl.scene());
    let at = |pose: &mut Pose, node: &str, frame: u32| {
        pose.update(tl, frame, Interpolation::Linear);
        pose.world(tl.scene().index_of(node).unwrap()).w_axis
    };
    for node in ["orbiter", "tip"] {
        assert_ne!(at(&mut pose, node, 0), at(&mut pose, node, 12), "{node}");
    }
}

#[test]
fn sample_reads_a_glb_directly() {
    let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["sample", "--frame", "12"])
        .arg(fixture("actions.glb"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth = truth("actions");
    let want = &truth.frames["12"].objects["orbiter"];
    let node = v["frames"][0]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == "orbiter")
        .expect("the orbiter is sampled");
    let world: Vec<f32> = node["world"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    let got = Vec3::new(world[12], world[13], world[14]);
    assert!(
        (got - Vec3::from(*want)).abs().max_element() < TOLERANCE,
        "{got} vs {want:?}"
    );
}

#[test]
fn every_fixtures_objects_are_where_blender_has_them() {
    // morph.glb's one channel animates morph target weights; its key
    // times give Blender's 24 fps.
    for name in ["rig", "textured", "morph"] {
        assert!(check_objects(name) > 0, "{name}");
    }
}

/// The largest distance from a point of `a` to the nearest point of `b`.
fn farthest_from(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .map(|p| b.iter().map(|q| p.distance(*q)).fold(f32::MAX, f32::min))
        .fold(0.0, f32::max)
}

/// Every deformed mesh of the truth, at every truth frame, as point sets
/// within [`TOLERANCE`] both ways; returns how many frames were compared.
fn check_vertices(name: &str) -> usize {
    check_vertices_of(&format!("{name}.glb"), name, TOLERANCE)
}

/// The deformed vertices of the meshes `node` and the nodes under it draw.
fn deformed_under(pose: &Pose, scene: &Scene, node: &str) -> Vec<Vec3> {
    let i = scene.index_of(node).unwrap();
    scene
        .subtree(i)
        .filter_map(|n| pose.deformed(n))
        .flatten()
        .collect()
}

/// [`check_vertices`] for `file` (under tests/blender) against `name`'s
/// truth, within `tolerance`: a mesh is the deformed meshes its node and
/// the nodes under it draw.
fn check_vertices_of(file: &str, name: &str, tolerance: f32) -> usize {
    let doc = opened_file(file);
    let truth = truth(name);
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    let mut compared = 0;
    for (frame, want) in &truth.frames {
        let frame: u32 = frame.parse().unwrap();
        pose.update(tl, frame, Interpolation::Linear);
        for (mesh, points) in &want.vertices {
            let ours = deformed_under(&pose, tl.scene(), mesh);
            assert!(!ours.is_empty(), "{file}: `{mesh}` is not deformed");
            let theirs: Vec<Vec3> = points.iter().map(|p| Vec3::from(*p)).collect();
            let (a, b) = (farthest_from(&ours, &theirs), farthest_from(&theirs, &ours));
            assert!(
                a < tolerance && b < tolerance,
                "{file} frame {frame} `{mesh}`: ours {a:.2e} from Blender's, theirs {b:.2e} from ours"
            );
        }
        compared += 1;
    }
    compared
}

#[test]
fn a_skinned_tube_bends_with_its_bones_as_in_blender() {
    assert_eq!(check_vertices("rig"), 13);
}

#[test]
fn a_sheet_bulges_and_twists_with_its_shape_keys_as_in_blender() {
    assert_eq!(check_vertices("morph"), 13);
}

/// The same files packed by gltfpack (tests/blender/gltfpack/README.md):
/// KHR_mesh_quantization's integer attributes under a node that scales
/// them back, which the skinned tube's node may not do (glTF: its joints
/// place it). gltfpack's other lossy steps keep them within 1e-3 of
/// Blender's tube and 2e-3 of the sheet (its float packing: 7.6e-4 and
/// 1.5e-3).
#[test]
fn gltfpacks_quantized_files_bend_and_bulge_as_in_blender() {
    assert_eq!(check_vertices_of("gltfpack/rig.glb", "rig", 1e-3), 13);
    assert_eq!(check_vertices_of("gltfpack/morph.glb", "morph", 2e-3), 13);
}

/// Quantization alone: the packed sheet is the same packing in floats,
/// vertex by vertex at every frame, within a few of its 14-bit steps
/// (1.3e-4 over its 2.1 units; the offsets of two shape keys add theirs).
#[test]
fn quantized_vertices_are_the_float_ones_within_their_steps() {
    let (q, f) = (
        opened_file("gltfpack/morph.glb"),
        opened_file("gltfpack/morph-float.glb"),
    );
    let (mut pq, mut pf) = (Pose::new(q.timeline.scene()), Pose::new(f.timeline.scene()));
    let mut worst = 0f32;
    for frame in 0..q.timeline.length() {
        pq.update(&q.timeline, frame, Interpolation::Linear);
        pf.update(&f.timeline, frame, Interpolation::Linear);
        let a = deformed_under(&pq, q.timeline.scene(), "sheet");
        let b = deformed_under(&pf, f.timeline.scene(), "sheet");
        assert!(!a.is_empty() && a.len() == b.len());
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max(x.distance(*y));
        }
    }
    assert!(worst < 3e-4, "{worst:.2e}");
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("blender");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn sample_vertices(file: &Path, frame: u32) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["sample", "--vertices", "--frame", &frame.to_string()])
        .arg(file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_skin_survives_the_keyframe_file_and_samples_the_same_from_it() {
    let doc = opened("rig");
    let path = scratch("rig.json");
    inbetween::formats::keyframe::save(&doc, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    // Skins need version 3; joints keyed at frames of their own, version 4.
    let version = if doc.timeline.has_partial_keys() {
        4
    } else {
        3
    };
    assert!(
        text.contains(&format!("\"version\": {version}")) && text.contains("\"skin\""),
        "{}",
        &text[..200]
    );
    let back = inbetween::formats::keyframe::load(&path).unwrap();
    assert_eq!(back, doc);
    // The command line agrees with itself from both files, and with Blender.
    let from_glb = sample_vertices(&fixture("rig.glb"), 40);
    assert_eq!(sample_vertices(&path, 40), from_glb);
    let tube: Vec<Vec3> = from_glb["frames"][0]["vertices"]["tube"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p: Vec<f32> = serde_json::from_value(p.clone()).unwrap();
            Vec3::new(p[0], p[1], p[2])
        })
        .collect();
    let truth = truth("rig");
    let theirs: Vec<Vec3> = truth.frames["40"].vertices["tube"]
        .iter()
        .map(|p| Vec3::from(*p))
        .collect();
    assert!(farthest_from(&tube, &theirs) < TOLERANCE);
    assert!(farthest_from(&theirs, &tube) < TOLERANCE);
}

#[test]
fn morph_targets_survive_the_keyframe_file_and_sample_the_same_from_it() {
    let doc = opened("morph");
    let path = scratch("morph.json");
    inbetween::formats::keyframe::save(&doc, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"version\": 6")
            && text.contains("\"morph\"")
            && text.contains("\"weights\""),
        "{}",
        &text[..200]
    );
    let back = inbetween::formats::keyframe::load(&path).unwrap();
    assert_eq!(back, doc);
    for frame in [0, 20, 33] {
        let from_glb = sample_vertices(&fixture("morph.glb"), frame);
        assert_eq!(sample_vertices(&path, frame), from_glb, "frame {frame}");
    }
    // The file says what is wrong with its weights, and where.
    let key = "\"sheet\": { \"weights\": [0.01967593, 0.0] }";
    assert!(text.contains(key), "a later key of the sheet");
    for (weights, says) in [
        (
            "[0.5, 0.0, 0.0]",
            "weights: 3 given, one per morph target of the node's mesh: 2",
        ),
        ("[0.5]", "weights: 1 given"),
    ] {
        let broken = text.replace(key, &format!("\"sheet\": {{ \"weights\": {weights} }}"));
        let err = inbetween::formats::keyframe::parse(&broken, &path)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("frame 1, node `sheet`") && err.contains(says),
            "{err}"
        );
    }
    let broken = text.replacen("\"weights\": [0.0, 0.0]", "\"weights\": [0.0]", 1);
    let err = inbetween::formats::keyframe::parse(&broken, &path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("morph has 1 weights for 2 targets"), "{err}");
    let old = text.replace("\"version\": 6", "\"version\": 5");
    let err = inbetween::formats::keyframe::parse(&old, &path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("need version 6"), "{err}");
}

#[test]
fn clicking_a_skinned_mesh_picks_the_joint_that_moves_it() {
    use inbetween::view::pick::{Ray, pick};
    let doc = opened("rig");
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    // Frame 40: the chain bent and moved right; aim at the deformed tube.
    pose.update(tl, 40, Interpolation::Linear);
    let tube = tl.scene().index_of("tube").unwrap();
    let points = pose.deformed(tube).unwrap();
    for (height, joint) in [(0.3, "lower"), (1.5, "middle"), (2.7, "upper")] {
        // The tube's middle at this height, seen from the front.
        let near: Vec<&Vec3> = points
            .iter()
            .filter(|p| (p.y - height).abs() < 0.15)
            .collect();
        let x = near.iter().map(|p| p.x).sum::<f32>() / near.len() as f32;
        let ray = Ray {
            origin: Vec3::new(x, height, 20.0),
            dir: -Vec3::Z,
        };
        let hit = pick(&pose, &ray).unwrap_or_else(|| panic!("nothing at {height}"));
        assert_eq!(
            tl.scene().nodes()[hit.node].name,
            joint,
            "at height {height}"
        );
        assert!(hit.point.z > 0.0 && hit.point.z < 0.5, "{}", hit.point);
    }
    // Beside the tube: nothing.
    let miss = Ray {
        origin: Vec3::new(-3.0, 1.0, 20.0),
        dir: -Vec3::Z,
    };
    assert!(pick(&pose, &miss).is_none());
}
