//! The smooth rotation mode (`"rotation": "squad"`, cubic only): squad with
//! Catmull-Rom-style controls. Keys are hit bit for bit, the angular velocity
//! is continuous across keys where slerp's jumps, two keys give slerp, and
//! the path stays unit length on the short arc.

use glam::{Quat, Vec3};
use inbetween::anim::{Interpolation, Pose, RotationCurve, Scene, Tangents, Timeline, Transform};
use proptest::prelude::*;

const CUBIC: Interpolation = Interpolation::Cubic;

fn rot(deg: [f32; 3]) -> Transform {
    Transform {
        translation: Vec3::ZERO,
        rotation_deg: Vec3::from_array(deg),
        scale: Vec3::ONE,
    }
}

/// One node keyed with `keys` (frame, Euler degrees).
fn timeline(keys: &[(u32, [f32; 3])], curve: RotationCurve, tangents: Tangents) -> Timeline {
    let mut scene = Scene::new();
    scene.add("joint", None, None).unwrap();
    let mut tl = Timeline::new(scene, vec![rot(keys[0].1)]).unwrap();
    for &(frame, deg) in &keys[1..] {
        tl.set_keyframe(frame, vec![rot(deg)]).unwrap();
    }
    tl.set_rotation_curve(curve);
    tl.set_tangents(tangents);
    tl
}

fn q(tl: &Timeline, frame: u32) -> Quat {
    tl.sample(frame, CUBIC)[0].rotation
}

/// Angular velocity (radians per frame, body frame) from `a` to `b` one frame later.
fn omega(a: Quat, b: Quat) -> Vec3 {
    let r = a.conjugate() * b;
    let r = if r.w < 0.0 { -r } else { r };
    let v = Vec3::new(r.x, r.y, r.z);
    let s = v.length();
    if s < 1e-9 {
        Vec3::ZERO
    } else {
        v * (2.0 * s.atan2(r.w) / s)
    }
}

/// |ω just after − ω just before| / |ω| at each interior key.
fn velocity_jumps(tl: &Timeline) -> Vec<f32> {
    let frames = tl.frames().to_vec();
    frames[1..frames.len() - 1]
        .iter()
        .map(|&k| {
            let before = omega(q(tl, k - 1), q(tl, k));
            let after = omega(q(tl, k), q(tl, k + 1));
            (after - before).length() / before.length().max(after.length())
        })
        .collect()
}

const WAVE: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [40.0, 10.0, -20.0],
    [10.0, 70.0, 30.0],
    [-30.0, 20.0, 80.0],
    [0.0, -40.0, 10.0],
];

fn evenly(step: u32) -> Vec<(u32, [f32; 3])> {
    WAVE.iter()
        .enumerate()
        .map(|(i, &d)| (i as u32 * step, d))
        .collect()
}

#[test]
fn keys_come_back_bit_for_bit() {
    let tl = timeline(&evenly(30), RotationCurve::Squad, Tangents::Uniform);
    let mut pose = Pose::new(tl.scene());
    for &f in tl.frames() {
        let want = tl.keyframe(f).unwrap().transforms().unwrap()[0].rotation();
        assert_eq!(q(&tl, f), want, "frame {f}");
        assert_eq!(tl.sample_node(0, f, CUBIC).rotation, want);
        pose.update(&tl, f, CUBIC);
        let (_, r, _) = pose.world(0).to_scale_rotation_translation();
        assert!(r.dot(want).abs() > 1.0 - 1e-6);
    }
}

#[test]
fn angular_velocity_is_continuous_at_keys_where_slerp_jumps() {
    // Keys far apart, so one-frame differences measure the velocity itself.
    let keys = evenly(1000);
    let squad = velocity_jumps(&timeline(&keys, RotationCurve::Squad, Tangents::Uniform));
    let slerp = velocity_jumps(&timeline(&keys, RotationCurve::Slerp, Tangents::Uniform));
    for (s, l) in squad.iter().zip(&slerp) {
        assert!(*s < 0.01, "squad jumps by {s} ({squad:?})");
        assert!(*l > 0.3, "slerp should jump: {l}");
    }
}

#[test]
fn time_aware_tangents_keep_it_continuous_on_uneven_spacing() {
    let frames = [0, 700, 2600, 3100, 5000];
    let keys: Vec<_> = frames.iter().zip(WAVE).map(|(&f, d)| (f, d)).collect();
    let aware = velocity_jumps(&timeline(&keys, RotationCurve::Squad, Tangents::TimeAware));
    assert!(aware.iter().all(|j| *j < 0.01), "{aware:?}");
    // The spec's uniform tangents are per segment, so the speed per frame
    // changes at a key where the spacing does (as for translation).
    let uniform = velocity_jumps(&timeline(&keys, RotationCurve::Squad, Tangents::Uniform));
    assert!(uniform.iter().any(|j| *j > 0.2), "{uniform:?}");
}

#[test]
fn two_keys_are_slerp() {
    let keys = [(0, [10.0, -20.0, 30.0]), (24, [80.0, 40.0, -60.0])];
    let squad = timeline(&keys, RotationCurve::Squad, Tangents::Uniform);
    let slerp = timeline(&keys, RotationCurve::Slerp, Tangents::Uniform);
    for f in 0..=24 {
        let (a, b) = (q(&squad, f), q(&slerp, f));
        assert!((a - b).length() < 1e-6, "frame {f}: {a} vs {b}");
    }
}

