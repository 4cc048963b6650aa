//! The animation core against the spec (§2.2): interpolation, control frames,
//! slerp, Euler <-> quaternion, model matrices.

use glam::{Mat4, Quat, Vec3, Vec4};
use inbetween::anim::curve::{catmull_rom_weights, linear_weights};
use inbetween::anim::rotation::{euler_to_quat, quat_to_euler, slerp};
use inbetween::anim::{Interpolation, Overrides, Pose, Scene, Tangents, Timeline, Transform};
use proptest::prelude::*;

const DEG: f32 = std::f32::consts::PI / 180.0;
const MODES: [Interpolation; 2] = [Interpolation::Linear, Interpolation::Cubic];

/// A two-node scene (root + child) with keyframes at `frames`; node values are
/// generated from the frame so every keyframe differs.
fn timeline(frames: &[u32], values: &[Transform]) -> Timeline {
    let mut scene = Scene::new();
    let root = scene.add("root", None, None).unwrap();
    scene.add("child", Some(root), None).unwrap();
    let key = |i: usize| vec![values[i], values[(i + 1) % values.len()]];
    let mut tl = Timeline::new(scene, key(0)).unwrap();
    for (i, &f) in frames.iter().enumerate().skip(1) {
        tl.set_keyframe(f, key(i)).unwrap();
    }
    tl
}

fn transform() -> impl Strategy<Value = Transform> {
    let v = || prop::array::uniform3(-10.0f32..10.0);
    (
        v(),
        prop::array::uniform3(-170.0f32..170.0),
        prop::array::uniform3(0.1f32..3.0),
    )
        .prop_map(|(t, r, s)| Transform {
            translation: t.into(),
            rotation_deg: r.into(),
            scale: s.into(),
        })
}

/// Sorted unique frames starting at 0.
fn frames(max_len: usize) -> impl Strategy<Value = Vec<u32>> {
    prop::collection::btree_set(1u32..200, 0..max_len)
        .prop_map(|s| std::iter::once(0).chain(s).collect())
}

fn keys_and_values(max_len: usize) -> impl Strategy<Value = (Vec<u32>, Vec<Transform>)> {
    frames(max_len).prop_flat_map(|f| {
        let n = f.len();
        (Just(f), prop::collection::vec(transform(), n))
    })
}

/// ½ [1 t t² t³] M [P0 P1 P2 P3]ᵀ, written as the spec writes it, with glam
/// matrices (rows of M as given in §2.2.2).
fn spec_catmull_rom(p: [Vec3; 4], t: f32) -> Vec3 {
    let m = Mat4::from_cols_array_2d(&[
        [0.0, -1.0, 2.0, -1.0],
        [2.0, 0.0, -5.0, 3.0],
        [0.0, 1.0, 4.0, -3.0],
        [0.0, 0.0, -1.0, 1.0],
    ]); // columns; row r is [0,2,0,0], [-1,0,1,0], [2,-5,4,-1], [-1,3,-3,1]
    let tv = Vec4::new(1.0, t, t * t, t * t * t);
    let w = m.transpose() * tv * 0.5; // (tᵀ M)ᵀ = Mᵀ t
    p[0] * w.x + p[1] * w.y + p[2] * w.z + p[3] * w.w
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps * (1.0 + a.abs().max_element().max(b.abs().max_element()))
}

