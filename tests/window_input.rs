//! The window driven by real input through the X server (xdotool under
//! xvfb-run): in a test binary of its own, one test at a time (ONE_WINDOW),
//! so that no other window takes the pointer or the keyboard focus.

mod support;
use support::xdotool;

use std::path::{Path, PathBuf};
use std::process::Command;

/// Held by each test for its window's life.
static ONE_WINDOW: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A fixed pause: only where nothing the window reports tells that it is
/// done (each use says why); elsewhere the tests wait on the report.
fn pause(ms: u64) {
    std::thread::sleep(std::time::Duration::from_millis(ms));
}

/// Real input through the X server: a click on a link of the arm selects its
/// joint, Alt+click the link itself, dragging its translate arrow moves it, Ctrl+Z puts it back, Ctrl+Q quits; the
/// validation layer reports nothing throughout.
#[test]
fn clicking_dragging_and_undoing_with_real_input() {
    use glam::Vec2;
    use inbetween::anim::{Interpolation, Pose};
    use inbetween::app::editor::{Space, Tool};
    use inbetween::app::gizmo::{Gizmo, Handle, Outline};
    use inbetween::view::pick::pick;

    let mut w = start("input", &["--size", "1000x640"]);
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(&w.report).unwrap()).unwrap()
    };
    let view = screen_view(&w.first);
    // The upper arm: where its centre shows, and that it is what a click there hits.
    let doc = inbetween::anim::Document::demo();
    let tl = &doc.timeline;
    let node = tl.scene().index_of("upper_arm").unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    let center = view.project(pose.world(node).w_axis.truncate()).unwrap();
    assert_eq!(pick(&pose, &view.ray(center)).map(|h| h.node), Some(node));
    let at = |p: Vec2| [format!("{}", p.x.round()), format!("{}", p.y.round())];
    let [x, y] = at(center);
    // A click on a rig's link selects the joint that turns it; Alt+click the link.
    xdotool(&["mousemove", "--window", &w.window, &x, &y, "click", "1"]);
    wait_for(&w.report, |r| r["selected"] == "shoulder");
    xdotool(&["keydown", "alt", "click", "1", "keyup", "alt"]);
    wait_for(&w.report, |r| r["selected"] == "upper_arm");

    // Its translate arrow along local x, grabbed 70% of the way out.
    let start = tl.keyframe(0).unwrap().transforms().unwrap()[node];
    let parent = pose.world(tl.scene().nodes()[node].parent.unwrap());
    let gizmo = Gizmo::new(Tool::Translate, Space::Local, parent, &start, &view);
    let (from, to) = gizmo
        .shapes(&view)
        .into_iter()
        .find_map(|s| match (s.handle, s.outline) {
            (Handle::Axis(0), Outline::Arrow { from, to, .. }) => Some((from, to)),
            _ => None,
        })
        .expect("an x arrow");
    let grab = from + (to - from) * 0.7;
    assert_eq!(gizmo.hit(&view, grab), Some(Handle::Axis(0)));
    let dir = (to - from).normalize();
    let [x, y] = at(grab);
    xdotool(&["mousemove", "--window", &w.window, &x, &y, "mousedown", "1"]);
    // A press alone changes nothing the report shows: a pause, so that the
    // window sees it before the first move.
    pause(200);
    // Each step (10 points, past egui's click distance) moves the node:
    // the report shows it before the next, so the drag spans many frames.
    let translation = |r: &serde_json::Value| -> Vec<f32> {
        serde_json::from_value(r["transform"]["translation"].clone()).unwrap()
    };
    let mut was = start.translation.to_array().to_vec();
    for step in 1..=8 {
        let [x, y] = at(grab + dir * (10.0 * step as f32));
        xdotool(&["mousemove", "--window", &w.window, &x, &y]);
        let r = wait_for(&w.report, |r| translation(r) != was);
        assert_eq!(r["undo"], "Move upper_arm", "step {step}: {r}");
        was = translation(&r);
    }
    xdotool(&["mouseup", "1"]);
    xdotool(&["key", "--clearmodifiers", "ctrl+z"]);
    let back = start.translation.to_array().to_vec();
    wait_for(&w.report, |r| {
        r["redo"] == "Move upper_arm" && translation(r) == back
    });
    quit_cleanly(&mut w.child);
    let r = read();
    assert_eq!(r["selected"], "upper_arm", "{r}");
    assert_eq!(
        r["redo"], "Move upper_arm",
        "the drag moved it, undo took it back: {r}"
    );
    let t: Vec<f32> = serde_json::from_value(r["transform"]["translation"].clone()).unwrap();
    assert_eq!(t, start.translation.to_array(), "{r}");
    assert_eq!(r["dirty"], false);
}

