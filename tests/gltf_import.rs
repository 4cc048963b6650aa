//! glTF and OBJ import: the hand-made fixtures in tests/gltf/ (see
//! make_fixtures.py there), every bad file with its own message, the round
//! trips export → import → sample and import → export → import, and the
//! version 2 keyframe file that holds imported meshes.

mod support;

use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec3};
use inbetween::anim::{Document, Interpolation, Pose, RotationCurve, Tangents, Timeline};
use inbetween::common::material::{Shader, ShapeRef};
use inbetween::formats::gltf::{self, Imported, Options};
use inbetween::formats::{keyframe, open};

const DEG: f32 = std::f32::consts::PI / 180.0;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/gltf")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    support::scratch("gltf_import", name)
}

fn import(name: &str, options: &Options) -> Imported {
    gltf::import(&fixture(name), options).unwrap_or_else(|e| panic!("{e}"))
}

fn animation(name: &str) -> Options {
    Options {
        animation: Some(name.into()),
        ..Options::default()
    }
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() < eps
}

fn angle(a: Quat, b: Quat) -> f32 {
    let d = (a - b).length().min((a + b).length());
    4.0 * (d / 2.0).min(1.0).asin()
}

#[test]
fn nested_nodes_with_a_matrix_and_trs_keep_names_meshes_and_world_pose() {
    let im = import("nested.gltf", &Options::default());
    let tl = &im.document.timeline;
    let s = tl.scene();
    let names: Vec<&str> = s.nodes().iter().map(|n| n.name.as_str()).collect();
    // The second "arm" becomes arm.001 (as Blender names copies); the
    // nameless camera node is named by its index.
    assert_eq!(names, ["root", "arm", "arm.001", "node3"]);
    let parents: Vec<_> = s.nodes().iter().map(|n| n.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(0)]);
    assert!(
        im.warnings
            .iter()
            .any(|w| w.contains("2 repeated or missing node names were made unique")),
        "{:?}",
        im.warnings
    );

    // The matrix: rotation 0.5 rad about z, scale 2, translation (1, 2, 3).
    let root = tl.keyframe(0).unwrap().transforms().unwrap()[0];
    assert!(close(root.translation, Vec3::new(1.0, 2.0, 3.0), 1e-5));
    assert!(close(root.scale, Vec3::splat(2.0), 1e-5));
    assert!(close(
        root.rotation_deg,
        Vec3::new(0.0, 0.0, 0.5 / DEG),
        1e-3
    ));

    // World pose at frame 0 is the glTF's own product of node matrices.
    let node_m = |t: Vec3, r: Quat, s: Vec3| Mat4::from_scale_rotation_translation(s, r, t);
    let m_root = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
        * Mat4::from_rotation_z(0.5)
        * Mat4::from_scale(Vec3::splat(2.0));
    // frame 0 of "bob": arm's translation is (0, 0, 0), arm.001's rotation identity
    let m_arm = node_m(
        Vec3::ZERO,
        Quat::from_rotation_x(0.4),
        Vec3::new(1.0, 2.0, 1.0),
    );
    let m_arm1 = node_m(Vec3::new(2.0, 0.0, 0.0), Quat::IDENTITY, Vec3::ONE);
    let mut pose = Pose::new(s);
    pose.update(tl, 0, Interpolation::Linear);
    assert!(pose.world(2).abs_diff_eq(m_root * m_arm * m_arm1, 1e-4));

    // One mesh of its own, shared by both arms, normalised into [-1, 1]^3:
    // the bar spans x 0..2, so its placement moves it by (1, 0, 0).
    assert_eq!(s.meshes().len(), 1);
    let bar = &s.meshes()[0];
    assert_eq!(bar.name, "bar");
    assert!(
        bar.placement
            .abs_diff_eq(Mat4::from_translation(Vec3::X), 1e-6)
    );
    for v in &bar.geometry.vertices {
        assert!(Vec3::from(v.position).abs().max_element() <= 1.0 + 1e-6);
    }
    for i in [1, 2] {
        let m = s.nodes()[i].mesh.unwrap();
        assert_eq!(m.shape, ShapeRef::Custom(0));
        assert_eq!(m.material.shader, Shader::Pbr);
        assert_eq!(m.material.get("color"), Some(&[0.8, 0.1, 0.1][..]));
    }
    // The camera: yfov 0.8 rad, 8 units along the root's local z.
    let cam = im.document.camera.expect("the camera is imported");
    assert!((cam.fov_deg - 0.8 / DEG).abs() < 1e-3);
    let eye = m_root.transform_point3(Vec3::new(0.0, 0.0, 8.0));
    assert!(close(Vec3::from(cam.eye), eye, 1e-4));
    // It looks down its node's −Z, at a target as far along the view as
    // the eye is from the origin.
    let view = Vec3::from(cam.target) - eye;
    let forward = m_root.transform_vector3(-Vec3::Z).normalize();
    assert!(close(view.normalize(), forward, 1e-4), "{view}");
    assert!((view.length() - eye.length()).abs() < 1e-3, "{view}");
}

#[test]
fn linear_curves_get_keys_only_on_their_own_key_frames() {
    let im = import("nested.gltf", &Options::default());
    // Both animations, as clips: "bob" plays.
    assert_eq!(im.imported, [0, 1]);
    assert_eq!(im.playing, None);
    let tl = &im.document.timeline;
    // "bob": translation keys at 0, 0.5, 2 s; rotation at 0, 1 s; 30 fps.
    assert_eq!(tl.fps(), 30.0);
    assert_eq!(tl.frames(), &[0, 15, 30, 60]);
    let at = |frame: u32| tl.sample(frame, Interpolation::Linear);
    // 1.5 s: two thirds of the way from (0, 1, 0) to (1, 1, -1)
    assert!(close(
        at(45)[1].translation,
        Vec3::new(2.0 / 3.0, 1.0, -2.0 / 3.0),
        1e-5
    ));
    // 0.5 s: half of a 3 rad turn about y
    assert!(angle(at(15)[2].rotation, Quat::from_rotation_y(1.5)) < 1e-4);
    assert!(angle(at(7)[2].rotation, Quat::from_rotation_y(3.0 * 7.0 / 30.0)) < 1e-4);
    // held after the last key
    assert!(close(
        at(90)[1].translation,
        Vec3::new(1.0, 1.0, -1.0),
        1e-6
    ));
}

/// The "spin" animation of nested.gltf, evaluated by hand from the fixture:
/// STEP scale of arm.001 (1 until 0.3 s, 2 until 1.5 s, then 0.5) and the
/// CUBICSPLINE translation of arm.
fn spin(t: f32) -> (Vec3, Vec3) {
    let scale = Vec3::splat(if t < 0.3 {
        1.0
    } else if t < 1.5 {
        2.0
    } else {
        0.5
    });
    // (in, value, out) per key at 0, 1, 3 s
    let keys = [
        (Vec3::ZERO, Vec3::ZERO, Vec3::X),
        (
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
        ),
        (
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::ZERO,
        ),
    ];
    let times = [0.0, 1.0, 3.0];
    let translation = if t >= 3.0 {
        keys[2].1
    } else {
        let k = if t < 1.0 { 0 } else { 1 };
        let td = times[k + 1] - times[k];
        let s = (t - times[k]) / td;
        let (s2, s3) = (s * s, s * s * s);
        keys[k].1 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + keys[k].2 * (td * (s3 - 2.0 * s2 + s))
            + keys[k + 1].1 * (-2.0 * s3 + 3.0 * s2)
            + keys[k + 1].0 * (td * (s3 - s2))
    };
    (translation, scale)
}

#[test]
fn step_and_cubicspline_are_reproduced_at_every_frame_in_both_modes() {
    for fps in [30.0, 24.0] {
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            let im = import(
                "nested.gltf",
                &Options {
                    animation: Some("spin".into()),
                    fps: Some(fps),
                    mode: Some(mode),
                },
            );
            assert_eq!(im.mode, mode);
            let tl = &im.document.timeline;
            assert_eq!(tl.fps(), fps);
            let last = (3.0 * fps) as u32;
            assert_eq!(tl.last_frame(), last);
            for frame in 0..=last + 3 {
                let s = tl.sample(frame, mode);
                let (t, sc) = spin(frame as f32 / fps);
                assert!(
                    close(s[1].translation, t, 1e-4),
                    "{fps} {mode:?} {frame}: {} vs {t}",
                    s[1].translation
                );
                assert!(
                    close(s[2].scale, sc, 1e-4),
                    "{fps} {mode:?} {frame}: {} vs {sc}",
                    s[2].scale
                );
            }
            // 0.3 s is frame 7.2 at 24 fps: the step shows from frame 8.
            if fps == 24.0 {
                assert_eq!(tl.sample(7, mode)[2].scale, Vec3::ONE);
                assert_eq!(tl.sample(8, mode)[2].scale, Vec3::splat(2.0));
            }
        }
    }
}

