//! The editor without a window: every control of the Animation panel, every
//! document edit with its undo and redo, and the session commands.

mod support;

use std::path::{Path, PathBuf};

use glam::Vec3;
use inbetween::anim::{Document, Interpolation, Overrides, Pose, Transform};
use inbetween::app::editor::{Answer, CameraState, Command, Edit, Editor, Pending, ViewCamera};
use inbetween::common::material::{Alpha, Shader, Shape};
use inbetween::formats::keyframe;
use inbetween::view::stage::Camera;
use proptest::prelude::*;

fn demo() -> Document {
    inbetween::anim::Document::demo()
}

fn editor() -> Editor {
    Editor::new(demo(), None, 16.0 / 9.0)
}

fn scratch(name: &str) -> PathBuf {
    support::scratch("editor", name)
}

/// Every node's transform as the panel shows it.
fn working(e: &Editor) -> Vec<Transform> {
    (0..e.doc().timeline.scene().len())
        .map(|n| e.transform(n))
        .collect()
}

fn node(e: &Editor, name: &str) -> usize {
    e.doc().timeline.scene().index_of(name).unwrap()
}

fn names(e: &Editor) -> Vec<String> {
    e.doc()
        .timeline
        .scene()
        .nodes()
        .iter()
        .map(|n| n.name.clone())
        .collect()
}

fn edit(e: &mut Editor, edit: Edit) {
    e.apply(Command::Edit(edit));
    e.apply(Command::EndGesture);
}

fn error(e: &Editor) -> String {
    let m = e.prompts().message.clone().expect("a message");
    assert!(m.error, "not an error: {m:?}");
    m.text
}

fn rotated(t: Transform, z: f32) -> Transform {
    Transform {
        rotation_deg: Vec3::new(0.0, 0.0, z),
        ..t
    }
}

#[test]
fn jumping_moves_the_working_pose_and_clamps() {
    let mut e = editor();
    e.apply(Command::JumpTo(30));
    assert_eq!(e.frame(), 30);
    assert_eq!(
        working(&e),
        e.doc().timeline.transforms_at(30, Interpolation::Linear)
    );
    e.apply(Command::JumpTo(1_000_000));
    assert_eq!(e.frame(), e.last_frame());
    e.apply(Command::Step(-5));
    assert_eq!(e.frame(), e.last_frame() - 5);
    e.apply(Command::JumpToStart);
    assert_eq!(e.frame(), 0);
    e.apply(Command::Step(-1));
    assert_eq!(e.frame(), 0);
    e.apply(Command::JumpToEnd);
    assert_eq!(e.frame(), e.last_frame());
}

#[test]
fn keyframe_it_stores_the_edited_pose() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::JumpTo(30));
    let t = rotated(e.transform(elbow), 123.0);
    edit(
        &mut e,
        Edit::SetTransform {
            node: elbow,
            transform: t,
        },
    );
    assert!(!e.is_dirty(), "editing the pose alone changes no keyframe");
    assert!(e.is_unkeyed(elbow));
    edit(&mut e, Edit::KeyframeIt);
    assert!(e.is_dirty());
    assert!(!e.is_unkeyed(elbow));
    assert!(e.doc().timeline.frames().contains(&30));
    assert_eq!(
        e.doc().timeline.keyframe(30).unwrap().transforms().unwrap()[elbow],
        t
    );
    assert_eq!(e.history().undo_label(), Some("Keyframe frame 30"));
    // a non-finite edit is refused with a message
    let bad = Transform {
        translation: Vec3::NAN,
        ..t
    };
    edit(
        &mut e,
        Edit::SetTransform {
            node: elbow,
            transform: bad,
        },
    );
    assert_eq!(e.transform(elbow), t);
    assert!(error(&e).contains("finite"));
}

#[test]
fn unkeyed_edits_are_discarded_by_a_frame_change_as_an_undoable_step() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::JumpTo(100));
    let t = rotated(e.transform(elbow), 33.0);
    edit(
        &mut e,
        Edit::SetTransform {
            node: elbow,
            transform: t,
        },
    );
    e.apply(Command::Step(1));
    e.apply(Command::Step(-1));
    assert!(!e.is_unkeyed(elbow), "gone, as the issue describes");
    assert!(
        e.prompts()
            .message
            .clone()
            .unwrap()
            .text
            .contains("discarded"),
        "but not silently"
    );
    assert_eq!(
        e.history().undo_label(),
        Some("Discard unkeyed edits at frame 100")
    );
    e.apply(Command::Undo);
    assert_eq!(e.frame(), 100, "undo goes back to where the edit was made");
    assert_eq!(e.transform(elbow), t);
}

#[test]
fn auto_key_makes_edits_keyframes_and_one_drag_is_one_step() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::SetAutoKey(true));
    e.apply(Command::JumpTo(77));
    let start = e.transform(elbow);
    // A drag: many edits, then the gesture ends.
    for z in 1..=10 {
        e.apply(Command::Edit(Edit::SetTransform {
            node: elbow,
            transform: rotated(start, z as f32 * 9.0),
        }));
    }
    e.apply(Command::EndGesture);
    let key = e.doc().timeline.keyframe(77).unwrap();
    assert_eq!(key.transform(elbow).unwrap().rotation_deg.z, 90.0);
    let base = node(&e, "base");
    assert!(
        !key.holds(base),
        "auto-key keys the node posed, not the others"
    );
    assert_eq!(e.history().usage().0, 1, "one drag, one undo step");
    assert_eq!(e.history().undo_label(), Some("Rotate elbow"));
    assert_eq!(e.selection().key, Some(77));
    e.apply(Command::Undo);
    assert!(e.doc().timeline.keyframe(77).is_none());
    assert_eq!(e.transform(elbow), start);
    assert!(!e.is_dirty());
    e.apply(Command::Redo);
    assert!(e.doc().timeline.keyframe(77).is_some());
}

#[test]
fn a_cancelled_drag_restores_the_pose_without_a_step() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    let start = e.transform(elbow);
    for x in 1..5 {
        e.apply(Command::Edit(Edit::SetTransform {
            node: elbow,
            transform: Transform {
                translation: start.translation + Vec3::X * x as f32,
                ..start
            },
        }));
    }
    e.apply(Command::CancelGesture);
    assert_eq!(e.transform(elbow), start);
    assert_eq!(e.history().usage(), (0, 0, 0));
}

#[test]
fn frame_zero_refuses_removal_with_a_visible_message() {
    let mut e = editor();
    let before = e.doc().timeline.frames().to_vec();
    edit(&mut e, Edit::RemoveKeyframe(0));
    assert_eq!(e.doc().timeline.frames(), &before[..]);
    assert!(error(&e).contains("frame 0"));
    assert!(!e.is_dirty());
    // another keyframe goes, and comes back with undo
    let k = before[2];
    e.apply(Command::SelectKeyframe(Some(k)));
    edit(&mut e, Edit::RemoveKeyframe(k));
    assert!(!e.doc().timeline.frames().contains(&k));
    assert_eq!(e.selection().key, None);
    assert!(e.is_dirty());
    assert_eq!(
        e.history().undo_label(),
        Some(format!("Remove Keyframe {k}").as_str())
    );
    e.apply(Command::Undo);
    assert_eq!(e.doc().timeline.frames(), &before[..]);
    assert_eq!(
        e.history().redo_label(),
        Some(format!("Remove Keyframe {k}").as_str())
    );
    e.apply(Command::DismissMessage);
    assert!(e.prompts().message.is_none());
}

#[test]
fn keyframes_move_but_frame_zero_stays_and_occupied_frames_refuse() {
    let mut e = editor();
    let frames = e.doc().timeline.frames().to_vec();
    let (k, next) = (frames[1], frames[2]);
    let key = e.doc().timeline.keyframe(k).unwrap().clone();
    edit(&mut e, Edit::MoveKeyframe { from: k, to: k + 3 });
    assert!(e.doc().timeline.keyframe(k).is_none());
    assert_eq!(e.doc().timeline.keyframe(k + 3), Some(&key));
    edit(
        &mut e,
        Edit::MoveKeyframe {
            from: k + 3,
            to: next,
        },
    );
    assert!(error(&e).contains(&format!("already a keyframe at frame {next}")));
    edit(&mut e, Edit::MoveKeyframe { from: 0, to: 5 });
    assert!(error(&e).contains("frame 0"));
    e.apply(Command::Undo);
    assert_eq!(e.doc().timeline.frames(), &frames[..]);
}

#[test]
fn play_advances_at_fps_and_stops_or_loops_at_the_end() {
    let mut e = editor();
    let fps = e.doc().timeline.fps() as f64;
    e.apply(Command::JumpTo(10));
    e.apply(Command::TogglePlay);
    assert!(e.playback().playing);
    e.tick(1.0 / fps * 0.5);
    assert_eq!(e.frame(), 10, "half a frame's time does not advance");
    e.tick(1.0 / fps * 0.6);
    assert_eq!(e.frame(), 11);
    e.tick(10.0 / fps);
    assert_eq!(e.frame(), 21);
    e.apply(Command::TogglePlay);
    assert!(!e.playback().playing);
    e.tick(1.0);
    assert_eq!(e.frame(), 21, "stopped");
    // looping wraps
    e.apply(Command::JumpTo(e.last_frame() - 1));
    e.apply(Command::TogglePlay);
    e.tick(3.0 / fps);
    assert!(
        e.playback().playing && e.frame() < 5,
        "wrapped to {}",
        e.frame()
    );
    // not looping stops at the last frame
    e.apply(Command::SetLoop(false));
    e.apply(Command::JumpTo(e.last_frame() - 1));
    e.tick(5.0 / fps);
    assert_eq!(e.frame(), e.last_frame());
    assert!(!e.playback().playing);
    // shaders follow the wall clock while playing
    let t0 = e.shader_time();
    e.tick(0.25);
    assert!((e.shader_time() - t0 - 0.25).abs() < 1e-4);
    // session commands are not undo steps
    assert_eq!(e.history().usage().0, 0);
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
        e.doc().timeline.transforms_at(30, Interpolation::Cubic)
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
    assert!(e.capture().capturing);
    let mut written = Vec::new();
    // however long the ticks, every frame comes out once, in order
    for _ in 0..10 {
        if let Some(f) = e.tick(0.5) {
            assert_eq!(e.frame(), f);
            assert!((e.shader_time() - f as f32 / e.doc().timeline.fps()).abs() < 1e-6);
            written.push(f);
        }
    }
    assert_eq!(written, vec![last - 3, last - 2, last - 1, last]);
    assert!(!e.playback().playing && !e.capture().capturing);
    assert_eq!(e.capture_path(42), dir.join("frame_00042.png"));
    // an uncreatable folder refuses to start, with a message
    e.apply(Command::SetCaptureDir(PathBuf::from(
        "/proc/no-capture-here",
    )));
    e.apply(Command::JumpTo(0));
    e.apply(Command::TogglePlay);
    assert!(!e.playback().playing);
    assert!(e.prompts().message.clone().unwrap().error);
    // opening another file disarms the capture
    e.apply(Command::SetCaptureDir(dir));
    e.apply(Command::Open(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/orbits.json"),
    ));
    assert!(!e.capture().enabled);
    assert!(
        e.prompts()
            .message
            .clone()
            .unwrap()
            .text
            .contains("Capture to file is off")
    );
}