/// A character opened straight from Blender's .glb: a click on the upper
/// part of its skinned tube selects the joint that moves it there, a click
/// on a joint's dot (View > Bones) selects that joint; no validation
/// messages.
#[test]
fn clicking_a_skinned_character_selects_its_joints() {
    use glam::{Vec2, Vec3};
    use inbetween::anim::{Interpolation, Pose};
    use inbetween::view::pick::pick;

    let rig = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb");
    let mut w = start("skin", &["--size", "1000x640", rig.to_str().unwrap()]);
    let view = screen_view(&w.first);
    let doc = inbetween::formats::open::open(&rig).unwrap().document;
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    let click = |p: Vec2| {
        let (x, y) = (format!("{}", p.x.round()), format!("{}", p.y.round()));
        xdotool(&["mousemove", "--window", &w.window, &x, &y, "click", "1"]);
    };
    // The tube at 2.6 units up, between joints: `upper` moves it there.
    let on_tube = view.project(Vec3::new(0.0, 2.6, 0.0)).unwrap();
    let upper = tl.scene().index_of("upper").unwrap();
    assert_eq!(pick(&pose, &view.ray(on_tube)).map(|h| h.node), Some(upper));
    click(on_tube);
    wait_for(&w.report, |r| r["selected"] == "upper");
    // The `middle` joint's dot.
    let middle = tl.scene().index_of("middle").unwrap();
    click(view.project(pose.world(middle).w_axis.truncate()).unwrap());
    wait_for(&w.report, |r| r["selected"] == "middle");
    quit_cleanly(&mut w.child);
}

/// The viewport as the report says it is: where on screen, and its camera.
fn screen_view(r: &serde_json::Value) -> inbetween::app::gizmo::ScreenView {
    use glam::{Vec2, Vec3};
    let f = |v: &serde_json::Value| v.as_f64().unwrap() as f32;
    let vp: Vec<f32> = r["viewport"].as_array().unwrap().iter().map(f).collect();
    let v3 = |v: &serde_json::Value| Vec3::new(f(&v[0]), f(&v[1]), f(&v[2]));
    inbetween::app::gizmo::ScreenView {
        camera: inbetween::view::stage::Camera {
            eye: v3(&r["camera"]["eye"]),
            target: v3(&r["camera"]["target"]),
            fov_y_deg: f(&r["camera"]["fov_deg"]),
        },
        min: Vec2::new(vp[0], vp[1]),
        size: Vec2::new(vp[2], vp[3]),
    }
}

/// Ctrl+Q, then: the window quits within 30 s, successfully, and the
/// validation layer said nothing.
fn quit_cleanly(child: &mut std::process::Child) {
    xdotool(&["key", "--clearmodifiers", "ctrl+q"]);
    let mut waited = 0;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        waited += 1;
        if waited > 300 {
            let _ = child.kill();
            panic!("the window did not quit on Ctrl+Q");
        }
        pause(100);
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
}