#[test]
fn two_animations_pick_by_name_or_index_and_unknown_ones_are_listed() {
    let by_name = import("nested.gltf", &animation("spin"));
    let by_index = import("nested.gltf", &animation("1"));
    assert_eq!(by_name.imported, [1]);
    assert_eq!(by_name.animations, ["0 \"bob\"", "1 \"spin\""]);
    assert_eq!(by_name.document, by_index.document);
    let e = gltf::import(&fixture("nested.gltf"), &animation("walk"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nested.gltf") && e.contains("no animation `walk`"),
        "{e}"
    );
    assert!(e.contains("0 \"bob\", 1 \"spin\""), "{e}");
}

#[test]
fn an_external_bin_and_a_glb_load() {
    let ext = import("external.gltf", &Options::default());
    let tl = &ext.document.timeline;
    assert_eq!(tl.frames(), &[0]);
    assert_eq!(tl.scene().nodes()[0].name, "bar");
    assert!(close(
        tl.keyframe(0).unwrap().transforms().unwrap()[0].translation,
        -Vec3::Z,
        1e-6
    ));
    assert_eq!(tl.scene().meshes()[0].geometry.indices.len(), 36);

    let glb = import("box.glb", &Options::default());
    let tl = &glb.document.timeline;
    assert_eq!(tl.frames(), &[0, 30, 60]);
    let mid = tl.sample(30, Interpolation::Linear)[0].translation;
    assert!(close(mid, Vec3::new(0.0, 2.0, 0.0), 1e-6));
    // A box from -1 to 1 needs no placement.
    assert!(
        tl.scene().meshes()[0]
            .placement
            .abs_diff_eq(Mat4::IDENTITY, 1e-6)
    );
}

#[test]
fn a_skin_with_unsigned_byte_joints_comes_in_bound_to_its_bone() {
    // skin.gltf: a cube skinned to one joint `bone` (JOINTS_0 as
    // UNSIGNED_BYTE, the usual type), the bone one unit up.
    let im = import("skin.gltf", &Options::default());
    assert!(
        !im.warnings.iter().any(|w| w.contains("skin")),
        "{:?}",
        im.warnings
    );
    let s = im.document.timeline.scene();
    assert_eq!(s.len(), 2);
    let ShapeRef::Custom(c) = s.nodes()[0].mesh.unwrap().shape else {
        panic!("a custom mesh")
    };
    let mesh = &s.meshes()[c as usize];
    let skin = mesh.skin.as_ref().expect("the skin is imported");
    assert_eq!(skin.joints, ["bone"]);
    assert_eq!(skin.influences.len(), mesh.geometry.vertices.len());
    assert!(
        skin.influences
            .iter()
            .all(|i| i.joints[0] == 0 && i.weights[0] == 1.0)
    );
    // Posed, the cube follows the bone: it is drawn by its joint.
    let tl = &im.document.timeline;
    let mut pose = Pose::new(s);
    pose.update(tl, 0, Interpolation::Linear);
    let points = pose.deformed(0).expect("deformed by its skin");
    assert_eq!(points.len(), mesh.geometry.vertices.len());
    assert!(pose.deformed(1).is_none(), "the bone draws nothing");
}

/// Each bad file of tests/gltf/bad, and what its error must say.
const BAD_FILES: &[(&str, &[&str])] = &[
    (
        "syntax.gltf",
        &["not a readable glTF file", "trailing comma", "line 3"],
    ),
    (
        "missing-buffer.gltf",
        &["buffers[0]", "nowhere.bin", "No such file"],
    ),
    (
        "short-buffer.gltf",
        &[
            "buffers[0]",
            "byteLength is 4096 but only 648 bytes are there",
        ],
    ),
    (
        "accessor-range.gltf",
        &[
            "accessors[0] (POSITION",
            "run past the end of bufferViews[0]",
        ],
    ),
    (
        "component-type.gltf",
        &[
            "accessors[0]",
            "componentType is UNSIGNED_SHORT, expected FLOAT",
        ],
    ),
    (
        "normal-type.gltf",
        &["accessors[1] (NORMAL", "type is VEC4, expected VEC3"],
    ),
    (
        "index-type.gltf",
        &["accessors[2]", "type is VEC2, expected SCALAR"],
    ),
    ("huge-count.gltf", &["accessors[2]", "count 4000000000"]),
    (
        "count-at-limit.gltf",
        &["accessors[2]", "run past the end of bufferViews[2]"],
    ),
    (
        "position-count-at-limit.gltf",
        &[
            "accessors[0] (POSITION",
            "run past the end of bufferViews[0]",
        ],
    ),
    (
        "bad-index.gltf",
        &["indices of meshes[0]", "index 5", "outside the 3 vertices"],
    ),
    ("shear-matrix.gltf", &["node `bar`", "shear"]),
    ("singular-matrix.gltf", &["node `bar`", "singular"]),
    ("projective-matrix.gltf", &["node `bar`", "projective"]),
    ("infinite-matrix.gltf", &["node `bar`", "not finite"]),
    (
        "two-parents.gltf",
        &["nodes[2]", "child of both nodes[0] and nodes[1]"],
    ),
    (
        "decreasing-times.gltf",
        &["animations[0].samplers[0]", "strictly increasing"],
    ),
    ("truncated.glb", &["not a readable glTF file"]),
    (
        "position-index.gltf",
        &[
            "meshes[0].primitives[0]",
            "POSITION names accessor 2147483648, but the file has 3",
        ],
    ),
    (
        "skin-no-weight.gltf",
        &[
            "meshes[0].primitives[0]",
            "vertex 0 has no positive joint weight",
        ],
    ),
    (
        "skin-joint-index.gltf",
        &["skins[0]", "a vertex names joint 3, but the skin has 1"],
    ),
    (
        "skin-no-weights.gltf",
        &[
            "meshes[0].primitives[0]",
            "has only one of JOINTS_0 and WEIGHTS_0",
        ],
    ),
    (
        "skin-inverse-binds.gltf",
        &["skins[0]", "1 inverse bind matrices for 2 joints"],
    ),
    (
        "skin-float-joints.gltf",
        &[
            "JOINTS_0",
            "componentType is FLOAT, expected UNSIGNED_BYTE or UNSIGNED_SHORT",
        ],
    ),
    // Indices the gltf crate follows with an unwrap, which its validation
    // does not all check (a channel's target node panicked, found by fuzzing).
    (
        "channel-node.gltf",
        &[
            "animations[1].channels[1]",
            "target node 57, but the file has 4 nodes",
        ],
    ),
    (
        "channel-sampler.gltf",
        &[
            "animations[0].channels[1]",
            "sampler 2, but the animation has 2 samplers",
        ],
    ),
    (
        "channel-path.gltf",
        &[
            "animations[0].channels[0]",
            "target path `color` is none of",
        ],
    ),
    (
        "child-node.gltf",
        &["nodes[1]", "child 4, but the file has 4 nodes"],
    ),
    (
        "scene-node.gltf",
        &["scenes[0]", "names node 7, but the file has 4 nodes"],
    ),
    (
        "camera-object.gltf",
        &[
            "cameras[0]",
            "is orthographic but has no `orthographic` object",
        ],
    ),
    (
        "skin-joint-node.gltf",
        &["skins[0]", "joint 9, but the file has 2 nodes"],
    ),
    (
        "texture-source.gltf",
        &["textures[0]", "source image 1, but the file has 1 images"],
    ),
    (
        "material-texture.gltf",
        &[
            "materials[0]",
            "normalTexture names texture 3, but the file has 0 textures",
        ],
    ),
    (
        "image-mime.gltf",
        &["images[0]", "has a bufferView but no mimeType"],
    ),
    (
        "image-source.gltf",
        &["images[0]", "has neither a uri nor a bufferView"],
    ),
];

#[test]
fn every_bad_file_is_an_error_naming_the_file_and_the_problem() {
    for (name, want) in BAD_FILES {
        let path = fixture(&format!("bad/{name}"));
        let e = gltf::import(&path, &Options::default())
            .expect_err(name)
            .to_string();
        assert!(
            e.starts_with(&path.display().to_string()),
            "names the file: {e}"
        );
        for w in *want {
            assert!(e.contains(w), "{name}: `{e}` should say `{w}`");
        }
    }
    let e = gltf::import(Path::new("/no/such/file.gltf"), &Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/no/such/file.gltf") && e.contains("cannot read"),
        "{e}"
    );
}

// ---- round trips ------------------------------------------------------------

fn assets() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

/// The worst difference between two timelines' samples over every frame.
fn worst(a: &Timeline, b: &Timeline, mode: Interpolation, frames: u32) -> f32 {
    let mut worst = 0f32;
    for f in 0..=frames {
        for (x, y) in a.sample(f, mode).iter().zip(b.sample(f, mode)) {
            worst = worst
                .max((x.translation - y.translation).abs().max_element())
                .max((x.scale - y.scale).abs().max_element())
                .max(angle(x.rotation, y.rotation));
        }
    }
    worst
}

fn through_gltf(doc: &Document, mode: Interpolation, dir: &Path, name: &str) -> Imported {
    let out = dir.join(name);
    gltf::save(doc, &out, mode).unwrap();
    gltf::import(&out, &Options::default()).unwrap()
}

#[test]
fn export_import_sample_equals_the_original_at_every_frame() {
    let dir = scratch("round-trip");
    for path in assets() {
        let mut doc = keyframe::load(&path).unwrap();
        for tangents in [Tangents::Uniform, Tangents::TimeAware] {
            doc.timeline.set_tangents(tangents);
            for (mode, ext) in [
                (Interpolation::Linear, "glb"),
                (Interpolation::Cubic, "gltf"),
            ] {
                let back = through_gltf(&doc, mode, &dir, &format!("x.{ext}"));
                let (a, b) = (&doc.timeline, &back.document.timeline);
                assert_eq!(back.mode, mode, "the export's interpolation is fitted for");
                let e = worst(a, b, mode, a.length() + 2);
                assert!(e < 1e-4, "{} {mode:?} {tangents:?}: {e}", path.display());
                // Nothing was lost: the same keys, names, materials, stage.
                // (Smooth rotations go out as many LINEAR keys, and come
                // back as keys of their own.)
                if a.rotation_curve() == RotationCurve::Squad && mode == Interpolation::Cubic {
                    assert!(a.frames().iter().all(|f| b.frames().contains(f)));
                } else {
                    assert_eq!(a.frames(), b.frames(), "{}", path.display());
                }
                assert_eq!(
                    (a.fps(), a.length(), a.tangents()),
                    (b.fps(), b.length(), b.tangents())
                );
                let meshes = |t: &Timeline| -> Vec<_> {
                    t.scene()
                        .nodes()
                        .iter()
                        .map(|n| (n.name.clone(), n.parent, n.mesh))
                        .collect()
                };
                assert_eq!(meshes(a), meshes(b));
                assert_eq!(doc.camera, back.document.camera);
                assert_eq!(doc.light, back.document.light);
                assert!(back.warnings.is_empty(), "{:?}", back.warnings);
            }
        }
    }
}

/// Two documents the same to within `eps`: nodes, meshes, keys, transforms.
fn assert_same(a: &Document, b: &Document, eps: f32) {
    let (ta, tb) = (&a.timeline, &b.timeline);
    assert_eq!(ta.scene().nodes(), tb.scene().nodes());
    assert_eq!(ta.frames(), tb.frames());
    for n in 0..ta.scene().len() {
        assert_eq!(ta.node_frames(n), tb.node_frames(n), "node {n}'s keys");
    }
    assert_eq!(ta.scene().meshes().len(), tb.scene().meshes().len());
    for (x, y) in ta.scene().meshes().iter().zip(tb.scene().meshes()) {
        assert_eq!(x.geometry.indices, y.geometry.indices);
        assert!(x.placement.abs_diff_eq(y.placement, eps));
        for (v, w) in x.geometry.vertices.iter().zip(&y.geometry.vertices) {
            assert!(close(v.position.into(), w.position.into(), eps));
            assert!(close(v.normal.into(), w.normal.into(), eps));
        }
    }
    for &f in ta.frames() {
        let (ka, kb) = (ta.keyframe(f).unwrap(), tb.keyframe(f).unwrap());
        for n in 0..ta.scene().len() {
            let (Some(x), Some(y)) = (ka.transform(n), kb.transform(n)) else {
                assert_eq!(ka.holds(n), kb.holds(n), "frame {f}, node {n}");
                continue;
            };
            assert!(close(x.translation, y.translation, eps) && close(x.scale, y.scale, eps));
            assert!(angle(x.rotation(), y.rotation()) < eps, "frame {f}");
        }
    }
}

#[test]
fn import_export_import_is_stable() {
    let dir = scratch("stable");
    for (name, options) in [
        ("nested.gltf", Options::default()),
        (
            "nested.gltf",
            Options {
                animation: Some("spin".into()),
                mode: Some(Interpolation::Cubic),
                ..Options::default()
            },
        ),
        ("box.glb", Options::default()),
        ("external.gltf", Options::default()),
    ] {
        let first = import(name, &options);
        let second = through_gltf(&first.document, first.mode, &dir, "again.glb");
        assert_eq!(second.mode, first.mode);
        assert_same(&first.document, &second.document, 1e-5);
        let third = through_gltf(&second.document, second.mode, &dir, "third.gltf");
        assert_same(&second.document, &third.document, 1e-5);
    }
}

// ---- OBJ ----------------------------------------------------------------------

#[test]
fn obj_objects_become_nodes_with_meshes_of_their_own() {
    let dir = scratch("obj");
    std::fs::write(dir.join("two.mtl"), "newmtl green\nKd 0.1 0.7 0.2\n").unwrap();
    let obj = "mtllib two.mtl\n\
               o tri\nusemtl green\nv 0 0 0\nv 4 0 0\nv 0 2 0\nf 1 2 3\n\
               o quad\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 4 5 6 7\n";
    let path = dir.join("two.obj");
    std::fs::write(&path, obj).unwrap();
    let im = open::import(&path, &Options::default()).unwrap();
    let s = im.document.timeline.scene();
    let names: Vec<&str> = s.nodes().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["tri", "quad"]);
    assert_eq!(s.meshes().len(), 2);
    assert_eq!(
        s.meshes()[1].geometry.indices.len(),
        6,
        "the quad is triangulated"
    );
    assert_eq!(
        s.nodes()[0].mesh.unwrap().material.get("color"),
        Some(&[0.1, 0.7, 0.2][..])
    );
    // The triangle spans 4 x 2: normalised to 2 x 1, placed back.
    let tri = &s.meshes()[0];
    let far = tri.placement.transform_point3(Vec3::new(1.0, -0.5, 0.0));
    assert!(close(far, Vec3::new(4.0, 0.0, 0.0), 1e-5), "{far}");
    assert_eq!(im.document.timeline.frames(), &[0]);

    // Normals indexed apart from positions (`f v//vn`): a position shared
    // by two faces with their own normals (a hard edge) is split in two.
    let normals = dir.join("normals.obj");
    std::fs::write(
        &normals,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 1 0 0\n\
         f 1//1 2//1 3//1\nf 1//2 3//2 4//2\n",
    )
    .unwrap();
    let im = open::import(&normals, &Options::default()).unwrap();
    let g = &im.document.timeline.scene().meshes()[0].geometry;
    assert_eq!(
        g.vertices.len(),
        6,
        "the two corners shared with other normals are split"
    );
    for (face, want) in g.indices.chunks(3).zip([Vec3::Z, Vec3::X]) {
        for &i in face {
            let n = Vec3::from(g.vertices[i as usize].normal);
            assert!(close(n, want, 1e-5), "{n} should be {want}");
        }
    }

    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let e = open::import(&bad, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(&bad.display().to_string()), "{e}");
}

// ---- the version 2 keyframe file ------------------------------------------------

