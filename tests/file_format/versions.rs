//! What each version added (skins and clips in 3, keys of some nodes in 4,
//! morph weights in 6): written where a document needs it, refused below.

use std::path::Path;

use inbetween::anim::Document;
use inbetween::formats::keyframe;

/// A version 3 file: a triangle skinned to the node `bone`.
fn skinned_file(version: u32, skin: &str) -> String {
    format!(
        r#"{{ "format": "inbetween-keyframes", "version": {version},
  "meshes": [ {{ "name": "tri", "placement": {{ "translation": [0, 0, 0], "scale": [1, 1, 1] }},
      "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
      "triangles": [[0, 1, 2]], "skin": {skin} }} ],
  "nodes": [ {{ "name": "bone" }}, {{ "name": "body", "mesh": {{ "custom": 0 }} }} ],
  "keyframes": [ {{ "frame": 0, "nodes": {{ "bone": {{}}, "body": {{}} }} }} ] }}"#
    )
}

const IDENTITY: &str = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]";

fn skin_json(joints: &str, ibm: &str, vj: &str, vw: &str) -> String {
    format!(
        r#"{{ "joints": {joints}, "inverse_bind": {ibm}, "vertex_joints": {vj}, "vertex_weights": {vw} }}"#
    )
}

#[test]
fn skins_load_in_version_3_and_every_fault_is_named() {
    let good = skin_json(
        r#"["bone"]"#,
        &format!("[{IDENTITY}]"),
        "[[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]",
        "[[1, 0, 0, 0], [1, 0, 0, 0], [0.5, 0.5, 0, 0]]",
    );
    let doc = keyframe::parse(&skinned_file(3, &good), Path::new("test.json")).unwrap();
    let skin = doc.timeline.scene().meshes()[0].skin.clone().unwrap();
    assert_eq!(skin.joints, ["bone"]);
    assert_eq!(skin.influences[2].weights, [0.5, 0.5, 0.0, 0.0]);
    let cases: Vec<(String, &str)> = vec![
        (
            skinned_file(2, &good),
            "a mesh's \"skin\" needs version 3 (this file says version 2)",
        ),
        (
            skinned_file(3, &good.replace(r#"["bone"]"#, r#"["elbow"]"#)),
            "mesh 0 `tri`: its skin's joint `elbow` is not a node",
        ),
        (
            skinned_file(3, &good.replace("[0.5, 0.5, 0, 0]", "[0, 0, 0, 0]")),
            "mesh 0 `tri`: vertex 2's weights [0.0, 0.0, 0.0, 0.0] must be at least 0 and not all 0",
        ),
        (
            skinned_file(3, &good.replace("[0.5, 0.5, 0, 0]", "[0.5, -0.5, 0, 0]")),
            "vertex 2's weights [0.5, -0.5, 0.0, 0.0] must be at least 0",
        ),
        (
            skinned_file(3, &good.replacen("[0, 0, 0, 0]", "[2, 0, 0, 0]", 1)),
            "mesh 0 `tri`: vertex 0 names joint 2, but the skin has 1",
        ),
        (
            skinned_file(3, &good.replacen("[0, 0, 0, 0], ", "", 1)),
            "mesh 0 `tri`: 2 vertex_joints for 3 positions",
        ),
        (
            skinned_file(3, &good.replace(&format!("[{IDENTITY}]"), "[]")),
            "mesh 0 `tri`: 0 inverse bind matrices for 1 joints",
        ),
    ];
    for (text, want) in cases {
        let e = keyframe::parse(&text, Path::new("test.json"))
            .expect_err(want)
            .to_string();
        assert!(
            e.starts_with("test.json") && e.contains(want),
            "`{e}` should say `{want}`"
        );
    }
    let singular = skinned_file(
        3,
        &good.replace(IDENTITY, "[0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"),
    );
    let e = keyframe::parse(&singular, Path::new("test.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the inverse bind matrix of joint `bone` is not finite and invertible"),
        "{e}"
    );
    // A skin saves as version 3 and comes back the same.
    let dir = std::env::temp_dir().join("inbetween-file-format-skin");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("skin.json");
    keyframe::save(&doc, &path).unwrap();
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("\"version\": 3")
    );
    assert_eq!(keyframe::load(&path).unwrap(), doc);
}

/// Clips came in with version 3: a file of whole-scene keys and clips is
/// written as version 3 and read back with them; the same file saying
/// version 2 is refused, naming what needs 3.
#[test]
fn clips_are_version_3_and_refused_below() {
    use inbetween::anim::{Clip, Clips};
    let mut doc = Document::demo();
    let walk = Clip::of("walk", &doc.timeline);
    let mut idle = Clip::of("idle", &doc.timeline);
    idle.keys.truncate(1);
    idle.length = 12;
    doc.clips = Clips {
        active: 0,
        all: vec![walk, idle],
    };
    doc.play_clip("idle").unwrap();
    let text = keyframe::to_text(&doc);
    assert!(
        text.contains("\"version\": 3"),
        "clips alone need version 3"
    );
    let back = keyframe::parse(&text, Path::new("clips.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.clip_names(), ["walk", "idle"]);
    assert_eq!(back.active_clip(), Some("idle"));
    assert_eq!(back.timeline.length(), 12);
    let old = text.replace("\"version\": 3", "\"version\": 2");
    let e = keyframe::parse(&old, Path::new("old.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("old.json") && e.contains("\"clips\" need version 3 (this file says version 2)"),
        "{e}"
    );
    // Clips without the played one named are refused as well.
    let mut value: serde_json::Value = serde_json::from_str(&old).unwrap();
    assert!(value.as_object_mut().unwrap().remove("clip").is_some());
    let e = keyframe::parse(&value.to_string(), Path::new("old.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("need version 3 (this file says version 2)"),
        "{e}"
    );
}

/// Version 4 (keys of some nodes, key shapes) is written wherever the
/// document needs it: for the timeline's keys or shapes, or another
/// clip's; each such document reads back as it was. A clip's frame 0
/// missing a node (added since the clip was played) holds it at the
/// timeline's frame-0 transform.
#[test]
fn version_4_is_written_for_partial_keys_or_shapes_anywhere() {
    use inbetween::anim::{Clip, Clips, KeyShape};
    let base = Document::demo();
    assert!(
        !keyframe::to_text(&base).contains("\"version\": 4"),
        "the demo alone needs no version 4"
    );
    let tl = &base.timeline;
    let node = 1;
    let name = tl.scene().nodes()[node].name.clone();
    let other = tl.scene().nodes()[2].name.clone();
    let f = tl.node_frames(node)[1];
    let eased = KeyShape {
        tension: 0.5,
        ..KeyShape::DEFAULT
    };
    let with_clip = |change: &dyn Fn(&mut Clip)| {
        let mut d = base.clone();
        // The played clip's slot is empty: the timeline holds it.
        let mut walk = Clip::of("walk", tl);
        walk.keys.clear();
        walk.length = 0;
        let mut idle = Clip::of("idle", tl);
        change(&mut idle);
        d.clips = Clips {
            active: 0,
            all: vec![walk, idle],
        };
        d
    };
    let mut partial = base.clone();
    partial.timeline.unkey_nodes(f, &[node]).unwrap();
    let mut shaped = base.clone();
    shaped.timeline.set_key_shape(f, node, eased).unwrap();
    let clip_shaped = with_clip(&|c| c.shapes.push((f, name.clone(), eased)));
    let clip_partial = with_clip(&|c| c.keys[1].1.retain(|(n, _)| *n == name));
    for (what, doc) in [
        ("the timeline's keys", &partial),
        ("the timeline's shapes", &shaped),
        ("another clip's shapes", &clip_shaped),
        ("another clip's keys", &clip_partial),
    ] {
        let text = keyframe::to_text(doc);
        assert!(text.contains("\"version\": 4"), "{what}");
        let back =
            keyframe::parse(&text, Path::new("v4.json")).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(back.clips.all.len(), doc.clips.all.len(), "{what}");
        for (a, b) in back.clips.all.iter().zip(&doc.clips.all) {
            assert_eq!(a.keys.len(), b.keys.len(), "{what}: {}", a.name);
            for (x, y) in a.keys.iter().zip(&b.keys) {
                assert_eq!(x, y, "{what}: {}", a.name);
            }
            assert_eq!(a.shapes, b.shapes, "{what}: {}", a.name);
            assert_eq!((a.fps, a.length), (b.fps, b.length), "{what}: {}", a.name);
        }
        assert!(back == *doc, "{what}");
    }
    let mut missing = clip_partial.clone();
    missing.clips.all[1].keys[0].1.retain(|(n, _)| *n != other);
    let back = keyframe::parse(&keyframe::to_text(&missing), Path::new("v4.json")).unwrap();
    assert_eq!(
        back, clip_partial,
        "frame 0 of the clip holds the node again"
    );
}

/// A clip the timeline does not play keeps its shape-key weights through
/// the file: Blender's morph.glb as two clips, the other one's weights
/// changed, saved while the second plays, read, and the first played back.
#[test]
fn the_other_clips_keep_their_weights_through_the_file() {
    use inbetween::anim::{Clip, Clips};
    use inbetween::formats::{gltf::Options, open};
    let glb = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/morph.glb");
    let mut doc = open::import(&glb, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let first = Clip::of("first", &doc.timeline);
    assert!(!first.weights.is_empty(), "morph.glb keys its weights");
    let mut second = first.clone();
    second.name = "second".into();
    for w in &mut second.weights {
        w.2.iter_mut().for_each(|x| *x = 0.5);
    }
    doc.clips = Clips {
        active: 0,
        all: vec![first.clone(), second],
    };
    doc.play_clip("second").unwrap();
    let text = keyframe::to_text(&doc);
    let mut back =
        keyframe::parse(&text, Path::new("morph.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.active_clip(), Some("second"));
    back.play_clip("first").unwrap();
    let scene = back.timeline.scene();
    for (f, name, w) in &first.weights {
        let n = scene.index_of(name).unwrap();
        assert_eq!(
            back.timeline.keyframe(*f).unwrap().weights(n),
            &w[..],
            "{name} at {f}"
        );
    }
}

/// The strip track came in with version 8: written only when there are
/// strips, read back as it was (with the clip it bakes into); below 8, a
/// strip of a clip the file lacks, or strips that cannot play are refused,
/// naming the file and the strip.
#[test]
fn strips_are_version_8_and_refused_below() {
    use inbetween::anim::strips::parse_strips;
    use inbetween::anim::{Clip, Clips, Interpolation};
    let mut doc = Document::demo();
    let mut idle = Clip::of("idle", &doc.timeline);
    idle.keys.truncate(1);
    idle.length = 12;
    doc.clips = Clips {
        active: 0,
        all: vec![Clip::of("walk", &doc.timeline), idle],
    };
    let without = keyframe::to_text(&doc);
    assert!(without.contains("\"version\": 3") && !without.contains("\"strips\""));
    doc.set_strips(
        parse_strips("walk@0,idle@20+5").unwrap(),
        Interpolation::Linear,
    )
    .unwrap();
    let text = keyframe::to_text(&doc);
    assert!(text.contains("\"version\": 8"), "strips need version 8");
    assert!(text.contains("\"fade\": 5"), "{text}");
    let back = keyframe::parse(&text, Path::new("strips.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.strips, doc.strips);
    assert_eq!(back.clip_names(), ["walk", "idle", "Strips"]);
    assert_eq!(back.active_clip(), Some("Strips"));
    let refused = |text: &str| {
        keyframe::parse(text, Path::new("bad.json"))
            .unwrap_err()
            .to_string()
    };
    let e = refused(&text.replace("\"version\": 8", "\"version\": 7"));
    assert!(
        e.contains("bad.json")
            && e.contains("\"strips\" need version 8 (this file says version 7)"),
        "{e}"
    );
    let e = refused(&text.replace("\"clip\": \"idle\"", "\"clip\": \"run\""));
    assert!(
        e.contains("\"strips\": no clip `run`; the file has walk, idle, Strips"),
        "{e}"
    );
    let e = refused(&text.replace("\"start\": 20", "\"start\": 0"));
    assert!(e.contains("not after the strip before it"), "{e}");
    let e = refused(&text.replace("\"start\": 20", "\"start\": 200000000"));
    assert!(e.contains("frames go up to 100000000"), "{e}");
    let e = refused(&text.replace("\"fade\": 5", "\"fade\": 5, \"speed\": 2"));
    assert!(e.contains("speed"), "{e}");
}