/// A window under test: `inbetween play --validate ARGS --report R` run in a
/// scratch folder of its own, drawn ten frames, its X window focused; holds
/// ONE_WINDOW for its life.
struct Started {
    child: std::process::Child,
    report: PathBuf,
    dir: PathBuf,
    window: String,
    /// The report once the layout settled.
    first: serde_json::Value,
    _one: std::sync::MutexGuard<'static, ()>,
}

/// A test that fails leaves no window behind to take the next one's input.
impl Drop for Started {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn start(name: &str, args: &[&str]) -> Started {
    assert!(std::env::var_os("DISPLAY").is_some(), "run under xvfb-run");
    let one = ONE_WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    let dir = support::scratch("window_input", name);
    let report = dir.join("report.json");
    let _ = std::fs::remove_file(&report);
    let child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["play", "--validate"])
        .args(args)
        .arg("--report")
        .arg(&report)
        .current_dir(&dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The layout settles over the first frames; the report says how many.
    let first = wait_for(&report, |r| r["presented"].as_u64() >= Some(10));
    let window = xdotool(&["search", "--sync", "--name", "^inbetween$"]);
    let window = window.lines().next().unwrap().to_string();
    xdotool(&["windowfocus", "--sync", &window]);
    Started {
        child,
        report,
        dir,
        window,
        first,
        _one: one,
    }
}

/// Waits for the window's report to satisfy `ok` (up to 30 s).
fn wait_for(report: &Path, ok: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
    let mut last = serde_json::Value::Null;
    for _ in 0..300 {
        if let Ok(text) = std::fs::read_to_string(report)
            && let Ok(v) = serde_json::from_str::<serde_json::Value>(&text)
        {
            if ok(&v) {
                return v;
            }
            last = v;
        }
        pause(100);
    }
    panic!("the window never got there: {last}");
}

/// Saving a shader while the window runs: a broken one shows its error and
/// the window goes on drawing; the fixed one is swapped in; no validation
/// messages throughout.
#[test]
fn shaders_edited_while_running_are_swapped_in() {
    assert!(std::env::var_os("DISPLAY").is_some(), "run under xvfb-run");
    let _one = ONE_WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    let dir = support::scratch("window_input", "watch");
    let glsl = dir.join("glsl");
    std::fs::create_dir_all(&glsl).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), glsl.join(e.file_name())).unwrap();
    }
    let report = dir.join("report.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["play", "--validate", "--size", "640x400", "--watch-shaders"])
        .arg(&glsl)
        .arg("--report")
        .arg(&report)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&report, |r| r["presented"].as_u64() >= Some(10));
    let fire = glsl.join("fire.frag");
    let original = std::fs::read_to_string(&fire).unwrap();
    // The watcher tells a save by a new modification time, and those have
    // a resolution (a second or two on some file systems): each save here
    // is stamped 10 s past the one before, instead of waiting for the
    // clock to move on.
    let copied = std::fs::metadata(&fire).unwrap().modified().unwrap();
    let save = |text: String, n: u64| {
        std::fs::write(&fire, text).unwrap();
        let f = std::fs::File::options().write(true).open(&fire).unwrap();
        f.set_modified(copied + std::time::Duration::from_secs(10 * n))
            .unwrap();
    };
    save(original.replace("emit(", "emit(no_such_thing + "), 1);
    let r = wait_for(&report, |r| r["shader_error"].is_string());
    let error = r["shader_error"].as_str().unwrap();
    assert!(error.contains("fire.frag:"), "{error}");
    save(original.replace("emit(", "emit(vec3(0.2, 0.0, 0.0) + "), 2);
    let r = wait_for(&report, |r| r["shader_error"].is_null());
    assert!(
        r["message"]
            .as_str()
            .unwrap_or("")
            .contains("reloaded fire.frag"),
        "{r}"
    );
    let window = xdotool(&["search", "--sync", "--name", "^inbetween$"]);
    let window = window.lines().next().unwrap().to_string();
    xdotool(&["windowfocus", "--sync", &window]);
    xdotool(&["key", "--clearmodifiers", "ctrl+q"]);
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
    assert!(err.contains("reloaded fire.frag in"), "{err}");
}

