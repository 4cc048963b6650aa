//! Keys per node (issue #17 §2): a keyframe may hold some of the nodes, and
//! a node's curve runs through its own keys only. A timeline whose every
//! keyframe holds every node samples bit for bit as before; the file, glTF
//! export and import keep each node's own keys.

mod support;

use std::path::Path;

use glam::Vec3;
use inbetween::anim::{
    Document, Interpolation, RotationCurve, Sample, Scene, Tangents, Timeline, TimelineError,
    Transform,
};
use inbetween::formats::gltf::{self, Options};
use inbetween::formats::keyframe;

fn t(x: f32, turn: f32, s: f32) -> Transform {
    Transform {
        translation: Vec3::new(x, 0.5 * x * x, -x),
        rotation_deg: Vec3::new(turn, 2.0 * turn, -0.5 * turn),
        scale: Vec3::splat(s),
    }
}

/// Every way a timeline interpolates: mode × tangents × rotation curve.
fn settings() -> Vec<(Interpolation, Tangents, RotationCurve)> {
    let mut out = Vec::new();
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        for tangents in [Tangents::Uniform, Tangents::TimeAware] {
            for rotation in [RotationCurve::Slerp, RotationCurve::Squad] {
                out.push((mode, tangents, rotation));
            }
        }
    }
    out
}

fn bits(s: &Sample) -> [u32; 13] {
    let mut out = [0; 13];
    let all = [
        s.translation.to_array().as_slice(),
        &s.rotation.to_array(),
        &s.rotation_deg.to_array(),
        &s.scale.to_array(),
    ]
    .concat();
    for (o, v) in out.iter_mut().zip(all) {
        *o = v.to_bits();
    }
    out
}

/// Nodes `a` and `b`; `a` keyed at 0, 10, 20, 30, 40, `b` at 0, 15, 35.
fn two_tracks() -> Timeline {
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    scene.add("b", None, None).unwrap();
    let mut tl = Timeline::new(scene, vec![t(0.0, 0.0, 1.0), t(5.0, 10.0, 2.0)]).unwrap();
    for (k, f) in [10, 20, 30, 40].into_iter().enumerate() {
        let k = k as f32 + 1.0;
        tl.key_nodes(f, &[(0, t(k, 40.0 * k, 1.0 + 0.25 * k))])
            .unwrap();
    }
    tl.key_nodes(15, &[(1, t(-3.0, 170.0, 0.5))]).unwrap();
    tl.key_nodes(35, &[(1, t(2.0, -60.0, 3.0))]).unwrap();
    tl
}

/// A one-node timeline with `keys` (frame 0 first).
fn alone(keys: &[(u32, Transform)]) -> Timeline {
    let mut scene = Scene::new();
    scene.add("only", None, None).unwrap();
    let mut tl = Timeline::new(scene, vec![keys[0].1]).unwrap();
    for &(f, k) in &keys[1..] {
        tl.set_keyframe(f, vec![k]).unwrap();
    }
    tl
}

#[test]
fn a_nodes_curve_runs_through_its_own_keys_only() {
    let mut tl = two_tracks();
    assert_eq!(tl.frames(), &[0, 10, 15, 20, 30, 35, 40]);
    assert_eq!(tl.node_frames(0), &[0, 10, 20, 30, 40]);
    assert_eq!(tl.node_frames(1), &[0, 15, 35]);
    assert!(tl.has_partial_keys());
    let own = |tl: &Timeline, n: usize| -> Vec<(u32, Transform)> {
        tl.node_frames(n)
            .iter()
            .map(|&f| (f, *tl.keyframe(f).unwrap().transform(n).unwrap()))
            .collect()
    };
    for (mode, tangents, rotation) in settings() {
        tl.set_tangents(tangents);
        tl.set_rotation_curve(rotation);
        for n in 0..2 {
            let mut one = alone(&own(&tl, n));
            one.set_tangents(tangents);
            one.set_rotation_curve(rotation);
            for f in 0..=45 {
                let want = one.sample(f, mode)[0];
                let what = format!("node {n}, frame {f}, {mode:?} {tangents:?} {rotation:?}");
                assert_eq!(bits(&tl.sample(f, mode)[n]), bits(&want), "{what}");
                assert_eq!(bits(&tl.sample_node(n, f, mode)), bits(&want), "{what}");
            }
        }
    }
    // On its own key a node has its stored Euler angles back, not derived ones.
    assert_eq!(
        tl.sample(15, Interpolation::Cubic)[1].rotation_deg,
        Vec3::new(170.0, 340.0, -85.0)
    );
}