#[test]
fn imported_meshes_save_as_version_2_and_load_back_equal() {
    let dir = scratch("v2");
    let im = import("nested.gltf", &animation("spin"));
    let path = dir.join("nested.json");
    keyframe::save(&im.document, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    // The import keys each node at frames of its own: version 4.
    assert!(im.document.timeline.has_partial_keys());
    assert!(text.contains("\"version\": 4"), "{}", &text[..200]);
    let back = keyframe::load(&path).unwrap();
    assert_eq!(back, im.document);
    assert_eq!(
        keyframe::to_text(&back),
        text,
        "saving again changes nothing"
    );
    // Where every keyframe holds every node, meshes of its own make version 2.
    let mut full = im.document.clone();
    for f in full.timeline.frames().to_vec() {
        let pose = full.timeline.transforms_at(f, Interpolation::Linear);
        full.timeline.set_keyframe(f, pose).unwrap();
    }
    let text = keyframe::to_text(&full);
    assert!(text.contains("\"version\": 2"));

    // Without meshes of its own a document is still version 1.
    let plain = keyframe::load(&assets()[0]).unwrap();
    assert!(!plain.timeline.has_partial_keys());
    assert!(keyframe::to_text(&plain).contains("\"version\": 1"));

    // Broken meshes are refused with a message.
    let bad = |from: &str, to: &str, want: &str| {
        assert!(text.contains(from), "{from}");
        let e = keyframe::parse(&text.replacen(from, to, 1), Path::new("v2.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "`{e}` should say `{want}`");
    };
    bad(
        "[0, 1, 2]",
        "[0, 1, 99]",
        "names a vertex beyond the 24 positions",
    );
    bad("\"custom\": 0", "\"custom\": 3", "has 1 meshes");
    bad(
        "[1.0, -0.5, -0.5]",
        "[3.0, -0.5, -0.5]",
        "outside the model space",
    );
    bad("\"version\": 2", "\"version\": 1", "needs version 2");
    bad(
        "\"custom\": 0",
        "\"custom\": 0, \"shape\": \"cube\"",
        "not both",
    );
}

// ---- the command line -------------------------------------------------------------

#[test]
fn the_commands_write_files_and_say_what_they_did() {
    let dir = scratch("cli");
    let out = dir.join("nested.json");
    let o = support::inbetween(
        &[
            "import",
            fixture("nested.gltf").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("2 animations") && err.contains("1 \"spin\""),
        "{err}"
    );
    assert!(
        err.contains("warning") && err.contains("made unique"),
        "{err}"
    );
    assert!(keyframe::load(&out).is_ok());

    let glb = dir.join("nested.glb");
    let o = support::inbetween(
        &[
            "export",
            out.to_str().unwrap(),
            "--out",
            glb.to_str().unwrap(),
            "--interp",
            "cubic",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&glb).unwrap().starts_with(b"glTF"));

    // The embedded demo, without a FILE.
    let demo = dir.join("demo.gltf");
    let o = support::inbetween(&["export", "--out", demo.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let o = support::inbetween(
        &[
            "export",
            out.to_str().unwrap(),
            "--out",
            dir.join("x.fbx").to_str().unwrap(),
        ],
        &[],
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("must end in .gltf or .glb"));

    let bad = fixture("bad/two-parents.gltf");
    let o = support::inbetween(
        &[
            "import",
            bad.to_str().unwrap(),
            "--out",
            dir.join("y.json").to_str().unwrap(),
        ],
        &[],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("two-parents.gltf") && err.contains("child of both"),
        "{err}"
    );
    assert!(
        !dir.join("y.json").exists(),
        "no file is written on failure"
    );
}

#[test]
fn the_window_exports_gltf_through_an_editor_command() {
    use inbetween::app::editor::{Command, Editor};
    let dir = scratch("editor");
    let demo = inbetween::anim::Document::demo();
    let mut e = Editor::new(demo.clone(), None, 16.0 / 9.0);
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    let out = dir.join("demo.glb");
    e.apply(Command::ExportGltf(out.clone()));
    let m = e.prompts().message.clone().expect("a message");
    assert!(!m.error && m.text.contains("exported"), "{m:?}");
    assert!(!e.is_dirty(), "exporting is not an edit");
    let back = gltf::import(&out, &Options::default()).unwrap();
    assert_eq!(
        back.mode,
        Interpolation::Cubic,
        "exported as the window plays"
    );
    let tl = &demo.timeline;
    assert!(
        worst(
            tl,
            &back.document.timeline,
            Interpolation::Cubic,
            tl.length()
        ) < 1e-4
    );

    e.apply(Command::ExportGltf(dir.join("no/such/folder/x.glb")));
    let m = e.prompts().message.clone().expect("a message");
    assert!(m.error && m.text.contains("not exported"), "{m:?}");
}

#[test]
fn animations_of_the_same_nodes_come_in_as_clips_that_play_and_save() {
    // nested.gltf: "bob" and "spin" both drive node 1: two clips.
    let mut doc = import("nested.gltf", &Options::default()).document;
    assert_eq!(doc.clip_names(), ["bob", "spin"]);
    assert_eq!(doc.active_clip(), Some("bob"));
    let bob = import("nested.gltf", &animation("bob")).document;
    let spin = import("nested.gltf", &animation("spin")).document;
    let samples = |d: &Document| -> Vec<Vec<(Vec3, Quat, Vec3)>> {
        (0..=d.timeline.last_frame() + 2)
            .map(|f| {
                d.timeline
                    .sample(f, Interpolation::Linear)
                    .iter()
                    .map(|s| (s.translation, s.rotation, s.scale))
                    .collect()
            })
            .collect()
    };
    assert_eq!(samples(&doc), samples(&bob));
    // Saved and loaded, the clips are all there.
    let path = scratch("clips").join("clips.json");
    keyframe::save(&doc, &path).unwrap();
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("\"clip\": \"bob\"")
    );
    assert_eq!(keyframe::load(&path).unwrap(), doc);
    // Playing "spin" plays what importing "spin" alone gives.
    doc.play_clip("spin").unwrap();
    assert_eq!(doc.active_clip(), Some("spin"));
    assert_eq!(samples(&doc), samples(&spin));
    assert_eq!(doc.timeline.fps(), spin.timeline.fps());
    keyframe::save(&doc, &path).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), doc);
    // And back.
    doc.play_clip("bob").unwrap();
    assert_eq!(samples(&doc), samples(&bob));
    let e = doc.play_clip("walk").unwrap_err().to_string();
    assert_eq!(e, "no clip `walk`; the file has bob, spin");
    // The command line plays a clip by name, and names the file when it has none such.
    let out = support::inbetween(
        &[
            "sample",
            "--clip",
            "spin",
            "--frame",
            "40",
            fixture("nested.gltf").to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = &v["frames"][0]["nodes"][1]["translation"];
    let want = spin.timeline.sample(40, Interpolation::Linear)[1].translation;
    assert!(
        (t[0].as_f64().unwrap() as f32 - want.x).abs() < 1e-6,
        "{t} vs {want}"
    );
    let out = support::inbetween(
        &[
            "sample",
            "--clip",
            "walk",
            "--frame",
            "0",
            fixture("nested.gltf").to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("nested.gltf") && err.contains("no clip `walk`"),
        "{err}"
    );
}

#[test]
fn clips_export_as_named_animations_and_come_back_as_clips() {
    let doc = import("nested.gltf", &Options::default()).document;
    let dir = scratch("clips-export");
    let out = dir.join("clips.glb");
    gltf::save(&doc, &out, Interpolation::Linear).unwrap();
    let back = gltf::import(&out, &Options::default()).unwrap().document;
    assert_eq!(back.clip_names(), ["bob", "spin"]);
    for clip in ["bob", "spin"] {
        let (mut a, mut b) = (doc.clone(), back.clone());
        a.play_clip(clip).unwrap();
        b.play_clip(clip).unwrap();
        for f in 0..=a.timeline.last_frame() {
            let (sa, sb) = (
                a.timeline.sample(f, Interpolation::Linear),
                b.timeline.sample(f, Interpolation::Linear),
            );
            for (x, y) in sa.iter().zip(&sb) {
                assert!(close(x.translation, y.translation, 1e-4), "{clip} {f}");
                assert!(close(x.scale, y.scale, 1e-4), "{clip} {f}");
                let d = (x.rotation - y.rotation)
                    .length()
                    .min((x.rotation + y.rotation).length());
                assert!(d < 1e-4, "{clip} {f}: {} vs {}", x.rotation, y.rotation);
            }
        }
    }
}

/// A still clip, and clips that drive different nodes, come back as the
/// clips they were (our export marks its clips; a still one gets one key),
/// each as long as it was.
#[test]
fn still_and_disjoint_clips_survive_export() {
    use inbetween::anim::{Clip, Clips};
    let mut doc = Document::demo();
    let fps = doc.timeline.fps();
    doc.clips = Clips {
        active: 0,
        all: vec![
            Clip {
                name: "move".into(),
                fps,
                length: 0,
                keys: Vec::new(),
                shapes: Vec::new(),
                weights: Vec::new(),
            },
            Clip {
                name: "hold".into(),
                fps,
                length: 90,
                keys: vec![(0, Vec::new())],
                shapes: Vec::new(),
                weights: Vec::new(),
            },
        ],
    };
    // A clip holding the first node still, elsewhere than its own place:
    // its channel is written, though it never changes.
    let scene = doc.timeline.scene();
    let mut aside: Vec<(String, inbetween::anim::Transform)> = (0..scene.len())
        .map(|n| (scene.nodes()[n].name.clone(), doc.timeline.rest()[n]))
        .collect();
    aside[0].1.translation += Vec3::new(5.0, 0.0, 0.0);
    let moved_to = aside[0].1.translation;
    // Another node moves, so the clip is an animation, not a still one.
    let mut other = aside[1].clone();
    other.1.translation += Vec3::Y;
    doc.clips.all.push(Clip {
        name: "aside".into(),
        fps,
        length: 30,
        keys: vec![(0, aside), (30, vec![other])],
        shapes: Vec::new(),
        weights: Vec::new(),
    });
    let out = scratch("clips-still").join("clips.glb");
    gltf::save(&doc, &out, Interpolation::Linear).unwrap();
    let mut back = gltf::import(&out, &Options::default()).unwrap().document;
    assert_eq!(back.clip_names(), ["move", "hold", "aside"]);
    let mut aside = back.clone();
    aside.play_clip("aside").unwrap();
    for f in [0, 15, 29] {
        let at = aside.timeline.sample(f, Interpolation::Linear)[0].translation;
        assert!(close(at, moved_to, 1e-4), "aside {f}: {at} vs {moved_to}");
    }
    assert_eq!(back.timeline.length(), doc.timeline.length());
    let moving = back.timeline.clone();
    back.play_clip("hold").unwrap();
    assert_eq!(back.timeline.frames(), &[0]);
    assert_eq!(back.timeline.length(), 90);
    let rest = doc.timeline.sample(0, Interpolation::Linear);
    for f in [0, 45, 89] {
        for (x, y) in back
            .timeline
            .sample(f, Interpolation::Linear)
            .iter()
            .zip(&rest)
        {
            assert!(close(x.translation, y.translation, 1e-4), "hold {f}");
        }
    }
    for f in [0, 37, 90] {
        let (a, b) = (
            doc.timeline.sample(f, Interpolation::Linear),
            moving.sample(f, Interpolation::Linear),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!(close(x.translation, y.translation, 1e-4), "move {f}");
        }
    }
}

// ---- hand-made files: what the fixtures do not feed in ---------------------

/// A glTF written by hand: one buffer in a file beside it whose name has a
/// space (so its URI is percent-encoded), views and accessors appended.
#[derive(Default)]
struct Hand {
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl Hand {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(serde_json::json!({
            "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()
        }));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn accessor(&mut self, a: serde_json::Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn floats(&mut self, v: &[f32], kind: &str) -> usize {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let width = match kind {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "MAT4" => 16,
            _ => 4,
        };
        let mut a = serde_json::json!({
            "bufferView": view, "componentType": 5126, "count": v.len() / width, "type": kind
        });
        let column = |c: usize| v.iter().skip(c).step_by(width).copied();
        let min: Vec<f32> = (0..width)
            .map(|c| column(c).fold(f32::MAX, f32::min))
            .collect();
        let max: Vec<f32> = (0..width)
            .map(|c| column(c).fold(f32::MIN, f32::max))
            .collect();
        a["min"] = serde_json::json!(min);
        a["max"] = serde_json::json!(max);
        self.accessor(a)
    }

    /// Writes NAME.gltf and "NAME data.bin" into `dir`, `rest` holding the
    /// scene, nodes, meshes and animations.
    fn write(self, dir: &Path, name: &str, mut rest: serde_json::Value) -> PathBuf {
        let bin = format!("{name} data.bin");
        std::fs::write(dir.join(&bin), &self.bin).unwrap();
        rest["asset"] = serde_json::json!({ "version": "2.0" });
        rest["buffers"] = serde_json::json!([{
            "uri": format!("{name}%20data.bin"), "byteLength": self.bin.len()
        }]);
        rest["bufferViews"] = serde_json::Value::Array(self.views);
        rest["accessors"] = serde_json::Value::Array(self.accessors);
        let path = dir.join(format!("{name}.gltf"));
        std::fs::write(&path, serde_json::to_string(&rest).unwrap()).unwrap();
        path
    }
}

/// A scene of one node drawing one mesh of `primitives`.
fn one_mesh(primitives: serde_json::Value) -> serde_json::Value {
    serde_json::json!({
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "mesh", "mesh": 0 }],
        "meshes": [{ "primitives": primitives }]
    })
}

/// A scratch folder holding pixel.png, the 1x1 image
/// [`with_pixel_material`] names.
fn scratch_with_pixel(name: &str) -> PathBuf {
    let dir = scratch(name);
    image::RgbaImage::new(1, 1)
        .save(dir.join("pixel.png"))
        .unwrap();
    dir
}

/// `scene` with `material` as its only one, its texture index 0 naming
/// pixel.png beside the file.
fn with_pixel_material(
    mut scene: serde_json::Value,
    material: serde_json::Value,
) -> serde_json::Value {
    scene["materials"] = serde_json::json!([material]);
    scene["textures"] = serde_json::json!([{ "source": 0 }]);
    scene["images"] = serde_json::json!([{ "uri": "pixel.png" }]);
    scene
}

/// The imported mesh's triangles in the file's own coordinates (placement
/// undone), with their face normals.
fn triangles_of(doc: &Document, mesh: usize) -> Vec<([Vec3; 3], Vec3)> {
    let m = &doc.timeline.scene().meshes()[mesh];
    let g = &m.geometry;
    let p = |i: u32| {
        m.placement
            .transform_point3(Vec3::from(g.vertices[i as usize].position))
    };
    g.indices
        .chunks(3)
        .map(|t| {
            let v = [p(t[0]), p(t[1]), p(t[2])];
            (v, (v[1] - v[0]).cross(v[2] - v[0]).normalize())
        })
        .collect()
}

/// Strips and fans become triangles wound as glTF 2.0 §3.7.2.1 says (all
/// facing +z here, the way the file's vertices turn), UNSIGNED_BYTE indices
/// read, a percent-encoded URI found, and normals made where the file has
/// none (smooth, facing +z on a flat mesh).
#[test]
fn strips_and_fans_with_byte_indices_and_no_normals() {
    let dir = scratch("hand-strip");
    let mut h = Hand::default();
    // A strip of two triangles: (0,1) (0,0) (1,1) (1,0).
    let strip = h.floats(
        &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0],
        "VEC3",
    );
    let view = h.view(&[0u8, 1, 2, 3]);
    let strip_indices = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5121, "count": 4, "type": "SCALAR"
    }));
    // A fan of two triangles about (0,0): (1,0) (0.7,0.7) (0,1).
    let fan = h.floats(
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.7, 0.7, 0.0, 0.0, 1.0, 0.0],
        "VEC3",
    );
    let path = h.write(
        &dir,
        "strip",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1] }],
            "nodes": [{ "name": "strip", "mesh": 0 }, { "name": "fan", "mesh": 1 }],
            "meshes": [
                { "primitives": [{ "attributes": { "POSITION": strip },
                                   "indices": strip_indices, "mode": 5 }] },
                { "primitives": [{ "attributes": { "POSITION": fan }, "mode": 6 }] }
            ]
        }),
    );
    let doc = open::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    for (mesh, name) in [(0, "strip"), (1, "fan")] {
        let tris = triangles_of(&doc, mesh);
        assert_eq!(tris.len(), 2, "{name}");
        for (v, n) in &tris {
            assert!(close(*n, Vec3::Z, 1e-5), "{name}: {v:?} faces {n}");
        }
        let m = &doc.timeline.scene().meshes()[mesh];
        for v in &m.geometry.vertices {
            let n = m.placement.transform_vector3(Vec3::from(v.normal));
            assert!(close(n.normalize(), Vec3::Z, 1e-5), "{name}: normal {n}");
        }
    }
    // the strip's four corners, in the file's order of first use
    let (first, _) = triangles_of(&doc, 0)[0];
    assert!(close(first[0], Vec3::new(0.0, 1.0, 0.0), 1e-5));
    assert!(close(first[1], Vec3::ZERO, 1e-5));
    assert!(close(first[2], Vec3::new(1.0, 1.0, 0.0), 1e-5));
    // the second: vertices 2, 1, 3 (an odd triangle's first two swapped)
    let (second, _) = triangles_of(&doc, 0)[1];
    assert!(
        close(second[0], Vec3::new(1.0, 1.0, 0.0), 1e-5),
        "{second:?}"
    );
    assert!(close(second[1], Vec3::ZERO, 1e-5), "{second:?}");
    assert!(
        close(second[2], Vec3::new(1.0, 0.0, 0.0), 1e-5),
        "{second:?}"
    );
}

