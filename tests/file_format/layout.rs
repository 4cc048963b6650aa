//! The text a saved file holds: its layout pinned line by line, and every
//! number in the shortest form that reads back as the same f32.

use std::fs;

use glam::Vec3;
use inbetween::anim::Document;
use inbetween::anim::{Scene, Timeline, Transform};
use inbetween::formats::keyframe;

use super::{parse, scratch};

/// Every kind of line the saver writes: the layout is pinned, so that a
/// change to it is a decision and not an accident.
const LAYOUT_IN: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24,
  "tangents": "time-aware",
  "camera": { "eye": [0.1, 2, 3.3333333], "target": [0, 0, 0], "fov_deg": 35 },
  "light": { "position": [1e-8, 1e20, -4.5] },
  "nodes": [
    { "name": "base", "mesh": { "shape": "cube" }, "children": [
      { "name": "arm", "mesh": { "shape": "sphere", "shader": "fire", "params": { "speed": 2, "color1": [1, 0, 0] } } },
      { "name": "an empty node with a rather long name that makes its keyframe line too long to fit" }
    ] }
  ],
  "keyframes": [
    { "frame": 0, "nodes": { "base": {}, "arm": { "translation": [0, 1, 0] }, "an empty node with a rather long name that makes its keyframe line too long to fit": { "translation": [0.1, 0.2, 0.3], "rotation_deg": [10, 20, 30] } } },
    { "frame": 12, "nodes": { "base": { "rotation_deg": [0, 90, 0] }, "arm": { "scale": [2, 2, 2] }, "an empty node with a rather long name that makes its keyframe line too long to fit": {} } }
  ]
}"#;

const LAYOUT_OUT: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24.0,
  "length": 13,
  "tangents": "time-aware",
  "camera": { "eye": [0.1, 2.0, 3.3333333], "target": [0.0, 0.0, 0.0], "fov_deg": 35.0 },
  "light": { "position": [1e-8, 1e+20, -4.5] },
  "nodes": [
    {
      "name": "base",
      "mesh": {
        "shape": "cube",
        "shader": "lambert",
        "params": { "color": [0.8, 0.8, 0.8], "shininess": 32.0, "specular": 0.3 }
      },
      "children": [
        {
          "name": "arm",
          "mesh": {
            "shape": "sphere",
            "shader": "fire",
            "params": {
              "color1": [1.0, 0.0, 0.0],
              "speed": 2.0,
              "color2": [0.75, 0.08, 0.0],
              "scale": 1.0,
              "turbulence": 0.6,
              "crease": 0.5,
              "intensity": 1.4,
              "world_up": false,
              "seed": 0.0
            }
          }
        },
        { "name": "an empty node with a rather long name that makes its keyframe line too long to fit" }
      ]
    }
  ],
  "keyframes": [
    {
      "frame": 0,
      "nodes": {
        "base": {},
        "arm": { "translation": [0.0, 1.0, 0.0] },
        "an empty node with a rather long name that makes its keyframe line too long to fit": {
          "translation": [0.1, 0.2, 0.3],
          "rotation_deg": [10.0, 20.0, 30.0]
        }
      }
    },
    {
      "frame": 12,
      "nodes": {
        "base": { "rotation_deg": [0.0, 90.0, 0.0] },
        "arm": { "scale": [2.0, 2.0, 2.0] },
        "an empty node with a rather long name that makes its keyframe line too long to fit": {}
      }
    }
  ]
}
"#;

#[test]
fn the_saved_text_is_laid_out_as_pinned() {
    let doc = parse(LAYOUT_IN).unwrap();
    assert_eq!(keyframe::to_text(&doc), LAYOUT_OUT);
    // And it reads back as the same document, which saves as the same text.
    let back = parse(LAYOUT_OUT).unwrap();
    assert_eq!(back, doc);
    assert_eq!(keyframe::to_text(&back), LAYOUT_OUT);
    // save writes exactly that text.
    let dir = scratch("layout");
    keyframe::save(&doc, &dir.join("a.json")).unwrap();
    assert_eq!(fs::read_to_string(dir.join("a.json")).unwrap(), LAYOUT_OUT);
}

