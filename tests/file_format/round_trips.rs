//! Files that load, with what they leave out filled in, and documents that
//! read back as they were saved.

use std::fs;
use std::path::Path;

use glam::Vec3;
use inbetween::anim::Document;
use inbetween::anim::{Interpolation, Scene, Tangents, Timeline, Transform};
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::formats::keyframe;
use proptest::prelude::*;

use super::{GOOD, assert_err, parse, scratch, with};

#[test]
fn a_good_file_loads_with_defaults_filled_in() {
    let a = parse(GOOD).unwrap();
    let tl = &a.timeline;
    assert_eq!(tl.fps(), 24.0);
    assert_eq!(tl.frames(), &[0, 12]);
    assert_eq!(tl.length(), 13);
    let arm = &tl.scene().nodes()[1];
    assert_eq!(arm.parent, Some(0));
    let m = arm.mesh.unwrap().material;
    assert_eq!(m.shader, Shader::Fire);
    assert_eq!(m.get("speed"), Some(&[2.0][..]));
    assert_eq!(
        m.get("turbulence"),
        Material::new(Shader::Fire).get("turbulence")
    );
    let k0 = tl.keyframe(0).unwrap().transforms().unwrap();
    assert_eq!(k0[0], Transform::default());
    assert_eq!(k0[1].translation, Vec3::Y);
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let with_bom = format!("\u{feff}{GOOD}");
    assert_eq!(parse(&with_bom).unwrap(), parse(GOOD).unwrap());
    let dir = scratch("bom");
    let path = dir.join("bom.json");
    fs::write(&path, with_bom.as_bytes()).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), parse(GOOD).unwrap());
    // Only at the start: elsewhere it is not JSON.
    let e = parse(&GOOD.replacen("\"fps\"", "\u{feff}\"fps\"", 1)).unwrap_err();
    assert_eq!(e, "test.json:4:3: key must be a string");
}

#[test]
fn the_shipped_examples_load_and_round_trip() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut n = 0;
    for entry in fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let a = keyframe::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                a.timeline.frames().len() >= 4,
                "{}: four or more keyframes",
                path.display()
            );
            let gaps: Vec<u32> = a
                .timeline
                .frames()
                .windows(2)
                .map(|w| w[1] - w[0])
                .collect();
            assert!(
                gaps.iter().any(|g| *g != gaps[0]),
                "{}: uneven spacing",
                path.display()
            );
            let back = keyframe::parse(&keyframe::to_text(&a), &path).unwrap();
            assert_eq!(back, a);
            n += 1;
        }
    }
    assert!(n >= 3, "at least three example animations");
}