/// A sparse accessor replaces the elements it names, reading its values
/// at their view's offset: positions (0,0,0) (5,5,5) (0,1,0) with element 1
/// replaced by (1,0,0), the values stored after twelve bytes of something
/// else.
#[test]
fn sparse_positions_replace_their_elements() {
    let dir = scratch("hand-sparse");
    // Indices as bytes and as shorts (little-endian), after two bytes of
    // something else.
    for (kind, indices) in [(5121, vec![7u8, 7, 1, 2]), (5123, vec![7, 7, 1, 0, 2, 0])] {
        let mut h = Hand::default();
        let base = h.floats(&[0.0, 0.0, 0.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0], "VEC3");
        // the bounds of what it holds after the replacement
        h.accessors[base]["min"] = serde_json::json!([0.0, 0.0, 0.0]);
        h.accessors[base]["max"] = serde_json::json!([1.0, 1.0, 0.0]);
        // Two indices two bytes into their view, two values twelve into theirs.
        let index_view = h.view(&indices);
        let mut values = vec![9u8; 12];
        values.extend(
            [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0]
                .iter()
                .flat_map(|x| x.to_le_bytes()),
        );
        let value_view = h.view(&values);
        h.accessors[base]["sparse"] = serde_json::json!({
            "count": 2,
            "indices": { "bufferView": index_view, "byteOffset": 2, "componentType": kind },
            "values": { "bufferView": value_view, "byteOffset": 12 }
        });
        let path = h.write(
            &dir,
            &format!("sparse-{kind}"),
            one_mesh(serde_json::json!([{ "attributes": { "POSITION": base } }])),
        );
        let doc = open::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document;
        let (v, n) = triangles_of(&doc, 0)[0];
        assert!(close(v[0], Vec3::ZERO, 1e-5), "{kind}: {v:?}");
        assert!(
            close(v[1], Vec3::X, 1e-5),
            "{kind}: element 1 replaced: {v:?}"
        );
        assert!(
            close(v[2], Vec3::Y, 1e-5),
            "{kind}: element 2 replaced: {v:?}"
        );
        assert!(close(n, Vec3::Z, 1e-5));
    }
}

/// A sparse accessor may replace every element, not more.
#[test]
fn a_sparse_accessor_replaces_at_most_every_element() {
    let dir = scratch("hand-sparse-count");
    for count in [3, 4] {
        let mut h = Hand::default();
        let base = h.floats(&[5.0; 9], "VEC3");
        h.accessors[base]["min"] = serde_json::json!([0.0, 0.0, 0.0]);
        h.accessors[base]["max"] = serde_json::json!([1.0, 1.0, 0.0]);
        let index_view = h.view(&[0u8, 1, 2, 2]);
        let values: Vec<u8> = [
            0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0,
        ]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
        let value_view = h.view(&values);
        h.accessors[base]["sparse"] = serde_json::json!({
            "count": count,
            "indices": { "bufferView": index_view, "componentType": 5121 },
            "values": { "bufferView": value_view }
        });
        let path = h.write(
            &dir,
            &format!("sparse-{count}"),
            one_mesh(serde_json::json!([{ "attributes": { "POSITION": base } }])),
        );
        let got = open::import(&path, &Options::default());
        if count == 3 {
            let doc = got.unwrap_or_else(|e| panic!("{e}")).document;
            let (v, _) = triangles_of(&doc, 0)[0];
            assert!(
                close(v[1], Vec3::X, 1e-5) && close(v[2], Vec3::Y, 1e-5),
                "{v:?}"
            );
        } else {
            let e = got.map(|_| ()).unwrap_err().to_string();
            assert!(
                e.contains("sparse count 4 is more than the accessor's 3"),
                "{e}"
            );
        }
    }
}

/// Positions and normals interleaved in one view (byteStride 24) are read
/// element by element; a stride shorter than the element is an error.
#[test]
fn interleaved_attributes_are_read_by_their_stride() {
    let dir = scratch("hand-stride");
    for stride in [24, 8] {
        let mut h = Hand::default();
        let interleaved: Vec<u8> = [
            [0.0f32, 0.0, 0.0, 0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        ]
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
        let view = h.view(&interleaved);
        h.views[view]["byteStride"] = serde_json::json!(stride);
        let position = h.accessor(serde_json::json!({
            "bufferView": view, "componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]
        }));
        let normal = h.accessor(serde_json::json!({
            "bufferView": view, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"
        }));
        let path = h.write(
            &dir,
            &format!("stride-{stride}"),
            one_mesh(
                serde_json::json!([{ "attributes": { "POSITION": position, "NORMAL": normal } }]),
            ),
        );
        let got = open::import(&path, &Options::default());
        if stride == 24 {
            let doc = got.unwrap_or_else(|e| panic!("{e}")).document;
            let (v, n) = triangles_of(&doc, 0)[0];
            assert!(
                close(v[1], Vec3::X, 1e-5) && close(v[2], Vec3::Y, 1e-5),
                "{v:?}"
            );
            assert!(close(n, Vec3::Z, 1e-5));
        } else {
            let e = got.map(|_| ()).unwrap_err().to_string();
            assert!(
                e.contains("has byteStride 8, less than the 12-byte element"),
                "{e}"
            );
        }
    }
}

/// Without our extras the frame rate is the first usual one every key time
/// falls on (1/25 s steps: 25; 1/24 s: 24), else 30.
#[test]
fn the_frame_rate_is_inferred_from_the_key_times() {
    let dir = scratch("hand-fps");
    for (name, times, fps) in [
        ("pal", vec![0.0, 0.04, 0.08, 0.4], 25.0),
        ("film", vec![0.0, 1.0 / 24.0, 5.0 / 24.0], 24.0),
        ("video", vec![0.0, 0.5, 1.0], 30.0),
        ("odd", vec![0.0, 0.013, 0.5], 30.0),
    ] {
        let path = moved(&dir, name, "moved", &times, &times);
        let doc = open::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document;
        assert_eq!(doc.timeline.fps(), fps, "{name}");
        // A rate asked for, or written in the scene's extras, that is not a
        // positive number is refused.
        for bad in [0.0, -24.0] {
            let e = open::import(
                &path,
                &Options {
                    fps: Some(bad),
                    ..Options::default()
                },
            )
            .expect_err("not a rate");
            assert!(
                e.to_string().contains("fps must be a positive number"),
                "{e}"
            );
        }
    }
    let h = Hand::default();
    let path = h.write(
        &dir,
        "negative",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0], "extras": { "inbetween": { "fps": -30 } } }],
            "nodes": [{ "name": "still" }]
        }),
    );
    let e = open::import(&path, &Options::default()).expect_err("a negative rate");
    assert!(
        e.to_string()
            .contains("fps must be a positive number, not -30"),
        "{e}"
    );
}

/// A hand-made file of one node, `name`, moved along x by a LINEAR
/// translation channel: x = `xs[k]` at `times[k]` seconds.
fn moved(dir: &Path, file: &str, name: &str, times: &[f32], xs: &[f32]) -> PathBuf {
    let mut h = Hand::default();
    let input = h.floats(times, "SCALAR");
    let values: Vec<f32> = xs.iter().flat_map(|&x| [x, 0.0, 0.0]).collect();
    let output = h.floats(&values, "VEC3");
    h.write(
        dir,
        file,
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "name": name }],
            "animations": [{
                "samplers": [{ "input": input, "output": output, "interpolation": "LINEAR" }],
                "channels": [{ "sampler": 0, "target": { "node": 0, "path": "translation" } }]
            }]
        }),
    )
}

/// A channel that ends between frames gets its last key on the frame
/// after (where it holds its last value), not at the animation's end.
#[test]
fn a_channel_ending_between_frames_is_keyed_on_the_frame_after() {
    let dir = scratch("hand-ends");
    let mut h = Hand::default();
    let short = h.floats(&[0.0, 0.51], "SCALAR");
    let long = h.floats(&[0.0, 2.0], "SCALAR");
    let moves = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], "VEC3");
    let path = h.write(
        &dir,
        "ends",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1] }],
            "nodes": [{ "name": "short" }, { "name": "long" }],
            "animations": [{
                "samplers": [
                    { "input": short, "output": moves, "interpolation": "LINEAR" },
                    { "input": long, "output": moves, "interpolation": "LINEAR" }
                ],
                "channels": [
                    { "sampler": 0, "target": { "node": 0, "path": "translation" } },
                    { "sampler": 1, "target": { "node": 1, "path": "translation" } }
                ]
            }]
        }),
    );
    let options = Options {
        fps: Some(30.0),
        ..Options::default()
    };
    let tl = open::import(&path, &options)
        .unwrap_or_else(|e| panic!("{e}"))
        .document
        .timeline;
    let n = tl.scene().index_of("short").unwrap();
    // 0.51 s is frame 15.3: the last key is at 16.
    assert_eq!(
        tl.node_frames(n).last(),
        Some(&16),
        "{:?}",
        tl.node_frames(n)
    );
    assert_eq!(tl.last_frame(), 60);
    let x = |f| tl.sample_node(n, f, Interpolation::Linear).translation.x;
    assert!((x(16) - 1.0).abs() < 1e-6 && (x(60) - 1.0).abs() < 1e-6); // A key time between frames is not a key of its own: a straight
    // motion through 0.51 s needs its ends only.
    let path = moved(
        &dir,
        "straight",
        "moved",
        &[0.0, 0.51, 1.0],
        &[0.0, 0.51, 1.0],
    );
    let tl = open::import(&path, &options).unwrap().document.timeline;
    assert_eq!(tl.node_frames(0), &[0, 30]);
}

/// glTF's metallic and roughness factors come in as pbr's own, as written,
/// each with the other's default beside it (metallic 1, roughness 1).
#[test]
fn metallic_and_roughness_factors_come_in_as_they_are() {
    let dir = scratch("hand-rough");
    let mut h = Hand::default();
    let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let cases = [
        (serde_json::json!({ "roughnessFactor": 0.3 }), 1.0, 0.3),
        (serde_json::json!({ "metallicFactor": 0.25 }), 0.25, 1.0),
        (
            serde_json::json!({ "metallicFactor": 0.0, "roughnessFactor": 0.0 }),
            0.0,
            0.0,
        ),
        (serde_json::json!({}), 1.0, 1.0),
    ];
    let materials: Vec<serde_json::Value> = cases
        .iter()
        .map(|(pbr, _, _)| serde_json::json!({ "pbrMetallicRoughness": pbr }))
        .collect();
    let meshes: Vec<serde_json::Value> = (0..cases.len())
        .map(|m| serde_json::json!({ "primitives": [{ "attributes": { "POSITION": tri }, "material": m }] }))
        .collect();
    let nodes: Vec<serde_json::Value> = (0..cases.len())
        .map(|m| serde_json::json!({ "name": format!("n{m}"), "mesh": m }))
        .collect();
    let path = h.write(
        &dir,
        "rough",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1, 2, 3] }],
            "nodes": nodes,
            "materials": materials,
            "meshes": meshes
        }),
    );
    let doc = open::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let scene = doc.timeline.scene();
    for (m, (pbr, metallic, roughness)) in cases.iter().enumerate() {
        let n = scene.index_of(&format!("n{m}")).unwrap();
        let material = scene.nodes()[n].mesh.unwrap().material;
        assert_eq!(material.shader, Shader::Pbr, "{pbr}");
        assert_eq!(material.get("metallic"), Some(&[*metallic][..]), "{pbr}");
        assert_eq!(material.get("roughness"), Some(&[*roughness][..]), "{pbr}");
    }
}