#[test]
fn selecting_a_mesh_sets_its_shader_and_parameters() {
    let mut e = editor();
    let torch = node(&e, "torch");
    e.apply(Command::Select(Some(torch)));
    let (n, m) = e.selected_material().unwrap();
    assert_eq!((n, m.shader), (torch, Shader::Flame));
    // a slider drag: one step
    for v in [1.0, 1.5, 2.0] {
        e.apply(Command::Edit(Edit::SetParam {
            node: torch,
            name: "speed".into(),
            value: vec![v],
        }));
    }
    e.apply(Command::EndGesture);
    assert_eq!(
        e.selected_material().unwrap().1.get("speed"),
        Some(&[2.0][..])
    );
    assert!(e.is_dirty());
    assert_eq!(e.history().usage().0, 1);
    assert_eq!(e.history().undo_label(), Some("Change speed of torch"));
    edit(
        &mut e,
        Edit::SetShader {
            node: torch,
            shader: Shader::Plasma,
        },
    );
    let m = e.selected_material().unwrap().1;
    assert_eq!(m.shader, Shader::Plasma);
    assert_eq!(
        m.get("speed"),
        Some(&[2.0][..]),
        "shared parameters carry over"
    );
    // a bad value is refused with a message
    edit(
        &mut e,
        Edit::SetParam {
            node: torch,
            name: "speed".into(),
            value: vec![1e9],
        },
    );
    assert!(error(&e).contains("outside"));
    assert_eq!(
        e.selected_material().unwrap().1.get("speed"),
        Some(&[2.0][..])
    );
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    let fire = demo().timeline.scene().nodes()[torch]
        .mesh
        .unwrap()
        .material;
    assert_eq!(e.selected_material().unwrap().1, fire);
    assert!(!e.is_dirty());
    // a node without a mesh has no material; selecting past the end selects nothing
    e.apply(Command::Select(Some(node(&e, "robot"))));
    assert!(e.selected_material().is_none());
    e.apply(Command::Select(Some(9999)));
    assert_eq!(e.selected(), None);
}

#[test]
fn a_pbr_materials_alpha_mode_is_an_undoable_edit_kept_through_a_change_of_shader() {
    let mut e = editor();
    let torch = node(&e, "torch");
    e.apply(Command::Select(Some(torch)));
    edit(
        &mut e,
        Edit::SetShader {
            node: torch,
            shader: Shader::Pbr,
        },
    );
    edit(
        &mut e,
        Edit::SetAlpha {
            node: torch,
            alpha: Alpha::Blend,
        },
    );
    assert_eq!(e.selected_material().unwrap().1.alpha, Alpha::Blend);
    assert_eq!(e.history().undo_label(), Some("Alpha of torch: BLEND"));
    // a round trip through another shader keeps it
    for shader in [Shader::Lambert, Shader::Pbr] {
        edit(
            &mut e,
            Edit::SetShader {
                node: torch,
                shader,
            },
        );
    }
    assert_eq!(e.selected_material().unwrap().1.alpha, Alpha::Blend);
    for _ in 0..3 {
        e.apply(Command::Undo);
    }
    let m = e.selected_material().unwrap().1;
    assert_eq!((m.shader, m.alpha), (Shader::Pbr, Alpha::Opaque));
    // a node without a mesh is refused
    let robot = node(&e, "robot");
    edit(
        &mut e,
        Edit::SetAlpha {
            node: robot,
            alpha: Alpha::Mask,
        },
    );
    assert!(error(&e).ends_with("has no mesh"), "{}", error(&e));
}

#[test]
fn nodes_are_added_deleted_renamed_and_duplicated() {
    let mut e = editor();
    let frames = e.doc().timeline.frames().len();
    let wrist = node(&e, "wrist");
    // add a sphere under the wrist
    edit(
        &mut e,
        Edit::AddNode {
            parent: Some(wrist),
            shape: Some(Shape::Sphere),
        },
    );
    let s = node(&e, "sphere");
    assert_eq!(e.selected(), Some(s), "the new node is selected");
    assert_eq!(
        e.doc().timeline.scene().nodes()[s].parent,
        Some(node(&e, "wrist"))
    );
    let placed = e.doc().timeline.rest()[s];
    assert_eq!(
        e.doc().timeline.node_frames(s),
        &[0],
        "a new node is keyed at frame 0 only"
    );
    let tl = &e.doc().timeline;
    for f in 0..tl.length() {
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            let at = tl.sample_node(s, f, mode);
            assert_eq!(
                (at.translation, at.rotation_deg, at.scale),
                (placed.translation, placed.rotation_deg, placed.scale),
                "it stays where it was made, at frame {f}"
            );
        }
    }
    assert_eq!(e.history().undo_label(), Some("Add sphere"));
    // a second one gets a new name
    edit(
        &mut e,
        Edit::AddNode {
            parent: None,
            shape: Some(Shape::Sphere),
        },
    );
    assert!(names(&e).contains(&"sphere.001".to_string()));
    // rename: empty and existing names are refused, nothing changes
    let before = e.doc().clone();
    edit(
        &mut e,
        Edit::RenameNode {
            node: s,
            name: "  ".into(),
        },
    );
    assert!(error(&e).contains("needs a name"));
    edit(
        &mut e,
        Edit::RenameNode {
            node: s,
            name: "torch".into(),
        },
    );
    assert!(error(&e).contains("another node is called `torch`"));
    assert_eq!(e.doc(), &before);
    edit(
        &mut e,
        Edit::RenameNode {
            node: s,
            name: "ball".into(),
        },
    );
    assert_eq!(e.node_name(s), "ball");
    assert_eq!(e.history().undo_label(), Some("Rename sphere to ball"));
    // duplicate the elbow: its whole subtree, keyframes included
    let elbow = node(&e, "elbow");
    let size = e.doc().timeline.scene().subtree(elbow).len();
    let count = names(&e).len();
    edit(&mut e, Edit::DuplicateNode(elbow));
    assert_eq!(names(&e).len(), count + size);
    let copy = node(&e, "elbow.001");
    assert_eq!(e.selected(), Some(copy));
    assert!(names(&e).contains(&"torch.001".to_string()));
    let elbow = node(&e, "elbow");
    let tl = &e.doc().timeline;
    assert_eq!(tl.node_frames(copy), tl.node_frames(elbow));
    for &f in tl.node_frames(elbow) {
        let k = tl.keyframe(f).unwrap();
        assert_eq!(k.transform(copy), k.transform(elbow));
    }
    // delete the copy: its subtree goes
    edit(&mut e, Edit::DeleteNode(copy));
    assert_eq!(names(&e).len(), count);
    assert!(!names(&e).contains(&"torch.001".to_string()));
    assert_eq!(e.selected(), None);
    assert_eq!(e.doc().timeline.frames().len(), frames);
    // undo everything: the demo as it was
    while e.history().undo_label().is_some() {
        e.apply(Command::Undo);
    }
    assert_eq!(e.doc(), &demo());
    assert!(!e.is_dirty());
}

#[test]
fn the_last_node_cannot_be_deleted_and_loops_are_refused() {
    let mut e = editor();
    let robot = node(&e, "robot");
    let torch = node(&e, "torch");
    edit(
        &mut e,
        Edit::Reparent {
            node: robot,
            parent: Some(torch),
            keep_world: false,
        },
    );
    assert!(error(&e).contains("inside it"));
    for root in ["floor", "forge"] {
        let n = node(&e, root);
        edit(&mut e, Edit::DeleteNode(n));
    }
    let robot = node(&e, "robot");
    edit(&mut e, Edit::DeleteNode(robot));
    assert!(error(&e).contains("at least one node"));
}

#[test]
fn reparenting_keeps_the_world_pose_or_the_local_values() {
    let mut e = editor();
    e.apply(Command::JumpTo(64));
    let torch = node(&e, "torch");
    let world = e.pose().world(torch);
    let local = e.transform(torch);
    // (under a parent without non-uniform scale, so that a T·R·S exists)
    let robot = node(&e, "robot");
    edit(
        &mut e,
        Edit::Reparent {
            node: torch,
            parent: Some(robot),
            keep_world: true,
        },
    );
    let torch = node(&e, "torch");
    assert_eq!(
        e.doc().timeline.scene().nodes()[torch].parent,
        Some(node(&e, "robot"))
    );
    assert!(
        e.pose().world(torch).abs_diff_eq(world, 1e-3),
        "{:?} vs {world:?}",
        e.pose().world(torch)
    );
    assert_eq!(e.history().undo_label(), Some("Reparent torch under robot"));
    e.apply(Command::Undo);
    // keeping the local values instead
    let torch = node(&e, "torch");
    edit(
        &mut e,
        Edit::Reparent {
            node: torch,
            parent: None,
            keep_world: false,
        },
    );
    let torch = node(&e, "torch");
    assert_eq!(e.transform(torch), local);
    assert!(e.pose().world(torch).abs_diff_eq(local.matrix(), 1e-5));
    assert!(!e.pose().world(torch).abs_diff_eq(world, 1e-2));
}

#[test]
fn fps_and_length_are_edits() {
    let mut e = editor();
    for fps in [25.0, 24.0] {
        e.apply(Command::Edit(Edit::SetFps(fps)));
    }
    e.apply(Command::EndGesture);
    assert_eq!(e.doc().timeline.fps(), 24.0);
    assert_eq!(e.history().usage().0, 1);
    edit(&mut e, Edit::SetFps(0.0));
    assert!(error(&e).contains("fps"));
    edit(&mut e, Edit::SetLength(400));
    assert_eq!(e.doc().timeline.length(), 400);
    edit(&mut e, Edit::SetLength(10));
    assert!(error(&e).contains("at least"));
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    assert_eq!(e.doc(), &demo());
}