/// Esc with a menu open closes the menu and nothing else (the selection
/// stays); with no menu open it deselects. The report says when the menu
/// is open: the first report with it closed is of the frame that took the
/// Esc, so the selection there is what that Esc left.
#[test]
fn escape_closes_an_open_menu_before_it_deselects() {
    let mut w = start("escape", &["--size", "1000x640", "--select", "elbow"]);
    assert_eq!(w.first["menu_open"], false, "{}", w.first);
    // The File menu, top left of the menu bar.
    xdotool(&["mousemove", "--window", &w.window, "20", "11", "click", "1"]);
    let r = wait_for(&w.report, |r| r["menu_open"] == true);
    assert_eq!(r["selected"], "elbow", "{r}");
    xdotool(&["key", "Escape"]);
    let r = wait_for(&w.report, |r| r["menu_open"] == false);
    assert_eq!(r["selected"], "elbow", "Esc closed the menu only: {r}");
    // The menu is closed: the next Esc is the view's, and deselects.
    xdotool(&["key", "Escape"]);
    let r = wait_for(&w.report, |r| r["selected"].is_null());
    assert_eq!(r["menu_open"], false, "{r}");
    quit_cleanly(&mut w.child);
}

/// Ctrl+Q with unsaved changes and no file yet, then Save: the question
/// gives way to the Save As dialog, which takes the click and the typed
/// name, and the window quits after saving there. (Positions are those of
/// the question and the dialog at 1000x640, both centred by egui.)
#[test]
fn quitting_unsaved_and_saving_writes_the_typed_name() {
    let mut w = start("save_on_quit", &["--size", "1000x640"]);
    // A keyframe at frame 1: unsaved changes in the embedded demo.
    xdotool(&["key", "Right"]);
    wait_for(&w.report, |r| r["frame"] == 1);
    xdotool(&["key", "k"]);
    wait_for(&w.report, |r| r["dirty"] == true);
    xdotool(&["key", "--clearmodifiers", "ctrl+q"]);
    // The question is not in the report: a pause for it to be drawn (a
    // click lands on what the frame before laid out).
    pause(800);
    // The question's Save button, then the dialog's file name field.
    xdotool(&[
        "mousemove",
        "--window",
        &w.window,
        "418",
        "341",
        "click",
        "1",
    ]);
    // Save without a file asks where; the Save As dialog itself is not in
    // the report: a pause for egui to lay it out before it takes a click.
    wait_for(&w.report, |r| r["message"] == "choose where to save it");
    pause(500);
    xdotool(&[
        "mousemove",
        "--window",
        &w.window,
        "364",
        "393",
        "click",
        "1",
    ]);
    // The field's focus and the typed name are not in the report either.
    pause(500);
    xdotool(&["key", "--clearmodifiers", "ctrl+a"]);
    xdotool(&["type", "typed"]);
    pause(300);
    xdotool(&["key", "Return"]);
    let mut waited = 0;
    while w.child.try_wait().unwrap().is_none() {
        waited += 1;
        if waited > 300 {
            let _ = w.child.kill();
            panic!("the window did not quit after saving");
        }
        pause(100);
    }
    let saved = w.dir.join("typed.json");
    let doc = inbetween::formats::keyframe::load(&saved).unwrap_or_else(|e| panic!("{e}"));
    assert!(doc.timeline.keyframe(1).is_some(), "the change was saved");
    assert!(
        !w.dir.join("Untitled.json").exists(),
        "not under the default name"
    );
}

