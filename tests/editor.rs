//! The editor without a window: every control of the Animation panel.

mod support;

use std::path::{Path, PathBuf};

use glam::Vec3;
use inbetween::anim::Document;
use inbetween::anim::file;
use inbetween::anim::{Interpolation, Transform};
use inbetween::app::editor::{Command, Editor, Pending, ViewCamera};
use inbetween::material::Shader;

fn demo() -> Document {
    file::parse(inbetween::cli::DEMO, Path::new("demo")).unwrap()
}

fn editor() -> Editor {
    Editor::new(demo(), None, 16.0 / 9.0)
}

fn scratch(name: &str) -> PathBuf {
    support::scratch("editor", name)
}

/// Every node's transform as the panel shows it.
fn working(e: &Editor) -> Vec<Transform> {
    (0..e.doc.timeline.scene().len())
        .map(|n| e.transform(n))
        .collect()
}

fn node(e: &Editor, name: &str) -> usize {
    e.doc.timeline.scene().index_of(name).unwrap()
}

#[test]
fn jumping_moves_the_working_pose_and_clamps() {
    let mut e = editor();
    e.apply(Command::JumpTo(30));
    assert_eq!(e.frame, 30);
    assert_eq!(
        working(&e),
        e.doc.timeline.transforms_at(30, Interpolation::Linear)
    );
    e.apply(Command::JumpTo(1_000_000));
    assert_eq!(e.frame, e.last_frame());
    e.apply(Command::Step(-5));
    assert_eq!(e.frame, e.last_frame() - 5);
    e.apply(Command::JumpToStart);
    assert_eq!(e.frame, 0);
    e.apply(Command::Step(-1));
    assert_eq!(e.frame, 0);
    e.apply(Command::JumpToEnd);
    assert_eq!(e.frame, e.last_frame());
}

#[test]
fn keyframe_it_stores_the_edited_pose() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::JumpTo(30));
    let mut t = e.transform(elbow);
    t.rotation_deg = Vec3::new(0.0, 0.0, 123.0);
    e.apply(Command::EditTransform {
        node: elbow,
        transform: t,
    });
    assert!(!e.dirty, "editing the pose alone changes no keyframe");
    e.apply(Command::KeyframeIt);
    assert!(e.dirty);
    assert!(e.doc.timeline.frames().contains(&30));
    assert_eq!(e.doc.timeline.keyframe(30).unwrap().transforms()[elbow], t);
    assert_eq!(e.selected_key, Some(30));
    // a non-finite edit is ignored
    let bad = Transform {
        translation: Vec3::NAN,
        ..t
    };
    e.apply(Command::EditTransform {
        node: elbow,
        transform: bad,
    });
    assert_eq!(e.transform(elbow), t);
}

#[test]
fn frame_zero_refuses_removal_with_a_visible_message() {
    let mut e = editor();
    let before = e.doc.timeline.frames().to_vec();
    e.apply(Command::RemoveKeyframe(0));
    assert_eq!(e.doc.timeline.frames(), &before[..]);
    let m = e.message.clone().expect("a message");
    assert!(m.error && m.text.contains("frame 0"), "{m:?}");
    assert!(!e.dirty);
    // another keyframe goes
    let k = before[2];
    e.apply(Command::SelectKeyframe(Some(k)));
    e.apply(Command::RemoveKeyframe(k));
    assert!(!e.doc.timeline.frames().contains(&k));
    assert_eq!(e.selected_key, None);
    assert!(e.dirty);
    e.apply(Command::DismissMessage);
    assert!(e.message.is_none());
}

