//! Every node's interpolation against references written apart from the
//! code, in f64: the spec's control points and Catmull-Rom matrix, the
//! three-point tangents of the time-aware form, the textbook slerp, glam's
//! Euler rotation and matrices. The scene has 70 nodes, so that the
//! timeline's blocks of 64 nodes and lanes of four all have a last,
//! partial one; some nodes turn by less than the slerp fallback's 3.6°.

use glam::{DMat4, DQuat, DVec3, EulerRot, Quat, Vec3};
use inbetween::anim::rotation::{SLERP_LINEAR_THRESHOLD, slerp};
use inbetween::anim::{Interpolation, Pose, Scene, Tangents, Timeline, Transform};

const NODES: usize = 70;
const FRAMES: [u32; 6] = [0, 4, 12, 20, 31, 32];

/// A small deterministic generator.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }

    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

/// Node values per keyframe: keys[k][n]. Every third node turns by under a
/// degree and a half per axis between keys (within the slerp fallback),
/// and every seventh by more than half a turn (the short way round flips).
fn values() -> Vec<Vec<Transform>> {
    let mut rng = Lcg(7);
    let base: Vec<Transform> = (0..NODES)
        .map(|_| Transform {
            translation: rng.vec(-5.0, 5.0),
            rotation_deg: rng.vec(-170.0, 170.0),
            scale: rng.vec(0.2, 3.0),
        })
        .collect();
    FRAMES
        .iter()
        .map(|_| {
            base.iter()
                .enumerate()
                .map(|(n, b)| {
                    let turn = match n {
                        n if n % 3 == 0 => rng.vec(-0.6, 0.6),
                        n if n % 7 == 0 => rng.vec(-200.0, 200.0),
                        _ => rng.vec(-60.0, 60.0),
                    };
                    Transform {
                        translation: b.translation + rng.vec(-3.0, 3.0),
                        rotation_deg: b.rotation_deg + turn,
                        scale: b.scale * rng.range(0.5, 1.5),
                    }
                })
                .collect()
        })
        .collect()
}

/// Chains of five: node n hangs off n - 1 unless n is a multiple of five.
fn parent(n: usize) -> Option<usize> {
    (!n.is_multiple_of(5)).then(|| n - 1)
}

fn timeline(keys: &[Vec<Transform>], tangents: Tangents) -> Timeline {
    let mut scene = Scene::new();
    for n in 0..NODES {
        scene.add(&format!("n{n}"), parent(n), None).unwrap();
    }
    let mut tl = Timeline::new(scene, keys[0].clone()).unwrap();
    for (&f, key) in FRAMES.iter().zip(keys).skip(1) {
        tl.set_keyframe(f, key.clone()).unwrap();
    }
    tl.set_tangents(tangents);
    tl
}

