//! BVH motion capture against two importers that are not ours: Blender
//! 5.0.1's (`NAME.blender.json`) and three.js's BVHLoader
//! (`NAME.three.json`), on a file from Blender's own BVH exporter and on
//! files in the CMU and Truebones conventions and with six channels on
//! every joint (tests/bvh/, README there). Each file is opened as a user
//! opens it, posed at every frame, and every joint's world position
//! compared, within 1e-4 of the skeleton's size. Then broken files: an
//! error naming the file and the line, and no panic on any mutation.

mod support;
use support::Rng;

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::Vec3;
use inbetween::anim::{Interpolation, Pose};
use inbetween::formats::bvh;
use inbetween::formats::open::{self, Kind};
use serde::Deserialize;

/// The tolerance, as a fraction of the skeleton's size.
const RELATIVE: f32 = 1e-4;

#[derive(Deserialize)]
struct Truth {
    frames: BTreeMap<String, BTreeMap<String, [f32; 3]>>,
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/bvh")
        .join(name)
}

fn truth(file: &str) -> Truth {
    let text = std::fs::read_to_string(fixture(file)).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The largest distance between two joints in a frame of the truth.
fn size(frame: &BTreeMap<String, [f32; 3]>) -> f32 {
    let p: Vec<Vec3> = frame.values().map(|&v| Vec3::from(v)).collect();
    p.iter()
        .flat_map(|a| p.iter().map(move |b| a.distance(*b)))
        .fold(0.0, f32::max)
}

/// Opens `NAME.bvh` and compares every joint at every frame, moved by
/// `shift`, with `NAME.ORACLE.json`; the largest miss relative to the
/// skeleton's size.
fn worst_against(name: &str, oracle: &str, shift: Vec3) -> f32 {
    let opened = open::open(&fixture(&format!("{name}.bvh"))).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(opened.kind, Kind::Imported);
    let truth = truth(&format!("{name}.{oracle}.json"));
    let tl = &opened.document.timeline;
    assert_eq!(
        tl.length() as usize,
        truth.frames.len(),
        "{name}: every frame plays"
    );
    let size = size(&truth.frames["0"]);
    let mut pose = Pose::new(tl.scene());
    let mut worst = 0.0f32;
    for (frame, joints) in &truth.frames {
        let frame: u32 = frame.parse().unwrap();
        pose.update(tl, frame, Interpolation::Linear);
        for (joint, at) in joints {
            let i = tl
                .scene()
                .index_of(joint)
                .unwrap_or_else(|| panic!("{name}: no joint `{joint}`"));
            let got = pose.world(i).w_axis.truncate() + shift;
            let miss = got.distance(Vec3::from(*at)) / size;
            assert!(
                miss < RELATIVE,
                "{name} frame {frame} `{joint}`: {got} against {oracle}'s {at:?} \
                 ({miss:.2e} of the size {size})"
            );
            worst = worst.max(miss);
        }
    }
    worst
}

#[test]
fn every_joint_is_where_blender_has_it_at_every_frame() {
    for name in ["rig_walk", "cmu_style", "truebones_style", "six_channels"] {
        let worst = worst_against(name, "blender", Vec3::ZERO);
        eprintln!("{name}: {worst:.2e} of the skeleton's size from Blender");
    }
}

#[test]
fn where_only_the_root_has_positions_three_js_agrees_but_for_the_roots_offset() {
    // three.js adds position channels to the OFFSET where Blender takes
    // them as the position. On a CMU file (only the root has position
    // channels, at OFFSET 0) the two readings are one; on the Truebones
    // one (root OFFSET 0 90 0) three.js's whole skeleton is that much
    // higher, and otherwise the same: its rotations check ours where
    // Blender's importer loses 7e-5 near gimbal lock (tests/bvh/README.md).
    for (name, shift) in [
        ("cmu_style", Vec3::ZERO),
        ("truebones_style", Vec3::new(0.0, 90.0, 0.0)),
    ] {
        eprintln!(
            "{name}: {:.2e} of the skeleton's size from three.js",
            worst_against(name, "three", shift)
        );
    }
}

#[test]
fn a_bvh_plays_at_its_frame_rate_with_a_node_per_joint_and_its_bones_drawn() {
    let opened = open::open(&fixture("cmu_style.bvh")).unwrap();
    assert!(opened.warnings.is_empty(), "{:?}", opened.warnings);
    assert_eq!(opened.playing.as_deref(), Some("cmu_style"));
    let doc = &opened.document;
    let tl = &doc.timeline;
    // Frame Time 0.008333 is 1/120 written to six places.
    assert_eq!(tl.fps(), 120.0);
    let scene = tl.scene();
    // 31 joints, then the skeleton's mesh.
    assert_eq!(scene.len(), 32);
    assert_eq!(scene.nodes()[0].name, "Hips");
    assert_eq!(scene.nodes()[0].parent, None);
    let last = &scene.nodes()[31];
    assert_eq!((last.name.as_str(), last.parent), ("cmu_style", None));
    let skin = scene.meshes()[0]
        .skin
        .as_ref()
        .expect("the bones are skinned");
    assert_eq!(skin.joints.len(), 31);
    assert_eq!(skin.joints[0], "Hips");
    // Every joint moves at every frame: a key each; the mesh's node is
    // never keyed after frame 0.
    assert_eq!(tl.node_frames(0).len(), 120);
    assert_eq!(tl.node_frames(31), [0]);
}

/// A scratch path for a test's own file.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bvh");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_broken_file_is_refused_naming_the_file_and_the_line() {
    let text = std::fs::read_to_string(fixture("six_channels.bvh")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let first = lines
        .iter()
        .position(|l| l.starts_with("Frame Time"))
        .unwrap()
        + 1;
    // Frame 3's line, one value short.
    let mut broken: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let cut = broken[first + 3].rsplit_once(' ').unwrap().0.to_string();
    broken[first + 3] = cut;
    let path = scratch("short.bvh");
    std::fs::write(&path, broken.join("\n")).unwrap();
    let e = open::open(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: line {}: frame 3 has 35 values; the HIERARCHY has 36 channels",
            path.display(),
            first + 4
        )
    );
    // Through the CLI, as a user meets it.
    let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["sample", "--frame", "0"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&e), "{stderr}");
}

