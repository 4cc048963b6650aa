//! Clips made on the command line (`inbetween clip`), as the timeline's Clip
//! menu makes them: a copy plays as the clip it copies, an empty one holds
//! frame 0's pose; every clip is saved, exported as a glTF animation of its
//! own and comes back as a clip; renames and deletes are refused with the
//! file named where they cannot be made.

mod support;
use support::ok;

use std::path::{Path, PathBuf};
use std::process::Output;

use inbetween::formats::open;

fn run(args: &[&str]) -> Output {
    support::inbetween(args, &[])
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("clips");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn clips_made_on_the_command_line_play_save_and_export() {
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/robot-arm.json");
    let demo = demo.to_str().unwrap();
    let file = scratch("arm.json");
    let f = file.to_str().unwrap();
    assert_eq!(
        ok(&["clip", demo]),
        "one animation, no clips (150 frames at 30 fps)\n"
    );
    assert_eq!(
        ok(&["clip", demo, "--new", "run", "--copy", "--out", f]),
        "Action (150 frames)\nrun (playing, 150 frames)\n"
    );
    assert_eq!(
        ok(&["clip", f, "--new", "pose"]),
        "Action (150 frames)\nrun (150 frames)\npose (playing, 150 frames)\n"
    );
    // The copy plays as the demo; the empty one holds frame 0's pose.
    let sample = |file: &str, clip: &str, frame: &str| {
        ok(&["sample", file, "--clip", clip, "--frame", frame])
    };
    let demo_at = |frame: &str| ok(&["sample", demo, "--frame", frame]);
    assert_eq!(sample(f, "run", "40"), demo_at("40"));
    let still = sample(f, "pose", "40").replace("\"frame\":40", "\"frame\":0");
    assert_eq!(
        still.replace("\"keyed\":false", "\"keyed\":true"),
        demo_at("0")
    );
    // Renamed, given a length, exported: each clip a glTF animation, back
    // as clips.
    ok(&["clip", f, "--rename", "pose=hold"]);
    ok(&["clip", f, "--length", "20"]);
    let glb = scratch("arm.glb");
    ok(&["export", f, "--out", glb.to_str().unwrap()]);
    // The clip playing goes first: an importer plays the first.
    let back = open::open(&glb).unwrap().document;
    assert_eq!(back.clip_names(), ["hold", "Action", "run"]);
    assert_eq!(back.active_clip(), Some("hold"));
    assert_eq!(back.timeline.length(), 20);
    // As short as its last keyframe allows, and no shorter (below).
    ok(&["clip", f, "--clip", "run", "--length", "150"]);
    // Deleting the playing one plays its neighbour.
    assert_eq!(
        ok(&["clip", f, "--delete", "hold"]),
        "Action (150 frames)\nrun (playing, 150 frames)\n"
    );
    for (args, says) in [
        (
            vec!["--delete", "walk"],
            "no clip `walk`; the file has Action, run",
        ),
        (vec!["--new", "run"], "there is a clip `run` already"),
        (vec!["--rename", "run"], "--rename run: give OLD=NEW"),
        (
            vec!["--length", "0"],
            "--length 0: the clip has a keyframe at frame 150, so it lasts at least 150 frames",
        ),
    ] {
        let mut all = vec!["clip", f];
        all.extend(&args);
        let o = run(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(err.contains(&format!("{f}: {says}")), "{args:?}: {err}");
    }
}

#[test]
fn a_clip_made_of_an_imported_file_is_saved_beside_it() {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb");
    let copy = scratch("rig.glb");
    std::fs::copy(&source, &copy).unwrap();
    let beside = copy.with_extension("json");
    let _ = std::fs::remove_file(&beside);
    ok(&["clip", copy.to_str().unwrap(), "--new", "wave"]);
    let doc = inbetween::formats::keyframe::load(&beside).unwrap();
    assert_eq!(doc.clip_names(), ["Action", "wave"]);
    assert_eq!(
        std::fs::read(&copy).unwrap(),
        std::fs::read(&source).unwrap()
    );
}