/// The shared per-keyframe path (every keyframe holds every node) and the
/// per-node one agree bit for bit: a timeline keyed whole, with one node
/// keyed alone at a frame of its own, samples every other node exactly as
/// before.
#[test]
fn keying_one_node_alone_leaves_the_others_bit_for_bit() {
    let demo = Document::demo().timeline;
    let mut scene_keys = demo.clone();
    assert!(!scene_keys.has_partial_keys());
    let between = (1..demo.last_frame())
        .find(|f| !demo.frames().contains(f))
        .unwrap();
    scene_keys
        .key_nodes(between, &[(0, t(9.0, 33.0, 1.5))])
        .unwrap();
    assert!(scene_keys.has_partial_keys());
    let (mut a, mut b) = (demo, scene_keys);
    for (mode, tangents, rotation) in settings() {
        for tl in [&mut a, &mut b] {
            tl.set_tangents(tangents);
            tl.set_rotation_curve(rotation);
        }
        for f in 0..=a.length() + 3 {
            let (sa, sb) = (a.sample(f, mode), b.sample(f, mode));
            for n in 1..sa.len() {
                assert_eq!(
                    bits(&sa[n]),
                    bits(&sb[n]),
                    "node {n}, frame {f}, {mode:?} {tangents:?} {rotation:?}"
                );
            }
        }
    }
}

#[test]
fn keys_come_out_node_by_node_and_frame_zero_keeps_every_node() {
    let mut tl = two_tracks();
    assert_eq!(tl.unkey_nodes(0, &[1]), Err(TimelineError::UnkeyFrameZero));
    assert_eq!(tl.unkey_nodes(16, &[1]), Err(TimelineError::NoKeyframe(16)));
    assert_eq!(tl.unkey_nodes(15, &[7]), Err(TimelineError::NoNode(7)));
    assert_eq!(
        tl.key_nodes(3, &[(2, Transform::default())]),
        Err(TimelineError::NoNode(2))
    );
    let mut bad = Transform::default();
    bad.scale.y = f32::NAN;
    assert_eq!(
        tl.key_nodes(3, &[(0, bad)]),
        Err(TimelineError::NotFinite(3))
    );
    assert_eq!(tl.frames().len(), 7, "a refused key changes nothing");
    // The keyframe at 15 held b only: it goes with b's key.
    tl.unkey_nodes(15, &[1]).unwrap();
    assert!(tl.keyframe(15).is_none());
    assert_eq!(tl.node_frames(1), &[0, 35]);
    // A keyframe of both loses one: the other keeps its key there.
    tl.key_nodes(20, &[(1, t(1.0, 1.0, 1.0))]).unwrap();
    assert!(tl.keyframe(20).unwrap().holds_all());
    tl.unkey_nodes(20, &[0]).unwrap();
    let k = tl.keyframe(20).unwrap();
    assert!(!k.holds(0) && k.holds(1) && !k.holds_all());
    assert_eq!(k.transform(0), None);
    assert_eq!(k.transforms(), None);
    assert_eq!(tl.node_frames(0), &[0, 10, 30, 40]);
    // Keyed whole again, the keyframe holds both, and the timeline is whole
    // once no keyframe holds only some.
    let pose = tl.transforms_at(20, Interpolation::Linear);
    tl.set_keyframe(20, pose).unwrap();
    assert!(tl.keyframe(20).unwrap().holds_all());
    for f in [10, 30, 35, 40] {
        let pose = tl.transforms_at(f, Interpolation::Linear);
        tl.set_keyframe(f, pose).unwrap();
    }
    assert!(!tl.has_partial_keys());
    assert_eq!(tl.node_frames(1), tl.frames());
}

