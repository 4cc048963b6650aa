//! glTF export against outside judges: the Khronos glTF-Validator finds
//! nothing wrong with any example, and an independent sampler of the glTF
//! spec's interpolation (Appendix C, written here from the spec and sharing
//! no code with the exporter) reproduces `inbetween sample` at every frame.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine;
use inbetween::anim::{Document, Interpolation, RotationCurve, Tangents};
use inbetween::formats::gltf::{self, Options};
use inbetween::formats::keyframe;
use inbetween::generate::{Spec, grid};
use serde_json::Value;

fn scratch(name: &str) -> PathBuf {
    support::scratch("gltf_export", name)
}

/// The examples: every asset, a generated grid (uneven keys, every shape
/// and shader) and a document with meshes of its own (imported), each saved
/// under `dir` with the given tangents and rotation curve. Returns their paths.
fn examples(dir: &Path, tangents: Tangents, rotation: RotationCurve) -> Vec<PathBuf> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut docs: Vec<(String, Document)> = std::fs::read_dir(&assets)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, keyframe::load(&p).unwrap())
        })
        .collect();
    docs.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(docs.len() >= 4, "the shipped examples");
    docs.push((
        "grid".into(),
        grid(&Spec {
            nodes: 40,
            keys: 7,
            ..Spec::default()
        }),
    ));
    let nested = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/nested.gltf");
    let imported = gltf::import(&nested, &Options::default()).unwrap();
    docs.push(("imported".into(), imported.document));
    docs.push(("shaped".into(), shaped()));
    docs.into_iter()
        .map(|(name, mut doc)| {
            doc.timeline.set_tangents(tangents);
            doc.timeline.set_rotation_curve(rotation);
            let path = dir.join(format!("{name}.json"));
            keyframe::save(&doc, &path).unwrap();
            path
        })
        .collect()
}

/// The demo with keys of their own shapes (tension, continuity, bias, and
/// holds, some a frame before the next key) and a node keyed alone.
fn shaped() -> Document {
    use inbetween::anim::{KeyShape, Transform};
    let mut doc = Document::demo();
    let tl = &mut doc.timeline;
    let shapes = [
        KeyShape {
            tension: 0.6,
            ..KeyShape::DEFAULT
        },
        KeyShape {
            continuity: -1.0,
            ..KeyShape::DEFAULT
        },
        KeyShape {
            tension: -0.3,
            bias: 0.5,
            ..KeyShape::DEFAULT
        },
        KeyShape {
            hold: true,
            ..KeyShape::DEFAULT
        },
        KeyShape {
            continuity: 0.4,
            bias: -0.8,
            hold: false,
            tension: 0.2,
        },
    ];
    let base = tl.scene().index_of("base").unwrap();
    tl.key_nodes(23, &[(base, Transform::default())]).unwrap();
    // Every key moved a little, differently per node and key (the demo's
    // nodes mostly turn in place, and a shape's tangents only show where
    // the values around a key differ).
    for n in 0..tl.scene().len() {
        for (k, f) in tl.node_frames(n).to_vec().into_iter().enumerate() {
            let mut t = *tl.keyframe(f).unwrap().transform(n).unwrap();
            t.translation += glam::Vec3::new(
                0.1 * k as f32,
                0.07 * ((n + k) % 3) as f32,
                -0.05 * k as f32,
            );
            t.scale *= 1.0 + 0.04 * ((n * 7 + k) % 5) as f32;
            tl.key_nodes(f, &[(n, t)]).unwrap();
        }
    }
    for n in 0..tl.scene().len() {
        for (k, f) in tl.node_frames(n).to_vec().into_iter().enumerate() {
            let i = n * 7 + k;
            if i % 6 < 5 {
                tl.set_key_shape(f, n, shapes[i % 6]).unwrap();
            }
        }
    }
    assert!(tl.has_key_shapes() && tl.has_partial_keys());
    doc
}

fn export(input: &Path, out: &Path, interp: &str) {
    export_with(input, out, &["--interp", interp]);
}