#[test]
fn open_and_save_failures_lose_nothing() {
    let dir = scratch("files");
    let mut e = editor();
    edit(&mut e, Edit::SetFps(29.0)); // dirty
    let doc = e.doc().clone();
    // a save that cannot happen keeps the document dirty
    e.apply(Command::SaveAs(dir.join("missing/folder/anim.json")));
    assert!(e.is_dirty() && e.prompts().message.clone().unwrap().error);
    // a good save
    let path = dir.join("anim.json");
    e.apply(Command::SaveAs(path.clone()));
    assert!(!e.is_dirty(), "{:?}", e.prompts().message);
    assert_eq!(keyframe::load(&path).unwrap(), doc);
    assert_eq!(e.path(), Some(path.as_path()));
    // undo after saving makes it dirty again, redo clean
    e.apply(Command::Undo);
    assert!(e.is_dirty());
    e.apply(Command::Redo);
    assert!(!e.is_dirty());
    // a broken file is refused; the document stays
    let broken = dir.join("broken.json");
    std::fs::write(
        &broken,
        "{\"format\": \"inbetween-keyframes\", \"version\": 1, \"nodes\": []",
    )
    .unwrap();
    e.apply(Command::Open(broken.clone()));
    assert_eq!(e.doc(), &doc);
    assert!(error(&e).contains("broken.json"));
    // a file whose keyframe does not fit its hierarchy is refused too
    let unfit = dir.join("unfit.json");
    let text = keyframe::to_text(&doc).replacen("\"floor\"", "\"ceiling\"", 1);
    std::fs::write(&unfit, text).unwrap();
    e.apply(Command::Open(unfit));
    assert_eq!(e.doc(), &doc);
    assert!(e.prompts().message.clone().unwrap().error);
    // opening with unsaved changes asks first: cancel, then discard
    edit(&mut e, Edit::SetFps(31.0));
    let other = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/orbits.json");
    e.apply(Command::Open(other.clone()));
    assert_eq!(e.prompts().pending, Some(Pending::Open(other.clone())));
    e.apply(Command::Answer(Answer::Cancel));
    assert_eq!(e.prompts().pending, None);
    assert_eq!(e.doc().timeline.fps(), 31.0);
    e.apply(Command::Open(other.clone()));
    e.apply(Command::Answer(Answer::Discard));
    assert_eq!(e.doc(), &keyframe::load(&other).unwrap());
    assert!(!e.is_dirty());
    // ... or save, then open
    let copy = dir.join("orbits.json");
    e.apply(Command::SaveAs(copy.clone()));
    edit(
        &mut e,
        Edit::SetShader {
            node: 0,
            shader: Shader::Lava,
        },
    );
    e.apply(Command::Open(path.clone()));
    e.apply(Command::Answer(Answer::Save));
    assert_eq!(e.path(), Some(path.as_path()), "opened after saving");
    assert_eq!(
        keyframe::load(&copy).unwrap().timeline.scene().nodes()[0]
            .mesh
            .unwrap()
            .material
            .shader,
        Shader::Lava
    );
}

#[test]
fn quitting_with_unsaved_changes_asks() {
    let mut e = editor();
    e.apply(Command::Quit);
    assert!(e.prompts().quit, "nothing to lose: quits at once");
    let mut e = editor();
    edit(&mut e, Edit::SetFps(12.0));
    e.apply(Command::Quit);
    assert!(!e.prompts().quit);
    assert_eq!(e.prompts().pending, Some(Pending::Quit));
    e.apply(Command::Answer(Answer::Cancel));
    assert!(!e.prompts().quit && e.prompts().pending.is_none());
    // Save without a file yet: the question gives way to the Save As dialog
    // (the window hides it, so the dialog takes the clicks and the typing)...
    e.apply(Command::Quit);
    e.apply(Command::Answer(Answer::Save));
    assert!(!e.prompts().quit);
    assert!(e.prompts().choosing_path);
    assert_eq!(e.prompts().pending, Some(Pending::Quit));
    // ... closing the dialog asks again ...
    e.apply(Command::Answer(Answer::NoPath));
    assert!(!e.prompts().choosing_path && !e.prompts().quit);
    assert_eq!(e.prompts().pending, Some(Pending::Quit));
    // ... and the Save As that follows a Save finishes the quit, at the typed name
    e.apply(Command::Answer(Answer::Save));
    let path = scratch("quit").join("typed name.json");
    e.apply(Command::SaveAs(path.clone()));
    assert!(e.prompts().quit);
    assert!(!e.prompts().choosing_path);
    assert_eq!(keyframe::load(&path).unwrap().timeline.fps(), 12.0);
    let mut e = editor();
    edit(&mut e, Edit::SetFps(12.0));
    e.apply(Command::Quit);
    e.apply(Command::Answer(Answer::Discard));
    assert!(e.prompts().quit);
}

#[test]
fn quitting_with_an_unkeyed_pose_asks_and_save_keys_it() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::JumpTo(30));
    let t = rotated(e.transform(elbow), 50.0);
    edit(
        &mut e,
        Edit::SetTransform {
            node: elbow,
            transform: t,
        },
    );
    assert!(!e.is_dirty() && e.has_unkeyed());
    assert!(e.has_unsaved_work(), "the title says (unsaved)");
    e.apply(Command::Quit);
    assert!(!e.prompts().quit, "the pose would be lost");
    assert_eq!(e.prompts().pending, Some(Pending::Quit));
    // Discard quits without it
    let mut discarded = editor();
    edit(
        &mut discarded,
        Edit::SetTransform {
            node: elbow,
            transform: t,
        },
    );
    discarded.apply(Command::Quit);
    discarded.apply(Command::Answer(Answer::Discard));
    assert!(discarded.prompts().quit);
    // Save keys the pose, then saves, then quits
    e.apply(Command::Answer(Answer::Save));
    let path = scratch("quit_unkeyed").join("posed.json");
    e.apply(Command::SaveAs(path.clone()));
    assert!(e.prompts().quit);
    let saved = keyframe::load(&path).unwrap();
    assert_eq!(
        saved.timeline.keyframe(30).unwrap().transforms().unwrap()[elbow],
        t
    );
}

#[test]
fn a_refused_key_move_keeps_the_moved_key_selected() {
    let mut e = editor();
    let frames = e.doc().timeline.frames().to_vec();
    let (k, next) = (frames[1], frames[2]);
    e.apply(Command::SelectKeyframe(Some(k)));
    edit(&mut e, Edit::MoveKeyframe { from: k, to: next });
    assert!(error(&e).contains("already a keyframe"));
    assert_eq!(
        e.selection().key,
        Some(k),
        "not the key it was dropped onto"
    );
    // Delete then removes the key that was dragged, not its neighbour
    edit(&mut e, Edit::RemoveKeyframe(k));
    assert!(e.doc().timeline.keyframe(next).is_some());
    // a move that is taken carries the selection along
    e.apply(Command::SelectKeyframe(Some(next)));
    edit(
        &mut e,
        Edit::MoveKeyframe {
            from: next,
            to: next + 1,
        },
    );
    assert_eq!(e.selection().key, Some(next + 1));
}

#[test]
fn the_status_line_forgets_what_an_edit_made_untrue() {
    let mut e = editor();
    let path = scratch("status").join("saved.json");
    e.apply(Command::SaveAs(path));
    assert!(
        e.prompts()
            .message
            .as_ref()
            .unwrap()
            .text
            .starts_with("saved")
    );
    edit(&mut e, Edit::SetFps(20.0));
    assert_eq!(e.prompts().message, None, "no \"saved\" beside (unsaved)");
    e.apply(Command::Undo);
    e.apply(Command::Redo);
    assert!(
        e.prompts()
            .message
            .as_ref()
            .unwrap()
            .text
            .starts_with("redid")
    );
    edit(&mut e, Edit::SetFps(21.0));
    assert_eq!(e.prompts().message, None, "no \"redid\" after a later edit");
    // a refused edit still says why
    edit(&mut e, Edit::MoveKeyframe { from: 0, to: 5 });
    assert!(error(&e).contains("frame 0"));
}

#[test]
fn the_camera_orbits_pans_zooms_and_frames_the_scene() {
    let mut e = editor();
    let start = e.view_camera();
    assert_eq!(e.view().camera, ViewCamera::Stage);
    e.apply(Command::Zoom(0.5));
    let zoomed = e.view_camera();
    assert_eq!(zoomed.target, start.target);
    let d = |c: &inbetween::view::stage::Camera| (c.eye - c.target).length();
    assert!((d(&zoomed) - d(&start) * 0.5).abs() < 1e-3);
    e.apply(Command::Orbit {
        yaw: 0.5,
        pitch: 0.1,
    });
    e.apply(Command::Pan { dx: 0.1, dy: 0.0 });
    assert!(matches!(e.view().camera, ViewCamera::Free(_)));
    assert_ne!(e.view_camera(), start);
    e.apply(Command::FrameScene);
    assert_eq!(e.view().camera, ViewCamera::Stage);
    assert_eq!(e.view_camera(), start);
    e.apply(Command::ToggleHelp);
    assert!(e.prompts().show_help);
    assert_eq!(e.history().usage().0, 0, "camera moves are not undo steps");
}

#[test]
fn the_camera_is_keyed_from_a_view_and_plays_back() {
    let mut e = editor();
    assert!(!e.doc().timeline.camera_keyed());
    assert_eq!(
        e.camera_state(),
        CameraState::Still,
        "the demo's own camera"
    );
    let still = e.view_camera();
    let second = e.doc().timeline.frames()[1];

    // Orbit away, put the camera there: an unkeyed edit, shown through the camera.
    e.apply(Command::Orbit {
        yaw: 0.8,
        pitch: 0.2,
    });
    let posed = e.view_camera();
    edit(&mut e, Edit::CameraToView);
    assert_eq!(e.view().camera, ViewCamera::Stage);
    assert_eq!(e.camera_state(), CameraState::Unkeyed);
    assert_eq!(e.view_camera(), posed);
    assert!(!e.doc().timeline.camera_keyed(), "not keyed yet");

    // Keyframe it keys it at frame 0; every other keyframe keeps the still camera.
    edit(&mut e, Edit::KeyframeIt);
    let tl = &e.doc().timeline;
    assert!(tl.camera_keyed());
    assert_eq!(e.camera_state(), CameraState::Keyed);
    assert_eq!(
        Camera::from(tl.camera_at(0, Interpolation::Linear).unwrap()),
        posed
    );
    let at_second = Camera::from(tl.camera_at(second, Interpolation::Linear).unwrap());
    assert!((at_second.eye - still.eye).length() < 1e-4);
    // In between, the camera moves on the way from one to the other.
    e.apply(Command::JumpTo(second / 2));
    let mid = e.view_camera();
    assert!(
        (mid.eye - (posed.eye + still.eye) * 0.5).length() < 1e-3,
        "{mid:?}"
    );

    // Saved and opened again, it is the same animation.
    let path = scratch("camera").join("camera.json");
    e.apply(Command::SaveAs(path.clone()));
    let back = keyframe::load(&path).unwrap();
    assert_eq!(back.timeline, e.doc().timeline);
    assert_eq!(back.camera, None);

    // Undo takes the keying back; redo brings it.
    e.apply(Command::Undo);
    assert!(!e.doc().timeline.camera_keyed());
    e.apply(Command::Redo);
    assert!(e.doc().timeline.camera_keyed());

    // A new keyframe in between records the camera as it is there.
    e.apply(Command::JumpTo(second / 2));
    edit(&mut e, Edit::KeyframeIt);
    let key = e.doc().timeline.keyframe(second / 2).unwrap();
    assert!((Vec3::from(key.camera().unwrap().eye) - mid.eye).length() < 1e-4);

    // Stop animating: the camera stays where it is at this frame.
    edit(&mut e, Edit::StillCamera);
    assert!(!e.doc().timeline.camera_keyed());
    assert_eq!(e.camera_state(), CameraState::Still);
    e.apply(Command::JumpTo(0));
    assert!((e.view_camera().eye - mid.eye).length() < 1e-4);
}

