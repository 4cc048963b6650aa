//! CUBICSPLINE outputs that are our curves exactly: per key the Hermite
//! in- and out-tangents of our Catmull-Rom or Kochanek-Bartels (the
//! tangent rule is the core's, [`chord_scales`]), for translation and scale
//! and, three targets at a time, for morph weights.

use glam::Vec3;

use super::keys::KeysWithHoldEnds;
use crate::anim::curve::{KeyShape, Tangents, chord_scales};
use crate::anim::timeline::Timeline;

/// Hermite tangents that make glTF's CUBICSPLINE our Catmull-Rom: for each
/// key, (in-tangent, out-tangent) in value per second.
///
/// For the segment from key k to k+1 our curve is the cubic Hermite with
/// unit-segment tangents M1 = −a·P0 + (a − ½)·P1 + ½·P2 and
/// M2 = −½·P1 + (½ − b)·P2 + b·P3 on the control keys (k−1, k, k+1, k+2;
/// the spec repeats an end key where there is none), with a and b half of
/// [`chord_scales`]: ½ for the spec's uniform tangents, h/(2·h0) and
/// h/(2·h3) for time-aware ones (see
/// [`crate::anim::curve::time_aware_weights`]). glTF evaluates
/// p(s) = h00·v_k + h10·td·b_k + h01·v_{k+1} + h11·td·a_{k+1}, with td the
/// segment's duration in seconds, so b_k = M1 / td and a_{k+1} = M2 / td.
pub(super) fn cubic_tangents(
    values: &[Vec3],
    frames: &[u32],
    times: &[f32],
    tangents: Tangents,
    shapes: &[KeyShape],
) -> Vec<(Vec3, Vec3)> {
    let n = values.len();
    let mut out = vec![(Vec3::ZERO, Vec3::ZERO); n];
    for k in 0..n.saturating_sub(1) {
        let (i0, i1, i2, i3) = (k.saturating_sub(1), k, k + 1, (k + 2).min(n - 1));
        let (from, to) = (&shapes[i1], &shapes[i2]);
        let (r0, r3) = chord_scales(
            [i0, i1, i2, i3].map(|i| frames[i]),
            tangents == Tangents::TimeAware,
        );
        if !(from.is_smooth() && to.is_smooth()) {
            // Kochanek-Bartels: each chord's share as the keys' shapes say
            // (crate::anim::curve::tcb_weights), time-aware chords as slopes.
            let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
            let (a, b) = from.outgoing();
            let (c, d) = to.incoming();
            let m1 = (p1 - p0) * (a * r0) + (p2 - p1) * b;
            let m2 = (p2 - p1) * c + (p3 - p2) * (d * r3);
            let td = times[k + 1] - times[k];
            out[k].1 = m1 / td;
            out[k + 1].0 = m2 / td;
            continue;
        }
        // Catmull-Rom: half of each end chord (exactly ½ for uniform tangents).
        let (a, b) = (0.5 * r0, 0.5 * r3);
        let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
        let m1 = -a * p0 + (a - 0.5) * p1 + 0.5 * p2;
        let m2 = -0.5 * p1 + (0.5 - b) * p2 + b * p3;
        let td = times[k + 1] - times[k];
        out[k].1 = m1 / td;
        out[k + 1].0 = m2 / td;
    }
    out
}

/// A node's weights as CUBICSPLINE (in-tangents, values, out-tangents per
/// key), our Catmull-Rom or Kochanek-Bartels curve exactly: the targets
/// three at a time through [`cubic_tangents`] and [`KeysWithHoldEnds::tangents`], whose
/// arithmetic is per component.
pub(super) fn cubic_weights(
    values: &[Vec<f32>],
    gltf_keys: &KeysWithHoldEnds,
    frames: &[u32],
    times: &[f32],
    tl: &Timeline,
    shapes: &[KeyShape],
) -> Vec<Vec<Vec<f32>>> {
    let targets = values.first().map_or(0, Vec::len);
    let mut out = vec![vec![vec![0.0; targets]; 3]; gltf_keys.frames.len()];
    for start in (0..targets).step_by(3) {
        let lane = |v: &Vec<f32>| {
            Vec3::from_array([0, 1, 2].map(|k| v.get(start + k).copied().unwrap_or(0.0)))
        };
        let packed: Vec<Vec3> = values.iter().map(lane).collect();
        let tangents = cubic_tangents(&packed, frames, times, tl.tangents(), shapes);
        for (key, (a, v, o)) in gltf_keys
            .tangents(&packed, &tangents, tl.fps())
            .into_iter()
            .enumerate()
        {
            for k in 0..3.min(targets - start) {
                out[key][0][start + k] = a[k];
                out[key][1][start + k] = v[k];
                out[key][2][start + k] = o[k];
            }
        }
    }
    out
}