/// At small window sizes the timeline's controls wrap instead of running
/// past the window's edge (which widened the keyframe strip too, cutting it
/// off after frame ~130 at 1024x600).
#[test]
fn the_timeline_fits_small_windows() {
    for size in ["1024x600", "800x600"] {
        let mut w = start(&format!("fits_{size}"), &["--size", size]);
        let right = w.first["timeline"][2].as_f64().unwrap();
        let width = w.first["window_points"][0].as_f64().unwrap();
        assert!(
            right <= width,
            "{size}: the timeline reaches {right} of {width}: {}",
            w.first
        );
        quit_cleanly(&mut w.child);
    }
}

/// The graph editor with real input: the elbow's rotation x key at frame
/// 22, dragged straight up 40 points, changes that value by 40 points of
/// the plot's scale and nothing else; one undo step puts it back.
#[test]
fn dragging_a_key_in_the_graph_editor_changes_that_value() {
    let mut w = start(
        "graph",
        &["--size", "1280x720", "--select", "elbow", "--graph"],
    );
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(&w.report).unwrap()).unwrap()
    };
    let doc = inbetween::anim::Document::demo();
    let tl = &doc.timeline;
    let elbow = tl.scene().index_of("elbow").unwrap();
    let key = *tl.keyframe(22).unwrap().transform(elbow).unwrap();
    // To frame 22, where the report shows the key's values.
    xdotool(&["key", "--repeat", "22", "--delay", "30", "Right"]);
    let r = wait_for(&w.report, |r| r["frame"] == 22);
    let rotation = |r: &serde_json::Value| -> Vec<f32> {
        serde_json::from_value(r["transform"]["rotation_deg"].clone()).unwrap()
    };
    assert_eq!(rotation(&r), key.rotation_deg.to_array(), "{r}");
    let g = &r["graph"];
    let f = |k: &str| g[k].as_f64().unwrap() as f32;
    let plot: Vec<f32> = serde_json::from_value(g["plot"].clone()).unwrap();
    let x = plot[0] + (22.0 - f("start")) / f("frames_per_point");
    let y = plot[1] + (f("top") - key.rotation_deg.x) / f("values_per_point");
    let (x, y) = (x.round(), y.round());
    xdotool(&[
        "mousemove",
        "--window",
        &w.window,
        &format!("{x}"),
        &format!("{y}"),
        "mousedown",
        "1",
    ]);
    // A press alone changes nothing the report shows: a pause, so that the
    // window sees it before the first move.
    pause(200);
    // The report follows the drag step by step: from the second step on
    // (the first, 5 points, is within egui's click distance and starts no
    // drag) each shows its value before the next is made.
    let near = |got: f32, want: f32| (got - want).abs() < 1e-3 * want.abs().max(1.0);
    for step in 1..=8 {
        let to = format!("{}", y - 5.0 * step as f32);
        xdotool(&["mousemove", "--window", &w.window, &format!("{x}"), &to]);
        if step >= 2 {
            let want = key.rotation_deg.x + 5.0 * step as f32 * f("values_per_point");
            wait_for(&w.report, |r| near(rotation(r)[0], want));
        }
    }
    xdotool(&["mouseup", "1"]);
    let want = key.rotation_deg.x + 40.0 * f("values_per_point");
    let r = wait_for(&w.report, |r| {
        r["undo"] == "Change rotation x of elbow at frame 22"
            && (rotation(r)[0] - want).abs() < 1e-3 * want.abs().max(1.0)
    });
    let got = rotation(&r);
    assert!(
        (got[0] - want).abs() < 1e-3 * want.abs().max(1.0),
        "{got:?}, not {want}: {r}"
    );
    assert_eq!(
        &got[1..],
        &key.rotation_deg.to_array()[1..],
        "only rotation x: {r}"
    );
    let t: Vec<f32> = serde_json::from_value(r["transform"]["translation"].clone()).unwrap();
    assert_eq!(t, key.translation.to_array());
    xdotool(&["key", "--clearmodifiers", "ctrl+z"]);
    let r = wait_for(&w.report, |r| {
        r["undo"] != "Change rotation x of elbow at frame 22"
    });
    assert_eq!(rotation(&r), key.rotation_deg.to_array(), "undone: {r}");
    quit_cleanly(&mut w.child);
    assert_eq!(read()["dirty"], false);
}