/// A skin may have as many joints as a 16-bit joint index can name
/// (65,535); one more is refused.
#[test]
fn a_skin_has_at_most_65535_joints() {
    let dir = scratch("hand-joints");
    for (name, joints, fits) in [("most", 65_535usize, true), ("more", 65_536, false)] {
        let mut h = Hand::default();
        let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
        let bone = h.view(&[0u8; 12]);
        let which = h.accessor(serde_json::json!({
            "bufferView": bone, "componentType": 5121, "count": 3, "type": "VEC4"
        }));
        let weights = h.floats(&[1.0, 0.0, 0.0, 0.0].repeat(3), "VEC4");
        let identity = [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let ibm = h.floats(&identity.repeat(joints), "MAT4");
        let mut nodes = vec![serde_json::json!({ "name": "skinned", "mesh": 0, "skin": 0 })];
        nodes.extend((0..joints).map(|j| serde_json::json!({ "name": format!("j{j}") })));
        let path = h.write(
            &dir,
            name,
            serde_json::json!({
                "scene": 0,
                "scenes": [{ "nodes": (0..=joints).collect::<Vec<_>>() }],
                "nodes": nodes,
                "meshes": [{ "primitives": [{ "attributes": {
                    "POSITION": tri, "JOINTS_0": which, "WEIGHTS_0": weights } }] }],
                "skins": [{ "joints": (1..=joints).collect::<Vec<_>>(), "inverseBindMatrices": ibm }]
            }),
        );
        match open::import(&path, &Options::default()) {
            Ok(im) if fits => assert_eq!(im.document.timeline.scene().len(), joints + 1),
            Err(e) if !fits => assert!(
                e.to_string()
                    .contains("has 65536 joints; 1 to 65535 are allowed"),
                "{e}"
            ),
            Ok(_) => panic!("{name}: imported"),
            Err(e) => panic!("{name}: {e}"),
        }
    }
}

/// An animation of exactly the most frames inbetween imports (1,000,000:
/// 40,000 s at 25 fps, both exact in f32) comes in; one that lasts a
/// frame longer is refused, saying why.
#[test]
fn the_longest_animation_is_a_million_frames() {
    let dir = scratch("hand-long");
    let options = Options {
        fps: Some(25.0),
        ..Options::default()
    };
    for (name, end, fits) in [("million", 40_000.0f32, true), ("more", 40_000.04, false)] {
        let path = moved(&dir, name, "slow", &[0.0, end], &[0.0, 1.0]);
        match open::import(&path, &options) {
            Ok(im) if fits => assert_eq!(im.document.timeline.last_frame(), 1_000_000),
            Err(e) if !fits => assert!(
                e.to_string()
                    .contains("1000001 frames at 25 fps; inbetween imports at most 1000000 frames"),
                "{e}"
            ),
            Ok(_) => panic!("{name}: imported"),
            Err(e) => panic!("{name}: {e}"),
        }
    }
}

/// A hand-made mesh with morph targets, in two primitives of two materials
/// (so two nodes of ours draw it), the first target's offsets sparse on a
/// zero accessor without a buffer view (how exporters store offsets that
/// touch few vertices), the second with NORMAL offsets; node weights over
/// the mesh's; a CUBICSPLINE weights channel. `change` edits the written
/// JSON.
fn morph_file(dir: &Path, name: &str, change: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    // Weights at 0 s and 1 s, CUBICSPLINE: per key in-tangents, values,
    // out-tangents, two targets each.
    let out = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0];
    morph_file_keyed(dir, name, (&[0.0, 1.0], &out, "CUBICSPLINE"), change)
}

/// [`morph_file`] with its weights channel's key times, output values and
/// interpolation given.
fn morph_file_keyed(
    dir: &Path,
    name: &str,
    (times, out, interpolation): (&[f32], &[f32], &str),
    change: impl FnOnce(&mut serde_json::Value),
) -> PathBuf {
    let mut h = Hand::default();
    let tri = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let a = h.floats(&tri, "VEC3");
    let b = h.floats(&tri.map(|v| v + 2.0), "VEC3");
    // Target 0: vertex 2 rises by 1 in z (sparse: one element).
    let index_view = h.view(&[2u8, 0, 0, 0]);
    let value_view = h.view(&[0.0f32, 0.0, 1.0].map(f32::to_le_bytes).concat());
    let sparse = |h: &mut Hand| {
        h.accessor(serde_json::json!({
            "componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 1.0],
            "sparse": { "count": 1,
                        "indices": { "bufferView": index_view, "componentType": 5121 },
                        "values": { "bufferView": value_view } }
        }))
    };
    let (sa, sb) = (sparse(&mut h), sparse(&mut h));
    // Target 1: every vertex moves by (0.5, 0, 0); normals tilt.
    let shift = h.floats(&[0.5, 0.0, 0.0].repeat(3), "VEC3");
    let tilt = h.floats(&[0.0, 0.1, 0.0].repeat(3), "VEC3");
    let times = h.floats(times, "SCALAR");
    let out = h.floats(out, "SCALAR");
    let json = serde_json::json!({
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "bump", "mesh": 0, "weights": [0.25, 0.0] }],
        "materials": [{ "name": "red" }, { "name": "blue" }],
        "meshes": [{
            "weights": [0.75, 0.0],
            "extras": { "targetNames": ["rise", "slide"] },
            "primitives": [
                { "attributes": { "POSITION": a }, "material": 0,
                  "targets": [{ "POSITION": sa }, { "POSITION": shift, "NORMAL": tilt }] },
                { "attributes": { "POSITION": b }, "material": 1,
                  "targets": [{ "POSITION": sb }, { "POSITION": shift, "NORMAL": tilt }] }
            ]
        }],
        "animations": [{
            "samplers": [{ "input": times, "output": out, "interpolation": interpolation }],
            "channels": [{ "sampler": 0, "target": { "node": 0, "path": "weights" } }]
        }]
    });
    let path = h.write(dir, name, json);
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    change(&mut json);
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    path
}

#[test]
fn morph_targets_come_in_with_their_names_weights_and_curve() {
    let dir = scratch("hand-morph");
    let path = morph_file(&dir, "morph", |_| {});
    let imported = open::import(&path, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    let doc = imported.document;
    let tl = &doc.timeline;
    let bump = tl.scene().index_of("bump").unwrap();
    let blue = tl.scene().index_of("bump.blue").unwrap();
    let morph = tl.scene().morph_of(bump).expect("targets");
    let names: Vec<&str> = morph.targets.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["rise", "slide"]);
    assert_eq!(morph.weights, [0.75, 0.0], "the mesh's own");
    assert_eq!(morph.targets[1].normals.len(), 3);
    let fps = tl.fps();
    // Keyed where the weights need it, by their difference from the
    // curve: at smoothstep's inflection (frame 15 of 30) the line between
    // its neighbours is within the tolerance.
    assert_eq!(fps, 30.0);
    assert!(
        !tl.node_frames(bump).contains(&15),
        "{:?}",
        tl.node_frames(bump)
    );
    let mut pose = Pose::new(tl.scene());
    for frame in 0..=fps as u32 + 2 {
        pose.update(tl, frame, Interpolation::Linear);
        // glTF's CUBICSPLINE from 0 to 1 with flat tangents: smoothstep.
        let s = (frame as f32 / fps).min(1.0);
        let want = s * s * (3.0 - 2.0 * s);
        for node in [bump, blue] {
            let w = pose.weights_of(node);
            assert!((w[0] - want).abs() < 1e-4, "frame {frame}: {w:?} vs {want}");
            assert!((w[1] - 0.5 * want).abs() < 1e-4, "frame {frame}: {w:?}");
            // Vertex 2 of each triangle: up by w0, right by w1/2.
            let p = pose.deformed(node).unwrap();
            let base = if node == bump { 0.0 } else { 2.0 };
            let expect = Vec3::new(base + 0.5 * w[1], base + 1.0, base + w[0]);
            assert!(
                close(p[2], expect, 1e-5),
                "frame {frame}: {} vs {expect}",
                p[2]
            );
        }
    }
    // A still file: the node's own weights beat the mesh's.
    let still = morph_file(&dir, "still", |j| {
        j.as_object_mut().unwrap().remove("animations");
    });
    let doc = open::import(&still, &Options::default()).unwrap().document;
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    assert_eq!(
        pose.weights_of(tl.scene().index_of("bump").unwrap()),
        &[0.25, 0.0]
    );
}

/// Weights keyed LINEAR and STEP (three keys of two targets) play as
/// glTF says at every frame.
#[test]
fn linear_and_step_morph_weights_play_as_keyed() {
    let dir = scratch("hand-morph-keys");
    let keys = [0.0, 0.0, 1.0, 0.5, 0.5, 1.0];
    for how in ["LINEAR", "STEP"] {
        let path = morph_file_keyed(&dir, how, (&[0.0, 0.5, 1.0], &keys, how), |_| {});
        let doc = open::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document;
        let tl = &doc.timeline;
        let bump = tl.scene().index_of("bump").unwrap();
        let mut pose = Pose::new(tl.scene());
        for frame in 0..=32u32 {
            pose.update(tl, frame, Interpolation::Linear);
            // Key k at frame 15k; between, the way there, or the key held.
            let k = (frame / 15).min(2) as usize;
            let s = if k == 2 || how == "STEP" {
                0.0
            } else {
                (frame % 15) as f32 / 15.0
            };
            let next = (k + 1).min(2);
            let want: Vec<f32> = (0..2)
                .map(|t| keys[2 * k + t] + s * (keys[2 * next + t] - keys[2 * k + t]))
                .collect();
            let w = pose.weights_of(bump);
            let off = (0..2).map(|t| (w[t] - want[t]).abs()).fold(0.0, f32::max);
            assert!(off < 1e-5, "{how} frame {frame}: {w:?} vs {want:?}");
        }
    }
}

/// Two primitives of one material merge with their targets: offsets
/// follow each other, and where the second has no normal offsets they are
/// zero for its vertices.
#[test]
fn merged_primitives_merge_their_morph_targets() {
    let dir = scratch("hand-morph-merge");
    let path = morph_file(&dir, "merged", |j| {
        let second = &mut j["meshes"][0]["primitives"][1];
        second["material"] = serde_json::json!(0);
        second["targets"][1]
            .as_object_mut()
            .unwrap()
            .remove("NORMAL");
    });
    let doc = open::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let scene = doc.timeline.scene();
    assert_eq!(scene.meshes().len(), 1);
    let morph = scene.meshes()[0].morph.as_ref().expect("targets");
    let (rise, slide) = (&morph.targets[0], &morph.targets[1]);
    assert_eq!((rise.positions.len(), slide.positions.len()), (6, 6));
    // Vertex 2 of each triangle rises; every vertex slides.
    let moved: Vec<bool> = rise.positions.iter().map(|d| d[2] != 0.0).collect();
    assert_eq!(moved, [false, false, true, false, false, true]);
    assert!(slide.positions.iter().all(|d| d[0] > 0.0));
    assert_eq!(slide.normals.len(), 6);
    assert!(slide.normals[..3].iter().all(|n| n[1] != 0.0));
    assert_eq!(&slide.normals[3..], &[[0.0; 3]; 3]);
}

#[test]
fn malformed_morph_targets_and_weights_are_errors_naming_the_part() {
    let dir = scratch("hand-morph-bad");
    type Change = fn(&mut serde_json::Value);
    let cases: [(&str, Change, &str); 6] = [
        (
            "fewer-targets",
            |j| {
                j["meshes"][0]["primitives"][1]["targets"]
                    .as_array_mut()
                    .unwrap()
                    .pop();
            },
            "meshes[0].primitives[1]: has 1 morph targets, the mesh's first primitive 2",
        ),
        (
            "short-offsets",
            |j| {
                let a = j["meshes"][0]["primitives"][0]["targets"][1]["POSITION"]
                    .as_u64()
                    .unwrap();
                j["accessors"][a as usize]["count"] = serde_json::json!(2);
            },
            "targets[1].POSITION has 2 elements, POSITION 3",
        ),
        (
            "mesh-weights",
            |j| j["meshes"][0]["weights"] = serde_json::json!([1.0]),
            "meshes[0].weights: has 1 weights for 2 morph targets",
        ),
        (
            "node-weights",
            |j| j["nodes"][0]["weights"] = serde_json::json!([1.0, 0.0, 0.0]),
            "nodes[0].weights: has 3 weights, but its mesh has 2 morph targets",
        ),
        (
            "outputs",
            |j| {
                let o = j["animations"][0]["samplers"][0]["output"]
                    .as_u64()
                    .unwrap();
                j["accessors"][o as usize]["count"] = serde_json::json!(10);
            },
            "10 output values for 2 key times of 2 morph targets; 12 expected",
        ),
        (
            "normals",
            |j| {
                let a = j["meshes"][0]["primitives"][0]["targets"][1]["NORMAL"]
                    .as_u64()
                    .unwrap();
                j["accessors"][a as usize]["count"] = serde_json::json!(1);
            },
            "targets[1].NORMAL has 1 elements, POSITION 3",
        ),
    ];
    for (name, change, says) in cases {
        let path = morph_file(&dir, name, change);
        let err = match open::import(&path, &Options::default()) {
            Ok(_) => panic!("{name}: imported"),
            Err(e) => e.to_string(),
        };
        assert!(
            err.contains(&format!("{name}.gltf")) && err.contains(says),
            "{name}: {err}"
        );
    }
}