#[test]
fn with_auto_key_the_camera_is_keyed_at_once() {
    let mut e = editor();
    e.apply(Command::SetAutoKey(true));
    e.apply(Command::JumpTo(7));
    e.apply(Command::ToggleCameraView);
    assert!(matches!(e.view().camera, ViewCamera::Free(_)));
    e.apply(Command::Zoom(0.5));
    let posed = e.view_camera();
    edit(&mut e, Edit::CameraToView);
    let tl = &e.doc().timeline;
    assert!(tl.keyframe(7).is_some() && tl.camera_keyed());
    assert_eq!(e.view_camera(), posed);
    assert_eq!(e.history().usage().0, 1, "one step");
}

/// A document edit of the demo, chosen from numbers.
fn arb_edit() -> impl Strategy<Value = Edit> {
    let node = 0usize..16;
    prop_oneof![
        Just(Edit::KeyframeIt),
        (1u32..149).prop_map(Edit::RemoveKeyframe),
        (1u32..149, 1u32..160).prop_map(|(from, to)| Edit::MoveKeyframe { from, to }),
        (node.clone(), 0usize..6).prop_map(|(node, s)| Edit::SetShader {
            node,
            shader: Shader::ALL[s],
        }),
        (node.clone(), 0usize..3).prop_map(|(node, a)| Edit::SetAlpha {
            node,
            alpha: Alpha::ALL[a],
        }),
        (node.clone(), 1.0f32..256.0).prop_map(|(node, v)| Edit::SetParam {
            node,
            name: "shininess".into(),
            value: vec![v],
        }),
        (node.clone(), prop::array::uniform3(-5.0f32..5.0)).prop_map(|(node, t)| {
            Edit::SetTransform {
                node,
                transform: Transform {
                    translation: t.into(),
                    rotation_deg: Vec3::from(t) * 20.0,
                    scale: Vec3::ONE,
                },
            }
        }),
        (prop::option::of(node.clone()), prop::option::of(0usize..6)).prop_map(|(parent, s)| {
            Edit::AddNode {
                parent,
                shape: s.map(|s| Shape::ALL[s]),
            }
        }),
        node.clone().prop_map(Edit::DeleteNode),
        (node.clone(), "[a-z]{0,3}").prop_map(|(node, name)| Edit::RenameNode { node, name }),
        node.clone().prop_map(Edit::DuplicateNode),
        (node.clone(), prop::option::of(node), any::<bool>()).prop_map(
            |(node, parent, keep_world)| Edit::Reparent {
                node,
                parent,
                keep_world,
            }
        ),
        (1.0f32..60.0).prop_map(Edit::SetFps),
        (150u32..300).prop_map(Edit::SetLength),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random edits (some refused), with frame changes between them: undo
    /// all gives the original, redo all the final document, and saving after
    /// each step loads back equal.
    #[test]
    fn undo_all_redo_all_and_every_step_saves(
        steps in prop::collection::vec((arb_edit(), 0u32..150), 1..12)
    ) {
        let dir = scratch("prop");
        let path = dir.join("step.json");
        let mut e = editor();
        let original = e.doc().clone();
        for (edit, frame) in steps {
            e.apply(Command::JumpTo(frame));
            e.apply(Command::Edit(edit));
            e.apply(Command::EndGesture);
            e.apply(Command::SaveAs(path.clone()));
            prop_assert!(!e.is_dirty(), "{:?}", e.prompts().message);
            prop_assert_eq!(&keyframe::load(&path).unwrap(), e.doc());
        }
        let last = e.doc().clone();
        let mut undone = 0;
        while e.history().undo_label().is_some() {
            e.apply(Command::Undo);
            undone += 1;
        }
        prop_assert_eq!(e.doc(), &original);
        for _ in 0..undone {
            e.apply(Command::Redo);
        }
        prop_assert_eq!(e.doc(), &last);
    }
}

/// The stage follows the document: a node keyed away past the bounds and
/// below the floor moves the bounds the shadow map is aimed at and the
/// floor's height, so it still casts its shadow (the first stage's map
/// misses it); undo brings the first stage back.
#[test]
fn the_stage_follows_edits_that_move_geometry_past_its_bounds() {
    let mut e = editor();
    let before = e.view().stage;
    let n = node(&e, "crucible");
    let far = Vec3::new(10.0, -3.0, -8.0);
    let transform = Transform {
        translation: far,
        ..e.transform(n)
    };
    edit(&mut e, Edit::SetTransform { node: n, transform });
    edit(&mut e, Edit::KeyframeIt);
    let stage = e.view().stage;
    let (lo, hi) = stage.bounds;
    assert!(
        hi.x >= far.x - 1.0 && lo.z <= far.z + 1.0,
        "{:?}",
        stage.bounds
    );
    assert!(lo.y <= far.y, "the floor goes under it: {:?}", stage.bounds);
    assert_eq!(
        stage.sky.floor,
        Some(lo.y).filter(|_| before.sky.floor.is_some())
    );
    // Its shadow: the node lies inside the shadow map's view.
    let m = inbetween::render::renderer::shadow_matrix(stage.light.position, stage.bounds)
        .expect("the light is outside the bounds");
    let clip = m * far.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    assert!(
        clip.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
        "{ndc:?}"
    );
    let old = inbetween::render::renderer::shadow_matrix(before.light.position, before.bounds)
        .expect("a shadow before");
    let c = old * far.extend(1.0);
    let old_ndc = c.truncate() / c.w;
    assert!(
        old_ndc.x.abs() > 1.0 || old_ndc.y.abs() > 1.0 || c.w <= 0.0,
        "the first stage's shadow map missed it: {old_ndc:?}"
    );
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    assert_eq!(e.view().stage, before);
}

/// One pose a state: asking again shares it; a new frame or an unkeyed edit
/// makes a new one, equal to posing afresh.
#[test]
fn the_pose_is_computed_once_per_state_and_shared() {
    use std::sync::Arc;
    let mut e = editor();
    let a = e.pose();
    assert!(Arc::ptr_eq(&a, &e.pose()));
    e.apply(Command::JumpTo(30));
    let b = e.pose();
    assert!(!Arc::ptr_eq(&a, &b));
    let n = node(&e, "crucible");
    let fresh = |e: &Editor| {
        let mut p = inbetween::anim::Pose::new(e.doc().timeline.scene());
        p.update_with(&e.doc().timeline, e.frame(), e.mode(), e.overrides());
        p.world(n)
    };
    assert_eq!(b.world(n), fresh(&e));
    let transform = Transform {
        translation: Vec3::new(0.0, 3.0, 0.0),
        ..e.transform(n)
    };
    edit(&mut e, Edit::SetTransform { node: n, transform });
    let c = e.pose();
    assert!(!Arc::ptr_eq(&b, &c));
    assert_eq!(c.world(n), fresh(&e));
    assert_ne!(c.world(n), b.world(n));
}

#[test]
fn playing_another_clip_is_one_undo_step() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/nested.gltf");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
    edit(&mut e, Edit::PlayClip("spin".into()));
    assert_eq!(e.doc().active_clip(), Some("spin"));
    assert_ne!(e.doc().timeline, doc.timeline);
    assert_eq!(e.history().undo_label(), Some("Play clip spin"));
    e.apply(Command::Undo);
    assert_eq!(e.doc(), &doc);
    edit(&mut e, Edit::PlayClip("run".into()));
    assert!(error(&e).contains("no clip `run`"), "{}", error(&e));
}

/// Making, renaming and deleting clips: each one undo step, refused with
/// the reason where the name is taken or the clip is the last.
#[test]
fn clips_are_made_renamed_and_deleted_one_undo_step_each() {
    let mut e = editor();
    let demo = e.doc().clone();
    edit(
        &mut e,
        Edit::NewClip {
            name: "wave".into(),
            copy: false,
        },
    );
    assert_eq!(e.doc().clip_names(), ["Action", "wave"]);
    assert_eq!(e.doc().active_clip(), Some("wave"));
    assert_eq!(e.doc().timeline.frames(), [0]);
    assert_eq!(e.history().undo_label(), Some("New clip wave"));
    edit(
        &mut e,
        Edit::NewClip {
            name: "wave".into(),
            copy: true,
        },
    );
    assert_eq!(error(&e), "there is a clip `wave` already");
    edit(
        &mut e,
        Edit::RenameClip {
            from: "wave".into(),
            to: "walk".into(),
        },
    );
    assert_eq!(e.doc().clip_names(), ["Action", "walk"]);
    assert_eq!(e.history().undo_label(), Some("Rename clip wave to walk"));
    edit(&mut e, Edit::DeleteClip("walk".into()));
    assert_eq!(e.doc().clip_names(), ["Action"]);
    assert_eq!(e.doc().timeline, demo.timeline);
    edit(&mut e, Edit::DeleteClip("Action".into()));
    assert!(error(&e).contains("only clip"), "{}", error(&e));
    // Back, one step at a time, to the demo as it was.
    e.apply(Command::Undo);
    assert_eq!(e.doc().clip_names(), ["Action", "walk"]);
    assert_eq!(e.doc().active_clip(), Some("walk"));
    e.apply(Command::Undo);
    assert_eq!(e.doc().clip_names(), ["Action", "wave"]);
    e.apply(Command::Undo);
    assert_eq!(e.doc(), &demo);
}