fn d3(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// q = qz * qy * qx from Euler degrees, by glam (not our expansion).
fn rotation(t: &Transform) -> DQuat {
    let r = d3(t.rotation_deg) * (std::f64::consts::PI / 180.0);
    DQuat::from_euler(EulerRot::ZYX, r.z, r.y, r.x)
}

/// The textbook slerp along the shorter arc, in f64.
fn textbook_slerp(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let (b, cos) = if a.dot(b) < 0.0 {
        (-b, -a.dot(b))
    } else {
        (b, a.dot(b))
    };
    let theta = cos.min(1.0).acos();
    if theta < 1e-9 {
        return a;
    }
    (a * ((1.0 - t) * theta).sin() + b * (t * theta).sin()) * (1.0 / theta.sin())
}

/// Control keys (spec §2.2.3) among `frames` and t for `frame`, or the key
/// it sits on (indices into `frames`).
fn controls(frames: &[u32], frame: u32) -> Result<usize, ([usize; 4], f64)> {
    let last = frames.len() - 1;
    if let Some(k) = frames.iter().position(|&f| f == frame) {
        return Ok(k);
    }
    if frame > frames[last] {
        return Ok(last);
    }
    let i2 = frames.iter().position(|&f| f > frame).unwrap();
    let i1 = i2 - 1;
    let t = (frame - frames[i1]) as f64 / (frames[i2] - frames[i1]) as f64;
    Err(([i1.saturating_sub(1), i1, i2, (i2 + 1).min(last)], t))
}

/// Translation or scale at t from the control points: linear, the spec's
/// matrix ½[1 t t² t³]M, or Hermite with three-point tangents scaled by the
/// frame gaps (a repeated end counting as one more gap of the same size).
fn curve(p: [DVec3; 4], x: [u32; 4], t: f64, mode: Interpolation, tangents: Tangents) -> DVec3 {
    match (mode, tangents) {
        (Interpolation::Linear, _) => p[1] + (p[2] - p[1]) * t,
        (Interpolation::Cubic, Tangents::Uniform) => {
            let m = [
                [0.0, 2.0, 0.0, 0.0],
                [-1.0, 0.0, 1.0, 0.0],
                [2.0, -5.0, 4.0, -1.0],
                [-1.0, 3.0, -3.0, 1.0],
            ];
            let tv = [1.0, t, t * t, t * t * t];
            (0..4)
                .map(|k| p[k] * (0.5 * (0..4).map(|r| tv[r] * m[r][k]).sum::<f64>()))
                .sum()
        }
        (Interpolation::Cubic, Tangents::TimeAware) => {
            let h = (x[2] - x[1]) as f64;
            let h0 = if x[0] == x[1] {
                h
            } else {
                (x[1] - x[0]) as f64
            };
            let h3 = if x[3] == x[2] {
                h
            } else {
                (x[3] - x[2]) as f64
            };
            // Slopes per frame on each side (a repeated end point has none).
            let s = (p[2] - p[1]) / h;
            let s0 = (p[1] - p[0]) / h0;
            let s3 = (p[3] - p[2]) / h3;
            let m1 = (s + s0) * 0.5 * h;
            let m2 = (s3 + s) * 0.5 * h;
            let (t2, t3) = (t * t, t * t * t);
            p[1] * (2.0 * t3 - 3.0 * t2 + 1.0)
                + m1 * (t3 - 2.0 * t2 + t)
                + p[2] * (-2.0 * t3 + 3.0 * t2)
                + m2 * (t3 - t2)
        }
    }
}

/// The reference local transform of node `n` at `frame`: (translation, rotation, scale).
fn reference(
    keys: &[Vec<Transform>],
    n: usize,
    frame: u32,
    mode: Interpolation,
    tangents: Tangents,
) -> (DVec3, DQuat, DVec3) {
    let own: Vec<(u32, Transform)> = FRAMES.iter().zip(keys).map(|(&f, k)| (f, k[n])).collect();
    reference_of(&own, frame, mode, tangents)
}

/// The reference local transform at `frame` of a node keyed at `own`
/// (frame, transform), frames ascending: its own keys only.
fn reference_of(
    own: &[(u32, Transform)],
    frame: u32,
    mode: Interpolation,
    tangents: Tangents,
) -> (DVec3, DQuat, DVec3) {
    let frames: Vec<u32> = own.iter().map(|k| k.0).collect();
    match controls(&frames, frame) {
        Ok(k) => {
            let t = &own[k].1;
            (d3(t.translation), rotation(t), d3(t.scale))
        }
        Err((idx, t)) => {
            let x = idx.map(|i| frames[i]);
            let tr = idx.map(|i| d3(own[i].1.translation));
            let sc = idx.map(|i| d3(own[i].1.scale));
            let r = textbook_slerp(rotation(&own[idx[1]].1), rotation(&own[idx[2]].1), t);
            (
                curve(tr, x, t, mode, tangents),
                r,
                curve(sc, x, t, mode, tangents),
            )
        }
    }
}

fn assert_vec_close(got: Vec3, want: DVec3, eps: f64, what: &str) {
    let err = (d3(got) - want).abs().max_element();
    assert!(
        err <= eps * (1.0 + want.abs().max_element()),
        "{what}: {got} vs {want} ({err:e})"
    );
}

/// Same rotation, component by component (q and -q are the same rotation).
fn assert_quat_close(got: Quat, want: DQuat, eps: f64, what: &str) {
    let got = got.as_dquat();
    let err = (got - want).length().min((got + want).length());
    assert!(err <= eps, "{what}: {got} vs {want} ({err:e})");
}

#[test]
fn every_node_interpolates_as_the_references_say() {
    let keys = values();
    // Some nodes turn within the fallback, some past it, some the long way.
    let cosines: Vec<f64> = (0..NODES)
        .map(|n| rotation(&keys[1][n]).dot(rotation(&keys[2][n])))
        .collect();
    let fallback = SLERP_LINEAR_THRESHOLD as f64;
    assert!(cosines.iter().filter(|c| c.abs() > fallback).count() >= 10);
    assert!(cosines.iter().filter(|c| c.abs() < 0.99).count() >= 30);
    assert!(cosines.iter().any(|c| *c < 0.0));
    for tangents in [Tangents::Uniform, Tangents::TimeAware] {
        let tl = timeline(&keys, tangents);
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            for frame in 0..=36 {
                let all = tl.sample(frame, mode);
                assert_eq!(all.len(), NODES);
                for (n, s) in all.iter().enumerate() {
                    let what = format!("{tangents:?} {mode:?} frame {frame} node {n}");
                    let (t, r, sc) = reference(&keys, n, frame, mode, tangents);
                    assert_vec_close(s.translation, t, 2e-6, &format!("{what} translation"));
                    assert_vec_close(s.scale, sc, 2e-6, &format!("{what} scale"));
                    assert_quat_close(s.rotation, r, 2e-6, &format!("{what} rotation"));
                    // The Euler angles given out describe the same rotation.
                    let back = rotation(&Transform {
                        rotation_deg: s.rotation_deg,
                        ..Transform::default()
                    });
                    // Within 0.08° of ±90° pitch the angles are snapped to
                    // the lock (src/anim/rotation.rs), by design.
                    let sin_pitch = 2.0 * (r.w * r.y - r.z * r.x);
                    let eps = if sin_pitch.abs() > 1.0 - 1e-5 {
                        2e-3
                    } else {
                        2e-5
                    };
                    assert_quat_close(back.as_quat(), r, eps, &format!("{what} euler"));
                    // One node alone is sampled bit for bit as the whole scene.
                    assert_eq!(&tl.sample_node(n, frame, mode), s, "{what}");
                }
            }
        }
    }
}