#[test]
fn moving_and_removing_a_keyframe_moves_and_removes_its_nodes_keys() {
    let mut tl = two_tracks();
    tl.move_keyframe(15, 17).unwrap();
    assert_eq!(tl.node_frames(1), &[0, 17, 35]);
    assert_eq!(tl.node_frames(0), &[0, 10, 20, 30, 40]);
    tl.remove_keyframe(35).unwrap();
    assert_eq!(tl.node_frames(1), &[0, 17]);
    // Past its last key a node holds it.
    assert_eq!(
        tl.sample(30, Interpolation::Cubic)[1].translation,
        t(-3.0, 0.0, 1.0).translation
    );
}

/// The version 4 file: keyframes after frame 0 name the nodes they key.
#[test]
fn the_file_keeps_each_nodes_keys() {
    let mut doc = Document::new_scene();
    doc.timeline = two_tracks();
    let text = keyframe::to_text(&doc);
    assert!(text.contains("\"version\": 4"), "{text}");
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let named = |k: usize| -> Vec<String> {
        let nodes = file["keyframes"][k]["nodes"].as_object().unwrap();
        nodes.keys().cloned().collect()
    };
    assert_eq!(file["keyframes"][2]["frame"], 15);
    assert_eq!(named(2), ["b"], "frame 15 names b only");
    assert_eq!(named(0), ["a", "b"], "frame 0 names every node");
    let back = keyframe::parse(&text, Path::new("t.json")).unwrap();
    assert_eq!(back, doc);
    assert_eq!(back.timeline.node_frames(1), &[0, 15, 35]);
    for f in 0..=45 {
        assert_eq!(
            back.timeline.sample(f, Interpolation::Cubic),
            doc.timeline.sample(f, Interpolation::Cubic)
        );
    }
    assert_eq!(
        keyframe::to_text(&back),
        text,
        "saving again changes nothing"
    );
}

/// Clips keep their nodes' own keys through a switch and through the file.
#[test]
fn clips_keep_each_nodes_keys() {
    let mut doc = Document::new_scene();
    doc.timeline = two_tracks();
    let mut other = two_tracks();
    other.unkey_nodes(20, &[0]).unwrap();
    let text = keyframe::to_text(&doc);
    // Two clips: "a" is the two-track timeline, "b" the one without a's key at 20.
    let mut with_clips = keyframe::parse(&text, Path::new("t.json")).unwrap();
    with_clips.clips.all = vec![
        inbetween::anim::Clip::of("a", &doc.timeline),
        inbetween::anim::Clip::of("b", &other),
    ];
    with_clips.clips.all[0].keys.clear();
    with_clips.clips.active = 0;
    with_clips.play_clip("b").unwrap();
    assert_eq!(with_clips.timeline.node_frames(0), &[0, 10, 30, 40]);
    assert_eq!(with_clips.timeline.node_frames(1), &[0, 15, 35]);
    let text = keyframe::to_text(&with_clips);
    let mut back = keyframe::parse(&text, Path::new("t.json")).unwrap();
    assert_eq!(back, with_clips);
    back.play_clip("a").unwrap();
    assert_eq!(back.timeline.node_frames(0), &[0, 10, 20, 30, 40]);
    assert_eq!(back.timeline.node_frames(1), &[0, 15, 35]);
}