/// `inbetween export INPUT --out OUT` with `args` after, which must succeed.
fn export_with(input: &Path, out: &Path, args: &[&str]) {
    let mut all = vec![
        "export",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = support::inbetween(&all, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

// ---- the Khronos validator ------------------------------------------------

fn validate(files: &[PathBuf]) -> Vec<Value> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/validator");
    assert!(
        dir.join("node_modules/gltf-validator").exists(),
        "the glTF-Validator is not installed: run `npm ci --prefix tests/gltf/validator` \
         (needs Debian's nodejs and npm; .ci/run does both)"
    );
    let out = Command::new("node")
        .arg(dir.join("validate.mjs"))
        .args(files)
        .output()
        .expect("node runs (on Debian: apt-get install nodejs)");
    assert!(
        out.status.success(),
        "validator: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let reports: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(reports.len(), files.len());
    reports
}

#[test]
fn the_khronos_validator_finds_no_errors_or_warnings_in_any_example() {
    let dir = scratch("validator");
    let mut files = Vec::new();
    for (tangents, rotation) in [
        (Tangents::Uniform, RotationCurve::Slerp),
        (Tangents::TimeAware, RotationCurve::Slerp),
        (Tangents::Uniform, RotationCurve::Squad),
    ] {
        let sub = dir.join(format!("{tangents:?}-{rotation:?}"));
        std::fs::create_dir_all(&sub).unwrap();
        for input in examples(&sub, tangents, rotation) {
            for (interp, ext) in [
                ("linear", "gltf"),
                ("linear", "glb"),
                ("cubic", "gltf"),
                ("cubic", "glb"),
            ] {
                if (tangents, rotation) != (Tangents::Uniform, RotationCurve::Slerp)
                    && interp == "linear"
                {
                    continue; // the tangents and squad only change cubic exports
                }
                let out = input.with_extension(format!("{interp}.{ext}"));
                export(&input, &out, interp);
                files.push(out);
            }
        }
    }
    let reports = validate(&files);
    for r in &reports {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    // The validator does find faults: one broken copy must fail.
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let mut broken: Value = serde_json::from_str(&text).unwrap();
    broken["nodes"][0]["rotation"] = serde_json::json!([0.0, 0.0, 0.0, 2.0]);
    let bad = dir.join("broken.gltf");
    std::fs::write(&bad, broken.to_string()).unwrap();
    let r = &validate(&[bad])[0];
    assert!(r["errors"].as_u64().unwrap() > 0, "{r:#}");
}

#[test]
fn a_textured_mesh_exports_validator_clean_with_its_image_sampler_and_coordinates() {
    // Blender's textured cube, opened straight from its .glb.
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/textured.glb");
    let dir = scratch("textured");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for ext in ["gltf", "glb"] {
        let out = dir.join(format!("crate.{ext}"));
        export(&input, &out, "linear");
        files.push(out);
    }
    for r in validate(&files) {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let gltf: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(gltf["images"][0]["mimeType"], "image/png");
    assert_eq!(gltf["samplers"][0]["minFilter"], 9987);
    assert_eq!(gltf["textures"][0]["source"], 0);
    assert_eq!(
        gltf["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"],
        0
    );
    assert!(gltf["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"].is_u64());
    // Drawn with fire, the crate shows no texture: none is written.
    let mut doc = inbetween::formats::open::open(&input).unwrap().document;
    let node = (0..doc.timeline.scene().len())
        .find(|&n| doc.timeline.scene().nodes()[n].mesh.is_some())
        .unwrap();
    let mut mesh = doc.timeline.scene().nodes()[node].mesh.unwrap();
    mesh.material =
        inbetween::common::material::Material::new(inbetween::common::material::Shader::Fire);
    doc.timeline.set_mesh(node, Some(mesh));
    let out = saved_and_exported(doc.timeline, &dir, "fire.gltf", &["--interp", "linear"]);
    let gltf: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(
        gltf.get("textures").is_none() && gltf.get("images").is_none(),
        "{}",
        gltf["materials"]
    );
    assert!(
        gltf["materials"][0]["pbrMetallicRoughness"]
            .get("baseColorTexture")
            .is_none()
    );
}

#[test]
fn a_skinned_character_exports_validator_clean_and_comes_back_deforming_the_same() {
    // Blender's rig, opened straight from its .glb and exported both ways.
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb");
    let dir = scratch("skin");
    std::fs::create_dir_all(&dir).unwrap();
    let original = inbetween::formats::open::open(&input).unwrap().document;
    let mut files = Vec::new();
    for (interp, ext) in [("linear", "glb"), ("cubic", "gltf")] {
        let out = dir.join(format!("rig.{interp}.{ext}"));
        export(&input, &out, interp);
        files.push(out);
    }
    for r in validate(&files) {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    let back = gltf::import(&files[0], &Options::default())
        .unwrap()
        .document;
    let (a, b) = (&original.timeline, &back.timeline);
    // The same nodes: the root node drawing the lifted mesh folds back.
    let names = |tl: &inbetween::anim::Timeline| -> Vec<String> {
        tl.scene().nodes().iter().map(|n| n.name.clone()).collect()
    };
    assert_eq!(names(a), names(b));
    let skins = |tl: &inbetween::anim::Timeline| -> Vec<Option<Vec<String>>> {
        let m = tl.scene().meshes();
        m.iter()
            .map(|m| m.skin.as_ref().map(|s| s.joints.clone()))
            .collect()
    };
    assert_eq!(skins(a), skins(b));
    let tube = |tl: &inbetween::anim::Timeline| tl.scene().index_of("tube").unwrap();
    let (mut pa, mut pb) = (
        inbetween::anim::Pose::new(a.scene()),
        inbetween::anim::Pose::new(b.scene()),
    );
    for frame in [0, 17, 40, 60] {
        pa.update(a, frame, Interpolation::Linear);
        pb.update(b, frame, Interpolation::Linear);
        let (va, vb) = (pa.deformed(tube(a)).unwrap(), pb.deformed(tube(b)).unwrap());
        assert_eq!(va.len(), vb.len());
        let worst = va
            .iter()
            .zip(&vb)
            .map(|(p, q)| (*p - *q).abs().max_element())
            .fold(0.0, f32::max);
        assert!(worst < 1e-4, "frame {frame}: {worst}");
    }
    // The file says it: a skin, its joints, JOINTS_0 as unsigned shorts.
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&files[1]).unwrap()).unwrap();
    assert_eq!(json["skins"].as_array().unwrap().len(), 1);
    assert_eq!(json["skins"][0]["joints"].as_array().unwrap().len(), 3);
    let joints_at = json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(json["accessors"][joints_at]["componentType"], 5123);
}

#[test]
fn morph_targets_and_their_weights_survive_export_and_play_the_same() {
    // Blender's sheet keyed at every 12th frame, with a shaped key (tension
    // and bias: the cubic export's Kochanek-Bartels tangents) on its
    // weights, saved, then exported linear, cubic and baked.
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/morph.glb");
    let dir = scratch("morph");
    std::fs::create_dir_all(&dir).unwrap();
    let mut original = inbetween::formats::open::open(&input).unwrap().document;
    let sheet = original.timeline.scene().index_of("sheet").unwrap();
    // Blender keys every frame; keep every 12th, so that the curve between
    // keys (where tangents matter) is seen.
    let frames = original.timeline.node_frames(sheet).to_vec();
    assert!(frames.len() > 40, "{frames:?}");
    for f in frames.into_iter().filter(|f| f % 12 != 0) {
        original.timeline.unkey_nodes(f, &[sheet]).unwrap();
    }
    let shaped = original.timeline.node_frames(sheet)[2];
    original
        .timeline
        .set_key_shape(
            shaped,
            sheet,
            inbetween::anim::KeyShape {
                tension: 0.5,
                bias: -0.4,
                ..Default::default()
            },
        )
        .unwrap();
    let saved = dir.join("sheet.json");
    keyframe::save(&original, &saved).unwrap();
    let runs = [
        (
            "linear",
            "glb",
            &["--interp", "linear"][..],
            Interpolation::Linear,
        ),
        (
            "cubic",
            "gltf",
            &["--interp", "cubic"][..],
            Interpolation::Cubic,
        ),
        (
            "baked",
            "glb",
            &["--interp", "cubic", "--bake"][..],
            Interpolation::Cubic,
        ),
    ];
    let mut files = Vec::new();
    for (name, ext, args, _) in runs {
        let out = dir.join(format!("sheet.{name}.{ext}"));
        export_with(&saved, &out, args);
        files.push(out);
    }
    for r in validate(&files) {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    let a = &original.timeline;
    let mut pa = inbetween::anim::Pose::new(a.scene());
    for (file, (name, _, _, mode)) in files.iter().zip(runs) {
        let back = gltf::import(file, &Options::default()).unwrap().document;
        let b = &back.timeline;
        let mut pb = inbetween::anim::Pose::new(b.scene());
        let at = b.scene().index_of("sheet").unwrap();
        assert_eq!(b.scene().morph_of(at), a.scene().morph_of(sheet), "{name}");
        let mut worst = 0f32;
        for frame in 0..=a.last_frame() + 2 {
            pa.update(a, frame, mode);
            pb.update(b, frame, mode);
            let (va, vb) = (pa.deformed(sheet).unwrap(), pb.deformed(at).unwrap());
            let off = va
                .iter()
                .zip(&vb)
                .map(|(p, q)| (*p - *q).abs().max_element())
                .fold(0.0, f32::max);
            worst = worst.max(off);
        }
        assert!(worst < 1e-4, "{name}: {worst}");
    }
    // The file says it: two targets with their names, the weights channel.
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&files[1]).unwrap()).unwrap();
    let mesh = &json["meshes"][0];
    assert_eq!(
        mesh["primitives"][0]["targets"].as_array().unwrap().len(),
        2
    );
    assert_eq!(mesh["weights"].as_array().unwrap().len(), 2);
    assert_eq!(mesh["extras"]["targetNames"].as_array().unwrap().len(), 2);
    let channels = json["animations"][0]["channels"].as_array().unwrap();
    let weights = channels
        .iter()
        .find(|c| c["target"]["path"] == "weights")
        .expect("a weights channel");
    let sampler = &json["animations"][0]["samplers"][weights["sampler"].as_u64().unwrap() as usize];
    assert_eq!(sampler["interpolation"], "CUBICSPLINE");
}

#[test]
fn a_skinned_mesh_under_a_parent_keeps_its_animated_weights_through_export() {
    // The tube's node has a parent, so export draws it from a root node of
    // its own, whose weights channel our import must bring back to it; a
    // second tube beside it, swelling less, from a second such root.
    let one = support::swelling_rig();
    let tube = one.scene().index_of("tube").unwrap();
    let mut scene = one.scene().clone();
    let node = &one.scene().nodes()[tube];
    let twin = scene.add("twin", node.parent, node.mesh).unwrap();
    let mut rest = one.rest().to_vec();
    rest.push(rest[tube]);
    let mut tl = inbetween::anim::Timeline::new(scene, rest).unwrap();
    for &f in &one.frames()[1..] {
        let key = one.keyframe(f).unwrap();
        let mut held: Vec<_> = (0..one.scene().len())
            .filter_map(|n| key.transform(n).map(|t| (n, *t)))
            .collect();
        if let Some(t) = key.transform(tube) {
            held.push((twin, *t));
        }
        tl.key_nodes(f, &held).unwrap();
        if !key.weights(tube).is_empty() {
            tl.key_weights(f, tube, key.weights(tube)).unwrap();
            tl.key_weights(f, twin, &[0.5 * key.weights(tube)[0]])
                .unwrap();
        }
    }
    tl.set_length(one.length());
    let out = saved_and_exported(
        tl.clone(),
        &scratch("swelling"),
        "rig.glb",
        &["--interp", "linear"],
    );
    let back = gltf::import(&out, &Options::default()).unwrap().document;
    let (a, b) = (&tl, &back.timeline);
    for name in ["tube", "twin"] {
        let node = |tl: &inbetween::anim::Timeline| tl.scene().index_of(name).unwrap();
        for frame in [0, 10, 20, 40] {
            let (wa, wb) = (
                a.node_weights(node(a), frame, Interpolation::Linear),
                b.node_weights(node(b), frame, Interpolation::Linear),
            );
            assert_eq!(wa.len(), 1);
            assert!(
                (wa[0] - wb[0]).abs() < 1e-4,
                "{name} frame {frame}: {wa:?} vs {wb:?}"
            );
        }
    }
    let w = |n: &str| a.node_weights(a.scene().index_of(n).unwrap(), 40, Interpolation::Linear)[0];
    assert!((w("twin") - 0.5 * w("tube")).abs() < 1e-6 && w("tube") > 0.5);
}

/// A still timeline of one node `name` drawing `mesh` with a lambert.
fn still_mesh(
    name: &str,
    mesh: inbetween::common::geometry::CustomMesh,
) -> inbetween::anim::Timeline {
    let mut scene = inbetween::anim::Scene::new();
    let c = scene.add_mesh(mesh);
    scene
        .add(
            name,
            None,
            Some(inbetween::anim::Mesh {
                shape: inbetween::common::material::ShapeRef::Custom(c),
                material: inbetween::common::material::Material::new(
                    inbetween::common::material::Shader::Lambert,
                ),
            }),
        )
        .unwrap();
    inbetween::anim::Timeline::new(scene, vec![Default::default()]).unwrap()
}

/// `tl` saved as a keyframe file in `dir` and exported to `name` there
/// with `args`, validator-clean; the glTF file written.
fn saved_and_exported(
    tl: inbetween::anim::Timeline,
    dir: &Path,
    name: &str,
    args: &[&str],
) -> PathBuf {
    let doc = Document::from(tl);
    std::fs::create_dir_all(dir).unwrap();
    let saved = dir.join("rig.json");
    keyframe::save(&doc, &saved).unwrap();
    let out = dir.join(name);
    export_with(&saved, &out, args);
    for r in validate(std::slice::from_ref(&out)) {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    out
}

/// The glTF file's channels that drive morph target weights.
fn weight_channels(out: &Path) -> usize {
    let json: Value = serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
    json["animations"][0]["channels"].as_array().map_or(0, |c| {
        c.iter()
            .filter(|c| c["target"]["path"] == "weights")
            .count()
    })
}

#[test]
fn five_shape_keys_export_cubic_and_come_back_the_same() {
    // Five targets: the cubic export's tangents go three targets at a
    // time, so the second three are two targets and a gap.
    let mut tl = support::swelling_rig_of(5);
    let tube = tl.scene().index_of("tube").unwrap();
    // A key between, so that the curve bends.
    let s = tl.sample_node(tube, 20, Interpolation::Linear);
    let t = inbetween::anim::Transform {
        translation: s.translation,
        rotation_deg: s.rotation_deg,
        scale: s.scale,
    };
    tl.key_nodes(20, &[(tube, t)]).unwrap();
    tl.key_weights(20, tube, &[0.2, 0.9, 0.4, 0.7, 0.1])
        .unwrap();
    let out = saved_and_exported(
        tl.clone(),
        &scratch("five-keys"),
        "rig.gltf",
        &["--interp", "cubic"],
    );
    assert_eq!(weight_channels(&out), 1);
    let back = gltf::import(&out, &Options::default())
        .unwrap()
        .document
        .timeline;
    let at = back.scene().index_of("tube").unwrap();
    for frame in 0..=45 {
        let (a, b) = (
            tl.node_weights(tube, frame, Interpolation::Cubic),
            back.node_weights(at, frame, Interpolation::Cubic),
        );
        assert_eq!(a.len(), 5);
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-4) && a.len() == b.len(),
            "frame {frame}: {a:?} vs {b:?}"
        );
    }
}

#[test]
fn weights_that_never_change_are_written_once_not_as_a_channel() {
    let mut tl = support::swelling_rig_of(2);
    let tube = tl.scene().index_of("tube").unwrap();
    for f in [0, 40] {
        tl.key_weights(f, tube, &[0.3, 0.6]).unwrap();
    }
    for (name, args) in [
        ("exact", &["--interp", "linear"][..]),
        ("baked", &["--interp", "linear", "--bake"][..]),
    ] {
        let out = saved_and_exported(
            tl.clone(),
            &scratch(&format!("still-weights-{name}")),
            "rig.gltf",
            args,
        );
        assert_eq!(
            weight_channels(&out),
            0,
            "{name}: no channel for still weights"
        );
        let back = gltf::import(&out, &Options::default())
            .unwrap()
            .document
            .timeline;
        let at = back.scene().index_of("tube").unwrap();
        for frame in [0, 20, 40] {
            assert_eq!(
                back.node_weights(at, frame, Interpolation::Linear),
                [0.3, 0.6],
                "{name}"
            );
        }
    }
}

#[test]
fn a_normal_map_and_its_tangents_export_validator_clean() {
    use inbetween::common::geometry::{CustomMesh, NormalMap, Sampler, Texture, tangents_of};
    let (g, uvs) = support::unit_square();
    let tangents = tangents_of(&g, &uvs);
    let map = Texture::new(
        "map",
        2,
        2,
        [204u8, 128, 230, 255].repeat(4),
        Sampler::default(),
    )
    .unwrap();
    let mesh = CustomMesh::normalized("square", g, false)
        .textured(uvs, None)
        .normal_mapped(
            NormalMap {
                texture: std::sync::Arc::new(map),
                scale: 0.75,
            },
            tangents,
        );
    let tl = still_mesh("square", mesh.clone());
    let out = saved_and_exported(
        tl,
        &scratch("normal-map"),
        "square.gltf",
        &["--interp", "linear"],
    );
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(json["materials"][0]["normalTexture"]["scale"], 0.75);
    let attributes = &json["meshes"][0]["primitives"][0]["attributes"];
    assert!(
        attributes["TANGENT"].is_u64() && attributes["TEXCOORD_0"].is_u64(),
        "{attributes}"
    );
    // Drawn with fire, the square shows no normal map: none is written.
    let mut tl = still_mesh("square", mesh);
    tl.set_mesh(
        0,
        Some(inbetween::anim::Mesh {
            shape: inbetween::common::material::ShapeRef::Custom(0),
            material: inbetween::common::material::Material::new(
                inbetween::common::material::Shader::Fire,
            ),
        }),
    );
    let out = saved_and_exported(
        tl,
        &scratch("normal-map"),
        "fire.gltf",
        &["--interp", "linear"],
    );
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(
        json["materials"][0].get("normalTexture").is_none(),
        "{}",
        json["materials"]
    );
    assert!(json.get("images").is_none());
}

/// A mesh of points without a whole triangle (what an OBJ of vertices
/// alone gives) has nothing to draw: the node is written without it, and
/// the file stays validator-clean. One whole triangle is a mesh.
#[test]
fn a_mesh_without_a_triangle_is_left_out_of_the_export() {
    use glam::Vec3;
    use inbetween::common::geometry::{CustomMesh, Geometry};
    for (indices, drawn) in [(vec![0, 1], false), (vec![0, 1, 2], true)] {
        let mut g = Geometry::default();
        for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            g.vertex(Vec3::from(p), Vec3::Z);
        }
        g.indices = indices;
        let count = g.indices.len();
        let tl = still_mesh("dots", CustomMesh::normalized("dots", g, false));
        let dir = scratch(&format!("dots{count}"));
        let out = saved_and_exported(tl, &dir, "dots.gltf", &["--interp", "linear"]);
        let json: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(json["nodes"][0]["name"], "dots");
        assert_eq!(
            json["nodes"][0].get("mesh").is_some(),
            drawn,
            "{count} indices: {}",
            json["nodes"][0]
        );
    }
}

/// A shape key of a mesh bigger than our unit box: its offsets go out in
/// the file's units (the mesh's placement scales them), so the mesh comes
/// back deforming where it did.
#[test]
fn shape_keys_of_a_large_mesh_export_in_its_units() {
    use glam::Vec3;
    use inbetween::anim::{Interpolation, Pose};
    use inbetween::common::geometry::{CustomMesh, Geometry, Morph, MorphTarget};
    let mut g = Geometry::default();
    for p in [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 3.0, 0.0]] {
        g.vertex(Vec3::from(p), Vec3::Z);
    }
    g.indices = vec![0, 1, 2];
    let mesh = CustomMesh::normalized("big", g, false).morphed(Morph {
        targets: vec![MorphTarget {
            name: "lift".into(),
            positions: vec![[0.0; 3], [0.0; 3], [0.0, 0.0, 3.0]],
            normals: Vec::new(),
        }],
        weights: vec![0.5],
    });
    assert_ne!(
        mesh.placement.x_axis.x, 1.0,
        "a mesh scaled into our unit box"
    );
    let tl = still_mesh("big", mesh);
    let deformed = |tl: &inbetween::anim::Timeline| {
        let mut pose = Pose::new(tl.scene());
        pose.update(tl, 0, Interpolation::Linear);
        pose.deformed(0).unwrap()
    };
    let before = deformed(&tl);
    assert!(
        (before[2] - Vec3::new(0.0, 3.0, 1.5)).length() < 1e-5,
        "{before:?}"
    );
    let out = saved_and_exported(
        tl,
        &scratch("big-morph"),
        "big.gltf",
        &["--interp", "linear"],
    );
    let back = inbetween::formats::gltf::import(&out, &Default::default()).unwrap();
    let after = deformed(&back.document.timeline);
    for (a, b) in before.iter().zip(&after) {
        assert!((*a - *b).length() < 1e-5, "{before:?} vs {after:?}");
    }
}