/// Keys per node: each node keyed at frames of its own (frame 0 and a
/// random subset of the others, some of them at frames no other node has),
/// each sampled through its own keys only, against the same references.
#[test]
fn every_node_with_keys_of_its_own_interpolates_as_the_references_say() {
    let keys = values();
    let mut rng = Lcg(11);
    let extra = [2u32, 7, 26, 40];
    for round in 0..4 {
        // Per node: its own (frame, transform) keys, frame 0 always.
        let own: Vec<Vec<(u32, Transform)>> = (0..NODES)
            .map(|n| {
                let mut k = vec![(0, keys[0][n])];
                for (i, &f) in FRAMES.iter().enumerate().skip(1) {
                    if rng.next() < 0.5 {
                        k.push((f, keys[i][n]));
                    }
                }
                for &f in &extra {
                    if rng.next() < 0.2 {
                        let at = keys[(f as usize) % FRAMES.len()][n];
                        k.push((f, at));
                    }
                }
                k.sort_by_key(|k| k.0);
                k
            })
            .collect();
        for tangents in [Tangents::Uniform, Tangents::TimeAware] {
            let mut tl = timeline(&[keys[0].clone()], tangents);
            for (n, k) in own.iter().enumerate() {
                for &(f, t) in &k[1..] {
                    tl.key_nodes(f, &[(n, t)]).unwrap();
                }
            }
            assert!(tl.has_partial_keys(), "round {round}");
            for mode in [Interpolation::Linear, Interpolation::Cubic] {
                for frame in 0..=44 {
                    let all = tl.sample(frame, mode);
                    for (n, s) in all.iter().enumerate() {
                        let what =
                            format!("round {round} {tangents:?} {mode:?} frame {frame} node {n}");
                        let (t, r, sc) = reference_of(&own[n], frame, mode, tangents);
                        assert_vec_close(s.translation, t, 2e-6, &format!("{what} translation"));
                        assert_vec_close(s.scale, sc, 2e-6, &format!("{what} scale"));
                        assert_quat_close(s.rotation, r, 2e-6, &format!("{what} rotation"));
                        assert_eq!(&tl.sample_node(n, frame, mode), s, "{what}");
                    }
                }
            }
        }
    }
}