proptest! {
    #[test]
    fn keyframes_come_back_bit_exact((f, v) in keys_and_values(6)) {
        let tl = timeline(&f, &v);
        for mode in MODES {
            for (i, &frame) in f.iter().enumerate() {
                let s = tl.transforms_at(frame, mode);
                prop_assert_eq!(s[0], v[i]);
                prop_assert_eq!(s[1], v[(i + 1) % v.len()]);
            }
        }
    }

    #[test]
    fn past_the_last_keyframe_it_holds((f, v) in keys_and_values(5), extra in 1u32..1000) {
        let tl = timeline(&f, &v);
        let last = *f.last().unwrap();
        for mode in MODES {
            prop_assert_eq!(tl.transforms_at(last + extra, mode), tl.transforms_at(last, mode));
        }
    }

    #[test]
    fn cubic_is_the_spec_matrix_with_the_spec_control_points((f, v) in keys_and_values(6), pick in 0.0f64..1.0) {
        prop_assume!(f.len() >= 2);
        let tl = timeline(&f, &v);
        // a frame strictly between two keyframes
        let seg = ((f.len() - 1) as f64 * pick) as usize;
        let (x1, x2) = (f[seg], f[seg + 1]);
        prop_assume!(x2 - x1 >= 2);
        let x = x1 + 1 + ((x2 - x1 - 2) as f64 * pick) as u32;
        let i0 = seg.saturating_sub(1);
        let i3 = (seg + 2).min(f.len() - 1);
        let p = [i0, seg, seg + 1, i3].map(|i| v[i].translation);
        let t = (x - x1) as f32 / (x2 - x1) as f32;
        let got = tl.sample(x, Interpolation::Cubic)[0].translation;
        prop_assert!(close(got, spec_catmull_rom(p, t), 1e-5), "{got} vs {}", spec_catmull_rom(p, t));
        // linear uses the same x1, x2
        let lin = tl.sample(x, Interpolation::Linear)[0].translation;
        prop_assert!(close(lin, p[1].lerp(p[2], t), 1e-5));
        // scale follows the same rule
        let ps = [i0, seg, seg + 1, i3].map(|i| v[i].scale);
        prop_assert!(close(tl.sample(x, Interpolation::Cubic)[0].scale, spec_catmull_rom(ps, t), 1e-5));
    }

    #[test]
    fn rotation_is_slerp_between_x1_and_x2_in_both_modes((f, v) in keys_and_values(5), x in 1u32..200) {
        let tl = timeline(&f, &v);
        prop_assume!(!f.contains(&x) && x < *f.last().unwrap());
        let i2 = f.iter().position(|&k| k > x).unwrap();
        let t = (x - f[i2 - 1]) as f32 / (f[i2] - f[i2 - 1]) as f32;
        let want = slerp(v[i2 - 1].rotation(), v[i2].rotation(), t);
        for mode in MODES {
            let got = tl.sample(x, mode)[0].rotation;
            prop_assert!(got.dot(want).abs() > 1.0 - 1e-6);
        }
    }

    #[test]
    fn slerp_has_unit_norm_fixed_ends_and_constant_speed(
        a in prop::array::uniform3(-3.0f32..3.0), b in prop::array::uniform3(-3.0f32..3.0), t in 0.0f32..1.0
    ) {
        let (qa, qb) = (euler_to_quat(a.into()), euler_to_quat(b.into()));
        let q = slerp(qa, qb, t);
        prop_assert!((q.length() - 1.0).abs() < 1e-5);
        prop_assert!(slerp(qa, qb, 0.0).dot(qa).abs() > 1.0 - 1e-6);
        prop_assert!(slerp(qa, qb, 1.0).dot(qb).abs() > 1.0 - 1e-6);
        let total = qa.angle_between(qb);
        prop_assume!(total > 0.05);
        // angle_between is the rotation angle (2x the quaternion arc), <= π: shortest path
        prop_assert!(total <= std::f32::consts::PI + 1e-4);
        prop_assert!((qa.angle_between(q) - t * total).abs() < 2e-3, "{} vs {}", qa.angle_between(q), t * total);
        prop_assert!((q.angle_between(qb) - (1.0 - t) * total).abs() < 2e-3);
    }

    #[test]
    fn euler_round_trips_away_from_gimbal_lock(a in -179.0f32..179.0, b in -85.0f32..85.0, c in -179.0f32..179.0) {
        let e = Vec3::new(a, b, c) * DEG;
        let back = quat_to_euler(euler_to_quat(e));
        prop_assert!((back - e).abs().max_element() < 1e-3, "{e} -> {back}");
    }

    #[test]
    fn euler_at_gimbal_lock_keeps_the_rotation(a in -179.0f32..179.0, c in -179.0f32..179.0, up in any::<bool>()) {
        let b = if up { 90.0f32 } else { -90.0 };
        let q = euler_to_quat(Vec3::new(a, b, c) * DEG);
        let e = quat_to_euler(q);
        prop_assert!(e.is_finite());
        prop_assert!(((e.y / DEG).abs() - 90.0).abs() < 0.1);
        prop_assert!(euler_to_quat(e).dot(q).abs() > 1.0 - 1e-5);
    }

    #[test]
    fn model_matrix_is_t_rz_ry_rx_s(tr in transform()) {
        let r = tr.rotation_deg * DEG;
        let want = Mat4::from_translation(tr.translation)
            * Mat4::from_rotation_z(r.z) * Mat4::from_rotation_y(r.y) * Mat4::from_rotation_x(r.x)
            * Mat4::from_scale(tr.scale);
        prop_assert!(tr.matrix().abs_diff_eq(want, 1e-4), "{:?} vs {want:?}", tr.matrix());
    }

    #[test]
    fn world_is_parent_times_local((f, v) in keys_and_values(4), x in 0u32..220) {
        let tl = timeline(&f, &v);
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, x, Interpolation::Cubic);
        let s = tl.sample(x, Interpolation::Cubic);
        let local = |i: usize| Mat4::from_scale_rotation_translation(s[i].scale, s[i].rotation, s[i].translation);
        prop_assert!(pose.world(0).abs_diff_eq(local(0), 1e-4));
        prop_assert!(pose.world(1).abs_diff_eq(local(0) * local(1), 1e-3));
    }

    #[test]
    fn one_node_samples_exactly_as_the_whole_scene((f, v) in keys_and_values(6), x in 0u32..220) {
        let tl = timeline(&f, &v);
        for mode in MODES {
            let all = tl.sample(x, mode);
            for (n, want) in all.iter().enumerate() {
                prop_assert_eq!(&tl.sample_node(n, x, mode), want);
            }
        }
    }

    #[test]
    fn overrides_replace_one_local_transform_and_move_its_children(
        (f, v) in keys_and_values(4), x in 0u32..220, edit in transform()
    ) {
        let tl = timeline(&f, &v);
        let mut plain = Pose::new(tl.scene());
        plain.update(&tl, x, Interpolation::Cubic);
        // No overrides: exactly the plain pose.
        let mut pose = Pose::new(tl.scene());
        pose.update_with(&tl, x, Interpolation::Cubic, &Overrides::NONE);
        prop_assert_eq!(pose.world(0), plain.world(0));
        prop_assert_eq!(pose.world(1), plain.world(1));
        // The root edited: its world is the edit, the child rides along.
        let mut o = Overrides::default();
        o.set(0, edit);
        pose.update_with(&tl, x, Interpolation::Cubic, &o);
        prop_assert!(pose.world(0).abs_diff_eq(edit.matrix(), 1e-4));
        let child_local = plain.world(0).inverse() * plain.world(1);
        prop_assert!(pose.world(1).abs_diff_eq(edit.matrix() * child_local, 1e-2));
    }
}