/// The same key dragged sideways with real input moves in time by the
/// frames the drag covers (all of them: the key was once lost after the
/// first frame of the drag), one undo step.
#[test]
fn dragging_a_key_sideways_in_the_graph_editor_moves_it_in_time() {
    let mut w = start(
        "graph-time",
        &["--size", "1280x720", "--select", "elbow", "--graph"],
    );
    let doc = inbetween::anim::Document::demo();
    let tl = &doc.timeline;
    let elbow = tl.scene().index_of("elbow").unwrap();
    let key = *tl.keyframe(22).unwrap().transform(elbow).unwrap();
    let r = wait_for(&w.report, |r| r["graph"].is_object());
    let g = &r["graph"];
    let f = |k: &str| g[k].as_f64().unwrap() as f32;
    let plot: Vec<f32> = serde_json::from_value(g["plot"].clone()).unwrap();
    let x = plot[0] + (22.0 - f("start")) / f("frames_per_point");
    let y = plot[1] + (f("top") - key.rotation_deg.x) / f("values_per_point");
    let (x, y) = (x.round(), y.round());
    // Six frames to the right, in eight steps.
    let dx = 6.0 / f("frames_per_point");
    xdotool(&[
        "mousemove",
        "--window",
        &w.window,
        &format!("{x}"),
        &format!("{y}"),
        "mousedown",
        "1",
    ]);
    // Paced, not waited on: a press, and steps of less than a frame in
    // time, show nothing in the report (it shows frame 0); the pauses
    // spread the drag over many frames, which is what this test is about.
    pause(200);
    for step in 1..=8 {
        let to = format!("{}", (x + dx * step as f32 / 8.0).round());
        xdotool(&["mousemove", "--window", &w.window, &to, &format!("{y}")]);
        pause(60);
    }
    xdotool(&["mouseup", "1"]);
    wait_for(&w.report, |r| r["undo"] == "Move keys of elbow");
    // Frame 28 now keys the elbow with the key's values; 22 no longer.
    xdotool(&["key", "--repeat", "28", "--delay", "30", "Right"]);
    let r = wait_for(&w.report, |r| r["frame"] == 28);
    let rotation: Vec<f32> =
        serde_json::from_value(r["transform"]["rotation_deg"].clone()).unwrap();
    assert_eq!(rotation, key.rotation_deg.to_array(), "{r}");
    xdotool(&["key", "--clearmodifiers", "ctrl+z"]);
    let r = wait_for(&w.report, |r| r["undo"] != "Move keys of elbow");
    assert_eq!(r["dirty"], false, "{r}");
    quit_cleanly(&mut w.child);
}

