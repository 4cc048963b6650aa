//! The window ended from outside, through the X server (xdotool under
//! xvfb-run): destroyed without a request to close (`xdotool windowclose`)
//! or its client's connection cut (`xdotool windowkill`). Either way the
//! program ends with status 1 and one line, no panic, and unsaved changes
//! in a recovery file beside the document (src/app/recovery.rs). In a test
//! binary of its own, one window at a time, so that no other window takes
//! the keyboard focus.

mod support;
use support::xdotool;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use inbetween::formats::keyframe;

/// One window at a time: the edit is a key press into the focused window.
static ONE_WINDOW: Mutex<()> = Mutex::new(());

fn pause(ms: u64) {
    std::thread::sleep(Duration::from_millis(ms));
}

/// How the window is ended.
#[derive(Clone, Copy)]
enum End {
    Close,
    Kill,
}

/// What a run left: its exit status, stderr, and the files in `dir`.
struct Ended {
    code: Option<i32>,
    stderr: String,
    files: Vec<String>,
}

/// Opens the window on `doc` (None: the embedded demo) in `dir` as the
/// current folder, with the upper arm selected; when `edit`, duplicates it
/// (Shift+D) and waits until the report says the document is dirty; then
/// ends the window from outside and waits for the program to end.
fn run(dir: &Path, doc: Option<&Path>, edit: bool, end: End) -> Ended {
    assert!(std::env::var_os("DISPLAY").is_some(), "run under xvfb-run");
    let _one = ONE_WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    // The report lives apart, so that `dir` holds only what the program wrote there.
    let report = dir.with_extension("report.json");
    let _ = std::fs::remove_file(&report);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inbetween"));
    cmd.current_dir(dir)
        .args([
            "play",
            "--validate",
            "--size",
            "480x320",
            "--select",
            "upper_arm",
        ])
        .arg("--report")
        .arg(&report)
        .args(doc)
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().unwrap();
    let read = || -> serde_json::Value {
        std::fs::read_to_string(&report)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default()
    };
    wait_for(&mut child, "the window to draw", || {
        read()["presented"].as_u64() >= Some(10)
    });
    let window = xdotool(&["search", "--sync", "--name", "^inbetween$"]);
    let window = window.lines().next().unwrap().to_string();
    if edit {
        xdotool(&["windowfocus", "--sync", &window]);
        xdotool(&["key", "--clearmodifiers", "shift+d"]);
        wait_for(&mut child, "the edit", || read()["dirty"] == true);
    }
    let before = std::fs::read_dir(dir).unwrap().count();
    assert_eq!(
        before,
        doc.iter().count(),
        "only the document before the end"
    );
    xdotool(&[
        match end {
            End::Close => "windowclose",
            End::Kill => "windowkill",
        },
        &window,
    ]);
    let status = wait(&mut child, Duration::from_secs(30));
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    Ended {
        code: status,
        stderr,
        files,
    }
}

/// Waits until `ready()` (or fails if the program ends first or 30 s pass).
fn wait_for(child: &mut Child, what: &str, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(s) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            panic!("the program ended ({s}) waiting for {what}:\n{err}");
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("waited 30 s for {what}");
        }
        pause(50);
    }
}

/// The exit code; a program that does not end within `limit` fails the test.
fn wait(child: &mut Child, limit: Duration) -> Option<i32> {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s.code();
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("the program did not end within {limit:?} of losing its window");
        }
        pause(50);
    }
}

const WHY_WINDOW: &str = "the window was destroyed from outside (without a request to close)";
const WHY_CONNECTION: &str =
    "the connection to the X server broke (this client was killed, or the server went away)";

/// A copy of the demo to edit, in a fresh folder.
fn document(name: &str) -> (PathBuf, PathBuf) {
    let dir = support::scratch("window_external", name);
    let doc = dir.join("anim.json");
    std::fs::copy(support::asset("robot-arm.json"), &doc).unwrap();
    (dir, doc)
}

/// The recovery file holds the edit (the duplicated arm) and loads; the
/// document itself is untouched.
fn assert_recovered(recovery: &Path, doc: Option<&Path>) {
    let kept = keyframe::load(recovery).unwrap_or_else(|e| panic!("{e}"));
    let scene = kept.timeline.scene();
    assert!(
        scene.index_of("upper_arm.001").is_some(),
        "the edit is kept"
    );
    let original = inbetween::anim::Document::demo();
    let o = original.timeline.scene();
    let copied = o.subtree(o.index_of("upper_arm").unwrap()).len();
    assert_eq!(
        scene.len(),
        o.len() + copied,
        "the arm and what hangs off it"
    );
    if let Some(doc) = doc {
        assert_eq!(
            keyframe::load(doc).unwrap(),
            original,
            "the document is untouched"
        );
    }
}

fn assert_one_line(e: &Ended, line: &str) {
    assert_eq!(e.code, Some(1), "{}", e.stderr);
    assert!(!e.stderr.contains("panicked"), "{}", e.stderr);
    assert_eq!(e.stderr.trim_end(), format!("inbetween: {line}"));
}

#[test]
fn a_window_destroyed_from_outside_keeps_unsaved_changes_beside_the_document() {
    let (dir, doc) = document("close");
    let e = run(&dir, Some(&doc), true, End::Close);
    let recovery = dir.join("anim.recovered.json");
    assert_one_line(
        &e,
        &format!(
            "{WHY_WINDOW}; unsaved changes kept in {} (open it, check it, and save it as {})",
            recovery.display(),
            doc.display()
        ),
    );
    assert_eq!(e.files, ["anim.json", "anim.recovered.json"]);
    assert_recovered(&recovery, Some(&doc));
}

#[test]
fn a_killed_x_connection_keeps_unsaved_changes_beside_the_document() {
    let (dir, doc) = document("kill");
    let e = run(&dir, Some(&doc), true, End::Kill);
    let recovery = dir.join("anim.recovered.json");
    assert_one_line(
        &e,
        &format!(
            "{WHY_CONNECTION}; unsaved changes kept in {} (open it, check it, and save it as {})",
            recovery.display(),
            doc.display()
        ),
    );
    assert_eq!(e.files, ["anim.json", "anim.recovered.json"]);
    assert_recovered(&recovery, Some(&doc));
}

/// The embedded demo has no file: its recovery goes to the current folder.
#[test]
fn unsaved_changes_to_the_demo_go_to_the_current_folder() {
    let dir = support::scratch("window_external", "demo");
    let e = run(&dir, None, true, End::Close);
    assert_one_line(
        &e,
        &format!(
            "{WHY_WINDOW}; unsaved changes kept in untitled.recovered.json (open it, check it, \
             and save it as where you want it)"
        ),
    );
    assert_eq!(e.files, ["untitled.recovered.json"]);
    assert_recovered(&dir.join("untitled.recovered.json"), None);
}

#[test]
fn with_nothing_unsaved_no_file_is_written() {
    for (end, why) in [(End::Close, WHY_WINDOW), (End::Kill, WHY_CONNECTION)] {
        let (dir, doc) = document("clean");
        let e = run(&dir, Some(&doc), false, end);
        assert_one_line(&e, &format!("{why}; nothing was unsaved"));
        assert_eq!(e.files, ["anim.json"]);
    }
}