/// Pose tools on a motion-capture skeleton (CMU names, symmetric across
/// x = 0 at rest): the whole pose pasted mirrored puts every joint where
/// its partner was, reflected; one undo step; reset puts the joints at
/// rest; the other side's joint is selected by name.
#[test]
fn a_pose_is_copied_pasted_mirrored_and_reset() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bvh/cmu_style.bvh");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
    edit(&mut e, Edit::PastePose { mirrored: false });
    assert_eq!(error(&e), "no pose copied yet: Pose > Copy pose first");
    e.apply(Command::JumpTo(40));
    let at = |e: &Editor, name: &str| {
        let n = node(e, name);
        e.pose().world(n).w_axis.truncate()
    };
    let scene = doc.timeline.scene().clone();
    let joints: Vec<String> = scene.nodes()[..31].iter().map(|n| n.name.clone()).collect();
    let before: Vec<Vec3> = joints.iter().map(|j| at(&e, j)).collect();
    e.apply(Command::CopyPose);
    assert_eq!(e.pose_copied(), 32);
    edit(&mut e, Edit::PastePose { mirrored: true });
    assert_eq!(
        e.history().undo_label(),
        Some("Paste pose mirrored (32 nodes)")
    );
    let size = 30.0;
    // Each joint's change from its rest is reflected (the plane's normal
    // is x): the hips rest at x = 0 and the legs' rest is symmetric about
    // them, so they land on the reflection about x = 0.
    let plane = 0.0;
    let mirrored = |j: &str| inbetween::anim::mirror::mirror_name(j).unwrap_or(j.to_string());
    for (j, was) in joints.iter().zip(&before) {
        let other = mirrored(j);
        let got = at(&e, &other);
        if j == "Hips" || j.contains("Leg") || j.contains("Foot") || j.contains("Toe") {
            let want = Vec3::new(2.0 * plane - was.x, was.y, was.z);
            assert!(
                got.distance(want) < 1e-5 * size,
                "{j} -> {other}: {got} against {want}"
            );
        }
    }
    // Every bone of the other side as long and as turned as this side's
    // was, reflected: the arms' shape carried over.
    for pair in scene.nodes()[..31].iter().filter(|n| n.parent.is_some()) {
        let parent = &scene.nodes()[pair.parent.unwrap()].name;
        let i = joints.iter().position(|j| *j == pair.name).unwrap();
        let k = joints.iter().position(|j| j == parent).unwrap();
        let was = before[i] - before[k];
        let now = at(&e, &mirrored(&pair.name)) - at(&e, &mirrored(parent));
        if pair.name.contains("Arm") || pair.name.contains("Hand") {
            assert!(
                now.distance(Vec3::new(-was.x, was.y, was.z)) < 1e-3,
                "{}: {now} against {was}",
                pair.name
            );
        }
    }
    // Unkeyed edits: the keys are as they were; undo puts the pose back.
    assert_eq!(e.doc().timeline, doc.timeline);
    e.apply(Command::Undo);
    for (j, was) in joints.iter().zip(&before) {
        assert!(at(&e, j).distance(*was) < 1e-6 * size, "{j}");
    }
    // With auto-key, a paste is a key of the nodes pasted.
    e.apply(Command::SetAutoKey(true));
    e.apply(Command::JumpTo(41));
    edit(&mut e, Edit::PastePose { mirrored: false });
    assert!(e.doc().timeline.keyframe(41).is_some());
    assert!(
        at(&e, "LeftFoot").distance(before[joints.iter().position(|j| j == "LeftFoot").unwrap()])
            < 1e-4
    );
    e.apply(Command::Undo);
    e.apply(Command::SetAutoKey(false));
    // Reset the left leg: it hangs at rest from where the hips are now.
    e.apply(Command::Select(Some(node(&e, "LeftUpLeg"))));
    edit(&mut e, Edit::ResetPose);
    assert_eq!(e.history().undo_label(), Some("Reset 4 nodes to rest"));
    let hips_now = at(&e, "LeftUpLeg");
    let foot = at(&e, "LeftFoot") - hips_now;
    let rest_foot =
        Vec3::new(1.36 + 2.45 + 2.56, -1.79 - 6.73 - 7.04, 0.84) - Vec3::new(1.36, -1.79, 0.84);
    let hips = e.pose().world(node(&e, "LHipJoint"));
    let want = hips.transform_vector3(rest_foot);
    assert!(foot.distance(want) < 1e-4, "{foot} against {want}");
    // The other side's joint.
    e.apply(Command::Select(Some(node(&e, "LeftHand"))));
    e.apply(Command::SelectMirror);
    assert_eq!(e.selected(), Some(node(&e, "RightHand")));
    e.apply(Command::Select(Some(node(&e, "Head"))));
    e.apply(Command::SelectMirror);
    assert_eq!(e.selected(), Some(node(&e, "Head")));
}

/// The motion path is the node's world position at every frame, as `sample`
/// reports it (the pose's world matrices), in the panel's interpolation; at the
/// current frame it shows the unkeyed pose being edited.
#[test]
fn the_motion_path_follows_the_sampled_world_position() {
    let mut e = editor();
    let torch = node(&e, "torch");
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    e.apply(Command::JumpTo(30));
    let path = e.motion_path(torch);
    let tl = &e.doc().timeline;
    assert_eq!(path.len() as u32, e.last_frame() + 1, "a point per frame");
    let mut pose = Pose::new(tl.scene());
    let mut moved = 0.0f32;
    for (f, p) in path.iter().enumerate() {
        pose.update(tl, f as u32, Interpolation::Cubic);
        let want = pose.world(torch).w_axis.truncate();
        assert!((*p - want).length() < 1e-5, "frame {f}: {p} vs {want}");
        moved = moved.max((*p - path[0]).length());
    }
    assert!(moved > 0.5, "the torch moves in the demo ({moved})");

    // An unkeyed edit of an ancestor moves the current frame's point only.
    let elbow = node(&e, "elbow");
    let t = rotated(e.transform(elbow), 40.0);
    edit(
        &mut e,
        Edit::SetTransform {
            node: elbow,
            transform: t,
        },
    );
    let edited = e.motion_path(torch);
    let mut overrides = Overrides::default();
    overrides.set(elbow, t);
    let tl = &e.doc().timeline;
    pose.update_with(tl, 30, Interpolation::Cubic, &overrides);
    let want = pose.world(torch).w_axis.truncate();
    assert!((edited[30] - want).length() < 1e-5);
    assert!((edited[30] - path[30]).length() > 0.01, "the edit moved it");
    for f in [0, 29, 31, 60] {
        assert_eq!(edited[f], path[f], "frame {f} is not the edited one");
    }
}

/// Clicking a rig's link poses its joint: the leaf meshes under an empty node
/// belong to it; anything else is itself.
#[test]
fn a_click_on_a_link_poses_its_joint() {
    let e = editor();
    let scene = e.doc().timeline.scene();
    let joint = |n: &str| {
        scene
            .joint_of(node(&e, n))
            .map(|j| scene.nodes()[j].name.clone())
    };
    assert_eq!(joint("upper_arm").as_deref(), Some("shoulder"));
    assert_eq!(joint("forearm").as_deref(), Some("elbow"));
    assert_eq!(joint("torch").as_deref(), Some("wrist"));
    assert_eq!(joint("base").as_deref(), Some("robot"));
    assert_eq!(joint("floor"), None, "a root");
    assert_eq!(joint("elbow"), None, "an empty: the joint itself");
    assert_eq!(joint("shoulder"), None);
    assert_eq!(scene.joint_of(9999), None);
    // a mesh with children is not a link
    let mut e = editor();
    let arm = node(&e, "upper_arm");
    edit(
        &mut e,
        Edit::AddNode {
            parent: Some(arm),
            shape: Some(Shape::Cube),
        },
    );
    let scene = e.doc().timeline.scene();
    let arm = scene.index_of("upper_arm").unwrap();
    assert_eq!(scene.joint_of(arm), None);
    let cube = scene.index_of("cube").unwrap();
    assert_eq!(scene.joint_of(cube), None, "under a mesh");
}

#[test]
fn brackets_walk_up_and_down_the_tree() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::SelectParent);
    assert_eq!(e.selected(), None, "nothing selected: nothing to walk");
    e.apply(Command::Select(Some(elbow)));
    e.apply(Command::SelectChild);
    assert_eq!(e.selected(), Some(node(&e, "elbow_ball")));
    e.apply(Command::SelectChild);
    assert_eq!(e.selected(), Some(node(&e, "elbow_ball")), "a leaf stays");
    e.apply(Command::SelectParent);
    e.apply(Command::SelectParent);
    assert_eq!(e.selected(), Some(node(&e, "shoulder")));
    let robot = node(&e, "robot");
    e.apply(Command::Select(Some(robot)));
    e.apply(Command::SelectParent);
    assert_eq!(e.selected(), Some(robot), "a root stays");
}

/// A node added lands where the user looks, at a size the view shows, not at
/// the origin inside the model; under a moved parent too.
#[test]
fn an_added_node_lands_in_front_of_the_view() {
    for parent in [None, Some("wrist")] {
        let mut e = editor();
        e.apply(Command::JumpTo(40));
        let cam = e.view_camera();
        let parent = parent.map(|p| node(&e, p));
        edit(
            &mut e,
            Edit::AddNode {
                parent,
                shape: Some(Shape::Cube),
            },
        );
        let cube = node(&e, "cube");
        let world = e.pose().world(cube);
        let (scale, _, at) = world.to_scale_rotation_translation();
        let want = cam.eye.lerp(cam.target, 0.5);
        assert!(at.distance(want) < 1e-3, "{parent:?}: at {at}, want {want}");
        // an eighth of the view's height: 2 * scale of 2 * d * tan(fov / 2)
        let d = want.distance(cam.eye);
        let height = 2.0 * d * (cam.fov_y_deg.to_radians() / 2.0).tan();
        for s in scale.to_array() {
            assert!(
                (2.0 * s / height - 0.125).abs() < 1e-3,
                "{parent:?}: {scale}"
            );
        }
        assert!(at.distance(Vec3::ZERO) > 0.5, "not at the origin");
    }
}

#[test]
fn file_new_starts_from_one_cube_and_asks_before_losing_work() {
    let mut e = editor();
    e.apply(Command::New);
    assert_eq!(e.doc(), &Document::new_scene());
    assert_eq!(e.path(), None);
    assert_eq!(e.name(), "untitled", "not the embedded demo any more");
    assert!(!e.has_unsaved_work());
    let scene = e.doc().timeline.scene();
    assert_eq!(scene.len(), 1);
    assert_eq!(scene.nodes()[0].mesh.unwrap().shape, Shape::Cube.into());
    assert_eq!(e.doc().timeline.frames(), &[0]);
    assert_eq!(e.doc().timeline.length(), 150);
    // with unsaved work it asks first
    let mut e = editor();
    edit(&mut e, Edit::SetFps(12.0));
    e.apply(Command::New);
    assert_eq!(e.prompts().pending, Some(Pending::New));
    assert_eq!(e.doc().timeline.fps(), 12.0);
    e.apply(Command::Answer(Answer::Cancel));
    assert_eq!(e.doc().timeline.fps(), 12.0);
    e.apply(Command::New);
    e.apply(Command::Answer(Answer::Discard));
    assert_eq!(e.doc(), &Document::new_scene());
}