// ---- an independent sampler of glTF Appendix C ----------------------------

/// A glTF file read with serde_json alone: JSON and the one buffer, and
/// each accessor's floats once decoded (the sampler asks for them at every
/// frame of every channel).
struct File {
    json: Value,
    bin: Vec<u8>,
    decoded: Vec<std::cell::OnceCell<Vec<f64>>>,
}

fn read_gltf(path: &Path) -> File {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(b"glTF") {
        // GLB: 12-byte header, then chunks of (length, type, data).
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
        let json_len = u32_at(12);
        assert_eq!(&bytes[16..20], b"JSON");
        let json = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
        let at = 20 + json_len;
        let bin_len = u32_at(at);
        assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
        let bin = bytes[at + 8..at + 8 + bin_len].to_vec();
        File::new(json, bin)
    } else {
        let json: Value = serde_json::from_slice(&bytes).unwrap();
        let uri = json["buffers"][0]["uri"].as_str().unwrap_or("");
        let data = uri.split_once(";base64,").map_or("", |(_, d)| d);
        let bin = base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap();
        File::new(json, bin)
    }
}

impl File {
    fn new(json: Value, bin: Vec<u8>) -> File {
        let accessors = json["accessors"].as_array().map_or(0, Vec::len);
        let decoded = (0..accessors).map(|_| Default::default()).collect();
        File { json, bin, decoded }
    }