/// Alt-dragging the torch's move arrow poses the arm by IK with real
/// input: one undo step "Pose torch by IK", the torch's own transform
/// unchanged (its ancestors turned), its world position moved along the
/// drag; Ctrl+Z puts the pose back; no validation messages.
#[test]
fn alt_dragging_the_move_handle_poses_the_chain_by_ik() {
    use glam::Vec2;
    use inbetween::anim::{Interpolation, Pose};
    use inbetween::app::editor::{Space, Tool};
    use inbetween::app::gizmo::{Gizmo, Handle, Outline};

    let mut w = start("ik", &["--size", "1000x640", "--select", "torch"]);
    let view = screen_view(&w.first);
    let doc = inbetween::anim::Document::demo();
    let tl = &doc.timeline;
    let torch = tl.scene().index_of("torch").unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    let start_t = tl.rest()[torch];
    let parent = pose.world(tl.scene().nodes()[torch].parent.unwrap());
    let gizmo = Gizmo::new(Tool::Translate, Space::Local, parent, &start_t, &view);
    let (from, to) = gizmo
        .shapes(&view)
        .into_iter()
        .find_map(|s| match (s.handle, s.outline) {
            (Handle::Axis(0), Outline::Arrow { from, to, .. }) => Some((from, to)),
            _ => None,
        })
        .expect("an x arrow");
    let grab = from + (to - from) * 0.7;
    assert_eq!(gizmo.hit(&view, grab), Some(Handle::Axis(0)));
    let at = |p: Vec2| [format!("{}", p.x.round()), format!("{}", p.y.round())];
    let dir = (to - from).normalize();
    let [x, y] = at(grab);
    xdotool(&["mousemove", "--window", &w.window, &x, &y]);
    xdotool(&["keydown", "alt", "mousedown", "1"]);
    // Paced, not waited on: the report shows the torch, which IK does not
    // move (its ancestors turn), so no step shows there; the pauses spread
    // the drag over frames as a hand would.
    pause(200);
    for step in 1..=8 {
        let [x, y] = at(grab - dir * (8.0 * step as f32));
        xdotool(&["mousemove", "--window", &w.window, &x, &y]);
        pause(60);
    }
    xdotool(&["mouseup", "1", "keyup", "alt"]);
    let r = wait_for(&w.report, |r| r["undo"] == "Pose torch by IK");
    let t: Vec<f32> = serde_json::from_value(r["transform"]["translation"].clone()).unwrap();
    assert_eq!(
        t,
        start_t.translation.to_array(),
        "the torch itself is not moved: {r}"
    );
    // docs/images/ik.png is this moment (ImageMagick's import, when asked).
    if let Some(png) = std::env::var_os("INBETWEEN_IK_PICTURE") {
        // The report is written once the frame is presented; nothing says
        // when the X server shows it: a pause before the screen is read.
        pause(500);
        let ok = Command::new("import")
            .args(["-window", "root"])
            .arg(png)
            .status();
        assert!(ok.is_ok_and(|s| s.success()));
    }
    xdotool(&["key", "--clearmodifiers", "ctrl+z"]);
    let r = wait_for(&w.report, |r| r["redo"] == "Pose torch by IK");
    assert_eq!(r["dirty"], false, "{r}");
    quit_cleanly(&mut w.child);
}