/// glTF has per-channel key times: export writes each node's own, and
/// import keeps them instead of keying every node at every frame.
#[test]
fn gltf_keeps_each_nodes_key_times() {
    let dir = support::scratch("keys_per_node", "gltf");
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        let mut doc = Document::new_scene();
        doc.timeline = two_tracks();
        doc.timeline.set_length(46);
        let path = dir.join(format!("two-{mode:?}.gltf"));
        gltf::save(&doc, &path, mode).unwrap();
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        // b's channels run on its own three key times.
        let accessors = json["accessors"].as_array().unwrap();
        let samplers = json["animations"][0]["samplers"].as_array().unwrap();
        for ch in json["animations"][0]["channels"].as_array().unwrap() {
            let node = ch["target"]["node"].as_u64().unwrap();
            let input = samplers[ch["sampler"].as_u64().unwrap() as usize]["input"]
                .as_u64()
                .unwrap();
            let count = accessors[input as usize]["count"].as_u64().unwrap();
            assert_eq!(count, [5, 3][node as usize], "node {node}: {ch}");
        }
        let options = Options {
            mode: Some(mode),
            ..Options::default()
        };
        let back = gltf::import(&path, &options).unwrap().document;
        let tl = &back.timeline;
        assert_eq!(tl.node_frames(0), &[0, 10, 20, 30, 40], "{mode:?}");
        assert_eq!(tl.node_frames(1), &[0, 15, 35], "{mode:?}");
        for f in 0..=45 {
            let (a, b) = (tl.sample(f, mode), doc.timeline.sample(f, mode));
            for n in 0..2 {
                assert!(
                    a[n].translation.abs_diff_eq(b[n].translation, 1e-4)
                        && a[n].scale.abs_diff_eq(b[n].scale, 1e-4)
                        && (a[n].rotation - b[n].rotation)
                            .length()
                            .min((a[n].rotation + b[n].rotation).length())
                            < 1e-5,
                    "{mode:?} frame {f} node {n}: {:?} vs {:?}",
                    a[n],
                    b[n]
                );
            }
        }
    }
}

/// Moving some of a node's keys in time: all at once (one may land where
/// another leaves), never onto a key the node keeps, never its frame 0.
#[test]
fn a_nodes_keys_move_in_time_together() {
    let mut tl = two_tracks();
    // a's keys at 10 and 20 move by 10: 20 lands where 20 leaves... and 30 stays.
    assert_eq!(
        tl.move_node_keys(0, &[(10, 20), (20, 30)]),
        Err(TimelineError::NodeKeyExists { node: 0, frame: 30 })
    );
    assert_eq!(tl, two_tracks(), "a refused move changes nothing");
    tl.move_node_keys(0, &[(20, 25), (10, 20)]).unwrap();
    assert_eq!(tl.node_frames(0), &[0, 20, 25, 30, 40]);
    let k = |tl: &Timeline, f: u32, n: usize| *tl.keyframe(f).unwrap().transform(n).unwrap();
    let old = two_tracks();
    assert_eq!(k(&tl, 20, 0), k(&old, 10, 0));
    assert_eq!(k(&tl, 25, 0), k(&old, 20, 0));
    assert_eq!(tl.node_frames(1), &[0, 15, 35], "b's keys stay");
    for (moves, err) in [
        (vec![(0, 5)], TimelineError::MoveFrameZero),
        (
            vec![(11, 12)],
            TimelineError::NoNodeKey { node: 0, frame: 11 },
        ),
        (
            vec![(15, 16)],
            TimelineError::NoNodeKey { node: 0, frame: 15 },
        ),
        (
            vec![(20, 0)],
            TimelineError::NodeKeyExists { node: 0, frame: 0 },
        ),
        (
            vec![(20, 33), (25, 33)],
            TimelineError::NodeKeyExists { node: 0, frame: 33 },
        ),
    ] {
        let before = tl.clone();
        assert_eq!(tl.move_node_keys(0, &moves), Err(err), "{moves:?}");
        assert_eq!(tl, before);
    }
    assert_eq!(
        tl.move_node_keys(2, &[(1, 2)]),
        Err(TimelineError::NoNode(2))
    );
    // A move to where it is changes nothing.
    let before = tl.clone();
    tl.move_node_keys(0, &[(25, 25)]).unwrap();
    assert_eq!(tl, before);
}