/// Our own camera, light and sky in the scene's extras come back where
/// they make sense; one that cannot be drawn (a field of view outside
/// (1°, 170°), an eye on its target, a value beyond f32, a negative colour
/// or intensity) is dropped, so the file frames itself as one without.
#[test]
fn the_stage_in_our_extras_is_kept_only_where_it_can_be_drawn() {
    use inbetween::anim::{CameraSpec, LightSpec, SkySpec};
    let dir = scratch("hand-stage");
    let import_with = |name: &str, stage: serde_json::Value| -> Document {
        let path = Hand::default().write(
            &dir,
            name,
            serde_json::json!({
                "scene": 0,
                "scenes": [{ "nodes": [0], "extras": { "inbetween": stage } }],
                "nodes": [{ "name": "still" }]
            }),
        );
        open::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document
    };
    let camera = |eye: [f64; 3], fov: f64| serde_json::json!({ "eye": eye, "target": [0.0, 0.0, 0.0], "fov_deg": fov });
    for (i, (cam, kept)) in [
        (camera([0.0, 2.0, 8.0], 40.0), true),
        (camera([0.0, 2.0, 8.0], 1.5), true),
        (camera([0.0, 2.0, 8.0], 169.5), true),
        (camera([0.0, 2.0, 8.0], 1.0), false),
        (camera([0.0, 2.0, 8.0], 170.0), false),
        (camera([0.0, 0.0, 0.0], 40.0), false),
        (camera([1e39, 0.0, 8.0], 40.0), false),
        (
            serde_json::json!({ "eye": [0, 2, 8], "target": [1e39, 0, 0] }),
            false,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let doc = import_with(&format!("camera{i}"), serde_json::json!({ "camera": cam }));
        let want: Option<CameraSpec> = kept.then(|| serde_json::from_value(cam.clone()).unwrap());
        assert_eq!(doc.camera, want, "{cam}");
    }
    let light = |color: [f64; 3], intensity: f64| serde_json::json!({ "position": [1.0, 5.0, 2.0], "color": color, "intensity": intensity });
    for (i, (l, kept)) in [
        (light([1.0, 0.9, 0.8], 2.0), true),
        (light([0.0, 0.0, 0.0], 0.0), true),
        (light([1.0, -0.1, 0.8], 2.0), false),
        (light([1.0, 0.9, 0.8], -0.5), false),
        (light([1.0, 0.9, 1e39], 1.0), false),
        (light([1.0, 0.9, 0.8], 1e39), false),
        (serde_json::json!({ "position": [1e39, 5.0, 2.0] }), false),
    ]
    .into_iter()
    .enumerate()
    {
        let doc = import_with(&format!("light{i}"), serde_json::json!({ "light": l }));
        let want: Option<LightSpec> = kept.then(|| serde_json::from_value(l.clone()).unwrap());
        assert_eq!(doc.light, want, "{l}");
    }
    let sky = |zenith: [f64; 3]| serde_json::json!({ "zenith": zenith, "horizon": [0.8, 0.8, 0.9], "ground": [0.2, 0.2, 0.2] });
    for (i, (s, kept)) in [
        (sky([0.1, 0.3, 0.8]), true),
        (sky([0.0, 0.0, 0.0]), true),
        (sky([0.1, -0.3, 0.8]), false),
        (sky([0.1, 1e39, 0.8]), false),
        (
            serde_json::json!({ "zenith": [0.1, 0.3, 0.8], "horizon": [-1, 0, 0] }),
            false,
        ),
        (
            serde_json::json!({ "zenith": [0.1, 0.3, 0.8], "ground": [0, 0, -1] }),
            false,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let doc = import_with(&format!("sky{i}"), serde_json::json!({ "sky": s }));
        let want: Option<SkySpec> = kept.then(|| serde_json::from_value(s.clone()).unwrap());
        assert_eq!(doc.sky, want, "{s}");
    }
}

/// A node matrix whose last row is off 0 0 0 1 by an exporter's rounding
/// (up to 1e-6) is taken as the affine matrix it means.
#[test]
fn a_matrix_off_affine_by_rounding_is_taken_as_affine() {
    let dir = scratch("hand-rounding");
    let mut m = [0.0f64; 16];
    for k in [0, 5, 10, 15] {
        m[k] = 2.0;
    }
    m[15] = 1.0;
    m[12] = 3.0; // translation x
    m[11] = 1e-6; // the last row's z, rounding
    let path = Hand::default().write(
        &dir,
        "rounded",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "name": "rounded", "matrix": m }]
        }),
    );
    let doc = open::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let t = doc
        .timeline
        .keyframe(0)
        .unwrap()
        .transform(0)
        .copied()
        .unwrap();
    assert!((t.translation - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-6);
    assert!(
        (t.scale - Vec3::splat(2.0)).length() < 1e-5,
        "{:?}",
        t.scale
    );
}

/// Our export marks a built-in shape's mesh with its name, and the import
/// takes it back as the built-in only where the mesh is still just that
/// shape: a second primitive of another material (drawn by a node of its
/// own) makes each primitive a mesh of its own, and so does a corner moved.
#[test]
fn a_shape_hint_is_taken_only_for_a_mesh_that_is_just_the_shape() {
    let dir = scratch("hand-hint");
    let doc = Document::new_scene();
    let plain = dir.join("cube.gltf");
    gltf::save(&doc, &plain, Interpolation::Linear).unwrap();
    let back = gltf::import(&plain, &Options::default()).unwrap().document;
    let scene = back.timeline.scene();
    assert!(scene.meshes().is_empty(), "the cube comes back built in");
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&plain).unwrap()).unwrap();
    let mut second = json["meshes"][0]["primitives"][0].clone();
    let material = json["materials"][0].clone();
    json["materials"].as_array_mut().unwrap().push(material);
    second["material"] = serde_json::json!(1);
    json["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(second);
    let two = dir.join("two.gltf");
    std::fs::write(&two, serde_json::to_vec(&json).unwrap()).unwrap();
    let back = gltf::import(&two, &Options::default()).unwrap().document;
    let scene = back.timeline.scene();
    assert_eq!(scene.meshes().len(), 2, "one mesh a primitive");
    assert!(
        scene
            .nodes()
            .iter()
            .filter_map(|n| n.mesh.as_ref())
            .all(|m| matches!(m.shape, ShapeRef::Custom(_))),
        "no node draws the built-in"
    );
    // The cube with one corner moved (same triangles, same vertex count) is
    // no longer the cube.
    let glb = dir.join("cube.glb");
    gltf::save(&doc, &glb, Interpolation::Linear).unwrap();
    let mut bytes = std::fs::read(&glb).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let position = &json["accessors"][json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize];
    let view = &json["bufferViews"][position["bufferView"].as_u64().unwrap() as usize];
    let at = 20
        + json_len
        + 8
        + view["byteOffset"].as_u64().unwrap_or(0) as usize
        + position["byteOffset"].as_u64().unwrap_or(0) as usize;
    let x = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    bytes[at..at + 4].copy_from_slice(&(x * 0.5).to_le_bytes());
    let moved = dir.join("moved.glb");
    std::fs::write(&moved, &bytes).unwrap();
    let back = gltf::import(&moved, &Options::default()).unwrap().document;
    let scene = back.timeline.scene();
    assert_eq!(
        scene.meshes().len(),
        1,
        "the moved cube is a mesh of its own"
    );
}

/// KHR_lights_punctual: the first light on a node of the scene lights it,
/// its colour kept (negative parts as 0). A directional light shines down
/// its node's −Z, so it is placed 50 units back along +Z; a point light
/// where its node is in the world.
#[test]
fn the_first_punctual_light_in_the_scene_lights_it() {
    let dir = scratch("lights");
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let lit = |name: &str, nodes: serde_json::Value, scene: serde_json::Value| {
        let path = Hand::default().write(
            &dir,
            name,
            serde_json::json!({
                "extensionsUsed": ["KHR_lights_punctual"],
                "extensions": { "KHR_lights_punctual": { "lights": [
                    { "type": "directional", "color": [1.0, 0.5, -0.2] },
                    { "type": "point", "color": [0.2, 0.3, 0.4] }
                ] } },
                "scene": 0,
                "scenes": [scene],
                "nodes": nodes
            }),
        );
        gltf::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document
            .light
            .expect("a light")
    };
    let light = |i: usize| serde_json::json!({ "KHR_lights_punctual": { "light": i } });
    // The sun turned −90° about x shines straight down: it sits above.
    let sun = lit(
        "sun",
        serde_json::json!([
            { "name": "plain" },
            { "name": "sun", "rotation": [-s, 0.0, 0.0, s], "extensions": light(0) },
            { "name": "lamp", "translation": [1.0, 2.0, 3.0], "extensions": light(1) }
        ]),
        serde_json::json!({ "nodes": [0, 1, 2] }),
    );
    assert!(
        close(sun.position.into(), Vec3::new(0.0, 50.0, 0.0), 1e-4),
        "{sun:?}"
    );
    assert_eq!(sun.color, [1.0, 0.5, 0.0]);
    assert_eq!(sun.intensity, 1.0);
    // A lamp under a moved parent, after a sun outside the scene.
    let lamp = lit(
        "lamp",
        serde_json::json!([
            { "name": "sun", "extensions": light(0) },
            { "name": "parent", "translation": [0.0, 1.0, 0.0], "children": [2] },
            { "name": "lamp", "translation": [1.0, 2.0, 3.0], "extensions": light(1) }
        ]),
        serde_json::json!({ "nodes": [1] }),
    );
    assert!(
        close(lamp.position.into(), Vec3::new(1.0, 3.0, 3.0), 1e-6),
        "{lamp:?}"
    );
    assert_eq!(lamp.color, [0.2, 0.3, 0.4]);
    // Our own camera in the scene's extras, no light there: the file's
    // light is still looked for.
    let camera =
        serde_json::json!({ "eye": [0.0, 2.0, 8.0], "target": [0.0, 0.0, 0.0], "fov_deg": 40.0 });
    let ours = lit(
        "camera-only",
        serde_json::json!([{ "name": "lamp", "translation": [1.0, 2.0, 3.0], "extensions": light(1) }]),
        serde_json::json!({ "nodes": [0], "extras": { "inbetween": { "camera": camera } } }),
    );
    assert_eq!(ours.position, [1.0, 2.0, 3.0]);
}

/// Emissive, occlusion and metal/roughness maps are read; where their
/// image is missing, each is one warning naming the image, the material
/// and the map it loses.
#[test]
fn a_pbr_map_without_its_image_is_a_warning_naming_the_map() {
    let dir = scratch("hand-maps");
    let mut h = Hand::default();
    let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let texture = serde_json::json!({ "index": 0 });
    let path = h.write(
        &dir,
        "maps",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1, 2] }],
            "nodes": [{ "name": "a", "mesh": 0 }, { "name": "b", "mesh": 1 }, { "name": "c", "mesh": 2 }],
            "materials": [
                { "name": "glow", "emissiveTexture": texture },
                { "name": "dark", "occlusionTexture": texture },
                { "name": "worn", "pbrMetallicRoughness": { "metallicRoughnessTexture": texture } }
            ],
            "meshes": (0..3)
                .map(|m| serde_json::json!({ "primitives": [{ "attributes": { "POSITION": tri }, "material": m }] }))
                .collect::<Vec<_>>(),
            "textures": [{ "source": 0 }],
            "images": [{ "uri": "nowhere.png" }]
        }),
    );
    let im = gltf::import(&path, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(im.warnings.len(), 3, "{:?}", im.warnings);
    for (w, (i, name, role)) in im.warnings.iter().zip([
        (0, "glow", "emissive map"),
        (1, "dark", "occlusion map"),
        (2, "worn", "metal/rough map"),
    ]) {
        for part in [
            "images[0] (nowhere.png)".to_string(),
            format!("materials[{i}] \"{name}\" is drawn without its {role}"),
        ] {
            assert!(w.contains(&part), "`{w}` should say `{part}`");
        }
    }
}

/// A node matrix is split into translation, rotation and scale; the check
/// that nothing (shear) is left over scales with the matrix, so a node
/// scaled by 500 to 2000 and far from the origin (a file in millimetres)
/// is no error for its rounding (2.4e-4 here).
#[test]
fn a_node_matrix_of_a_large_scale_splits_into_its_trs() {
    let dir = scratch("hand-matrix");
    let (scale, turn, at) = (
        Vec3::new(1000.0, 2000.0, 500.0),
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 50f32.to_radians()),
        Vec3::new(1234.5, -77.0, 3.0),
    );
    let m = Mat4::from_scale_rotation_translation(scale, turn, at);
    let path = Hand::default().write(
        &dir,
        "millimetres",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "name": "big", "matrix": m.to_cols_array() }]
        }),
    );
    let doc = gltf::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let t = doc.timeline.keyframe(0).unwrap().transform(0).unwrap();
    assert!(close(t.scale, scale, 1e-2), "{t:?}");
    assert!(close(t.translation, at, 1e-3), "{t:?}");
    assert!(angle(t.rotation(), turn) < 1e-4, "{t:?}");
}

/// A file that requires an extension we cannot read is refused, naming it;
/// one that requires only extensions whose absence changes nothing we
/// import (lights, materials, texture transforms) comes in.
#[test]
fn required_extensions_are_read_or_refused_by_name() {
    let dir = scratch("hand-required");
    let requiring = |name: &str, ext: &[&str]| {
        Hand::default().write(
            &dir,
            name,
            serde_json::json!({
                "extensionsUsed": ext,
                "extensionsRequired": ext,
                "scene": 0,
                "scenes": [{ "nodes": [0] }],
                "nodes": [{ "name": "empty" }]
            }),
        )
    };
    let fine = [
        "KHR_lights_punctual",
        "KHR_mesh_quantization",
        "KHR_materials_anisotropy",
        "KHR_materials_clearcoat",
        "KHR_materials_dispersion",
        "KHR_materials_emissive_strength",
        "KHR_materials_ior",
        "KHR_materials_iridescence",
        "KHR_materials_sheen",
        "KHR_materials_specular",
        "KHR_materials_transmission",
        "KHR_materials_unlit",
        "KHR_materials_variants",
        "KHR_materials_volume",
        "KHR_texture_transform",
        "EXT_meshopt_compression",
        "KHR_draco_mesh_compression",
    ];
    let path = requiring("fine", &fine);
    gltf::import(&path, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    for ext in ["KHR_materials_pbrSpecularGlossiness", "KHR_texture_basisu"] {
        let path = requiring(ext, &["KHR_lights_punctual", ext]);
        let e = gltf::import(&path, &Options::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&path.display().to_string())
                && e.contains(&format!(
                    "requires the extension {ext}, which inbetween cannot read"
                )),
            "{e}"
        );
    }
}

/// Texture coordinates may be normalized bytes or shorts (0..=65535 is
/// 0..=1); shorts that are not normalized are refused, saying what may be.
#[test]
fn texture_coordinates_may_be_normalized_shorts() {
    // Coordinates are kept with a texture to look up: a pixel's.
    let dir = scratch_with_pixel("hand-uv-shorts");
    for normalized in [true, false] {
        let mut h = Hand::default();
        let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
        let shorts: Vec<u8> = [0u16, 65535, 65535, 0, 32768, 16384]
            .iter()
            .flat_map(|s| s.to_le_bytes())
            .collect();
        let view = h.view(&shorts);
        let uv = h.accessor(serde_json::json!({
            "bufferView": view, "componentType": 5123, "normalized": normalized,
            "count": 3, "type": "VEC2"
        }));
        let path = h.write(
            &dir,
            &format!("uv-{normalized}"),
            with_pixel_material(
                one_mesh(serde_json::json!([{
                    "attributes": { "POSITION": tri, "TEXCOORD_0": uv }, "material": 0
                }])),
                serde_json::json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }),
            ),
        );
        let got = gltf::import(&path, &Options::default());
        if normalized {
            let doc = got.unwrap_or_else(|e| panic!("{e}")).document;
            let uvs = &doc.timeline.scene().meshes()[0].uvs;
            let want = [
                [0.0, 1.0],
                [1.0, 0.0],
                [32768.0 / 65535.0, 16384.0 / 65535.0],
            ];
            assert_eq!(uvs.len(), 3);
            for (u, w) in uvs.iter().zip(want) {
                assert!(
                    (u[0] - w[0]).abs() < 1e-6 && (u[1] - w[1]).abs() < 1e-6,
                    "{uvs:?}"
                );
            }
        } else {
            let e = got.map(|_| ()).unwrap_err().to_string();
            assert!(
                e.contains("TEXCOORD_0")
                    && e.contains(
                        "componentType is UNSIGNED_SHORT, expected FLOAT or normalized BYTE, \
                         UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT"
                    ),
                "{e}"
            );
        }
    }
}