/// The selection is a node's identity: it follows the node when an edit
/// moves it to another index, and goes when the node does.
#[test]
fn the_selection_follows_its_node_through_tree_edits() {
    let mut e = editor();
    let torch = node(&e, "torch");
    e.apply(Command::Select(Some(torch)));
    e.apply(Command::Hover(Some(torch)));
    let id = e.doc().timeline.scene().id(torch);
    // Deleting a node before it moves the torch to a lower index.
    let floor = node(&e, "floor");
    edit(&mut e, Edit::DeleteNode(floor));
    assert_eq!(e.selected(), Some(node(&e, "torch")));
    assert_eq!(e.hovered(), Some(node(&e, "torch")));
    assert_ne!(e.selected(), Some(torch), "its index changed");
    // Renaming and reparenting keep the identity.
    let torch_now = node(&e, "torch");
    edit(
        &mut e,
        Edit::RenameNode {
            node: torch_now,
            name: "lamp".into(),
        },
    );
    let lamp = node(&e, "lamp");
    edit(
        &mut e,
        Edit::Reparent {
            node: lamp,
            parent: None,
            keep_world: true,
        },
    );
    let lamp = node(&e, "lamp");
    assert_eq!(e.selected(), Some(lamp));
    assert_eq!(e.doc().timeline.scene().id(lamp), id);
    // Undo brings the old tree back, the selection with it.
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    assert_eq!(e.selected(), Some(torch));
    // Deleting it (its parent) deselects.
    let wrist = node(&e, "wrist");
    edit(&mut e, Edit::DeleteNode(wrist));
    assert_eq!(e.selected(), None);
    assert_eq!(e.hovered(), None);
}

/// Renaming a node renames it in the clips that are not playing too: their
/// keys hold node names, and the renamed node keeps its animation there.
#[test]
fn a_renamed_node_keeps_its_keys_in_the_other_clips() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/nested.gltf");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let spin = doc.clips.all.iter().find(|c| c.name == "spin").unwrap();
    assert_ne!(doc.active_clip(), Some("spin"));
    // A node the clip moves: keyed at the second key frame, differently
    // from the first.
    let keyed = spin.keys[1]
        .1
        .iter()
        .find(|(name, t)| spin.keys[0].1.iter().any(|(m, u)| m == name && u != t))
        .map(|(name, _)| name.clone())
        .expect("spin moves something");
    let frames: Vec<u32> = spin.keys.iter().map(|(f, _)| *f).collect();
    let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
    edit(&mut e, Edit::PlayClip("spin".into()));
    let n = node(&e, &keyed);
    let before: Vec<_> = frames
        .iter()
        .map(|&f| e.doc().timeline.sample_node(n, f, Interpolation::Linear))
        .collect();
    e.apply(Command::Undo);
    edit(
        &mut e,
        Edit::RenameNode {
            node: n,
            name: "renamed".into(),
        },
    );
    edit(&mut e, Edit::PlayClip("spin".into()));
    let n = node(&e, "renamed");
    let after: Vec<_> = frames
        .iter()
        .map(|&f| e.doc().timeline.sample_node(n, f, Interpolation::Linear))
        .collect();
    assert_eq!(after, before);
    assert!(
        before.windows(2).any(|w| w[0] != w[1]),
        "the node moves in the clip"
    );
}

/// Under a parent scaled to nothing there is no local space to place a new
/// node in: it gets the identity, not a matrix of infinities.
#[test]
fn a_node_added_under_a_flattened_parent_gets_the_identity() {
    let mut e = editor();
    let wrist = node(&e, "wrist");
    let flat = Transform {
        scale: Vec3::ZERO,
        ..e.transform(wrist)
    };
    edit(
        &mut e,
        Edit::SetTransform {
            node: wrist,
            transform: flat,
        },
    );
    edit(&mut e, Edit::KeyframeIt);
    edit(
        &mut e,
        Edit::AddNode {
            parent: Some(wrist),
            shape: Some(Shape::Cube),
        },
    );
    let cube = node(&e, "cube");
    let t = e.doc().timeline.keyframe(0).unwrap().transforms().unwrap()[cube];
    assert_eq!(t, Transform::default());
}

/// The case: a sphere added to the keyed demo and keyed at 0, 30
/// and 60 ran through the origin at the demo's own keys 22, 40 and 52. With
/// keys per node it follows its own keys, and the demo's nodes keep theirs.
#[test]
fn key_selected_keys_one_node_and_a_new_node_follows_its_own_keys() {
    let d = demo();
    let mut e = editor();
    edit(
        &mut e,
        Edit::AddNode {
            parent: None,
            shape: Some(Shape::Sphere),
        },
    );
    let s = node(&e, "sphere");
    let placed = e.transform(s);
    for (f, x) in [(0, -1.0), (30, 2.0), (60, 4.0)] {
        e.apply(Command::JumpTo(f));
        let mut t = placed;
        t.translation.x = x;
        edit(
            &mut e,
            Edit::SetTransform {
                node: s,
                transform: t,
            },
        );
        edit(&mut e, Edit::KeySelected);
        assert_eq!(
            e.history().undo_label(),
            Some(format!("Key sphere at frame {f}").as_str())
        );
        assert!(!e.has_unkeyed(), "the key took the unkeyed edit");
    }
    let tl = &e.doc().timeline;
    assert_eq!(tl.node_frames(s), &[0, 30, 60]);
    for (f, want) in [
        (22, -1.0 + 3.0 * 22.0 / 30.0),
        (40, 2.0 + 2.0 * 10.0 / 30.0),
        (52, 2.0 + 2.0 * 22.0 / 30.0),
    ] {
        assert!(d.timeline.frames().contains(&f));
        let x = tl.sample_node(s, f, Interpolation::Linear).translation.x;
        assert!((x - want).abs() < 1e-5, "frame {f}: x = {x}, not {want}");
    }
    // The demo's nodes sample exactly as the demo's.
    for (n, node) in d.timeline.scene().nodes().iter().enumerate() {
        let m = tl.scene().index_of(&node.name).unwrap();
        for f in 0..d.timeline.length() {
            assert_eq!(
                tl.sample_node(m, f, Interpolation::Cubic),
                d.timeline.sample_node(n, f, Interpolation::Cubic),
                "{} at {f}",
                node.name
            );
        }
    }
    // Nothing selected: K has nothing to key alone, and says so.
    e.apply(Command::Select(None));
    edit(&mut e, Edit::KeySelected);
    assert!(error(&e).contains("select a node"));
    // The key comes out again; frame 0 keeps it.
    e.apply(Command::Select(Some(s)));
    edit(&mut e, Edit::UnkeySelected(30));
    assert_eq!(e.doc().timeline.node_frames(s), &[0, 60]);
    assert!(
        e.doc().timeline.keyframe(30).is_none(),
        "it keyed the sphere alone"
    );
    edit(&mut e, Edit::UnkeySelected(0));
    assert!(error(&e).contains("frame 0 holds every node"));
}

// ---- the graph editor ------------------------------------------------------

/// The graph editor draws what plays: each channel at each frame is the
/// sampled value (rotation as Euler angles of the sampled rotation, running
/// on across ±180° from the keys as stored).
#[test]
fn the_graph_curves_are_the_sampled_channels() {
    use inbetween::anim::Channel;
    use inbetween::anim::rotation::euler_to_quat;
    let mut e = editor();
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    let frames: Vec<u32> = (0..=e.doc().timeline.length()).collect();
    for name in ["elbow", "torch", "turret"] {
        let n = node(&e, name);
        let curves = e.channel_curves(n, &frames);
        for (&f, v) in frames.iter().zip(&curves) {
            let s = e.doc().timeline.sample_node(n, f, Interpolation::Cubic);
            assert_eq!(&v[0..3], &s.translation.to_array(), "{name} at {f}");
            assert_eq!(&v[6..9], &s.scale.to_array(), "{name} at {f}");
            let q = euler_to_quat(Vec3::new(v[3], v[4], v[5]) * (std::f32::consts::PI / 180.0));
            assert!(
                (q - s.rotation).length().min((q + s.rotation).length()) < 1e-5,
                "{name} at {f}"
            );
        }
        // Its keys are its own keys' values.
        let keys = e.channel_keys(n);
        assert_eq!(
            keys.iter().map(|k| k.0).collect::<Vec<_>>(),
            e.doc().timeline.node_frames(n)
        );
        for (f, v) in keys {
            let t = *e.doc().timeline.keyframe(f).unwrap().transform(n).unwrap();
            assert_eq!(v, Channel::values(&t));
        }
    }
    // Across ±180°: keyed at 170° and 190°, the curve runs 170..190 without a jump.
    let elbow = node(&e, "elbow");
    e.apply(Command::Select(Some(elbow)));
    for (f, x) in [(0, 170.0), (22, 190.0)] {
        e.apply(Command::JumpTo(f));
        let mut t = e.transform(elbow);
        t.rotation_deg = Vec3::new(x, 0.0, 0.0);
        edit(
            &mut e,
            Edit::SetTransform {
                node: elbow,
                transform: t,
            },
        );
        edit(&mut e, Edit::KeySelected);
    }
    let span: Vec<u32> = (0..=22).collect();
    let x: Vec<f32> = e
        .channel_curves(elbow, &span)
        .iter()
        .map(|v| v[3])
        .collect();
    assert_eq!((x[0], x[22]), (170.0, 190.0));
    assert!(x.windows(2).all(|w| (w[1] - w[0]).abs() < 5.0), "{x:?}");
}

/// Dragging keys in the graph editor: exactly the dragged channel changes,
/// keys move in time (frame 0 keeps its time), a refused move changes
/// nothing, and a drag of many steps is one undo step.
#[test]
fn dragging_graph_keys_changes_their_values_and_times() {
    use inbetween::anim::{Channel, Property};
    use inbetween::app::editor::KeyDrag;
    let mut e = editor();
    let elbow = node(&e, "elbow");
    let before = e.doc().clone();
    let rot_x = Channel {
        property: Property::Rotation,
        axis: 0,
    };
    let ty = Channel {
        property: Property::Translation,
        axis: 1,
    };
    let key = |e: &Editor, f: u32| {
        *e.doc()
            .timeline
            .keyframe(f)
            .unwrap()
            .transform(elbow)
            .unwrap()
    };
    let k22 = key(&e, 22);
    // One gesture of three steps, each counted from where it began.
    for v in [1.0, 2.0, 3.0] {
        e.apply(Command::Edit(Edit::DragKeys(KeyDrag {
            node: elbow,
            keys: vec![(22, rot_x)],
            frames: 0,
            value: v,
        })));
    }
    e.apply(Command::EndGesture);
    assert_eq!(e.history().usage().0, 1, "one drag, one undo step");
    assert_eq!(
        e.history().undo_label(),
        Some("Change rotation x of elbow at frame 22")
    );
    let mut want = k22;
    want.rotation_deg.x += 3.0;
    assert_eq!(key(&e, 22), want);
    // Nothing else changed: the other nodes, the elbow's other keys.
    for f in before.timeline.frames() {
        for n in 0..before.timeline.scene().len() {
            if (n, *f) != (elbow, 22) {
                assert_eq!(
                    e.doc().timeline.keyframe(*f).unwrap().transform(n),
                    before.timeline.keyframe(*f).unwrap().transform(n)
                );
            }
        }
    }
    // Two keys up by 0.5 and 5 frames later; frame 0's value changes, its time stays.
    edit(
        &mut e,
        Edit::DragKeys(KeyDrag {
            node: elbow,
            keys: vec![(0, ty), (22, ty), (40, ty)],
            frames: 5,
            value: 0.5,
        }),
    );
    let tl = &e.doc().timeline;
    assert_eq!(e.history().undo_label(), Some("Move keys of elbow"));
    let tl_moved = tl.clone();
    edit(
        &mut e,
        Edit::DragKeys(KeyDrag {
            node: elbow,
            keys: vec![(27, ty), (45, ty)],
            frames: 0,
            value: 0.0,
        }),
    );
    assert_eq!(
        e.doc().timeline,
        tl_moved,
        "a drag of nothing changes nothing"
    );
    edit(
        &mut e,
        Edit::DragKeys(KeyDrag {
            node: elbow,
            keys: vec![(27, ty), (45, ty)],
            frames: 0,
            value: 0.1,
        }),
    );
    assert_eq!(e.history().undo_label(), Some("Change 2 keys of elbow"));
    e.apply(Command::Undo);
    let tl = &e.doc().timeline;
    assert_eq!(&tl.node_frames(elbow)[..4], &[0, 27, 45, 52]);
    assert_eq!(tl.keyframe(22).map(|k| k.holds(elbow)), Some(false));
    assert_eq!(key(&e, 27).translation.y, k22.translation.y + 0.5);
    assert_eq!(
        key(&e, 0).translation.y,
        before.timeline.rest()[elbow].translation.y + 0.5
    );
    // Onto the elbow's own key at 52: refused, nothing changes.
    let now = e.doc().clone();
    edit(
        &mut e,
        Edit::DragKeys(KeyDrag {
            node: elbow,
            keys: vec![(45, ty)],
            frames: 7,
            value: 0.0,
        }),
    );
    assert!(error(&e).contains("already has a key at frame 52"));
    assert_eq!(e.doc(), &now);
    while e.history().undo_label().is_some() {
        e.apply(Command::Undo);
    }
    assert_eq!(e.doc(), &before);
}