#[test]
fn play_advances_at_fps_and_stops_or_loops_at_the_end() {
    let mut e = editor();
    let fps = e.doc.timeline.fps() as f64;
    e.apply(Command::JumpTo(10));
    e.apply(Command::TogglePlay);
    assert!(e.playing);
    e.tick(1.0 / fps * 0.5);
    assert_eq!(e.frame, 10, "half a frame's time does not advance");
    e.tick(1.0 / fps * 0.6);
    assert_eq!(e.frame, 11);
    e.tick(10.0 / fps);
    assert_eq!(e.frame, 21);
    e.apply(Command::TogglePlay);
    assert!(!e.playing);
    e.tick(1.0);
    assert_eq!(e.frame, 21, "stopped");
    // looping wraps
    e.apply(Command::JumpTo(e.last_frame() - 1));
    e.apply(Command::TogglePlay);
    e.tick(3.0 / fps);
    assert!(e.playing && e.frame < 5, "wrapped to {}", e.frame);
    // not looping stops at the last frame
    e.apply(Command::SetLoop(false));
    e.apply(Command::JumpTo(e.last_frame() - 1));
    e.tick(5.0 / fps);
    assert_eq!(e.frame, e.last_frame());
    assert!(!e.playing);
    // shaders follow the wall clock while playing
    let t0 = e.shader_time();
    e.tick(0.25);
    assert!((e.shader_time() - t0 - 0.25).abs() < 1e-4);
}

#[test]
fn cubic_checkbox_changes_the_inbetweens() {
    let mut e = editor();
    e.apply(Command::JumpTo(30)); // between keyframes 18 and 50
    let linear = working(&e);
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    assert_ne!(working(&e), linear);
    assert_eq!(
        working(&e),
        e.doc.timeline.transforms_at(30, Interpolation::Cubic)
    );
}

#[test]
fn capture_writes_every_following_frame_with_frame_numbers() {
    let dir = scratch("capture");
    let mut e = editor();
    e.apply(Command::SetCaptureDir(dir.clone()));
    e.apply(Command::SetCapture(true));
    let last = e.last_frame();
    e.apply(Command::JumpTo(last - 3));
    e.apply(Command::TogglePlay);
    assert!(e.capturing);
    let mut written = Vec::new();
    // however long the ticks, every frame comes out once, in order
    for _ in 0..10 {
        if let Some(f) = e.tick(0.5) {
            assert_eq!(e.frame, f);
            assert!((e.shader_time() - f as f32 / e.doc.timeline.fps()).abs() < 1e-6);
            written.push(f);
        }
    }
    assert_eq!(written, vec![last - 3, last - 2, last - 1, last]);
    assert!(!e.playing && !e.capturing);
    assert_eq!(e.capture_path(42), dir.join("frame_00042.png"));
    // an uncreatable folder refuses to start, with a message
    e.apply(Command::SetCaptureDir(PathBuf::from(
        "/proc/no-capture-here",
    )));
    e.apply(Command::JumpTo(0));
    e.apply(Command::TogglePlay);
    assert!(!e.playing);
    assert!(e.message.clone().unwrap().error);
}

#[test]
fn selecting_a_mesh_sets_its_shader_and_parameters() {
    let mut e = editor();
    let torch = node(&e, "torch");
    e.apply(Command::Select(Some(torch)));
    let (n, m) = e.selected_material().unwrap();
    assert_eq!((n, m.shader), (torch, Shader::Fire));
    e.apply(Command::SetParam {
        node: torch,
        name: "speed".into(),
        value: vec![2.0],
    });
    assert_eq!(
        e.selected_material().unwrap().1.get("speed"),
        Some(&[2.0][..])
    );
    assert!(e.dirty);
    e.apply(Command::SetShader {
        node: torch,
        shader: Shader::Plasma,
    });
    let m = e.selected_material().unwrap().1;
    assert_eq!(m.shader, Shader::Plasma);
    assert_eq!(
        m.get("speed"),
        Some(&[2.0][..]),
        "shared parameters carry over"
    );
    // a bad value is refused with a message
    e.apply(Command::SetParam {
        node: torch,
        name: "speed".into(),
        value: vec![1e9],
    });
    assert!(e.message.clone().unwrap().error);
    assert_eq!(
        e.selected_material().unwrap().1.get("speed"),
        Some(&[2.0][..])
    );
    // a node without a mesh has no material; selecting past the end selects nothing
    e.apply(Command::Select(Some(node(&e, "robot"))));
    assert!(e.selected_material().is_none());
    e.apply(Command::Select(Some(9999)));
    assert_eq!(e.selected_node, None);
}