    /// An accessor's floats, as f64, `width` per element (tightly packed,
    /// as the exporter writes them; asserted).
    fn floats(&self, accessor: usize) -> &[f64] {
        self.decoded[accessor].get_or_init(|| self.decode(accessor))
    }

    fn decode(&self, accessor: usize) -> Vec<f64> {
        let a = &self.json["accessors"][accessor];
        assert_eq!(a["componentType"], 5126);
        let width = match a["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            t => panic!("{t}"),
        };
        let v = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        assert!(v.get("byteStride").is_none());
        let start = v["byteOffset"].as_u64().unwrap_or(0) as usize
            + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        let n = a["count"].as_u64().unwrap() as usize * width;
        (0..n)
            .map(|i| {
                let b = &self.bin[start + 4 * i..start + 4 * i + 4];
                f32::from_le_bytes(b.try_into().unwrap()) as f64
            })
            .collect()
    }
}

/// Appendix C's slerp: the angle from |a·b|, the sign of a·b on b.
fn slerp(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    let d: f64 = (0..4).map(|k| a[k] * b[k]).sum();
    let sign = if d < 0.0 { -1.0 } else { 1.0 };
    let angle = d.abs().min(1.0).acos();
    let (wa, wb) = if angle < 1e-9 {
        (1.0 - t, t)
    } else {
        let s = angle.sin();
        (((1.0 - t) * angle).sin() / s, (t * angle).sin() / s)
    };
    let q: Vec<f64> = (0..4).map(|k| wa * a[k] + sign * wb * b[k]).collect();
    let len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    [q[0] / len, q[1] / len, q[2] / len, q[3] / len]
}

/// A sampler's value at time `t`: §3.11 and Appendix C; or with
/// `lerp_quaternions` as Blender's importer plays LINEAR rotations: the
/// components lerped, then normalised.
fn sample_as(f: &File, sampler: &Value, width: usize, t: f64, lerp_quaternions: bool) -> Vec<f64> {
    let times = f.floats(sampler["input"].as_u64().unwrap() as usize);
    let out = f.floats(sampler["output"].as_u64().unwrap() as usize);
    let how = sampler["interpolation"].as_str().unwrap_or("LINEAR");
    let cubic = how == "CUBICSPLINE";
    let value = |k: usize| -> Vec<f64> {
        let i = if cubic { 3 * k + 1 } else { k };
        out[i * width..(i + 1) * width].to_vec()
    };
    let n = times.len();
    if t <= times[0] {
        return value(0);
    }
    if t >= times[n - 1] {
        return value(n - 1);
    }
    let k = (0..n - 1)
        .find(|&k| times[k] <= t && t < times[k + 1])
        .unwrap();
    let td = times[k + 1] - times[k];
    let s = (t - times[k]) / td;
    match how {
        "STEP" => value(k),
        "LINEAR" if width == 4 && !lerp_quaternions => {
            let (a, b) = (value(k), value(k + 1));
            slerp([a[0], a[1], a[2], a[3]], [b[0], b[1], b[2], b[3]], s).to_vec()
        }
        "LINEAR" => {
            let (a, b) = (value(k), value(k + 1));
            let v: Vec<f64> = (0..width).map(|c| a[c] + s * (b[c] - a[c])).collect();
            if width == 4 {
                let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                v.iter().map(|x| x / len).collect()
            } else {
                v
            }
        }
        "CUBICSPLINE" => {
            let e = |i: usize| &out[i * width..(i + 1) * width];
            let (vk, bk, ak1, vk1) = (e(3 * k + 1), e(3 * k + 2), e(3 * k + 3), e(3 * k + 4));
            let (s2, s3) = (s * s, s * s * s);
            (0..width)
                .map(|c| {
                    (2.0 * s3 - 3.0 * s2 + 1.0) * vk[c]
                        + td * (s3 - 2.0 * s2 + s) * bk[c]
                        + (-2.0 * s3 + 3.0 * s2) * vk1[c]
                        + td * (s3 - s2) * ak1[c]
                })
                .collect()
        }
        other => panic!("{other}"),
    }
}

/// Every node's local (translation, rotation [x y z w], scale) at time
/// `t`; with `lerp_quaternions`, rotations as Blender's importer plays them.
fn pose_as(f: &File, t: f64, lerp_quaternions: bool) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let nodes = f.json["nodes"].as_array().unwrap();
    let get = |n: &Value, key: &str, default: Vec<f64>| match n.get(key) {
        Some(v) => v
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect(),
        None => default,
    };
    let mut out: Vec<_> = nodes
        .iter()
        .map(|n| {
            assert!(n.get("matrix").is_none());
            (
                get(n, "translation", vec![0.0; 3]),
                get(n, "rotation", vec![0.0, 0.0, 0.0, 1.0]),
                get(n, "scale", vec![1.0; 3]),
            )
        })
        .collect();
    if let Some(anim) = f.json.get("animations").and_then(|a| a.get(0)) {
        for ch in anim["channels"].as_array().unwrap() {
            let node = ch["target"]["node"].as_u64().unwrap() as usize;
            let sampler = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
            match ch["target"]["path"].as_str().unwrap() {
                "translation" => out[node].0 = sample_as(f, sampler, 3, t, lerp_quaternions),
                "rotation" => out[node].1 = sample_as(f, sampler, 4, t, lerp_quaternions),
                "scale" => out[node].2 = sample_as(f, sampler, 3, t, lerp_quaternions),
                p => panic!("{p}"),
            }
        }
    }
    out
}

/// The angle between two unit quaternions (either sign), accurate near 0.
fn angle(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = (0..4).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    let sum: f64 = (0..4).map(|k| (a[k] + b[k]).powi(2)).sum::<f64>().sqrt();
    4.0 * (diff.min(sum) / 2.0).min(1.0).asin()
}