/// A key's shape from the inspector or the graph editor's presets: one undo
/// step for a drag of its fields, and what the curve does follows it.
#[test]
fn key_shapes_are_edited_as_one_step_and_shape_the_curve() {
    use inbetween::anim::KeyShape;
    let mut e = editor();
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    let elbow = node(&e, "elbow");
    e.apply(Command::JumpTo(22));
    assert_eq!(e.key_shape(elbow), Some(KeyShape::DEFAULT));
    e.apply(Command::JumpTo(41));
    assert_eq!(e.key_shape(elbow), None, "not on its key");
    let before = e.doc().clone();
    let at = |e: &Editor, f: u32| e.doc().timeline.sample_node(elbow, f, Interpolation::Cubic);
    for t in [0.2, 0.6, 1.0] {
        e.apply(Command::Edit(Edit::SetKeyShape {
            node: elbow,
            frames: vec![22],
            shape: KeyShape {
                tension: t,
                ..KeyShape::DEFAULT
            },
        }));
    }
    e.apply(Command::EndGesture);
    assert_eq!(e.history().usage().0, 1);
    assert_eq!(
        e.history().undo_label(),
        Some("Shape the key of elbow at frame 22")
    );
    // Tension 1 with smooth rotations: the elbow arrives at the key and
    // leaves it at rest (a frame's turn there is a fraction of before).
    edit(
        &mut e,
        Edit::SetRotationCurve(inbetween::anim::RotationCurve::Squad),
    );
    let mut smooth = before.clone();
    smooth
        .timeline
        .set_rotation_curve(inbetween::anim::RotationCurve::Squad);
    let turn =
        |a: glam::Quat, b: glam::Quat| 4.0 * ((a - b).length().min((a + b).length()) / 2.0).asin();
    let near = |tl: &inbetween::anim::Timeline, f: u32| {
        let q = |f| tl.sample_node(elbow, f, Interpolation::Cubic).rotation;
        turn(q(f), q(22))
    };
    // At rest, the turn grows with the square of the distance from the key
    // (a frame away: a quarter of two frames away); in motion, linearly.
    for (a, b) in [(21, 20), (23, 24)] {
        let shaped = near(&e.doc().timeline, a) / near(&e.doc().timeline, b);
        let was = near(&smooth.timeline, a) / near(&smooth.timeline, b);
        assert!(
            shaped < 0.3 && was > 0.4,
            "frames {a}, {b}: {shaped} vs {was}"
        );
    }
    e.apply(Command::Undo);
    // Hold from the graph editor's menu, on two keys at once: one step.
    edit(
        &mut e,
        Edit::SetKeyShape {
            node: elbow,
            frames: vec![52, 78],
            shape: KeyShape {
                hold: true,
                ..KeyShape::DEFAULT
            },
        },
    );
    assert_eq!(e.history().undo_label(), Some("Shape 2 keys of elbow"));
    assert_eq!(at(&e, 60), at(&e, 52), "held");
    edit(
        &mut e,
        Edit::SetKeyShape {
            node: elbow,
            frames: vec![41],
            shape: KeyShape::DEFAULT,
        },
    );
    assert!(error(&e).contains("no key at frame 41"));
    e.apply(Command::Undo);
    e.apply(Command::Undo);
    assert_eq!(e.doc(), &before);
    let _ = at;
}

// ---- posing by IK --------------------------------------------------------

/// Dragging the torch by IK: the end reaches a reachable target within
/// 1e-3, the chain's links keep their lengths, only the chain's joints
/// change, and one undo step puts the pose back.
#[test]
fn posing_by_ik_reaches_the_target_and_keeps_the_lengths() {
    let mut e = editor();
    e.apply(Command::JumpTo(30));
    let torch = node(&e, "torch");
    let chain = e.ik_chain(torch);
    // The demo never branches in three (its meshes hang on the joints):
    // the chain runs up to the scene root.
    let names: Vec<&str> = chain.iter().map(|&n| e.node_name(n)).collect();
    assert_eq!(names, ["robot", "turntable", "shoulder", "elbow", "wrist"]);
    let world = |e: &Editor, n: usize| e.pose().world(n).w_axis.truncate();
    let links = |e: &Editor| -> Vec<f32> {
        let mut pts: Vec<Vec3> = chain.iter().map(|&j| world(e, j)).collect();
        pts.push(world(e, torch));
        pts.windows(2).map(|w| w[0].distance(w[1])).collect()
    };
    let before = (links(&e), e.pose().clone());
    let start = world(&e, torch);
    // A drag of several steps toward a point nearer the chain's root.
    let root = world(&e, chain[0]);
    let target = start + (root - start) * 0.3 + Vec3::new(0.0, 0.2, 0.1);
    for i in 1..=5 {
        let t = start + (target - start) * (i as f32 / 5.0);
        e.apply(Command::Edit(Edit::PoseIk {
            node: torch,
            target: t,
        }));
    }
    e.apply(Command::EndGesture);
    assert!(
        world(&e, torch).distance(target) < 1e-3,
        "{} vs {target}",
        world(&e, torch)
    );
    for (a, b) in links(&e).iter().zip(&before.0) {
        assert!((a - b).abs() < 1e-4, "a link changed length: {a} vs {b}");
    }
    assert_eq!(e.history().usage().0, 1, "one drag, one undo step");
    assert_eq!(e.history().undo_label(), Some("Pose torch by IK"));
    // Only the chain's joints have unkeyed edits.
    for n in 0..e.doc().timeline.scene().len() {
        if e.is_unkeyed(n) {
            assert!(chain.contains(&n), "{} changed", e.node_name(n));
        }
    }
    e.apply(Command::Undo);
    for n in 0..e.doc().timeline.scene().len() {
        assert_eq!(
            e.pose().world(n),
            before.1.world(n),
            "undone: {}",
            e.node_name(n)
        );
    }
    // Out of reach: the chain points at it.
    let far = root + (start - root).normalize() * 100.0 + Vec3::new(0.0, 50.0, 0.0);
    edit(
        &mut e,
        Edit::PoseIk {
            node: torch,
            target: far,
        },
    );
    let dir = (world(&e, torch) - root).normalize();
    assert!(dir.dot((far - root).normalize()) > 0.999, "{dir}");
}

/// An IK root stops the chain; with auto-key the posed joints are keyed,
/// the others not; a root node cannot be posed by IK.
#[test]
fn ik_roots_stop_the_chain_and_auto_key_keys_the_joints() {
    let mut e = editor();
    let torch = node(&e, "torch");
    let elbow = node(&e, "elbow");
    e.apply(Command::SetIkRoot(elbow, true));
    assert!(e.is_ik_root(elbow));
    let chain = e.ik_chain(torch);
    assert_eq!(chain[0], elbow, "{chain:?}");
    e.apply(Command::SetAutoKey(true));
    e.apply(Command::JumpTo(70));
    let target = e.pose().world(torch).w_axis.truncate() + Vec3::new(0.05, -0.1, 0.0);
    edit(
        &mut e,
        Edit::PoseIk {
            node: torch,
            target,
        },
    );
    let key = e.doc().timeline.keyframe(70).expect("keyed at once");
    for n in 0..e.doc().timeline.scene().len() {
        assert_eq!(key.holds(n), chain.contains(&n), "{}", e.node_name(n));
    }
    e.apply(Command::SetIkRoot(elbow, false));
    assert!(!e.is_ik_root(elbow));
    assert!(
        !e.is_ik_root(e.doc().timeline.scene().len()),
        "no such node"
    );
    assert!(e.ik_chain(torch).len() > chain.len());
    let roots: Vec<usize> = e.doc().timeline.scene().children(None).collect();
    edit(
        &mut e,
        Edit::PoseIk {
            node: roots[0],
            target: Vec3::ONE,
        },
    );
    assert!(error(&e).contains("has no parent"));
}

/// With auto-key, an IK drag keys the chain's joints and any other unkeyed
/// edit waiting at that frame (nothing is dropped).
#[test]
fn an_ik_drag_with_auto_key_keeps_the_other_unkeyed_edits() {
    let mut e = editor();
    let torch = node(&e, "torch");
    let base = node(&e, "base");
    e.apply(Command::JumpTo(70));
    let mut moved = e.transform(base);
    moved.translation.x += 0.25;
    edit(
        &mut e,
        Edit::SetTransform {
            node: base,
            transform: moved,
        },
    );
    assert!(e.is_unkeyed(base));
    e.apply(Command::SetAutoKey(true));
    let target = e.pose().world(torch).w_axis.truncate() + Vec3::new(0.05, -0.1, 0.0);
    edit(
        &mut e,
        Edit::PoseIk {
            node: torch,
            target,
        },
    );
    let key = e.doc().timeline.keyframe(70).expect("keyed");
    assert_eq!(
        key.transform(base),
        Some(&moved),
        "the other edit was keyed too"
    );
    for &j in &e.ik_chain(torch) {
        assert!(key.holds(j), "{}", e.node_name(j));
    }
}