/// Kochanek-Bartels, from the 1984 paper's tangents written out in f64:
/// TS = (1−t)(1+c)(1+b)/2 (P − P₋) + (1−t)(1−c)(1−b)/2 (P₊ − P) leaving a
/// key, TD = (1−t)(1−c)(1+b)/2 (P − P₋) + (1−t)(1+c)(1−b)/2 (P₊ − P)
/// arriving; with time-aware spacing each chord as a slope times the
/// segment's frames. An end key repeats (the spec's corner case).
fn kb(p: [DVec3; 4], x: [u32; 4], t: f64, from: [f64; 3], to: [f64; 3], time_aware: bool) -> DVec3 {
    let h = (x[2] - x[1]) as f64;
    let gap = |a: u32, b: u32| if a == b { h } else { (b - a) as f64 };
    // The chords on either side of each key, in value per segment.
    let (before1, after1, before2, after2) = if time_aware {
        (
            (p[1] - p[0]) / gap(x[0], x[1]) * h,
            p[2] - p[1],
            p[2] - p[1],
            (p[3] - p[2]) / gap(x[2], x[3]) * h,
        )
    } else {
        (p[1] - p[0], p[2] - p[1], p[2] - p[1], p[3] - p[2])
    };
    let [tt, c, b] = from;
    let m1 = before1 * ((1.0 - tt) * (1.0 + c) * (1.0 + b) / 2.0)
        + after1 * ((1.0 - tt) * (1.0 - c) * (1.0 - b) / 2.0);
    let [tt, c, b] = to;
    let m2 = before2 * ((1.0 - tt) * (1.0 - c) * (1.0 + b) / 2.0)
        + after2 * ((1.0 - tt) * (1.0 + c) * (1.0 - b) / 2.0);
    let (t2, t3) = (t * t, t * t * t);
    p[1] * (2.0 * t3 - 3.0 * t2 + 1.0)
        + m1 * (t3 - 2.0 * t2 + t)
        + p[2] * (-2.0 * t3 + 3.0 * t2)
        + m2 * (t3 - t2)
}

/// Per-key tension, continuity, bias and holds against [`kb`]: every node
/// keyed at every frame of FRAMES with a random shape (some the default,
/// some holds), uniform and time-aware, cubic (and linear, where only the
/// hold applies); rotations slerp (TCB shapes squad only).
#[test]
fn tension_continuity_bias_and_holds_follow_the_references() {
    use inbetween::anim::KeyShape;
    let keys = values();
    let mut rng = Lcg(5);
    let shapes: Vec<Vec<KeyShape>> = FRAMES
        .iter()
        .map(|_| {
            (0..NODES)
                .map(|_| match (rng.next() * 5.0) as u32 {
                    0 => KeyShape::DEFAULT,
                    1 => KeyShape {
                        hold: true,
                        ..KeyShape::DEFAULT
                    },
                    _ => KeyShape {
                        tension: rng.range(-1.0, 1.0),
                        continuity: rng.range(-1.0, 1.0),
                        bias: rng.range(-1.0, 1.0),
                        hold: false,
                    },
                })
                .collect()
        })
        .collect();
    let tcb = |s: &KeyShape| [s.tension, s.continuity, s.bias].map(|v| v as f64);
    for tangents in [Tangents::Uniform, Tangents::TimeAware] {
        let mut tl = timeline(&keys, tangents);
        for (k, &f) in FRAMES.iter().enumerate() {
            for (n, &shape) in shapes[k].iter().enumerate() {
                tl.set_key_shape(f, n, shape).unwrap();
            }
        }
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            for frame in 0..=36 {
                let all = tl.sample(frame, mode);
                for (n, s) in all.iter().enumerate() {
                    let what = format!("{tangents:?} {mode:?} frame {frame} node {n}");
                    let (t, r, sc) = match controls(&FRAMES, frame) {
                        Err((idx, _)) if shapes[idx[1]][n].hold => {
                            reference(&keys, n, FRAMES[idx[1]], mode, tangents)
                        }
                        Err((idx, t)) if mode == Interpolation::Cubic => {
                            let x = idx.map(|i| FRAMES[i]);
                            let (from, to) = (tcb(&shapes[idx[1]][n]), tcb(&shapes[idx[2]][n]));
                            let ta = tangents == Tangents::TimeAware;
                            let tr = idx.map(|i| d3(keys[i][n].translation));
                            let scl = idx.map(|i| d3(keys[i][n].scale));
                            let (_, r, _) = reference(&keys, n, frame, mode, tangents);
                            (kb(tr, x, t, from, to, ta), r, kb(scl, x, t, from, to, ta))
                        }
                        _ => reference(&keys, n, frame, mode, tangents),
                    };
                    assert_vec_close(s.translation, t, 2e-6, &format!("{what} translation"));
                    assert_vec_close(s.scale, sc, 2e-6, &format!("{what} scale"));
                    assert_quat_close(s.rotation, r, 2e-6, &format!("{what} rotation"));
                }
            }
        }
    }
}