/// Primitives of one material are one mesh of ours: each one's indices
/// move past the vertices before, and texture coordinates follow (a
/// primitive without any gets zeros beside ones with them, before or after).
#[test]
fn primitives_of_one_material_merge_into_one_mesh() {
    let dir = scratch_with_pixel("hand-merge");
    let mut h = Hand::default();
    let a = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let b = h.floats(&[5.0, 0.0, 0.0, 6.0, 0.0, 0.0, 5.0, 1.0, 0.0], "VEC3");
    let c = h.floats(&[9.0, 0.0, 0.0, 10.0, 0.0, 0.0, 9.0, 1.0, 0.0], "VEC3");
    let uv = h.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC2");
    let view = h.view(&[0u8, 1, 2, 0]);
    let indices = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5121, "count": 3, "type": "SCALAR"
    }));
    let path = h.write(
        &dir,
        "merge",
        with_pixel_material(
            one_mesh(serde_json::json!([
                { "attributes": { "POSITION": a }, "indices": indices, "material": 0 },
                { "attributes": { "POSITION": b, "TEXCOORD_0": uv }, "indices": indices, "material": 0 },
                { "attributes": { "POSITION": c }, "indices": indices, "material": 0 }
            ])),
            serde_json::json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }),
        ),
    );
    let doc = gltf::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    assert_eq!(doc.timeline.scene().meshes().len(), 1);
    let tris = triangles_of(&doc, 0);
    assert_eq!(tris.len(), 3);
    let want = [
        [Vec3::ZERO, Vec3::X, Vec3::Y],
        [
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
        ],
        [
            Vec3::new(9.0, 0.0, 0.0),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(9.0, 1.0, 0.0),
        ],
    ];
    for ((got, _), want) in tris.iter().zip(want) {
        for k in 0..3 {
            assert!(close(got[k], want[k], 1e-5), "{got:?} vs {want:?}");
        }
    }
    let uvs = &doc.timeline.scene().meshes()[0].uvs;
    let mut want = vec![[0.0, 0.0]; 9];
    want[4] = [1.0, 0.0];
    want[5] = [0.0, 1.0];
    assert_eq!(uvs, &want);
}

/// Key times start at 0 or later (a channel that starts late holds its
/// first value until then); a negative one is an error.
#[test]
fn key_times_may_start_late_but_not_before_zero() {
    let dir = scratch("hand-late");
    let late = moved(&dir, "late", "slider", &[0.5, 1.0], &[2.0, 4.0]);
    let doc = open::import(&late, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let tl = &doc.timeline;
    let x = |f: u32| tl.sample(f, Interpolation::Linear)[0].translation.x;
    assert_eq!((x(0), x(15), x(30)), (2.0, 2.0, 4.0));
    assert!((x(20) - 2.0 - 2.0 / 3.0).abs() < 1e-5, "{}", x(20));
    let early = moved(&dir, "early", "slider", &[-0.5, 1.0], &[2.0, 4.0]);
    let e = open::import(&early, &Options::default())
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("animations[0].samplers[0]")
            && e.contains("key times must be zero or more and strictly increasing"),
        "{e}"
    );
}

/// Merged primitives keep the file's tangents where every one has them;
/// where one has none, the whole mesh's are made from its coordinates.
#[test]
fn merged_primitives_keep_their_tangents_only_when_all_have_them() {
    let dir = scratch_with_pixel("hand-merge-tangents");
    for both in [true, false] {
        let mut h = Hand::default();
        let a = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
        let b = h.floats(&[5.0, 0.0, 0.0, 6.0, 0.0, 0.0, 5.0, 1.0, 0.0], "VEC3");
        let uv = h.floats(&[0.0, 1.0, 1.0, 1.0, 0.0, 0.0], "VEC2");
        // Given along −x, mirrored: what coordinates would not make.
        let tangent = h.floats(&[-1.0, 0.0, 0.0, -1.0].repeat(3), "VEC4");
        let mut second = serde_json::json!({ "POSITION": b, "TEXCOORD_0": uv });
        if both {
            second["TANGENT"] = serde_json::json!(tangent);
        }
        let path = h.write(
            &dir,
            &format!("tangents-{both}"),
            with_pixel_material(
                one_mesh(serde_json::json!([
                    { "attributes": { "POSITION": a, "TEXCOORD_0": uv, "TANGENT": tangent }, "material": 0 },
                    { "attributes": second, "material": 0 }
                ])),
                serde_json::json!({ "normalTexture": { "index": 0 } }),
            ),
        );
        let doc = gltf::import(&path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .document;
        let m = &doc.timeline.scene().meshes()[0];
        assert!(m.normal_map.is_some());
        assert_eq!(m.tangents.len(), 6);
        let given = m.tangents.iter().all(|t| *t == [-1.0, 0.0, 0.0, -1.0]);
        assert_eq!(given, both, "{:?}", m.tangents);
    }
}

/// A node named "" is as nameless as one without a name: named by its
/// index, and counted in the renaming warning.
#[test]
fn an_empty_node_name_is_no_name() {
    let dir = scratch("hand-empty-name");
    let path = Hand::default().write(
        &dir,
        "empty-name",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1] }],
            "nodes": [{ "name": "kept" }, { "name": "" }]
        }),
    );
    let im = gltf::import(&path, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    let scene = im.document.timeline.scene();
    let names: Vec<&str> = scene.nodes().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["kept", "node1"]);
    assert_eq!(
        im.warnings,
        ["1 repeated or missing node names were made unique (`name.001`, ...)"]
    );
}

/// An influence of weight 0 may name any joint (exporters leave unused
/// slots so); one that weighs must name a joint of the skin.
#[test]
fn a_weightless_influence_may_name_a_joint_the_skin_lacks() {
    let dir = scratch("hand-weightless");
    for (weight, fits) in [(0.0f32, true), (0.25, false)] {
        let mut h = Hand::default();
        let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
        // Slot 1 names joint 7 of a one-joint skin.
        let bone = h.view(&[0u8, 7, 0, 0].repeat(3));
        let which = h.accessor(serde_json::json!({
            "bufferView": bone, "componentType": 5121, "count": 3, "type": "VEC4"
        }));
        let weights = h.floats(&[1.0 - weight, weight, 0.0, 0.0].repeat(3), "VEC4");
        let path = h.write(
            &dir,
            &format!("weight-{weight}"),
            serde_json::json!({
                "scene": 0,
                "scenes": [{ "nodes": [0, 1] }],
                "nodes": [{ "name": "skinned", "mesh": 0, "skin": 0 }, { "name": "bone" }],
                "meshes": [{ "primitives": [{ "attributes": {
                    "POSITION": tri, "JOINTS_0": which, "WEIGHTS_0": weights } }] }],
                "skins": [{ "joints": [1] }]
            }),
        );
        match open::import(&path, &Options::default()) {
            Ok(_) if fits => {}
            Err(e) if !fits => assert!(
                e.to_string()
                    .contains("a vertex names joint 7, but the skin has 1"),
                "{e}"
            ),
            Ok(_) => panic!("{weight}: imported"),
            Err(e) => panic!("{weight}: {e}"),
        }
    }
}

/// Three animations of one name driving the same channels come in as
/// clips named apart: walk, walk.001, walk.002.
#[test]
fn clips_of_one_name_are_numbered_apart() {
    let dir = scratch("hand-same-names");
    let mut h = Hand::default();
    let times = h.floats(&[0.0, 1.0], "SCALAR");
    let xs: Vec<usize> = (0..3)
        .map(|k| h.floats(&[0.0, 0.0, 0.0, k as f32 + 1.0, 0.0, 0.0], "VEC3"))
        .collect();
    let animations: Vec<serde_json::Value> = xs
        .iter()
        .map(|&out| {
            serde_json::json!({
                "name": "walk",
                "samplers": [{ "input": times, "output": out }],
                "channels": [{ "sampler": 0, "target": { "node": 0, "path": "translation" } }]
            })
        })
        .collect();
    let path = h.write(
        &dir,
        "walks",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "name": "walker" }],
            "animations": animations
        }),
    );
    let doc = open::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    assert_eq!(doc.clip_names(), ["walk", "walk.001", "walk.002"]);
}

/// An accessor of no elements reads as none, whatever its view: a mesh
/// of no vertices.
#[test]
fn an_accessor_of_no_elements_reads_as_none() {
    let dir = scratch("hand-empty-accessor");
    let mut h = Hand::default();
    let view = h.view(&[0u8; 12]);
    let empty = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5126, "count": 0, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0]
    }));
    let path = h.write(
        &dir,
        "empty",
        one_mesh(serde_json::json!([{ "attributes": { "POSITION": empty } }])),
    );
    let doc = gltf::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let meshes = doc.timeline.scene().meshes();
    assert!(meshes.iter().all(|m| m.geometry.vertices.is_empty()));
}

/// A base-colour texture comes in only for a lambert material: a material
/// of ours whose shader is an effect (fire here) draws no texture, so none
/// is read, and its image is not even opened.
#[test]
fn only_a_lambert_material_takes_its_base_colour_texture() {
    let dir = scratch_with_pixel("hand-effect-texture");
    let mut h = Hand::default();
    let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let uv = h.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC2");
    let primitive = |material: usize| {
        serde_json::json!({ "primitives": [{
            "attributes": { "POSITION": tri, "TEXCOORD_0": uv }, "material": material
        }] })
    };
    let textured = |image: usize| serde_json::json!({ "baseColorTexture": { "index": image } });
    let path = h.write(
        &dir,
        "effect",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0, 1] }],
            "nodes": [{ "name": "plain", "mesh": 0 }, { "name": "flame", "mesh": 1 }],
            "meshes": [primitive(0), primitive(1)],
            "materials": [
                { "pbrMetallicRoughness": textured(0) },
                {
                    "pbrMetallicRoughness": textured(1),
                    "extras": { "inbetween": { "shader": "fire" } }
                }
            ],
            "textures": [{ "source": 0 }, { "source": 1 }],
            "images": [{ "uri": "pixel.png" }, { "uri": "nowhere.png" }]
        }),
    );
    let doc = gltf::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let scene = doc.timeline.scene();
    let node = |name: &str| scene.nodes()[scene.index_of(name).unwrap()].mesh.unwrap();
    let mesh_of = |name: &str| {
        let ShapeRef::Custom(c) = node(name).shape else {
            panic!("{name} draws a built-in shape")
        };
        &scene.meshes()[c as usize]
    };
    assert!(mesh_of("plain").texture.is_some());
    assert!(mesh_of("flame").texture.is_none());
    assert_eq!(node("flame").material.shader, Shader::Fire);
}

/// A camera node scaled to nothing has no direction of its own left: it
/// looks down the world's −Z, as an unturned glTF camera does, at its
/// distance from the origin.
#[test]
fn a_camera_scaled_to_nothing_looks_down_minus_z() {
    let dir = scratch("hand-flat-camera");
    let path = Hand::default().write(
        &dir,
        "flat-camera",
        serde_json::json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "camera": 0, "translation": [0.0, 0.0, 5.0], "scale": [0.0, 0.0, 0.0] }],
            "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.5, "znear": 0.1 } }]
        }),
    );
    let cam = gltf::import(&path, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document
        .camera
        .expect("the camera is imported");
    assert_eq!(cam.eye, [0.0, 0.0, 5.0]);
    assert_eq!(cam.target, [0.0, 0.0, 0.0]);
}

