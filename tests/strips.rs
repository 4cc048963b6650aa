//! The strip track (`--strips`): a character's clips played in sequence and
//! crossfaded as three.js's AnimationMixer crossfades them, on a file from
//! Blender's glTF exporter (`tests/strips/`, README there), and the
//! sequence exported baked beside the clips it plays.

mod support;
use support::ok;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use inbetween::anim::Interpolation;
use inbetween::anim::rotation::angle_between;
use inbetween::formats::open;
use serde_json::Value;

fn run(args: &[&str]) -> Output {
    support::inbetween(args, &[])
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/strips")
        .join(name)
}

fn walker() -> String {
    fixture("walker.glb").display().to_string()
}

/// `walker.glb` with each clip as long as its glTF duration (Walk 24
/// frames, Wave 36), so that it loops where three.js loops it. (An imported
/// clip lasts one frame past its last key, so that key is a frame of its
/// own; where the last key closes a loop, it then shows twice.)
fn looped_as_three() -> String {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("strips");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(format!("walker-{:?}.json", std::thread::current().id()));
    let out = out.to_str().unwrap();
    ok(&[
        "clip",
        &walker(),
        "--clip",
        "Walk",
        "--length",
        "24",
        "--out",
        out,
    ]);
    ok(&[
        "clip", out, "--clip", "Wave", "--length", "36", "--out", out,
    ]);
    out.to_string()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The angle between two unit quaternions (x, y, z, w order both),
/// 4·asin(|a − b|/2) with the sign that brings them closer: accurate near 0.
fn angle(a: &[f64], b: &[f64]) -> f64 {
    let dist = |sign: f64| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - sign * y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    4.0 * (dist(1.0).min(dist(-1.0)) / 2.0).min(1.0).asin()
}

/// The worst differences (translation, rotation in radians, scale) between
/// `inbetween sample --strips SPEC` and three.js's mixer on the same strips.
fn against_three(file: &str, spec: &str, truth: &str) -> (f64, f64, f64) {
    let three: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture(truth)).unwrap()).unwrap();
    assert_eq!(three["strips"], spec);
    let frames = three["frames"].as_object().unwrap();
    let last = frames.len() - 1;
    let ours: Value = serde_json::from_str(&ok(&[
        "sample",
        file,
        "--strips",
        spec,
        "--frames",
        &format!("0..{last}"),
    ]))
    .unwrap();
    let (mut t, mut r, mut s) = (0f64, 0f64, 0f64);
    let mut compared = 0;
    for frame in ours["frames"].as_array().unwrap() {
        let k = frame["frame"].as_u64().unwrap().to_string();
        let want = &frames[&k];
        for node in frame["nodes"].as_array().unwrap() {
            let name = node["name"].as_str().unwrap();
            let w = &want[name];
            let d3 = |a: &[f64], b: &[f64]| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
            t = t.max(d3(&floats(&node["translation"]), &floats(&w["t"])));
            s = s.max(d3(&floats(&node["scale"]), &floats(&w["s"])));
            let q = floats(&node["rotation_quat"]); // w, x, y, z
            r = r.max(angle(&[q[1], q[2], q[3], q[0]], &floats(&w["r"])));
            compared += 1;
        }
    }
    assert_eq!(compared, (last + 1) * 6, "every node of every frame");
    (t, r, s)
}

#[test]
fn strips_play_as_three_js_crossfades_them() {
    // The character is 3 units tall: 1e-5 is a third of a millionth of it.
    let file = looped_as_three();
    for (spec, truth) in [
        ("Walk@0,Wave@30+12", "walk-wave.three.json"),
        ("Wave@0,Walk@20,Wave@40+6", "wave-walk-wave.three.json"),
    ] {
        let (t, r, s) = against_three(&file, spec, truth);
        eprintln!("{spec}: translation {t:.2e}, rotation {r:.2e} rad, scale {s:.2e}");
        assert!(
            t < 1e-5 && r < 1e-5 && s < 1e-5,
            "{spec}: {t:e} {r:e} {s:e}"
        );
    }
}