#[test]
fn the_cli_imports_samples_and_names_the_one_animation() {
    let out = scratch("rig_walk.json");
    let run = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg("import")
        .arg(fixture("rig_walk.bvh"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("imported the one animation in ")
            && stderr.contains(": 0 \"rig_walk\"")
            && stderr.contains("wrote 4 nodes, 1 mesh of their own, 49 keyframes at 24 fps"),
        "{stderr}"
    );
    // The keyframe file plays as the BVH does.
    let sample = |file: &Path, clip: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_inbetween"));
        c.args(["sample", "--frame", "21"]).arg(file);
        if let Some(clip) = clip {
            c.args(["--clip", clip]);
        }
        c.output().unwrap()
    };
    let from_bvh = sample(&fixture("rig_walk.bvh"), Some("rig_walk"));
    assert!(from_bvh.status.success());
    assert_eq!(from_bvh.stdout, sample(&out, None).stdout);
    let other = sample(&fixture("rig_walk.bvh"), Some("run"));
    assert_eq!(
        String::from_utf8_lossy(&other.stderr).trim(),
        format!(
            "inbetween: {}: no clip `run`; the file's one animation is `rig_walk`",
            fixture("rig_walk.bvh").display()
        )
    );
}

/// Imports `text`; the panic's message if it panics. An error must name
/// the file and a line.
fn import_survives(text: &str, path: &Path) -> Result<(), String> {
    match catch_unwind(AssertUnwindSafe(|| bvh::import_text(text, path))) {
        Ok(Ok(_)) => Ok(()),
        Ok(Err(e)) => {
            let e = e.to_string();
            let named = format!("{}: line ", path.display());
            if e.starts_with(&named) {
                Ok(())
            } else {
                Err(format!(
                    "an error that does not name the file and a line: {e}"
                ))
            }
        }
        Err(panic) => Err(panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())),
    }
}

#[test]
fn no_mutation_of_a_bvh_file_panics() {
    // Words a BVH file is made of, and words that break it.
    const WORDS: [&str; 16] = [
        "{", "}", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "MOTION", "Frames:",
        "Frame", "Time:", "nan", "-1", "7", "1e40",
    ];
    let mut rng = Rng(0x5eed_b5b5_0000_0001);
    let mut failures = Vec::new();
    let mut tried = 0;
    for name in ["truebones_style.bvh", "six_channels.bvh", "rig_walk.bvh"] {
        let text = std::fs::read_to_string(fixture(name)).unwrap();
        let words: Vec<&str> = text.split_inclusive(char::is_whitespace).collect();
        let path = Path::new("fuzzed").join(name);
        for case in 0..1000 {
            let mutated = match case % 4 {
                // A word replaced, by a keyword or a broken number.
                0 | 1 => {
                    let at = rng.below(words.len());
                    let mut w = words.clone();
                    let with = format!("{} ", WORDS[rng.below(WORDS.len())]);
                    w[at] = &with;
                    w.concat()
                }
                // A word removed: counts and braces no longer match.
                2 => {
                    let mut w = words.clone();
                    w.remove(rng.below(words.len()));
                    w.concat()
                }
                // Cut short anywhere.
                _ => {
                    let mut at = rng.below(text.len());
                    while !text.is_char_boundary(at) {
                        at -= 1;
                    }
                    text[..at].to_string()
                }
            };
            tried += 1;
            if let Err(why) = import_survives(&mutated, &path) {
                failures.push(format!("{name} case {case}: {why}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {tried} mutations failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