/// Graph curves sampled from the middle of the animation run on from the
/// node's key before them, as the ones from frame 0 do.
#[test]
fn graph_curves_from_mid_animation_run_on_from_the_key_before() {
    let mut e = editor();
    let elbow = node(&e, "elbow");
    e.apply(Command::Select(Some(elbow)));
    // From -10 (frame 0 and the last key) the way to 183 is shorter
    // backwards (-177): only the key before the first sampled frame (170
    // at 22) says which way.
    let last = *e.doc().timeline.node_frames(elbow).last().unwrap();
    edit(&mut e, Edit::SetLength(last + 10));
    for (f, x) in [(0, -10.0), (22, 170.0), (40, 200.0), (last, -10.0)] {
        e.apply(Command::JumpTo(f));
        let mut t = e.transform(elbow);
        t.rotation_deg = Vec3::new(x, 0.0, 0.0);
        edit(
            &mut e,
            Edit::SetTransform {
                node: elbow,
                transform: t,
            },
        );
        edit(&mut e, Edit::KeySelected);
    }
    let all: Vec<u32> = (0..=40).collect();
    let whole = e.channel_curves(elbow, &all);
    let tail: Vec<u32> = (30..=40).collect();
    let part = e.channel_curves(elbow, &tail);
    for (f, v) in tail.iter().zip(&part) {
        assert!(
            (v[3] - whole[*f as usize][3]).abs() < 1e-3,
            "frame {f}: {} vs {}",
            v[3],
            whole[*f as usize][3]
        );
    }
    assert!(
        part[8][3] > 180.0,
        "past 180 without a jump: {}",
        part[8][3]
    );
}

/// A shader edited while the window runs gets a parameter: the editor's own
/// tables take it (the built-in ones do not), every mesh of that shader in
/// the history gets its default, the panel can set it, and Save and Open
/// keep it. A program with only the built-in tables refuses the file,
/// naming the parameter.
#[test]
fn a_parameter_added_live_is_edited_saved_and_opened_with_the_editors_tables() {
    use inbetween::common::shader_source::{Decl, DeclKind};
    let mut e = editor();
    let arm = node(&e, "upper_arm");
    let material =
        |e: &Editor, n: usize| e.doc().timeline.scene().nodes()[n].mesh.unwrap().material;
    assert_eq!(material(&e, arm).shader, Shader::Lambert);
    let mut decls = e.shaders().declarations(Shader::Lambert);
    let used: usize = decls.iter().map(|d| d.offset + d.len()).max().unwrap();
    decls.push(Decl {
        name: "glow".into(),
        kind: DeclKind::Scalar { min: 0.0, max: 2.0 },
        offset: used,
        default: [0.25, 0.0, 0.0],
        help: "added while running".into(),
    });
    e.apply(Command::ShaderReloaded {
        shader: Shader::Lambert,
        decls,
        took: std::time::Duration::from_millis(3),
    });
    assert!(
        Shader::Lambert.param("glow").is_none(),
        "built-in tables unchanged"
    );
    let m = material(&e, arm);
    assert_eq!(
        m.get_in(e.shaders(), "glow"),
        Some(&[0.25][..]),
        "the default, migrated"
    );
    edit(
        &mut e,
        Edit::SetParam {
            node: arm,
            name: "glow".into(),
            value: vec![1.5],
        },
    );
    let m = material(&e, arm);
    assert_eq!(m.get_in(e.shaders(), "glow"), Some(&[1.5][..]));
    // Undo goes back to the migrated default, not to a state without it.
    e.apply(Command::Undo);
    let m = material(&e, arm);
    assert_eq!(m.get_in(e.shaders(), "glow"), Some(&[0.25][..]));
    e.apply(Command::Redo);

    let path = scratch("live-param").join("live-param.json");
    e.save_to(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"glow\": 1.5"), "{text}");
    let err = keyframe::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("live-param.json") && err.contains("no parameter `glow`"),
        "{err}"
    );

    e.apply(Command::Open(path.clone()));
    let arm = node(&e, "upper_arm");
    let m = material(&e, arm);
    assert_eq!(
        m.get_in(e.shaders(), "glow"),
        Some(&[1.5][..]),
        "opened with it"
    );
}

#[test]
fn shape_key_sliders_key_the_weights_at_the_frame_in_one_step() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/morph.glb");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
    let sheet = node(&e, "sheet");
    // Keys at every 12th frame only: frame 18 lies between two.
    e.apply(Command::Select(Some(sheet)));
    let frames: Vec<u32> = e.doc().timeline.node_frames(sheet).to_vec();
    for f in frames.into_iter().filter(|f| f % 12 != 0) {
        e.apply(Command::JumpTo(f));
        edit(&mut e, Edit::UnkeySelected(f));
    }
    assert!(
        e.doc()
            .timeline
            .node_frames(sheet)
            .iter()
            .all(|f| f % 12 == 0)
    );
    e.apply(Command::SetInterpolation(Interpolation::Cubic));
    e.apply(Command::JumpTo(18));
    let before = e.doc().clone();
    let shown = e.morph_weights(sheet);
    assert_eq!(shown.len(), 2);
    let played = e
        .doc()
        .timeline
        .node_weights(sheet, 18, Interpolation::Cubic);
    assert_eq!(shown.iter().map(|s| s.1).collect::<Vec<_>>(), played);
    // A slider dragged: three changes, one step.
    for w in [0.2, 0.5, 0.8] {
        e.apply(Command::Edit(Edit::SetWeights {
            node: sheet,
            weights: vec![w, played[1]],
        }));
    }
    e.apply(Command::EndGesture);
    let tl = &e.doc().timeline;
    let key = tl.keyframe(18).expect("keyed at 18");
    assert!(key.holds(sheet));
    assert_eq!(key.weights(sheet), &[0.8, played[1]]);
    assert_eq!(e.morph_weights(sheet)[0].1, 0.8);
    // The pose did not move: keyed where it was played.
    assert_eq!(
        tl.sample_node(sheet, 18, Interpolation::Cubic),
        before.timeline.sample_node(sheet, 18, Interpolation::Cubic)
    );
    e.apply(Command::Undo);
    assert_eq!(e.doc(), &before, "one undo step puts it back");
    // Keying the pose in cubic mode keeps the weights as cubic plays them.
    e.apply(Command::JumpTo(30));
    let cubic = e
        .doc()
        .timeline
        .node_weights(sheet, 30, Interpolation::Cubic);
    edit(&mut e, Edit::KeySelected);
    assert_eq!(
        e.doc().timeline.keyframe(30).unwrap().weights(sheet),
        &cubic[..]
    );
    edit(&mut e, Edit::KeyframeIt);
    assert_eq!(
        e.doc().timeline.keyframe(30).unwrap().weights(sheet),
        &cubic[..]
    );
    // A node without targets: nothing to show, and a refusal that says why.
    let mut plain = editor();
    assert!(plain.morph_weights(0).is_empty());
    plain.apply(Command::Edit(Edit::SetWeights {
        node: 0,
        weights: vec![1.0],
    }));
    assert!(error(&plain).contains("morph targets"), "{}", error(&plain));
}

/// The strip track's edits: each one undo step named for what it did,
/// baking the track into the clip Strips and playing it; a drag of a fade
/// (edits with no gesture's end between) one step; refusals say why and
/// change nothing.
#[test]
fn strips_are_added_moved_faded_and_deleted_as_undo_steps() {
    use inbetween::app::editor::StripEdit;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/strips/walker.glb");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
    let strips =
        |e: &Editor| -> Vec<String> { e.doc().strips.iter().map(ToString::to_string).collect() };
    let add = |clip: &str, start| {
        Edit::Strips(StripEdit::Add {
            clip: clip.into(),
            start,
        })
    };
    edit(&mut e, add("Walk", 0));
    assert_eq!(e.history().undo_label(), Some("Add strip Walk at frame 0"));
    assert_eq!(e.doc().active_clip(), Some("Strips"));
    assert_eq!(e.doc().timeline.length(), 25);
    edit(&mut e, add("Wave", 25));
    edit(
        &mut e,
        Edit::Strips(StripEdit::Move {
            index: 1,
            start: 30,
        }),
    );
    assert_eq!(
        e.history().undo_label(),
        Some("Move strip Wave to frame 30")
    );
    assert_eq!(strips(&e), ["Walk@0", "Wave@30"]);
    assert_eq!(e.doc().timeline.length(), 30 + 37);
    // A drag of the fade field: three values, one step.
    for fade in [2, 6, 12] {
        e.apply(Command::Edit(Edit::Strips(StripEdit::Fade {
            index: 1,
            fade,
        })));
    }
    e.apply(Command::EndGesture);
    assert_eq!(strips(&e), ["Walk@0", "Wave@30+12"]);
    assert_eq!(
        e.history().undo_label(),
        Some("Fade strip Wave in over 12 frames")
    );
    // What plays is the bake: at frame 36 the blend, half way.
    let seq = inbetween::anim::strips::Sequence::new(
        &doc.timeline,
        &doc.clips,
        inbetween::anim::strips::parse_strips("Walk@0,Wave@30+12").unwrap(),
    )
    .unwrap();
    let want = seq.sample(36, Interpolation::Linear);
    let got = e.doc().timeline.sample(36, Interpolation::Linear);
    for (w, g) in want.iter().zip(&got) {
        assert!(w.translation.distance(g.translation) < 1e-6);
    }
    e.apply(Command::Undo);
    assert_eq!(strips(&e), ["Walk@0", "Wave@30"], "the fade's drag at once");
    e.apply(Command::Redo);
    // Refused, with the reason, nothing changed.
    let before = e.doc().clone();
    edit(&mut e, add("Walk", 30));
    assert_eq!(error(&e), "two strips start at frame 30: one strip a frame");
    edit(&mut e, Edit::Strips(StripEdit::Fade { index: 0, fade: 4 }));
    assert_eq!(
        error(&e),
        "the first strip (`Walk`) has nothing to fade in from: its fade must be 0"
    );
    edit(&mut e, Edit::Strips(StripEdit::Move { index: 5, start: 3 }));
    assert_eq!(error(&e), "no strip 5: the track has 2");
    edit(&mut e, Edit::DeleteClip("Wave".into()));
    assert_eq!(
        error(&e),
        "clip `Wave` plays in the strip track (from frame 30): delete its strips first"
    );
    assert_eq!(e.doc(), &before);
    // Deleting the first strip: the next cuts in.
    edit(&mut e, Edit::Strips(StripEdit::Delete(0)));
    assert_eq!(e.history().undo_label(), Some("Delete strip Walk"));
    assert_eq!(strips(&e), ["Wave@30"]);
    edit(&mut e, Edit::Strips(StripEdit::Delete(0)));
    assert!(strips(&e).is_empty());
    assert_eq!(
        e.doc().active_clip(),
        Some("Strips"),
        "the bake stays a clip"
    );
}
