//! The keyframe file: round trips, every bad-file case with its own message,
//! atomic saves. One test binary; each file holds one topic.

#[path = "../support/mod.rs"]
mod support;

mod layout;
mod materials;
mod problems;
mod refusals;
mod round_trips;
mod saving;
mod versions;

use std::path::{Path, PathBuf};

use inbetween::anim::Document;
use inbetween::formats::keyframe;

fn scratch(name: &str) -> PathBuf {
    support::scratch("file_format", name)
}

const GOOD: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24,
  "nodes": [
    { "name": "base", "mesh": { "shape": "cube" }, "children": [
      { "name": "arm", "mesh": { "shape": "sphere", "shader": "fire", "params": { "speed": 2, "color1": [1, 0, 0] } } }
    ] }
  ],
  "keyframes": [
    { "frame": 0, "nodes": { "base": {}, "arm": { "translation": [0, 1, 0] } } },
    { "frame": 12, "nodes": { "base": { "rotation_deg": [0, 90, 0] }, "arm": { "scale": [2, 2, 2] } } }
  ]
}"#;

fn parse(text: &str) -> Result<Document, String> {
    keyframe::parse(text, Path::new("test.json")).map_err(|e| e.to_string())
}

/// GOOD with one substring replaced.
fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

fn assert_err(text: &str, want: &[&str]) {
    let e = parse(text).expect_err("should fail");
    assert!(e.starts_with("test.json"), "names the file: {e}");
    for w in want {
        assert!(e.contains(w), "`{e}` should contain `{w}`");
    }
}
