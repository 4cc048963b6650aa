//! `inbetween sample`, run as the real binary.

mod support;

use std::path::PathBuf;
use std::process::Output;

use support::asset;

use serde_json::Value;

fn inbetween(args: &[&str]) -> Output {
    support::inbetween(args, &[])
}

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

#[test]
fn samples_the_embedded_demo_with_the_documented_shape() {
    let v = json(&inbetween(&[
        "sample", "--frame", "0", "--frame", "7", "--interp", "cubic",
    ]));
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[1]["frame"], 7);
    let nodes = frames[0]["nodes"].as_array().unwrap();
    assert!(nodes.len() >= 10);
    for n in nodes {
        assert!(n["name"].is_string());
        assert_eq!(n["translation"].as_array().unwrap().len(), 3);
        assert_eq!(n["rotation_deg"].as_array().unwrap().len(), 3);
        assert_eq!(n["rotation_quat"].as_array().unwrap().len(), 4);
        assert_eq!(n["scale"].as_array().unwrap().len(), 3);
        assert_eq!(n["world"].as_array().unwrap().len(), 16);
    }
    // depth-first order: the root "robot" comes before its joints
    let names: Vec<&str> = nodes.iter().map(|n| n["name"].as_str().unwrap()).collect();
    let pos = |n: &str| names.iter().position(|x| *x == n).unwrap();
    assert!(
        pos("robot") < pos("turntable")
            && pos("turntable") < pos("shoulder")
            && pos("elbow") < pos("wrist")
    );
}

#[test]
fn frame_ranges_include_both_ends_and_modes_differ() {
    let file = asset("pendulum-chain-smooth.json");
    let lin = json(&inbetween(&["sample", &file, "--frames", "3..6"]));
    let frames: Vec<u64> = lin["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(frames, [3, 4, 5, 6]);
    let cub = json(&inbetween(&[
        "sample", &file, "--frames", "3..6", "--interp", "cubic",
    ]));
    assert_ne!(lin, cub);
    // world of a root node is its local matrix: translation in the last column
    let stand = &lin["frames"][0]["nodes"][0];
    assert_eq!(stand["name"], "stand");
    assert_eq!(stand["world"][13], stand["translation"][1]);
}

#[test]
fn bad_input_is_a_clear_error_without_a_panic() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_sample");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        "{\"format\": \"inbetween-keyframes\", \"version\": 1, \"nodes\": [}",
    )
    .unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "sample".into(),
                bad.display().to_string(),
                "--frame".into(),
                "1".into(),
            ],
            "bad.json:1:",
        ),
        (
            vec![
                "sample".into(),
                "/no/such/file.json".into(),
                "--frame".into(),
                "1".into(),
            ],
            "inbetween: /no/such/file.json: cannot read: No such file or directory",
        ),
        (vec!["sample".into()], "say which frames"),
        (
            vec!["sample".into(), "--frames".into(), "9..3".into()],
            "ends before it starts",
        ),
        (
            vec!["sample".into(), "--frames".into(), "a..3".into()],
            "not a frame number",
        ),
        (
            vec!["sample".into(), "--frame".into(), "-2".into()],
            "unexpected argument '-2' found",
        ),
        (
            vec!["sample".into(), "--frames".into(), "0..4000000000".into()],
            "at most",
        ),
        (
            vec![
                "sample".into(),
                "--interp".into(),
                "bezier".into(),
                "--frame".into(),
                "1".into(),
            ],
            "bezier",
        ),
    ];
    for (args, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = inbetween(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        assert!(
            err.contains(want),
            "{args:?}: `{err}` should contain `{want}`"
        );
        assert!(
            !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
            "{args:?}: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
    }
}

#[test]
fn every_command_has_help() {
    for args in [&["--help"][..], &["sample", "--help"]] {
        let out = inbetween(args);
        assert!(out.status.success());
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"));
    }
}