#[test]
fn linear_mode_ignores_the_option() {
    let squad = timeline(&evenly(10), RotationCurve::Squad, Tangents::Uniform);
    let slerp = timeline(&evenly(10), RotationCurve::Slerp, Tangents::Uniform);
    for f in 0..=40 {
        assert_eq!(
            squad.sample(f, Interpolation::Linear),
            slerp.sample(f, Interpolation::Linear)
        );
    }
}

#[test]
fn takes_the_short_way_round() {
    // 350° and 10° about z are 20° apart; 350° is stored with w < 0.
    let keys = [
        (0, [0.0, 0.0, 330.0]),
        (10, [0.0, 0.0, 350.0]),
        (20, [0.0, 0.0, 10.0]),
        (30, [0.0, 0.0, 30.0]),
    ];
    let tl = timeline(&keys, RotationCurve::Squad, Tangents::Uniform);
    let start = q(&tl, 10);
    let mut last = 0.0;
    for f in 10..=20 {
        let angle = 2.0 * start.dot(q(&tl, f)).abs().min(1.0).acos().to_degrees();
        assert!(
            angle <= 20.01 && angle >= last - 1e-3,
            "frame {f}: {angle}°"
        );
        last = angle;
    }
    assert!((last - 20.0).abs() < 1e-2);
}

#[test]
fn the_file_option_round_trips() {
    let text = r#"{"format": "inbetween-keyframes", "version": 1, "rotation": "squad",
        "nodes": [{"name": "a"}],
        "keyframes": [{"frame": 0, "nodes": {"a": {}}}, {"frame": 5, "nodes": {"a": {"rotation_deg": [0, 90, 0]}}}]}"#;
    let doc = inbetween::formats::keyframe::parse(text, std::path::Path::new("t.json")).unwrap();
    assert_eq!(doc.timeline.rotation_curve(), RotationCurve::Squad);
    let saved = inbetween::formats::keyframe::to_text(&doc);
    assert!(saved.contains(r#""rotation": "squad""#), "{saved}");
    let plain = text.replace(r#""rotation": "squad","#, "");
    let doc = inbetween::formats::keyframe::parse(&plain, std::path::Path::new("t.json")).unwrap();
    assert_eq!(doc.timeline.rotation_curve(), RotationCurve::Slerp);
    assert!(!inbetween::formats::keyframe::to_text(&doc).contains("squad"));
}

fn euler() -> impl Strategy<Value = [f32; 3]> {
    [-170.0f32..170.0, -85.0f32..85.0, -170.0f32..170.0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_keys(
        rotations in prop::collection::vec(euler(), 2..7),
        gaps in prop::collection::vec(1u32..40, 6),
        aware in any::<bool>(),
    ) {
        let mut frame = 0;
        let keys: Vec<_> = rotations.iter().enumerate().map(|(i, &d)| {
            if i > 0 { frame += gaps[i - 1]; }
            (frame, d)
        }).collect();
        let tangents = if aware { Tangents::TimeAware } else { Tangents::Uniform };
        let tl = timeline(&keys, RotationCurve::Squad, tangents);
        let mut pose = Pose::new(tl.scene());
        for f in 0..=frame {
            let s = tl.sample(f, CUBIC)[0].rotation;
            prop_assert!((s.length() - 1.0).abs() < 1e-5, "frame {f}: |q| = {}", s.length());
            prop_assert!(s.is_finite());
            // the one-node path and the whole-scene path agree bit for bit
            prop_assert_eq!(tl.sample_node(0, f, CUBIC).rotation, s);
            if let Some(key) = tl.keyframe(f) {
                prop_assert_eq!(s, key.transforms().unwrap()[0].rotation());
            }
            pose.update(&tl, f, CUBIC);
            let (_, r, _) = pose.world(0).to_scale_rotation_translation();
            prop_assert!(r.dot(s).abs() > 1.0 - 1e-5);
        }
    }

    #[test]
    fn random_keys_on_even_spacing_have_no_velocity_jumps(
        rotations in prop::collection::vec(euler(), 3..6),
    ) {
        let keys: Vec<_> = rotations.iter().enumerate().map(|(i, &d)| (i as u32 * 800, d)).collect();
        let tl = timeline(&keys, RotationCurve::Squad, Tangents::Uniform);
        for &k in &tl.frames()[1..tl.frames().len() - 1] {
            let before = omega(q(&tl, k - 1), q(&tl, k));
            let after = omega(q(&tl, k), q(&tl, k + 1));
            let jump = (after - before).length();
            prop_assert!(jump <= 0.02 * before.length().max(after.length()) + 1e-4,
                "key {k}: {before} then {after}");
        }
    }
}

#[test]
fn a_pose_reused_across_edits_matches_a_fresh_one() {
    // The pose keeps squad's controls for the segment it last drew: an edit
    // to any key of that segment, or to the tangents, must be seen.
    let mut tl = timeline(&evenly(10), RotationCurve::Squad, Tangents::Uniform);
    let mut pose = Pose::new(tl.scene());
    let check = |tl: &Timeline, pose: &mut Pose| {
        pose.update(tl, 15, CUBIC);
        let mut fresh = Pose::new(tl.scene());
        fresh.update(tl, 15, CUBIC);
        assert_eq!(pose.world(0), fresh.world(0));
    };
    check(&tl, &mut pose);
    for frame in [0, 10, 20, 30] {
        tl.set_keyframe(frame, vec![rot([5.0, frame as f32, -7.0])])
            .unwrap();
        check(&tl, &mut pose);
    }
    tl.set_tangents(Tangents::TimeAware);
    tl.move_keyframe(30, 33).unwrap();
    check(&tl, &mut pose);
}