/// A line is kept on one line up to 120 bytes, key included, and no further.
#[test]
fn lines_wrap_past_120_bytes() {
    let text_for = |name_len: usize| {
        let name = "n".repeat(name_len);
        let mut scene = Scene::new();
        scene.add(&name, None, None).unwrap();
        let t = Transform {
            translation: Vec3::X,
            ..Transform::default()
        };
        let doc = Document::from(Timeline::new(scene, vec![t]).unwrap());
        keyframe::to_text(&doc)
    };
    // `        "nnn": { "translation": [1.0, 0.0, 0.0] }`: 8 + 2 + n + 2 + 34 bytes.
    let fits = 120 - 8 - 2 - 2 - 34;
    let text = text_for(fits);
    let line = text.lines().find(|l| l.contains("translation")).unwrap();
    assert_eq!(line.len(), 120, "{line}");
    assert!(
        line.ends_with("{ \"translation\": [1.0, 0.0, 0.0] }"),
        "{line}"
    );
    let text = text_for(fits + 1);
    let opening = format!("        \"{}\": {{", "n".repeat(fits + 1));
    let wrapped: Vec<&str> = text.lines().skip_while(|l| *l != opening).take(3).collect();
    assert_eq!(
        wrapped,
        [
            opening.as_str(),
            "          \"translation\": [1.0, 0.0, 0.0]",
            "        }"
        ]
    );
}

/// Every number is an f32 in memory: it is written in the shortest form that
/// reads back as the same f32 (0.1, not 0.10000000149011612), as serde_json
/// writes that decimal (a whole number with ".0", an exponent with its sign).
#[test]
fn numbers_are_written_in_their_shortest_form_and_read_back_exactly() {
    // Each value, and the translation [v, -v, 0] as the file writes it.
    let values: [(f32, &str); 8] = [
        (0.1, "[0.1, -0.1, 0.0]"),
        (1.0 / 3.0, "[0.33333334, -0.33333334, 0.0]"),
        (1e-8, "[1e-8, -1e-8, 0.0]"),
        (1e20, "[1e+20, -1e+20, 0.0]"),
        (-4.5, "[-4.5, 4.5, 0.0]"),
        (16_777_216.0, "[16777216.0, -16777216.0, 0.0]"),
        (f32::MAX, "[3.4028235e+38, -3.4028235e+38, 0.0]"),
        (f32::MIN_POSITIVE, "[1.1754944e-38, -1.1754944e-38, 0.0]"),
    ];
    let mut scene = Scene::new();
    scene.add("n", None, None).unwrap();
    for (i, (v, written)) in values.into_iter().enumerate() {
        // The expectation itself is right: its first number is v.
        let first = written[1..].split(',').next().unwrap();
        assert_eq!(first.parse::<f32>(), Ok(v), "{first}");
        let t = Transform {
            translation: Vec3::new(v, -v, 0.0),
            ..Transform::default()
        };
        let doc = Document::from(Timeline::new(scene.clone(), vec![t]).unwrap());
        let text = keyframe::to_text(&doc);
        let line = format!("\"translation\": {written}");
        assert!(text.contains(&line), "{i}: {v} as {written} in\n{text}");
        let back = parse(&text).unwrap();
        assert_eq!(
            back.timeline.keyframe(0).unwrap().transforms().unwrap()[0],
            t,
            "{v}"
        );
    }
}

/// The smallest file: short lists of objects are expanded all the same.
#[test]
fn the_smallest_file_is_laid_out_as_pinned() {
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    let doc = Document::from(Timeline::new(scene, vec![Transform::default()]).unwrap());
    assert_eq!(
        keyframe::to_text(&doc),
        r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 30.0,
  "length": 1,
  "nodes": [
    { "name": "a" }
  ],
  "keyframes": [
    {
      "frame": 0,
      "nodes": {
        "a": {}
      }
    }
  ]
}
"#
    );
}