/// The strip track with real input on a character of two clips: Add strip
/// twice (Walk, then Wave after it), drag Wave along the lane to frame 30,
/// drag its fade field; each one undo step, the track baked into the clip
/// Strips that plays; Ctrl+Z takes each back, the fade's whole drag at once.
#[test]
fn strips_are_added_dragged_and_faded_with_real_input() {
    let walker = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/strips/walker.glb");
    let mut w = start("strips", &["--size", "1280x720", walker.to_str().unwrap()]);
    let track = &w.first["track"];
    assert!(
        track.is_object(),
        "a file of clips shows the track: {}",
        w.first
    );
    let f = |v: &serde_json::Value, i: usize| v[i].as_f64().unwrap();
    let add = &track["add"];
    let (add_x, add_y) = ((f(add, 0) + f(add, 2)) / 2.0, (f(add, 1) + f(add, 3)) / 2.0);
    // The menu lists the clips under the button, a row each.
    let pick = |row: f64| {
        let s = |v: f64| format!("{}", v.round());
        xdotool(&[
            "mousemove",
            "--window",
            &w.window,
            &s(add_x),
            &s(add_y),
            "click",
            "1",
        ]);
        wait_for(&w.report, |r| r["menu_open"] == true);
        let y = f(add, 3) + 15.0 + 21.0 * row;
        xdotool(&[
            "mousemove",
            "--window",
            &w.window,
            &s(f(add, 0) + 20.0),
            &s(y),
            "click",
            "1",
        ]);
    };
    pick(0.0);
    let r = wait_for(&w.report, |r| r["strips"] == serde_json::json!(["Walk@0"]));
    assert_eq!(r["clip"], "Strips", "{r}");
    pick(1.0);
    // Wave goes after Walk's 25 frames (an imported clip lasts one frame
    // past its last key).
    // The report's layout is the last frame's: wait for the lane drawn
    // with Wave (25 + 37 frames).
    let r = wait_for(&w.report, |r| {
        r["strips"] == serde_json::json!(["Walk@0", "Wave@25"]) && r["track"]["last"] == 62.0
    });
    assert_eq!(r["undo"], "Add strip Wave at frame 25", "{r}");
    // Dragged five frames later along the lane.
    let lane = &r["track"]["lane"];
    let last = r["track"]["last"].as_f64().unwrap();
    let per_frame = (f(lane, 2) - f(lane, 0) - 20.0) / last;
    let x = |frame: f64| f(lane, 0) + 10.0 + frame * per_frame;
    let y = format!("{}", ((f(lane, 1) + f(lane, 3)) / 2.0).round());
    let (from, to) = (x(27.0), x(32.0));
    xdotool(&[
        "mousemove",
        "--window",
        &w.window,
        &format!("{from:.0}"),
        &y,
    ]);
    // The pointer on the strip before the press: egui takes a press where
    // it last saw the pointer.
    pause(300);
    xdotool(&["mousedown", "1"]);
    // A press alone changes nothing the report shows: a pause, so that the
    // window sees it before the first move, and one between moves.
    pause(200);
    for k in 1..=5 {
        let at = from + (to - from) * k as f64 / 5.0;
        pause(150);
        xdotool(&["mousemove", "--window", &w.window, &format!("{at:.0}"), &y]);
    }
    pause(150);
    xdotool(&["mouseup", "1"]);
    let r = wait_for(&w.report, |r| {
        r["strips"] == serde_json::json!(["Walk@0", "Wave@30"])
            && r["track"]["last"] == 67.0
            && r["track"]["fade"].is_array()
    });
    assert_eq!(r["undo"], "Move strip Wave to frame 30", "{r}");
    // Its fade: the field beside its name, dragged right in steps.
    let field = &r["track"]["fade"];
    assert!(
        field.is_array(),
        "the dragged strip is the selected one: {r}"
    );
    let fy = format!("{}", ((f(field, 1) + f(field, 3)) / 2.0).round());
    let fx = (f(field, 0) + f(field, 2)) / 2.0;
    xdotool(&["mousemove", "--window", &w.window, &format!("{fx:.0}"), &fy]);
    pause(300);
    xdotool(&["mousedown", "1"]);
    pause(200);
    for k in 1..=8 {
        pause(150);
        xdotool(&[
            "mousemove",
            "--window",
            &w.window,
            &format!("{:.0}", fx + 6.0 * k as f64),
            &fy,
        ]);
    }
    pause(100);
    xdotool(&["mouseup", "1"]);
    let r = wait_for(&w.report, |r| {
        r["strips"][1]
            .as_str()
            .is_some_and(|s| s.starts_with("Wave@30+"))
    });
    let faded = r["strips"][1].as_str().unwrap().to_string();
    assert!(
        r["undo"]
            .as_str()
            .unwrap()
            .starts_with("Fade strip Wave in over"),
        "{r}"
    );
    // Undo: the fade at once, then the move, then each strip.
    for want in [
        serde_json::json!(["Walk@0", "Wave@30"]),
        serde_json::json!(["Walk@0", "Wave@25"]),
        serde_json::json!(["Walk@0"]),
        serde_json::json!([]),
    ] {
        xdotool(&["key", "--clearmodifiers", "ctrl+z"]);
        wait_for(&w.report, |r| r["strips"] == want);
    }
    let r = wait_for(&w.report, |r| r["dirty"] == false);
    assert_ne!(r["clip"], "Strips", "{faded} undone: {r}");
    quit_cleanly(&mut w.child);
}