fn arb_timeline() -> impl Strategy<Value = Document> {
    let t = (
        prop::array::uniform3(-1e3f32..1e3),
        prop::array::uniform3(-360f32..360.0),
        prop::array::uniform3(-5f32..5.0),
    )
        .prop_map(|(t, r, s)| Transform {
            translation: t.into(),
            rotation_deg: r.into(),
            scale: s.into(),
        });
    (
        1usize..6,
        prop::collection::btree_set(1u32..500, 0..5),
        prop::collection::vec(t, 36),
        0.5f32..120.0,
        any::<bool>(),
        prop::sample::select(Shader::ALL.to_vec()),
    )
        .prop_map(|(n, frames, ts, fps, aware, shader)| {
            let mut scene = Scene::new();
            for i in 0..n {
                let mesh = (i % 2 == 0).then(|| inbetween::anim::Mesh {
                    shape: Shape::ALL[i % Shape::ALL.len()].into(),
                    material: Material::new(shader),
                });
                scene
                    .add(&format!("node {i}"), i.checked_sub(1), mesh)
                    .unwrap();
            }
            let key = |k: usize| {
                (0..n)
                    .map(|i| ts[(k * n + i) % ts.len()])
                    .collect::<Vec<_>>()
            };
            let mut tl = Timeline::new(scene, key(0)).unwrap();
            for (k, f) in frames.into_iter().enumerate() {
                tl.set_keyframe(f, key(k + 1)).unwrap();
            }
            tl.set_fps(fps).unwrap();
            tl.set_tangents(if aware {
                Tangents::TimeAware
            } else {
                Tangents::Uniform
            });
            Document::from(tl)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn save_then_load_gives_the_same_animation(a in arb_timeline()) {
        let dir = scratch("roundtrip");
        let path = dir.join("anim.json");
        keyframe::save(&a, &path).unwrap();
        let back = keyframe::load(&path).unwrap();
        prop_assert_eq!(&back, &a);
    }
}

#[test]
fn an_animated_camera_is_keyed_in_every_keyframe() {
    let cam = |x: f32| {
        format!(r#""camera": {{"eye": [{x}, 2, 8], "target": [0, 1, 0], "fov_deg": 35}}, "#)
    };
    let keyed = with(
        r#"{ "frame": 0, "#,
        &format!(r#"{{ "frame": 0, {}"#, cam(0.0)),
    );
    let keyed = keyed.replace(
        r#"{ "frame": 12, "#,
        &format!(r#"{{ "frame": 12, {}"#, cam(4.0)),
    );
    let doc = parse(&keyed).unwrap();
    let tl = &doc.timeline;
    assert!(tl.camera_keyed());
    let mid = tl.camera_at(6, Interpolation::Linear).unwrap();
    assert_eq!(mid.eye, [2.0, 2.0, 8.0]);
    assert_eq!(mid.fov_deg, 35.0);
    // saved and read back the same
    let again = parse(&keyframe::to_text(&doc)).unwrap();
    assert_eq!(again, doc);
    // A keyframe without it, or a top-level camera beside it, is refused.
    let partial = with(
        r#"{ "frame": 0, "#,
        &format!(r#"{{ "frame": 0, {}"#, cam(0.0)),
    );
    assert_err(&partial, &["frame 12", "no camera", "every keyframe"]);
    let both = keyed.replace(
        r#""fps": 24,"#,
        r#""fps": 24, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0]},"#,
    );
    assert_err(&both, &["top-level camera"]);
    let bad = keyed.replace(r#""fov_deg": 35}, "#, r#""fov_deg": 300}, "#);
    assert_err(&bad, &["frame 0", "camera", "fov_deg"]);
}

/// What a file leaves out takes its documented default.
#[test]
fn what_a_file_leaves_out_takes_the_defaults() {
    let minimal = r#"{ "format": "inbetween-keyframes", "version": 1,
        "nodes": [ { "name": "a", "mesh": { "shape": "torus" } }, { "name": "b" } ],
        "keyframes": [ { "frame": 0, "nodes": { "a": {}, "b": {} } },
                       { "frame": 7, "nodes": { "a": {}, "b": {} } } ] }"#;
    let d = parse(minimal).unwrap();
    let tl = &d.timeline;
    assert_eq!(tl.fps(), 30.0, "fps 30");
    assert_eq!(tl.length(), 8, "the last keyframe + 1");
    assert_eq!(tl.tangents(), Tangents::Uniform);
    assert_eq!((d.camera, d.light), (None, None));
    let mesh = tl.scene().nodes()[0].mesh.unwrap();
    assert_eq!(mesh.shape, Shape::Torus.into());
    assert_eq!(
        mesh.material,
        Material::new(Shader::Lambert),
        "lambert, default parameters"
    );
    assert_eq!(tl.scene().nodes()[1].mesh, None);
    assert_eq!(tl.scene().nodes()[1].parent, None);
    for f in [0, 7] {
        for t in tl.keyframe(f).unwrap().transforms().unwrap() {
            assert_eq!(t.translation, Vec3::ZERO);
            assert_eq!(t.rotation_deg, Vec3::ZERO);
            assert_eq!(t.scale, Vec3::ONE);
        }
    }
    // And a saved default shows as what it is.
    let text = keyframe::to_text(&d);
    assert!(
        text.contains("\"fps\": 30.0,\n  \"length\": 8,\n  \"nodes\""),
        "{text}"
    );
}

#[test]
fn length_is_kept_and_clamped_to_the_frame_limit() {
    let length = |l: u64| {
        parse(&with(
            "\"fps\": 24,",
            &format!("\"fps\": 24, \"length\": {l},"),
        ))
        .map(|d| d.timeline.length())
    };
    assert_eq!(length(13), Ok(13), "just past the last keyframe");
    assert_eq!(length(500), Ok(500));
    assert_eq!(length(keyframe::MAX_FRAME + 1), Ok(100_000_001));
    assert_eq!(length(200_000_000), Ok(100_000_001), "clamped");
    assert_eq!(length(u64::MAX), Ok(100_000_001), "clamped");
}

/// The last allowed frame is allowed: the check is "beyond", not "at".
#[test]
fn a_keyframe_at_the_last_allowed_frame_loads() {
    let text = with(
        "\"frame\": 12",
        &format!("\"frame\": {}", keyframe::MAX_FRAME),
    );
    let doc = parse(&text).unwrap();
    assert_eq!(u64::from(doc.timeline.last_frame()), keyframe::MAX_FRAME);
    assert_eq!(u64::from(doc.timeline.length()), keyframe::MAX_FRAME + 1);
}