/// Key shapes in the file: "tcb" and "hold" where not the default, version
/// 4, read back equal; refused below version 4 and out of range.
#[test]
fn key_shapes_travel_in_the_file() {
    use inbetween::anim::KeyShape;
    let mut doc = Document::new_scene();
    let mut tl = two_tracks();
    let full: Vec<Transform> = tl.transforms_at(20, Interpolation::Linear);
    tl.set_keyframe(20, full).unwrap();
    let shape = KeyShape {
        tension: 0.5,
        continuity: -1.0,
        bias: 0.25,
        hold: false,
    };
    tl.set_key_shape(10, 0, shape).unwrap();
    tl.set_key_shape(
        35,
        1,
        KeyShape {
            hold: true,
            ..KeyShape::DEFAULT
        },
    )
    .unwrap();
    assert_eq!(
        tl.set_key_shape(15, 0, shape),
        Err(TimelineError::NoNodeKey { node: 0, frame: 15 })
    );
    assert_eq!(
        tl.set_key_shape(10, 0, KeyShape { bias: 2.0, ..shape }),
        Err(TimelineError::BadShape)
    );
    doc.timeline = tl;
    let text = keyframe::to_text(&doc);
    assert!(text.contains("\"tcb\": [0.5, -1.0, 0.25]"), "{text}");
    assert!(text.contains("\"hold\": true"), "{text}");
    assert_eq!(
        text.matches("\"tcb\"").count(),
        1,
        "only where not the default"
    );
    let back = keyframe::parse(&text, Path::new("t.json")).unwrap();
    assert_eq!(back, doc);
    assert_eq!(back.timeline.keyframe(10).unwrap().shape(0), shape);
    // Re-keying a key keeps its shape; taking the key out forgets it.
    let mut tl = back.timeline.clone();
    let pose = tl.transforms_at(10, Interpolation::Cubic);
    tl.set_keyframe(10, pose).unwrap();
    assert_eq!(tl.keyframe(10).unwrap().shape(0), shape);
    tl.move_node_keys(0, &[(10, 12)]).unwrap();
    assert_eq!(
        tl.keyframe(12).unwrap().shape(0),
        shape,
        "a moved key keeps its shape"
    );
    tl.unkey_nodes(12, &[0]).unwrap();
    tl.key_nodes(12, &[(0, Transform::default())]).unwrap();
    assert_eq!(tl.keyframe(12).unwrap().shape(0), KeyShape::DEFAULT);
    // A hold holds: b stays at its frame-35 value... it is its last key; use a.
    let mut tl = two_tracks();
    tl.set_key_shape(
        10,
        0,
        KeyShape {
            hold: true,
            ..KeyShape::DEFAULT
        },
    )
    .unwrap();
    let held = tl.sample(10, Interpolation::Cubic)[0];
    for f in 11..20 {
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            assert_eq!(tl.sample(f, mode)[0], held, "frame {f} {mode:?}");
        }
    }
    assert_ne!(tl.sample(20, Interpolation::Linear)[0], held);
    // Refused: below version 4, and out of range.
    let bad = text.replacen("\"version\": 4", "\"version\": 3", 1);
    let e = keyframe::parse(&bad, Path::new("t.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"tcb\" and \"hold\" need version 4") || e.contains("version 4"),
        "{e}"
    );
    let bad = text.replacen("[0.5, -1.0, 0.25]", "[0.5, -1.5, 0.25]", 1);
    let e = keyframe::parse(&bad, Path::new("t.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("must be three numbers from -1 to 1"), "{e}");
}