/// KHR_texture_transform moves the coordinates a texture reads, so import
/// applies it to them: uv' = T·R·S·uv. The extension's own example (offset
/// 0, 1; a quarter turn; scale ½) reads the image's lower left quadrant,
/// turned: (0, 0) → (0, 1), (1, 0) → (0, ½), (0, 1) → (½, 1). Its
/// `texCoord` picks the set. A normal map reading other coordinates than
/// the base colour is skipped with a warning (a mesh keeps one set); one
/// with a malformed transform is an error naming the material.
#[test]
fn texture_transforms_move_the_coordinates_a_texture_reads() {
    let dir = scratch_with_pixel("hand-texture-transform");
    let quadrant = serde_json::json!({
        "offset": [0.0, 1.0], "rotation": std::f64::consts::FRAC_PI_2, "scale": [0.5, 0.5]
    });
    let import = |name: &str, material: serde_json::Value| {
        let mut h = Hand::default();
        let tri = h.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
        let uv0 = h.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC2");
        let uv1 = h.floats(&[0.25, 0.5, 0.25, 0.5, 0.75, 0.5], "VEC2");
        let path = h.write(
            &dir,
            name,
            with_pixel_material(
                one_mesh(serde_json::json!([{
                    "attributes": { "POSITION": tri, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1 },
                    "material": 0
                }])),
                material,
            ),
        );
        gltf::import(&path, &Options::default())
    };
    let read = |transform: serde_json::Value| serde_json::json!({ "index": 0, "extensions": { "KHR_texture_transform": transform } });
    // The imported coordinates, whether the normal map was kept, warnings.
    let got = |name: &str, material: serde_json::Value| {
        let im = import(name, material).unwrap_or_else(|e| panic!("{e}"));
        let m = &im.document.timeline.scene().meshes()[0];
        (m.uvs.clone(), m.normal_map.is_some(), im.warnings)
    };
    let near = |got: &[[f32; 2]], want: &[[f32; 2]]| {
        got.len() == want.len()
            && got
                .iter()
                .zip(want)
                .all(|(g, w)| (g[0] - w[0]).abs() < 1e-6 && (g[1] - w[1]).abs() < 1e-6)
    };
    let turned = [[0.0, 1.0], [0.0, 0.5], [0.5, 1.0]];
    let skipped = "a normal map on other texture coordinates than its base colour was \
                   skipped (a mesh keeps one set)";

    // The base colour's transform; a normal map under the same one is kept.
    let (uvs, normal_map, warnings) = got(
        "base",
        serde_json::json!({
            "pbrMetallicRoughness": { "baseColorTexture": read(quadrant.clone()) },
            "normalTexture": read(quadrant.clone())
        }),
    );
    assert!(near(&uvs, &turned) && normal_map, "{uvs:?}");
    assert!(warnings.is_empty(), "{warnings:?}");

    // Without a base colour, the normal map's own.
    let (uvs, normal_map, _) = got(
        "normal",
        serde_json::json!({ "normalTexture": read(quadrant.clone()) }),
    );
    assert!(near(&uvs, &turned) && normal_map, "{uvs:?}");

    // `texCoord` in the transform picks TEXCOORD_1; the normal map, left
    // on TEXCOORD_0, reads other coordinates and is skipped.
    let (uvs, normal_map, warnings) = got(
        "set",
        serde_json::json!({
            "pbrMetallicRoughness": {
                "baseColorTexture": read(serde_json::json!({ "texCoord": 1, "offset": [1.0, 0.0] }))
            },
            "normalTexture": { "index": 0 }
        }),
    );
    assert!(
        near(&uvs, &[[1.25, 0.5], [1.25, 0.5], [1.75, 0.5]]) && !normal_map,
        "{uvs:?}"
    );
    assert_eq!(warnings, [skipped]);

    // A scale the normal map does not share: skipped too.
    let (uvs, normal_map, warnings) = got(
        "scale",
        serde_json::json!({
            "pbrMetallicRoughness": { "baseColorTexture": read(serde_json::json!({ "scale": [2.0, 0.5] })) },
            "normalTexture": { "index": 0 }
        }),
    );
    assert!(
        near(&uvs, &[[0.0, 0.0], [2.0, 0.0], [0.0, 0.5]]) && !normal_map,
        "{uvs:?}"
    );
    assert_eq!(warnings, [skipped]);

    let refused = |name: &str, material: serde_json::Value| {
        import(name, material).map(|_| ()).unwrap_err().to_string()
    };
    // A transform that takes coordinates past f32: an error too.
    let e = refused(
        "overflow",
        serde_json::json!({
            "pbrMetallicRoughness": {
                "baseColorTexture": read(serde_json::json!({ "offset": [3e38, 0.0], "scale": [3e38, 1.0] }))
            }
        }),
    );
    assert!(
        e.contains("meshes[0].primitives[0]") && e.contains("TEXCOORD_0 is not finite"),
        "{e}"
    );

    let e = refused(
        "malformed",
        serde_json::json!({ "normalTexture": read(serde_json::json!({ "offset": "up" })) }),
    );
    assert!(
        e.contains("materials[0].normalTexture") && e.contains("KHR_texture_transform"),
        "{e}"
    );
}

/// A triangle written as gltfpack quantizes it (see the tests below), into
/// `dir` as `name`; `used`: the file declares KHR_mesh_quantization;
/// `change` edits the accessors first.
fn quantized_file(
    dir: &Path,
    name: &str,
    used: bool,
    change: &dyn Fn(&mut [serde_json::Value]),
) -> Result<Document, gltf::GltfError> {
    let mut h = Hand::default();
    let shorts =
        |v: &[[i16; 4]]| -> Vec<u8> { v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect() };
    let view = h.view(&shorts(&[[0, 0, 0, 0], [1000, 0, 0, 0], [0, 1000, 0, 0]]));
    h.views[view]["byteStride"] = serde_json::json!(8);
    let position = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5122, "count": 3, "type": "VEC3",
        "min": [0, 0, 0], "max": [1000, 1000, 0]
    }));
    let view = h.view(&[0, 0, 127, 0].repeat(3));
    h.views[view]["byteStride"] = serde_json::json!(4);
    let normal = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5120, "normalized": true, "count": 3,
        "type": "VEC3"
    }));
    let uvs: Vec<u8> = [0u16, 0, 2, 0, 0, 2]
        .iter()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let view = h.view(&uvs);
    let uv = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5123, "count": 3, "type": "VEC2"
    }));
    let view = h.view(&shorts(&[[32767, 0, 0, 32767]; 3]));
    let tangent = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5122, "normalized": true, "count": 3,
        "type": "VEC4"
    }));
    let view = h.view(&shorts(&[[0; 4], [0; 4], [0, 0, -1, 0]]));
    h.views[view]["byteStride"] = serde_json::json!(8);
    let sink = h.accessor(serde_json::json!({
        "bufferView": view, "componentType": 5122, "count": 3, "type": "VEC3",
        "min": [0, 0, -1], "max": [0, 0, 0]
    }));
    let mut scene = with_pixel_material(
        one_mesh(serde_json::json!([{
            "attributes": {
                "POSITION": position, "NORMAL": normal, "TEXCOORD_0": uv, "TANGENT": tangent
            },
            "targets": [{ "POSITION": sink }],
            "material": 0
        }])),
        serde_json::json!({
            "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } },
            "normalTexture": { "index": 0 }
        }),
    );
    scene["nodes"][0]["scale"] = serde_json::json!([0.001, 0.001, 0.001]);
    if used {
        scene["extensionsUsed"] = serde_json::json!(["KHR_mesh_quantization"]);
        scene["extensionsRequired"] = serde_json::json!(["KHR_mesh_quantization"]);
    }
    change(&mut h.accessors);
    let path = h.write(dir, name, scene);
    gltf::import(&path, &Options::default()).map(|im| im.document)
}

/// KHR_mesh_quantization, as gltfpack writes it: positions as shorts
/// scaled back by their node, normals as normalised bytes, texture
/// coordinates as unsigned shorts, tangents as normalised shorts, a morph
/// target's position offsets as shorts, each padded to 4 bytes.
#[test]
fn quantized_attributes_are_read_where_the_file_uses_the_extension() {
    let dir = scratch_with_pixel("hand-quantized");
    let doc = quantized_file(&dir, "quantized", true, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let (v, _) = triangles_of(&doc, 0)[0];
    assert_eq!(
        v,
        [
            Vec3::ZERO,
            Vec3::new(1000.0, 0.0, 0.0),
            Vec3::new(0.0, 1000.0, 0.0)
        ]
    );
    let scene = doc.timeline.scene();
    let at = scene.index_of("mesh").unwrap();
    assert_eq!(
        doc.timeline.sample(0, Interpolation::Linear)[at].scale,
        Vec3::splat(0.001)
    );
    let m = &scene.meshes()[0];
    assert!(
        m.geometry
            .vertices
            .iter()
            .all(|v| v.normal == [0.0, 0.0, 1.0])
    );
    assert_eq!(m.uvs, [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]);
    assert_eq!(m.tangents, [[1.0, 0.0, 0.0, 1.0]; 3]);
    let sink = &m.morph.as_ref().expect("a morph target").targets[0].positions;
    let offset = m.placement.transform_vector3(Vec3::from(sink[2]));
    assert!(close(offset, Vec3::new(0.0, 0.0, -1.0), 1e-6), "{offset}");
    assert_eq!(sink[..2], [[0.0; 3]; 2]);
}

/// Where a file does not use KHR_mesh_quantization, or stores a type even
/// it does not allow, the accessor is refused naming what may be.
#[test]
fn quantized_types_the_file_may_not_hold_are_refused_naming_what_may() {
    let dir = scratch_with_pixel("hand-quantized-refused");
    let refused = |name: &str, used: bool, change: &dyn Fn(&mut [serde_json::Value])| {
        quantized_file(&dir, name, used, change)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = refused("unused", false, &|_| {});
    assert!(
        e.contains("POSITION of meshes[0].primitives[0]")
            && e.contains("componentType is SHORT, expected FLOAT"),
        "{e}"
    );
    let e = refused("int-positions", true, &|s| {
        s[0]["componentType"] = serde_json::json!(5125);
    });
    assert!(
        e.contains("POSITION of")
            && e.contains(
                "componentType is UNSIGNED_INT, expected FLOAT or BYTE, UNSIGNED_BYTE, SHORT \
                 or UNSIGNED_SHORT, normalized or not"
            ),
        "{e}"
    );
    let signed = "expected FLOAT or normalized BYTE or SHORT";
    for (accessor, what, why) in [
        (1, "NORMAL", format!("normalized UNSIGNED_BYTE, {signed}")),
        (3, "TANGENT", format!("normalized UNSIGNED_BYTE, {signed}")),
        (
            4,
            "targets[0].POSITION",
            "UNSIGNED_BYTE, expected FLOAT or BYTE or SHORT, normalized or not".to_string(),
        ),
    ] {
        let e = refused(&format!("unsigned-{accessor}"), true, &|s| {
            s[accessor]["componentType"] = serde_json::json!(5121);
        });
        assert!(
            e.contains(&format!("{what} of")) && e.contains(&format!("componentType is {why}")),
            "{e}"
        );
    }
}

// ---- images that are missing or do not decode ---------------------------

/// The textured box of tests/gltf/imperfect/ (make_fixtures.py), imported.
fn imperfect(name: &str) -> (Imported, inbetween::common::geometry::CustomMesh) {
    let im = import(&format!("imperfect/{name}"), &Options::default());
    let scene = im.document.timeline.scene();
    assert_eq!(scene.meshes().len(), 1, "{name}");
    let mesh = (*scene.meshes()[0]).clone();
    (im, mesh)
}

/// A base-colour image cut short, one whose file is not there, and a
/// normal map whose bytes are no image: each file opens with one warning
/// naming the image and the material; the mesh keeps its geometry, its
/// coordinates and the other map, and loses only the broken one.
#[test]
fn a_missing_or_broken_image_is_a_warning_and_only_its_map_is_dropped() {
    let (good, whole) = imperfect("good.gltf");
    assert!(good.warnings.is_empty(), "{:?}", good.warnings);
    let base = whole.texture.clone().expect("the base colour");
    assert_eq!(
        (base.width, base.height, base.name.as_str()),
        (8, 8, "base")
    );
    let normal = whole.normal_map.clone().expect("the normal map");
    assert_eq!((normal.texture.width, normal.scale), (8, 0.5));
    assert_eq!(whole.uvs.len(), 24);
    for (name, image, why, role) in [
        (
            "truncated-base.gltf",
            "images[0] \"base\" (truncated.png)",
            "not a PNG or JPEG image",
            "base-colour texture",
        ),
        (
            "missing-image.gltf",
            "images[0] \"base\" (nowhere.png)",
            "cannot read",
            "base-colour texture",
        ),
        (
            "garbage-normal.gltf",
            "images[1] \"normal\"",
            "not a PNG or JPEG image",
            "normal map",
        ),
    ] {
        let (im, mesh) = imperfect(name);
        assert_eq!(im.warnings.len(), 1, "{name}: {:?}", im.warnings);
        let w = &im.warnings[0];
        for part in [
            image,
            why,
            &format!("materials[0] \"painted\" is drawn without its {role}"),
        ] {
            assert!(w.contains(part), "{name}: `{w}` should say `{part}`");
        }
        assert_eq!(mesh.geometry, whole.geometry, "{name}");
        assert_eq!(mesh.placement, whole.placement, "{name}");
        assert_eq!(mesh.uvs, whole.uvs, "{name}");
        if role == "normal map" {
            assert_eq!(mesh.texture, whole.texture, "{name}");
            assert!(mesh.normal_map.is_none(), "{name}");
        } else {
            assert!(mesh.texture.is_none(), "{name}");
            assert_eq!(mesh.normal_map, whole.normal_map, "{name}");
            assert_eq!(mesh.tangents, whole.tangents, "{name}");
        }
    }
}

/// A missing image's file is named where it was looked for; two materials
/// on one broken texture are each warned of; an image's buffer view past
/// its buffer is still a broken file, refused naming the image.
#[test]
fn broken_images_name_their_file_and_each_material_and_broken_views_are_errors() {
    let text = std::fs::read_to_string(fixture("imperfect/missing-image.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (_, mesh) = imperfect("missing-image.gltf");
    let path = fixture("imperfect/missing-image.gltf");
    let im = gltf::import_bytes(text.as_bytes(), &path, &Options::default()).unwrap();
    let looked = fixture("imperfect/nowhere.png").display().to_string();
    assert!(im.warnings[0].contains(&looked), "{:?}", im.warnings);
    assert!(mesh.texture.is_none());

    // A second material on the same texture, drawn by a second primitive.
    let mut second = doc["materials"][0].clone();
    second["name"] = "other".into();
    doc["materials"].as_array_mut().unwrap().push(second);
    let mut prim = doc["meshes"][0]["primitives"][0].clone();
    prim["material"] = 1.into();
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(prim);
    let two = serde_json::to_vec(&doc).unwrap();
    let im = gltf::import_bytes(&two, &path, &Options::default()).unwrap();
    let without: Vec<&String> = im
        .warnings
        .iter()
        .filter(|w| w.contains("nowhere.png"))
        .collect();
    assert_eq!(without.len(), 2, "{:?}", im.warnings);
    assert!(without[0].contains("materials[0] \"painted\""));
    assert!(without[1].contains("materials[1] \"other\""));

    // The normal map's image in a buffer view that runs past the buffer.
    let text = std::fs::read_to_string(fixture("imperfect/garbage-normal.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let view = doc["images"][1]["bufferView"].as_u64().unwrap() as usize;
    doc["bufferViews"][view]["byteOffset"] = 1_000_000.into();
    let e = gltf::import_bytes(
        &serde_json::to_vec(&doc).unwrap(),
        &path,
        &Options::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("images[1]") && e.contains(&format!("bufferViews[{view}] runs past its buffer")),
        "{e}"
    );
}