#[test]
fn catmull_rom_tangents_at_the_knots_are_half_the_chord() {
    // dP/dt at t = 0 is 0.5 (P_i - P_{i-2}) and at t = 1 it is 0.5 (P_{i+1} - P_{i-1}).
    let p = [1.0f32, 4.0, -2.0, 7.0];
    let curve = |t: f32| {
        let w = catmull_rom_weights(t);
        (0..4).map(|k| w[k] * p[k]).sum::<f32>()
    };
    // second-order one-sided differences
    let h = 1e-2;
    let d0 = (-3.0 * curve(0.0) + 4.0 * curve(h) - curve(2.0 * h)) / (2.0 * h);
    let d1 = (3.0 * curve(1.0) - 4.0 * curve(1.0 - h) + curve(1.0 - 2.0 * h)) / (2.0 * h);
    assert!((d0 - 0.5 * (p[2] - p[0])).abs() < 1e-2, "{d0}");
    assert!((d1 - 0.5 * (p[3] - p[1])).abs() < 1e-2, "{d1}");
    assert_eq!(curve(0.0), p[1]);
    assert_eq!(curve(1.0), p[2]);
}

fn at(x: f32) -> Transform {
    Transform {
        translation: Vec3::new(x, 0.0, 0.0),
        ..Transform::default()
    }
}

fn x_at(tl: &Timeline, frame: u32, mode: Interpolation) -> f32 {
    tl.sample(frame, mode)[0].translation.x
}

#[test]
fn one_keyframe_holds_everywhere() {
    let tl = timeline(&[0], &[at(3.0)]);
    for mode in MODES {
        for f in [0, 1, 50, 10_000] {
            assert_eq!(x_at(&tl, f, mode), 3.0);
        }
    }
}

#[test]
fn two_keyframes_use_p0_p0_p1_p1() {
    let tl = timeline(&[0, 10], &[at(0.0), at(10.0)]);
    // Catmull-Rom with P0,P0,P1,P1 at t = 0.3: ½(2 P0 + (P1 - P0) t + ... )
    let want = spec_catmull_rom(
        [Vec3::ZERO, Vec3::ZERO, Vec3::X * 10.0, Vec3::X * 10.0],
        0.3,
    )
    .x;
    assert!((x_at(&tl, 3, Interpolation::Cubic) - want).abs() < 1e-5);
    assert!((x_at(&tl, 3, Interpolation::Linear) - 3.0).abs() < 1e-5);
    assert_eq!(x_at(&tl, 25, Interpolation::Cubic), 10.0);
}