#[test]
fn the_sequence_exports_baked_beside_the_clips_and_comes_back_playing_so() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("strips");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("walker-strips.glb");
    let spec = "Walk@0,Wave@30+12";
    let file = looped_as_three();
    ok(&[
        "export",
        &file,
        "--strips",
        spec,
        "--out",
        out.to_str().unwrap(),
    ]);
    let back = open::open(&out).unwrap().document;
    assert_eq!(
        back.clip_names(),
        ["Strips", "Walk", "Wave"],
        "the played clip first"
    );
    assert_eq!(back.active_clip(), Some("Strips"));
    assert_eq!(back.timeline.length(), 66, "Wave, 36 frames, from frame 30");
    let direct = open::open(Path::new(&file)).unwrap().document;
    let mut baked = direct.clone();
    baked
        .set_strips(
            inbetween::anim::strips::parse_strips(spec).unwrap(),
            Interpolation::Linear,
        )
        .unwrap();
    let names: HashMap<&str, usize> = back
        .timeline
        .scene()
        .nodes()
        .iter()
        .enumerate()
        .map(|(i, n)| (n.name.as_str(), i))
        .collect();
    let mut worst = 0f32;
    for f in 0..66 {
        let a = baked.timeline.sample(f, Interpolation::Linear);
        let b = back.timeline.sample(f, Interpolation::Linear);
        for (node, s) in baked.timeline.scene().nodes().iter().zip(&a) {
            let o = &b[names[node.name.as_str()]];
            worst = worst
                .max(s.translation.distance(o.translation))
                .max(angle_between(s.rotation, o.rotation))
                .max(s.scale.distance(o.scale));
        }
    }
    eprintln!("exported and imported again: {worst:.2e} at worst");
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn strips_that_cannot_play_are_refused_naming_the_file() {
    let file = walker();
    let fail = |args: &[&str]| {
        let o = run(args);
        assert!(!o.status.success(), "{args:?}");
        String::from_utf8(o.stderr).unwrap()
    };
    let err = fail(&["sample", &file, "--strips", "Walk@0,Run@30", "--frame", "0"]);
    assert!(
        err.contains(&file) && err.contains("no clip `Run`"),
        "{err}"
    );
    assert!(
        err.contains("Walk, Wave"),
        "the clips there are named: {err}"
    );
    let err = fail(&["sample", &file, "--strips", "Walk@0,Wave", "--frame", "0"]);
    assert!(err.contains("`Wave` is not a strip"), "{err}");
    let err = fail(&[
        "sample",
        &file,
        "--strips",
        "Walk@10,Wave@5",
        "--frame",
        "0",
    ]);
    assert!(err.contains("not after the strip before it"), "{err}");
    let err = fail(&["render", &file, "--strips", "Walk@0", "--clip", "Walk"]);
    assert!(err.contains("cannot be used with"), "{err}");
}

#[test]
fn the_clip_command_saves_the_track_and_its_bake() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("strips");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("walker-track.json");
    let out = out.to_str().unwrap();
    let spec = "Walk@0,Wave@30+12";
    ok(&["clip", &walker(), "--strips", spec, "--out", out]);
    let saved = open::open(Path::new(out)).unwrap().document;
    assert_eq!(
        saved.strips,
        inbetween::anim::strips::parse_strips(spec).unwrap()
    );
    assert_eq!(saved.active_clip(), Some("Strips"));
    // The saved file plays its bake as --strips plays the glTF.
    let frames = ["--frames", "0..66"];
    let from_file = ok(&[&["sample", out][..], &frames[..]].concat());
    let direct = ok(&[&["sample", &walker(), "--strips", spec][..], &frames[..]].concat());
    let (a, b): (Value, Value) = (
        serde_json::from_str(&from_file).unwrap(),
        serde_json::from_str(&direct).unwrap(),
    );
    assert!(near(&a, &b, 1e-6), "the saved bake plays as the strips do");
}

/// Two JSON values alike but for numbers within `tol` (a saved -0 is 0).
fn near(a: &Value, b: &Value, tol: f64) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() <= tol
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| near(x, y, tol))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| near(v, w, tol)))
        }
        _ => a == b,
    }
}