/// The largest differences between `inbetween sample`'s output `want` and
/// the glTF file `f` played at `fps` (quaternions lerped when
/// `lerp_quaternions`): translation, rotation (as an angle, radians), scale.
fn worst_error(f: &File, want: &Value, fps: f32, lerp_quaternions: bool) -> [f64; 3] {
    let mut worst = [0f64; 3];
    for frame in want["frames"].as_array().unwrap() {
        let n = frame["frame"].as_u64().unwrap() as f64;
        let got = pose_as(f, n / fps as f64, lerp_quaternions);
        for (i, node) in frame["nodes"].as_array().unwrap().iter().enumerate() {
            let v = |k: &str| -> Vec<f64> {
                node[k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            };
            let (t, r, s) = &got[i];
            let dt = (0..3).map(|k| (t[k] - v("translation")[k]).abs());
            let ds = (0..3).map(|k| (s[k] - v("scale")[k]).abs());
            let wxyz = v("rotation_quat");
            let ours = [wxyz[1], wxyz[2], wxyz[3], wxyz[0]];
            worst[0] = worst[0].max(dt.fold(0.0, f64::max));
            worst[1] = worst[1].max(angle(r, &ours));
            worst[2] = worst[2].max(ds.fold(0.0, f64::max));
        }
    }
    worst
}

fn sampled(input: &Path, interp: &str, last: u32) -> Value {
    let o = support::inbetween(
        &[
            "sample",
            input.to_str().unwrap(),
            "--frames",
            &format!("0..{last}"),
            "--interp",
            interp,
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn an_independent_gltf_sampler_reproduces_inbetween_sample_at_every_frame() {
    let dir = scratch("sampler");
    let (mut checked, mut expected) = (0, 0);
    for (tangents, rotation) in [
        (Tangents::Uniform, RotationCurve::Slerp),
        (Tangents::TimeAware, RotationCurve::Slerp),
        (Tangents::Uniform, RotationCurve::Squad),
        (Tangents::TimeAware, RotationCurve::Squad),
    ] {
        let sub = dir.join(format!("{tangents:?}-{rotation:?}"));
        std::fs::create_dir_all(&sub).unwrap();
        let inputs = examples(&sub, tangents, rotation);
        expected += 2 * inputs.len();
        for input in inputs {
            let doc = keyframe::load(&input).unwrap();
            let tl = &doc.timeline;
            // Past the last key too: both hold it.
            let last = tl.last_frame() + 5;
            for (mode, interp, ext) in [
                (Interpolation::Linear, "linear", "glb"),
                (Interpolation::Cubic, "cubic", "gltf"),
            ] {
                let out = input.with_extension(format!("{interp}.{ext}"));
                export(&input, &out, interp);
                let f = read_gltf(&out);
                let want = sampled(&input, interp, last);
                let worst = worst_error(&f, &want, tl.fps(), false);
                assert!(
                    worst.iter().all(|&w| w < 1e-4),
                    "{} {mode:?} {tangents:?} {rotation:?}: worst translation, rotation (rad), scale {worst:?}",
                    input.display()
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, expected);
}

/// A held key plays its value until the frame before the next key, then
/// a straight line into it: the cubic export's Hermite segment there is
/// that line, so between frames too it plays as the linear export does.
#[test]
fn a_held_key_exports_cubic_as_a_flat_run_then_a_straight_last_frame() {
    let dir = scratch("held");
    std::fs::create_dir_all(&dir).unwrap();
    let mut doc = shaped();
    // And a hold before a key that moves the node, from a key elsewhere
    // again (the shaped demo's holds are of nodes whose keys around are
    // where they are, so neither the slope nor the key it is taken from
    // would show).
    let moves = |tl: &inbetween::anim::Timeline, n: usize, f: u32, g: u32| {
        let at = |f| tl.keyframe(f).unwrap().transform(n).unwrap().translation;
        at(f) != at(g)
    };
    let tl = &doc.timeline;
    let n = (0..tl.scene().len())
        .max_by_key(|&n| tl.node_frames(n).len())
        .unwrap();
    let frames = tl.node_frames(n).to_vec();
    let i = (1..frames.len() - 1)
        .find(|&i| frames[i + 1] - frames[i] >= 2)
        .expect("keys apart");
    let (f, g) = (frames[i], frames[i + 1]);
    for (frame, by) in [(f, glam::Vec3::X * 0.5), (g, glam::Vec3::Y * 0.7)] {
        let mut t = *doc.timeline.keyframe(frame).unwrap().transform(n).unwrap();
        t.translation += by;
        doc.timeline.key_nodes(frame, &[(n, t)]).unwrap();
    }
    let hold = inbetween::anim::KeyShape {
        hold: true,
        ..inbetween::anim::KeyShape::DEFAULT
    };
    doc.timeline.set_key_shape(f, n, hold).unwrap();
    let input = dir.join("held.json");
    keyframe::save(&doc, &input).unwrap();
    let tl = &doc.timeline;
    let fps = tl.fps() as f64;
    let played = |interp: &str| {
        let out = dir.join(format!("held.{interp}.gltf"));
        export(&input, &out, interp);
        read_gltf(&out)
    };
    let (linear, cubic) = (played("linear"), played("cubic"));
    let (mut runs, mut moving) = (0, 0);
    for n in 0..tl.scene().len() {
        for pair in tl.node_frames(n).windows(2) {
            let (f, next) = (pair[0], pair[1]);
            if !tl.keyframe(f).unwrap().shape(n).hold || next - f < 2 {
                continue;
            }
            runs += 1;
            moving += moves(tl, n, f, next) as usize;
            for quarter in 4 * f..=4 * next {
                let t = quarter as f64 / 4.0 / fps;
                let (a, b) = (
                    &pose_as(&linear, t, false)[n],
                    &pose_as(&cubic, t, false)[n],
                );
                let off = (0..3)
                    .map(|k| (a.0[k] - b.0[k]).abs().max((a.2[k] - b.2[k]).abs()))
                    .fold(0.0, f64::max);
                assert!(
                    off < 1e-5,
                    "node {n}, frame {}: {a:?} vs {b:?}",
                    quarter as f64 / 4.0
                );
            }
        }
    }
    assert!(runs > 1 && moving > 0, "{runs} holds, {moving} moving");
}

/// Each rotation key is the sign (q or −q) nearer the key before, so a
/// player that lerps quaternion components (Blender's importer) takes the
/// short way between keys as ours does: in every example, linear and cubic
/// (with squad, the frames kept between keys too), and in a three-quarter
/// turn between two keys, whose quaternions from our Euler conversion are
/// more than a half turn apart in 4D (the export flips the second), and in
/// such turns under squad (the frames kept between keys flipped as well).
#[test]
fn exported_rotation_keys_are_sign_matched_key_to_key() {
    use inbetween::anim::Transform;
    let dir = scratch("signs");
    let mut inputs = Vec::new();
    for rotation in [RotationCurve::Slerp, RotationCurve::Squad] {
        let sub = dir.join(format!("{rotation:?}"));
        std::fs::create_dir_all(&sub).unwrap();
        inputs.extend(examples(&sub, Tangents::Uniform, rotation));
    }
    let mut spin = Document::new_scene();
    let t = Transform {
        rotation_deg: glam::Vec3::new(0.0, 270.0, 0.0),
        ..Transform::default()
    };
    spin.timeline.key_nodes(10, &[(0, t)]).unwrap();
    assert!(t.rotation().dot(Transform::default().rotation()) < 0.0);
    inputs.push(dir.join("spin.json"));
    keyframe::save(&spin, inputs.last().unwrap()).unwrap();
    spin.timeline.set_rotation_curve(RotationCurve::Squad);
    let t2 = Transform {
        rotation_deg: glam::Vec3::new(0.0, 540.0, 0.0),
        ..Transform::default()
    };
    spin.timeline.key_nodes(20, &[(0, t2)]).unwrap();
    inputs.push(dir.join("squad-spin.json"));
    keyframe::save(&spin, inputs.last().unwrap()).unwrap();
    let mut checked = 0;
    for input in &inputs {
        for interp in ["linear", "cubic"] {
            let out = input.with_extension(format!("{interp}.gltf"));
            export(input, &out, interp);
            let f = read_gltf(&out);
            let Some(anim) = f.json.get("animations").and_then(|a| a.get(0)) else {
                continue;
            };
            for ch in anim["channels"].as_array().unwrap() {
                if ch["target"]["path"] != "rotation" {
                    continue;
                }
                let sampler = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
                let q = f.floats(sampler["output"].as_u64().unwrap() as usize);
                // CUBICSPLINE: (in-tangent, value, out-tangent) per key.
                let (step, at) = match sampler["interpolation"].as_str() {
                    Some("CUBICSPLINE") => (3, 1),
                    _ => (1, 0),
                };
                let key = |k: usize| &q[4 * (step * k + at)..4 * (step * k + at) + 4];
                for k in 1..q.len() / (4 * step) {
                    let (a, b) = (key(k - 1), key(k));
                    let dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
                    assert!(
                        dot >= 0.0,
                        "{} {interp}: key {k} of {ch}: dot {dot}",
                        input.display()
                    );
                    checked += input.ends_with("spin.json") as usize;
                }
            }
        }
    }
    assert_eq!(checked, 2, "the spin's one pair of keys, linear and cubic");
}

/// +90° then −90° about x: quaternions whose dot is exactly 0 in f32 (a
/// half turn apart, both ways round as short). Ours keeps b's sign there
/// and turns through 0°; the export's sign matching must keep it too, or a
/// glTF player turns through 180°. So must the baked export's, between
/// two frames a half turn apart, and squad's.
#[test]
fn a_half_turn_between_keys_plays_the_same_way_round_in_gltf() {
    use glam::Vec3;
    use inbetween::anim::Transform;
    let dir = scratch("half-turn");
    std::fs::create_dir_all(&dir).unwrap();
    let mut doc = Document::new_scene();
    for (frame, x) in [(0, 90.0), (10, -90.0)] {
        let t = Transform {
            rotation_deg: Vec3::new(x, 0.0, 0.0),
            ..Transform::default()
        };
        doc.timeline.key_nodes(frame, &[(0, t)]).unwrap();
    }
    let input = dir.join("turn.json");
    keyframe::save(&doc, &input).unwrap();
    let want = sampled(&input, "linear", 10);
    let half = &want["frames"][5]["nodes"][0]["rotation_quat"];
    assert!(
        (half[0].as_f64().unwrap() - 1.0).abs() < 1e-6,
        "ours passes 0°: {half}"
    );
    for interp in ["linear", "cubic"] {
        let out = dir.join(format!("turn.{interp}.gltf"));
        export(&input, &out, interp);
        let worst = worst_error(
            &read_gltf(&out),
            &sampled(&input, interp, 10),
            doc.timeline.fps(),
            false,
        );
        assert!(worst[1] < 1e-4, "{interp}: {worst:?}");
    }
    // The same half turn in one frame, baked: half a frame in, a player
    // lerping the components turns as the exact export does, through 0°.
    let mut quick = Document::new_scene();
    for (frame, x) in [(0, 90.0), (1, -90.0)] {
        let t = Transform {
            rotation_deg: Vec3::new(x, 0.0, 0.0),
            ..Transform::default()
        };
        quick.timeline.key_nodes(frame, &[(0, t)]).unwrap();
    }
    let input = dir.join("quick.json");
    keyframe::save(&quick, &input).unwrap();
    let (exact, baked) = (dir.join("quick.gltf"), dir.join("quick.baked.gltf"));
    export(&input, &exact, "linear");
    export_with(&input, &baked, &["--interp", "linear", "--bake"]);
    let half = 0.5 / quick.timeline.fps() as f64;
    let exact = pose_as(&read_gltf(&exact), half, false)[0].1.clone();
    let baked = pose_as(&read_gltf(&baked), half, true)[0].1.clone();
    assert!((exact[3].abs() - 1.0).abs() < 1e-6, "exact: {exact:?}");
    // And under squad, whose cubic export keeps frames for glTF's slerp.
    quick.timeline.set_rotation_curve(RotationCurve::Squad);
    keyframe::save(&quick, &input).unwrap();
    let squad = dir.join("quick.squad.gltf");
    export(&input, &squad, "cubic");
    let squad = pose_as(&read_gltf(&squad), half, false)[0].1.clone();
    assert!(
        angle(&exact, &squad) < 1e-4,
        "exact {exact:?} squad {squad:?}"
    );
    assert!(
        angle(&exact, &baked) < 1e-4,
        "exact {exact:?} baked {baked:?}"
    );
}

#[test]
fn a_baked_export_plays_the_same_where_quaternions_are_lerped() {
    // The crane in cubic mode (its slew and jib turn far between keys): baked,
    // every channel is LINEAR with a key per frame, and a player that lerps
    // quaternion components (Blender's importer) gets `sample` at every
    // frame; the exact export, played so, does not.
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/crane.json");
    let dir = scratch("bake");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("baked.gltf");
    export_with(&input, &out, &["--interp", "cubic", "--bake"]);
    assert_eq!(validate(std::slice::from_ref(&out))[0]["warnings"], 0);
    let f = read_gltf(&out);
    let doc = keyframe::load(&input).unwrap();
    let tl = &doc.timeline;
    let samplers = f.json["animations"][0]["samplers"].as_array().unwrap();
    assert!(samplers.iter().all(|s| s["interpolation"] == "LINEAR"));
    let keys = f.floats(samplers[0]["input"].as_u64().unwrap() as usize);
    assert_eq!(keys.len() as u32, tl.last_frame() + 1);
    let want = sampled(&input, "cubic", tl.last_frame());
    let worst = |f: &File| {
        worst_error(f, &want, tl.fps(), true)
            .into_iter()
            .fold(0.0, f64::max)
    };
    let baked = worst(&f);
    assert!(baked < 1e-4, "{baked}");
    let exact = dir.join("exact.gltf");
    export(&input, &exact, "cubic");
    let off = worst(&read_gltf(&exact));
    assert!(
        off > 1e-3,
        "the exact export played with lerped quaternions is {off} off"
    );
}

#[test]
fn cubic_export_on_uneven_keys_has_different_in_and_out_tangents() {
    // The grid's keys are unevenly spaced; the uniform Catmull-Rom's
    // tangent at a key is the same per unit segment on both sides, so per
    // second it differs by the ratio of the segment lengths.
    let doc = grid(&Spec {
        nodes: 1,
        keys: 4,
        ..Spec::default()
    });
    let f = {
        let e = gltf::export(&doc, Interpolation::Cubic);
        let dir = scratch("tangents");
        let p = dir.join("g.glb");
        std::fs::write(&p, e.to_bytes(gltf::Format::Glb)).unwrap();
        read_gltf(&p)
    };
    let anim = &f.json["animations"][0];
    let s = anim["samplers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["interpolation"] == "CUBICSPLINE")
        .expect("a cubic channel");
    let out = f.floats(s["output"].as_u64().unwrap() as usize);
    // key 1: in-tangent at element 3, out-tangent at element 5 (VEC3)
    let (a, b) = (&out[9..12], &out[15..18]);
    let differs = (0..3).any(|k| (a[k] - b[k]).abs() > 1e-6 * (1.0 + a[k].abs()));
    assert!(differs, "in {a:?} out {b:?}");
}

// ---- materials: pbr, alpha, sides, vertex colours, images -------------------

/// `a` and `b` draw the same surfaces, bit for bit: the same nodes with
/// the same shapes and materials (every parameter's bits, the alpha mode),
/// the same custom meshes (geometry, sides, coordinates, vertex colours,
/// tangents, every map's pixels and sampler) and each map the same encoded
/// bytes (`what` names the comparison).
fn assert_same_surfaces(a: &Document, b: &Document, what: &str) {
    use inbetween::common::geometry::{CustomMesh, Texture};
    let (sa, sb) = (a.timeline.scene(), b.timeline.scene());
    assert_eq!(sa.len(), sb.len(), "{what}: nodes");
    for (na, nb) in sa.nodes().iter().zip(sb.nodes()) {
        assert_eq!(na.name, nb.name, "{what}");
        match (&na.mesh, &nb.mesh) {
            (Some(ma), Some(mb)) => {
                assert_eq!(ma.shape, mb.shape, "{what}: {}", na.name);
                let (pa, pb) = (&ma.material, &mb.material);
                assert_eq!(pa.shader, pb.shader, "{what}: {}", na.name);
                assert_eq!(pa.alpha, pb.alpha, "{what}: {}", na.name);
                assert_eq!(
                    pa.params.map(f32::to_bits),
                    pb.params.map(f32::to_bits),
                    "{what}: {} {:?} {:?}",
                    na.name,
                    pa.params,
                    pb.params
                );
            }
            (None, None) => {}
            _ => panic!("{what}: {} has a mesh in one only", na.name),
        }
    }
    assert_eq!(sa.meshes().len(), sb.meshes().len(), "{what}: meshes");
    let maps = |m: &CustomMesh| -> Vec<Option<std::sync::Arc<Texture>>> {
        vec![
            m.texture.clone(),
            m.normal_map.as_ref().map(|n| n.texture.clone()),
            m.maps.metal_rough.clone(),
            m.maps.occlusion.clone(),
            m.maps.emissive.clone(),
        ]
    };
    for (ma, mb) in sa.meshes().iter().zip(sb.meshes()) {
        // Positions are stored normalized to the unit box beside a
        // placement (CustomMesh::normalized), so the file's positions come
        // back through (p - centre) / half and centre + half * p: within a
        // few float roundings of the mesh's size, not bit for bit.
        let world = |m: &CustomMesh| -> Vec<glam::Vec3> {
            let g = &m.geometry;
            g.vertices
                .iter()
                .map(|v| m.placement.transform_point3(glam::Vec3::from(v.position)))
                .collect()
        };
        let size = ma.placement.to_scale_rotation_translation().0.max_element();
        for (pa, pb) in world(ma).into_iter().zip(world(mb)) {
            assert!(
                (pa - pb).abs().max_element() <= 4e-7 * size.max(1.0),
                "{what}: {}: {pa} {pb}",
                ma.name
            );
        }
        let bits = |m: &CustomMesh| -> Vec<u32> {
            let g = &m.geometry;
            g.vertices
                .iter()
                .flat_map(|v| v.normal.iter())
                .chain(m.uvs.iter().flatten())
                .chain(m.colors.iter().flatten())
                .chain(m.tangents.iter().flatten())
                .map(|f| f.to_bits())
                .collect()
        };
        assert_eq!(ma.name, mb.name, "{what}");
        assert_eq!(ma.two_sided, mb.two_sided, "{what}: {}", ma.name);
        assert_eq!(
            ma.geometry.indices, mb.geometry.indices,
            "{what}: {}",
            ma.name
        );
        assert_eq!(
            (ma.uvs.len(), ma.colors.len(), ma.tangents.len()),
            (mb.uvs.len(), mb.colors.len(), mb.tangents.len()),
            "{what}: {}",
            ma.name
        );
        let (ba, bb) = (bits(ma), bits(mb));
        if let Some(i) = (0..ba.len()).find(|&i| ba[i] != bb[i]) {
            panic!(
                "{what}: {}'s numbers differ at {i} of {}: {} against {}",
                ma.name,
                ba.len(),
                f32::from_bits(ba[i]),
                f32::from_bits(bb[i])
            );
        }
        for (ta, tb) in maps(ma).into_iter().zip(maps(mb)) {
            assert_eq!(ta, tb, "{what}: {}'s maps", ma.name);
            if let (Some(ta), Some(tb)) = (ta, tb) {
                assert!(ta.encoded.is_some(), "{what}: {} keeps its bytes", ta.name);
                assert_eq!(ta.encoded, tb.encoded, "{what}: {}'s bytes", ta.name);
            }
        }
    }
}

/// The file at `path` as JSON: a .gltf's text, or a .glb's JSON chunk.
fn gltf_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(b"glTF") {
        let length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&bytes[20..20 + length]).unwrap()
    } else {
        serde_json::from_slice(&bytes).unwrap()
    }
}

/// A .glb's binary chunk.
fn glb_bin(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap();
    let length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let at = 20 + length;
    let bin = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    bytes[at + 8..at + 8 + bin].to_vec()
}

/// Image `i` of a .glb's JSON `json` and binary chunk `bin`: its bytes.
fn glb_image(json: &Value, bin: &[u8], i: usize) -> Vec<u8> {
    let view = &json["bufferViews"][json["images"][i]["bufferView"].as_u64().unwrap() as usize];
    let at = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let n = view["byteLength"].as_u64().unwrap() as usize;
    bin[at..at + n].to_vec()
}

/// `json` (a .gltf written by us) with our extras removed from every
/// material: what another tool that knows only core glTF reads.
fn core_only(mut json: Value) -> Value {
    for m in json["materials"].as_array_mut().unwrap() {
        m.as_object_mut().unwrap().remove("extras");
    }
    json
}

#[test]
fn blender_pbr_materials_come_back_bit_for_bit_from_core_gltf_validator_clean() {
    let dir = scratch("materials");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["features", "spheres"] {
        let input = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/blender/{name}.glb"));
        let a = gltf::import(&input, &Options::default()).unwrap().document;
        let mut files = Vec::new();
        for ext in ["glb", "gltf"] {
            let out = dir.join(format!("{name}.{ext}"));
            gltf::save(&a, &out, Interpolation::Linear).unwrap();
            files.push(out);
        }
        // The core material alone, without our extras, must say it all.
        let core = dir.join(format!("{name}.core.gltf"));
        std::fs::write(&core, core_only(gltf_json(&files[1])).to_string()).unwrap();
        files.push(core);
        for r in validate(&files) {
            assert_eq!(r["errors"], 0, "{r:#}");
            assert_eq!(r["warnings"], 0, "{r:#}");
        }
        for f in &files {
            let b = gltf::import(f, &Options::default()).unwrap().document;
            assert_same_surfaces(&a, &b, &f.display().to_string());
            // And again: export of the import is a fixed point.
            let again = f.with_extension("again.glb");
            gltf::save(&b, &again, Interpolation::Linear).unwrap();
            let c = gltf::import(&again, &Options::default()).unwrap().document;
            assert_same_surfaces(&b, &c, &again.display().to_string());
        }
        // Each image as the source had it, once.
        let (src, out) = (gltf_json(&input), gltf_json(&files[0]));
        let (src_bin, out_bin) = (glb_bin(&input), glb_bin(&files[0]));
        let images = |j: &Value| {
            j.get("images")
                .and_then(Value::as_array)
                .map_or(0, Vec::len)
        };
        assert_eq!(images(&out), images(&src), "{name}");
        for i in 0..images(&src) {
            assert_eq!(out["images"][i]["mimeType"], src["images"][i]["mimeType"]);
            assert!(
                glb_image(&out, &out_bin, i) == glb_image(&src, &src_bin, i),
                "{name}"
            );
        }
    }
}

#[test]
fn features_export_as_core_alpha_sides_emission_and_vertex_colours() {
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/features.glb");
    let dir = scratch("features");
    std::fs::create_dir_all(&dir).unwrap();
    let doc = gltf::import(&input, &Options::default()).unwrap().document;
    let out = dir.join("features.gltf");
    gltf::save(&doc, &out, Interpolation::Linear).unwrap();
    let j = gltf_json(&out);
    let materials = j["materials"].as_array().unwrap();
    let with = |key: &'static str, value: Value| materials.iter().filter(move |m| m[key] == value);
    // The checker-masked plane: MASK at 0.5, its texture read at TEXCOORD_0.
    let mask: Vec<_> = with("alphaMode", "MASK".into()).collect();
    assert_eq!(mask.len(), 1, "{materials:#?}");
    assert_eq!(mask[0]["alphaCutoff"], 0.5);
    let base = &mask[0]["pbrMetallicRoughness"]["baseColorTexture"];
    assert!(base["index"].is_u64() && base.get("texCoord").is_none_or(|t| t == 0));
    // The pane: BLEND at alpha 0.5, no cutoff (it means nothing there).
    let blend: Vec<_> = with("alphaMode", "BLEND".into()).collect();
    assert_eq!(blend.len(), 1, "{materials:#?}");
    assert_eq!(blend[0]["pbrMetallicRoughness"]["baseColorFactor"][3], 0.5);
    assert!(blend[0].get("alphaCutoff").is_none());
    // The one double-sided plane.
    assert_eq!(
        with("doubleSided", true.into()).count(),
        1,
        "{materials:#?}"
    );
    // The green glow at strength 4, its extension declared.
    let glow: Vec<_> = materials
        .iter()
        .filter(|m| m["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] == 4.0)
        .collect();
    assert_eq!(glow.len(), 1, "{materials:#?}");
    let src = gltf_json(&input);
    let src_glow = src["materials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["extensions"]["KHR_materials_emissive_strength"].is_object())
        .unwrap();
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    assert_eq!(
        numbers(&glow[0]["emissiveFactor"]),
        numbers(&src_glow["emissiveFactor"])
    );
    assert!(
        j["extensionsUsed"]
            .as_array()
            .unwrap()
            .contains(&"KHR_materials_emissive_strength".into())
    );
    assert!(j.get("extensionsRequired").is_none());
    // The vertex-coloured cube's COLOR_0: FLOAT VEC4, within [0, 1].
    let colors: Vec<usize> = j["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m["primitives"].as_array().unwrap())
        .filter_map(|p| p["attributes"]["COLOR_0"].as_u64())
        .map(|a| a as usize)
        .collect();
    assert_eq!(colors.len(), 1);
    let acc = &j["accessors"][colors[0]];
    assert_eq!(
        (acc["componentType"].as_u64(), acc["type"].as_str()),
        (Some(5126), Some("VEC4"))
    );
    assert!(
        acc["min"]
            .as_array()
            .is_none_or(|m| m.iter().all(|v| v.as_f64().unwrap() >= 0.0))
    );
    // Every pbr material is metallic-roughness in core glTF.
    for m in materials {
        let pbr = &m["pbrMetallicRoughness"];
        assert!(
            pbr["metallicFactor"].is_number() && pbr["roughnessFactor"].is_number(),
            "{m}"
        );
    }
}

/// A .gltf of two quads whose five maps all read one JPEG (`jpeg`): the
/// first draws it as base colour, the second as base colour under another
/// sampler and as its metal/rough, occlusion and emissive maps.
fn one_jpeg_five_maps(jpeg: &[u8]) -> Value {
    let floats = |v: &[f32]| v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
    let mut bin = floats(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.]);
    bin.extend(floats(&[0., 0., 1.].repeat(4)));
    bin.extend(floats(&[0., 1., 1., 1., 1., 0., 0., 0.]));
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let image_at = bin.len();
    bin.extend(jpeg);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let t = |i: usize| serde_json::json!({ "index": i });
    let meshes = [0, 1].map(|m| {
        serde_json::json!({ "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2 }, "indices": 3, "material": m,
        }] })
    });
    serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "name": "one", "mesh": 0 }, { "name": "two", "mesh": 1, "translation": [2, 0, 0] }],
        "meshes": meshes,
        "materials": [
            { "pbrMetallicRoughness": { "baseColorTexture": t(0) } },
            {
                "pbrMetallicRoughness": { "baseColorTexture": t(1), "metallicRoughnessTexture": t(0) },
                "occlusionTexture": { "index": 0, "strength": 0.25 },
                "emissiveTexture": t(0), "emissiveFactor": [1, 0.5, 0.25],
            },
        ],
        "textures": [{ "source": 0, "sampler": 0 }, { "source": 0, "sampler": 1 }],
        "samplers": [{}, { "magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33648 }],
        "images": [{ "name": "photo", "bufferView": 4, "mimeType": "image/jpeg" }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR" },
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 128, "byteLength": 12 },
            { "buffer": 0, "byteOffset": image_at, "byteLength": jpeg.len() },
        ],
        "buffers": [{ "byteLength": bin.len(), "uri": uri }],
    })
}

#[test]
fn a_jpeg_read_by_five_maps_stays_that_jpeg_decoded_once_and_written_once() {
    use inbetween::common::geometry::ImageFormat;
    let dir = scratch("jpeg");
    std::fs::create_dir_all(&dir).unwrap();
    let photo = image::RgbImage::from_fn(32, 16, |x, y| {
        image::Rgb([(x * 8) as u8, (y * 16) as u8, ((x ^ y) * 8) as u8])
    });
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 85)
        .encode_image(&photo)
        .unwrap();
    let input = dir.join("photo.gltf");
    std::fs::write(&input, one_jpeg_five_maps(&jpeg).to_string()).unwrap();
    let doc = gltf::import(&input, &Options::default()).unwrap().document;
    let meshes = doc.timeline.scene().meshes();
    assert_eq!(meshes.len(), 2);
    let two = &meshes[1];
    let maps = [
        meshes[0].texture.clone().unwrap(),
        two.texture.clone().unwrap(),
        two.maps.metal_rough.clone().unwrap(),
        two.maps.occlusion.clone().unwrap(),
        two.maps.emissive.clone().unwrap(),
    ];
    // One decode: the first texture's pixels under both samplers, the same
    // bytes behind all five; the first sampler's texture one Arc.
    for m in &maps {
        let e = m.encoded.as_ref().unwrap();
        assert_eq!(e.format, ImageFormat::Jpeg);
        assert!(*e.bytes == jpeg[..]);
        assert!(std::sync::Arc::ptr_eq(
            &e.bytes,
            &maps[0].encoded.as_ref().unwrap().bytes
        ));
        assert_eq!(m.rgba, maps[0].rgba);
    }
    for m in [&maps[2], &maps[3], &maps[4]] {
        assert!(std::sync::Arc::ptr_eq(m, &maps[0]));
    }
    assert_ne!(maps[1].sampler, maps[0].sampler);

    // glTF: the JPEG once, as itself; a texture per sampler.
    let out = dir.join("photo.glb");
    gltf::save(&doc, &out, Interpolation::Linear).unwrap();
    for r in validate(std::slice::from_ref(&out)) {
        assert_eq!(r["errors"], 0, "{r:#}");
        assert_eq!(r["warnings"], 0, "{r:#}");
    }
    let j = gltf_json(&out);
    assert_eq!(j["images"].as_array().unwrap().len(), 1, "{}", j["images"]);
    assert_eq!(j["images"][0]["mimeType"], "image/jpeg");
    assert!(glb_image(&j, &glb_bin(&out), 0) == jpeg);
    assert_eq!(j["textures"].as_array().unwrap().len(), 2);
    assert_eq!(j["samplers"].as_array().unwrap().len(), 2);
    let m1 = &j["materials"][1];
    for t in [
        &m1["pbrMetallicRoughness"]["metallicRoughnessTexture"],
        &m1["occlusionTexture"],
        &m1["emissiveTexture"],
    ] {
        assert_eq!(
            t["index"],
            j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"]
        );
    }
    assert_eq!(m1["occlusionTexture"]["strength"], 0.25);
    let back = gltf::import(&out, &Options::default()).unwrap().document;
    assert_same_surfaces(&doc, &back, "photo.glb");

    // The keyframe file: version 7, the JPEG as it came, once, each of
    // the five textures naming it.
    let text = keyframe::to_text(&doc);
    let file: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(file["version"], 7);
    assert!(!text.contains("\"png\""));
    assert_eq!(file["images"].as_array().unwrap().len(), 1);
    let stored = base64::engine::general_purpose::STANDARD
        .decode(file["images"][0]["jpeg"].as_str().unwrap())
        .unwrap();
    assert!(stored == jpeg);
    assert_eq!(file["meshes"][1]["emissive_map"]["image"], 0);
    assert_eq!(text.matches("\"image\": 0").count(), 5);
    let reread = keyframe::parse(&text, &dir.join("photo.json")).unwrap();
    assert_same_surfaces(&doc, &reread, "photo.json");
    // Read back, the image is decoded once: one Arc per name and sampler.
    let m = reread.timeline.scene().meshes();
    let (a, b) = (
        m[0].texture.as_ref().unwrap(),
        m[1].maps.emissive.as_ref().unwrap(),
    );
    assert!(std::sync::Arc::ptr_eq(a, b));
    let (c, d) = (
        m[1].texture.as_ref().unwrap(),
        m[1].maps.occlusion.as_ref().unwrap(),
    );
    assert!(!std::sync::Arc::ptr_eq(c, d) && c.sampler != d.sampler);
    assert!(std::sync::Arc::ptr_eq(
        &c.encoded.as_ref().unwrap().bytes,
        &d.encoded.as_ref().unwrap().bytes
    ));
}