#[test]
fn open_and_save_failures_lose_nothing() {
    let dir = scratch("files");
    let mut e = editor();
    e.apply(Command::KeyframeIt); // frame 0 again: dirty
    let doc = e.doc.clone();
    // a save that cannot happen keeps the document dirty
    e.apply(Command::SaveAs(dir.join("missing/folder/anim.json")));
    assert!(e.dirty && e.message.clone().unwrap().error);
    // a good save
    let path = dir.join("anim.json");
    e.apply(Command::SaveAs(path.clone()));
    assert!(!e.dirty, "{:?}", e.message);
    assert_eq!(file::load(&path).unwrap(), doc);
    assert_eq!(e.path.as_deref(), Some(path.as_path()));
    // a broken file is refused; the document stays
    let broken = dir.join("broken.json");
    std::fs::write(
        &broken,
        "{\"format\": \"inbetween-keyframes\", \"version\": 1, \"nodes\": []",
    )
    .unwrap();
    e.apply(Command::Open(broken.clone()));
    assert_eq!(e.doc, doc);
    let m = e.message.clone().unwrap();
    assert!(m.error && m.text.contains("broken.json"), "{m:?}");
    // a file whose keyframe does not fit its hierarchy is refused too
    let unfit = dir.join("unfit.json");
    let text = file::to_text(&doc).replacen("\"floor\"", "\"ceiling\"", 1);
    std::fs::write(&unfit, text).unwrap();
    e.apply(Command::Open(unfit));
    assert_eq!(e.doc, doc);
    assert!(e.message.clone().unwrap().error);
    // opening with unsaved changes asks first
    e.apply(Command::KeyframeIt);
    let other = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/orbits.json");
    e.apply(Command::Open(other.clone()));
    assert_eq!(e.pending, Some(Pending::Open(other.clone())));
    e.apply(Command::ConfirmDiscard(false));
    assert_eq!(e.doc, doc);
    e.apply(Command::Open(other.clone()));
    e.apply(Command::ConfirmDiscard(true));
    assert_eq!(e.doc, file::load(&other).unwrap());
    assert!(!e.dirty);
    // Save writes back to where the document came from
    e.apply(Command::SetShader {
        node: 0,
        shader: Shader::Lava,
    });
    assert!(e.dirty);
    let copy = dir.join("orbits.json");
    e.apply(Command::SaveAs(copy.clone()));
    e.apply(Command::SetShader {
        node: 0,
        shader: Shader::Fire,
    });
    e.apply(Command::Save);
    assert!(!e.dirty);
    assert_eq!(
        file::load(&copy).unwrap().timeline.scene().nodes()[0]
            .mesh
            .unwrap()
            .material
            .shader,
        Shader::Fire
    );
}

#[test]
fn quitting_with_unsaved_changes_asks() {
    let mut e = editor();
    e.apply(Command::Quit);
    assert!(e.quit, "nothing to lose: quits at once");
    let mut e = editor();
    e.apply(Command::KeyframeIt);
    e.apply(Command::Quit);
    assert!(!e.quit);
    assert_eq!(e.pending, Some(Pending::Quit));
    e.apply(Command::ConfirmDiscard(false));
    assert!(!e.quit && e.pending.is_none());
    e.apply(Command::Quit);
    e.apply(Command::ConfirmDiscard(true));
    assert!(e.quit);
}

#[test]
fn the_camera_orbits_pans_zooms_and_frames_the_scene() {
    let mut e = editor();
    let start = e.view_camera();
    assert_eq!(e.camera, ViewCamera::Stage);
    e.apply(Command::Zoom(0.5));
    let zoomed = e.view_camera();
    assert_eq!(zoomed.target, start.target);
    let d = |c: &inbetween::stage::Camera| (c.eye - c.target).length();
    assert!((d(&zoomed) - d(&start) * 0.5).abs() < 1e-3);
    e.apply(Command::Orbit {
        yaw: 0.5,
        pitch: 0.1,
    });
    e.apply(Command::Pan { dx: 0.1, dy: 0.0 });
    assert!(matches!(e.camera, ViewCamera::Free(_)));
    assert_ne!(e.view_camera(), start);
    e.apply(Command::FrameScene);
    assert_eq!(e.camera, ViewCamera::Stage);
    assert_eq!(e.view_camera(), start);
    e.apply(Command::ToggleHelp);
    assert!(e.show_help);
}