#[test]
fn three_keyframes_use_the_spec_example() {
    // P0 < x < P1 gives control points P0, P0, P1, P2 (spec §2.2.3).
    let tl = timeline(&[0, 10, 20], &[at(0.0), at(5.0), at(-5.0)]);
    let p = [0.0, 0.0, 5.0, -5.0].map(|x| Vec3::X * x);
    assert!((x_at(&tl, 4, Interpolation::Cubic) - spec_catmull_rom(p, 0.4).x).abs() < 1e-5);
    let p = [0.0, 5.0, -5.0, -5.0].map(|x| Vec3::X * x);
    assert!((x_at(&tl, 17, Interpolation::Cubic) - spec_catmull_rom(p, 0.7).x).abs() < 1e-5);
}

#[test]
fn four_keyframes_use_all_four() {
    let tl = timeline(&[0, 4, 12, 20], &[at(1.0), at(2.0), at(8.0), at(3.0)]);
    let p = [1.0, 2.0, 8.0, 3.0].map(|x| Vec3::X * x);
    assert!((x_at(&tl, 10, Interpolation::Cubic) - spec_catmull_rom(p, 0.75).x).abs() < 1e-5);
    assert!((x_at(&tl, 10, Interpolation::Linear) - (2.0 + 0.75 * 6.0)).abs() < 1e-5);
}

#[test]
fn frame_zero_cannot_be_removed_and_others_can() {
    let mut tl = timeline(&[0, 10], &[at(0.0), at(1.0)]);
    assert_eq!(
        tl.remove_keyframe(0).unwrap_err().to_string(),
        "frame 0 is the first keyframe and cannot be removed"
    );
    assert!(tl.remove_keyframe(7).is_err());
    tl.remove_keyframe(10).unwrap();
    assert_eq!(tl.frames(), &[0]);
}

#[test]
fn adding_at_an_existing_frame_replaces_it() {
    let mut tl = timeline(&[0, 10], &[at(0.0), at(1.0)]);
    tl.set_keyframe(10, vec![at(9.0), at(9.0)]).unwrap();
    assert_eq!(tl.frames(), &[0, 10]);
    assert_eq!(x_at(&tl, 10, Interpolation::Linear), 9.0);
}

/// Change of per-frame velocity across frame `k` (a discrete second difference).
fn velocity_jump(tl: &Timeline, k: u32) -> f32 {
    let x = |f| x_at(tl, f, Interpolation::Cubic);
    ((x(k + 1) - x(k)) - (x(k) - x(k - 1))).abs()
}

#[test]
fn time_aware_tangents_keep_velocity_continuous_on_uneven_keys() {
    // Keys 10 frames apart, then 200 apart: the uniform spline's tangent at
    // frame 20 is far too steep for the long segment, so the velocity jumps there.
    let mut tl = timeline(&[0, 10, 20, 220], &[at(0.0), at(10.0), at(20.0), at(30.0)]);
    let uniform = velocity_jump(&tl, 20);
    tl.set_tangents(Tangents::TimeAware);
    let aware = velocity_jump(&tl, 20);
    // Uniform: 1.0 per frame before the key, 0.05 after. Time-aware: 0.525 on
    // both sides, less the curvature of one frame.
    assert!(uniform > 0.8, "uniform jump {uniform}");
    assert!(aware < 0.1, "time-aware jump {aware}");
    // Both still pass through the keys.
    assert_eq!(x_at(&tl, 20, Interpolation::Cubic), 20.0);
    // On evenly spaced keys the two agree.
    let even = timeline(&[0, 10, 20, 30], &[at(0.0), at(4.0), at(1.0), at(9.0)]);
    let mut even_aware = even.clone();
    even_aware.set_tangents(Tangents::TimeAware);
    for f in 0..=40 {
        let (a, b) = (
            x_at(&even, f, Interpolation::Cubic),
            x_at(&even_aware, f, Interpolation::Cubic),
        );
        assert!((a - b).abs() < 1e-4, "frame {f}: {a} vs {b}");
    }
}

#[test]
fn linear_weights_are_plain_lerp() {
    assert_eq!(linear_weights(0.25), [0.0, 0.75, 0.25, 0.0]);
}

#[test]
fn sampled_euler_matches_the_quaternion() {
    let tl = timeline(
        &[0, 10],
        &[
            Transform {
                rotation_deg: Vec3::new(10.0, 20.0, 30.0),
                ..Transform::default()
            },
            Transform {
                rotation_deg: Vec3::new(-40.0, 5.0, 60.0),
                ..Transform::default()
            },
        ],
    );
    let s = tl.sample(5, Interpolation::Linear)[0];
    let q = euler_to_quat(s.rotation_deg * DEG);
    assert!(q.dot(s.rotation).abs() > 1.0 - 1e-6);
    assert!(s.rotation.is_normalized());
    let _ = Quat::IDENTITY;
}