/// Default shapes leave the curve as it was, bit for bit: shaping one node's
/// key changes nothing for the others, and a shape set back to the default
/// gives the old timeline back.
#[test]
fn a_default_shape_changes_nothing() {
    use inbetween::anim::KeyShape;
    let keys = values();
    let plain = timeline(&keys, Tangents::TimeAware);
    let mut shaped = plain.clone();
    let bent = KeyShape {
        tension: 0.5,
        ..KeyShape::DEFAULT
    };
    shaped.set_key_shape(FRAMES[2], 3, bent).unwrap();
    assert!(shaped.has_key_shapes());
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        for frame in 0..=36 {
            let (a, b) = (plain.sample(frame, mode), shaped.sample(frame, mode));
            for n in (0..NODES).filter(|&n| n != 3) {
                assert_eq!(a[n], b[n], "{mode:?} frame {frame} node {n}");
            }
        }
    }
    assert_ne!(
        plain.sample(FRAMES[2] + 2, Interpolation::Cubic)[3],
        shaped.sample(FRAMES[2] + 2, Interpolation::Cubic)[3]
    );
    shaped
        .set_key_shape(FRAMES[2], 3, KeyShape::DEFAULT)
        .unwrap();
    assert!(!shaped.has_key_shapes());
    assert_eq!(shaped, plain);
}

/// On a keyframe, every node's stored transform comes back as it was.
#[test]
fn on_a_keyframe_every_node_comes_back_bit_for_bit() {
    let keys = values();
    let tl = timeline(&keys, Tangents::TimeAware);
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        for (k, &f) in FRAMES.iter().enumerate() {
            assert_eq!(tl.transforms_at(f, mode), keys[k], "frame {f}");
        }
        assert_eq!(tl.transforms_at(1000, mode), keys[FRAMES.len() - 1]);
    }
}

/// World matrices: each node's is its parent's times its own T·R·S, all
/// from the references, the chains five deep.
#[test]
fn every_world_matrix_is_the_chain_of_reference_locals() {
    let keys = values();
    let tl = timeline(&keys, Tangents::Uniform);
    let mut pose = Pose::new(tl.scene());
    for frame in [0, 2, 9, 25, 31, 40] {
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            pose.update(&tl, frame, mode);
            let mut world: Vec<DMat4> = Vec::with_capacity(NODES);
            for n in 0..NODES {
                let (t, r, s) = reference(&keys, n, frame, mode, Tangents::Uniform);
                let local = DMat4::from_scale_rotation_translation(s, r, t);
                let w = parent(n).map_or(local, |p| world[p] * local);
                world.push(w);
                let got = pose.world(n).as_dmat4();
                let err = (got - w)
                    .to_cols_array()
                    .iter()
                    .map(|e| e.abs())
                    .fold(0.0, f64::max);
                let scale = w
                    .to_cols_array()
                    .iter()
                    .map(|e| e.abs())
                    .fold(1.0, f64::max);
                assert!(
                    err <= 1e-5 * scale,
                    "{mode:?} frame {frame} node {n}: {err:e} of {scale}"
                );
            }
        }
    }
}

/// The fallback for nearly equal rotations, which blends linearly and
/// normalises, against the textbook slerp: a weight off by t (1 + t instead
/// of 1 - t) moves the result by a quarter of the gap at t = ½, far beyond
/// these tolerances. Its threshold |cos| > 0.9995 on the quaternion dot
/// product is a rotation angle of 2·acos(0.9995) ≈ 3.62°.
#[test]
fn the_slerp_fallback_follows_the_arc() {
    let angle = 2.0 * (SLERP_LINEAR_THRESHOLD as f64).acos();
    assert!(
        (angle.to_degrees() - 3.62).abs() < 0.01,
        "{}",
        angle.to_degrees()
    );
    let axis = DVec3::new(0.3, -0.8, 0.5).normalize();
    let start = DQuat::from_euler(EulerRot::ZYX, 0.4, -0.7, 1.1);
    for degrees in [0.01, 0.5, 2.0, 3.6, 3.65, 5.0] {
        let turn = DQuat::from_axis_angle(axis, f64::to_radians(degrees));
        let (a, b) = (start, turn * start);
        for flip in [1.0, -1.0] {
            let b = b * flip; // the same rotation, the long way round as a quaternion
            for i in 0..=8 {
                let t = i as f64 / 8.0;
                let want = textbook_slerp(a, b, t);
                let got = slerp(a.as_quat(), b.as_quat(), t as f32);
                assert_quat_close(got, want, 1e-6, &format!("{degrees}° {flip} t = {t}"));
                assert!((got.length() - 1.0).abs() < 1e-6);
            }
        }
    }
}
