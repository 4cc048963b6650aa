//! Sampling the timeline at a frame: where a frame falls among a node's
//! keys and the weights there, the nodes' local transforms (rotations a
//! block at a time, four lanes per step), one node alone, the animated
//! camera, and the squad controls a pose keeps between frames of a segment.

use std::sync::Arc;

use glam::{Quat, Vec3, Vec3A, Vec4};

use super::keyframe::Keyframe;
use super::{Sample, Timeline};
use crate::anim::curve::{self, Interpolation, RotationCurve, Span, Tangents, Weights};
use crate::anim::rotation::{
    SQUAD_BLOCK, Squad, quat_to_euler_deg, slerp, slerp_weights, squad_control,
    squad_control_shaped, squad_into,
};
use crate::anim::scene::Transform;
use crate::anim::stage_spec::CameraSpec;

/// Where a frame falls for one node: on key index `i` of `Timeline::keys`,
/// or between four control keys (indices into `Timeline::keys`, their
/// frames), with the weights for translation and scale and slerp's t.
pub(super) enum NodeSpan {
    Key(usize),
    Between {
        keys: [usize; 4],
        frames: [u32; 4],
        w: Weights,
        t: f32,
    },
}

impl Timeline {
    /// Where `frame` falls and the weights on the four control keyframes for
    /// translation and scale; slerp runs between the middle two at `t`.
    fn weights(
        &self,
        frame: u32,
        mode: Interpolation,
    ) -> Result<usize, ([usize; 4], Weights, f32)> {
        weights_in(&self.frames, frame, mode, self.tangents)
    }

    /// [`Self::weights`] for one node, among its own keys.
    pub(super) fn node_span(&self, node: usize, frame: u32, mode: Interpolation) -> NodeSpan {
        let (frames, keys): (&[u32], Option<&[usize]>) = match self.tracks() {
            Some(t) => (&t.frames[node], Some(&t.keys[node])),
            None => (&self.frames, None),
        };
        let key = |i: usize| keys.map_or(i, |k| k[i]);
        match weights_in(frames, frame, mode, self.tangents) {
            Ok(i) => NodeSpan::Key(key(i)),
            Err((idx, w, t)) => {
                let keys = idx.map(key);
                let frames = idx.map(|i| frames[i]);
                let (from, to) = (
                    self.keys[keys[1]].shape(node),
                    self.keys[keys[2]].shape(node),
                );
                if from.hold {
                    // Held: the key's value until the next key.
                    return NodeSpan::Key(keys[1]);
                }
                let w = if mode == Interpolation::Cubic && !(from.is_smooth() && to.is_smooth()) {
                    let time_aware = self.tangents == Tangents::TimeAware;
                    curve::tcb_weights(frames, t, &from, &to, time_aware)
                } else {
                    w
                };
                NodeSpan::Between { keys, frames, w, t }
            }
        }
    }

    /// Whether rotations between keys use squad at this mode.
    fn squad(&self, mode: Interpolation) -> bool {
        mode == Interpolation::Cubic && self.rotation == RotationCurve::Squad
    }

    /// Squad for one node on the segment `keys[1]` → `keys[2]` (indices into
    /// the keyframes, at `frames`), with the outgoing control of the first
    /// key and the incoming one of the second.
    fn segment_squad(&self, keys: [usize; 4], frames: [u32; 4], node: usize) -> Squad {
        let [i0, i1, i2, i3] = keys;
        let q = |i: usize| self.keys[i].values[node].rotation;
        let gap = |a: usize, b: usize| frames[b] - frames[a];
        let time_aware = self.tangents == Tangents::TimeAware;
        let prev = (i0 != i1).then(|| (q(i0), gap(0, 1)));
        let next = (i3 != i2).then(|| (q(i3), gap(2, 3)));
        let (from, to) = (self.keys[i1].shape(node), self.keys[i2].shape(node));
        let a = if from.is_smooth() {
            squad_control(q(i1), (q(i2), gap(1, 2)), prev, time_aware)
        } else {
            let (a, b) = from.outgoing();
            squad_control_shaped(q(i1), (q(i2), gap(1, 2)), prev, time_aware, (b, a))
        };
        let b = if to.is_smooth() {
            squad_control(q(i2), (q(i1), gap(1, 2)), next, time_aware)
        } else {
            squad_control_shaped(q(i2), (q(i1), gap(1, 2)), next, time_aware, to.incoming())
        };
        Squad::new(q(i1), a, b, q(i2))
    }

    /// Calls `f(node, translation, rotation, scale)` for every node's local
    /// transform at `frame`, in scene order. The shared core of [`Self::sample`]
    /// and pose updates; `cache` keeps squad's controls between calls on the
    /// same segment.
    #[inline]
    pub(crate) fn for_each_local(
        &self,
        frame: u32,
        mode: Interpolation,
        cache: &mut SquadCache,
        mut f: impl FnMut(usize, Vec3A, Quat, Vec3A),
    ) {
        if self.tracks().is_some() {
            // Each node among its own keys.
            for n in 0..self.scene.len() {
                let (translation, rotation, scale) = self.local_node(n, frame, mode);
                f(n, translation, rotation, scale);
            }
            return;
        }
        match self.weights(frame, mode) {
            Ok(i) => {
                for (n, v) in self.keys[i].values.iter().enumerate() {
                    f(n, v.translation, v.rotation, v.scale);
                }
            }
            Err((idx, w, t)) => {
                let len = self.scene.len();
                let [k0, k1, k2, k3] = idx.map(|i| &self.keys[i].values[..len]);
                let squads = self.squad(mode).then(|| cache.squads(self, idx));
                let blend = |a: Vec3A, b: Vec3A, c: Vec3A, d: Vec3A| {
                    a * w[0] + b * w[1] + c * w[2] + d * w[3]
                };
                // Rotations for a block of nodes first, four per step, then
                // blend and hand out each node of the block.
                let mut rot = [Quat::IDENTITY; BLOCK];
                for start in (0..len).step_by(BLOCK) {
                    let end = (start + BLOCK).min(len);
                    let n = end - start;
                    let (q1, q2) = (&k1[start..end], &k2[start..end]);
                    match squads {
                        None => slerp_into(|i| q1[i].rotation, |i| q2[i].rotation, n, t, &mut rot),
                        Some(sq) => squad_into(|i| q1[i].rotation, &sq[start..end], t, &mut rot),
                    }
                    for (j, node) in (start..end).enumerate() {
                        let (a, b, c, d) = (&k0[node], &k1[node], &k2[node], &k3[node]);
                        let translation =
                            blend(a.translation, b.translation, c.translation, d.translation);
                        let scale = blend(a.scale, b.scale, c.scale, d.scale);
                        f(node, translation, rot[j], scale);
                    }
                }
            }
        }
    }

    /// The interpolated scene at `frame`, like the spec's
    /// `getLinearlyInterpolatedScene` / `getCatmullRomInterpolatedScene`.
    /// On a node's key (and past its last one) its stored transform comes
    /// back unchanged, bit for bit.
    pub fn sample(&self, frame: u32, mode: Interpolation) -> Vec<Sample> {
        if self.tracks().is_some() {
            // Each node among its own keys, its span found once.
            return (0..self.scene.len())
                .map(|n| self.sample_node(n, frame, mode))
                .collect();
        }
        let on_key = self.weights(frame, mode).ok().map(|i| &self.keys[i]);
        let mut out = Vec::with_capacity(self.scene.len());
        let mut cache = SquadCache::default();
        self.for_each_local(
            frame,
            mode,
            &mut cache,
            |n, translation, rotation, scale| {
                let rotation_deg = match on_key {
                    Some(key) => key.transforms[n].rotation_deg,
                    None => quat_to_euler_deg(rotation),
                };
                out.push(Sample {
                    translation: translation.into(),
                    rotation,
                    rotation_deg,
                    scale: scale.into(),
                });
            },
        );
        out
    }

    /// One node of [`Self::sample`], bit for bit the same, without sampling
    /// the others (for the editor's fields and motion paths).
    pub fn sample_node(&self, node: usize, frame: u32, mode: Interpolation) -> Sample {
        let span = self.node_span(node, frame, mode);
        let (translation, rotation, scale) = self.local_in(&span, node, mode);
        // On one of its own keys (or past its last) the stored angles hold.
        let rotation_deg = match span {
            NodeSpan::Key(i) => self.keys[i].transforms[node].rotation_deg,
            NodeSpan::Between { .. } => quat_to_euler_deg(rotation),
        };
        Sample {
            translation: translation.into(),
            rotation,
            rotation_deg,
            scale: scale.into(),
        }
    }

    /// One node's local translation, rotation and scale at `frame`, as
    /// [`Self::for_each_local`] gives them, without Euler angles (the glTF
    /// import compares thousands of these against its curves).
    pub(crate) fn local_node(
        &self,
        node: usize,
        frame: u32,
        mode: Interpolation,
    ) -> (Vec3A, Quat, Vec3A) {
        self.local_in(&self.node_span(node, frame, mode), node, mode)
    }

    /// Node `node`'s local translation, rotation and scale where `span` says.
    fn local_in(&self, span: &NodeSpan, node: usize, mode: Interpolation) -> (Vec3A, Quat, Vec3A) {
        match *span {
            NodeSpan::Key(i) => {
                let v = &self.keys[i].values[node];
                (v.translation, v.rotation, v.scale)
            }
            NodeSpan::Between { keys, frames, w, t } => {
                let [a, b, c, d] = keys.map(|i| &self.keys[i].values[node]);
                let blend = |a: Vec3A, b: Vec3A, c: Vec3A, d: Vec3A| {
                    a * w[0] + b * w[1] + c * w[2] + d * w[3]
                };
                let rotation = if self.squad(mode) {
                    self.segment_squad(keys, frames, node).at(b.rotation, t)
                } else {
                    slerp(b.rotation, c.rotation, t)
                };
                (
                    blend(a.translation, b.translation, c.translation, d.translation),
                    rotation,
                    blend(a.scale, b.scale, c.scale, d.scale),
                )
            }
        }
    }

    /// [`Self::sample`] as editable transforms.
    pub fn transforms_at(&self, frame: u32, mode: Interpolation) -> Vec<Transform> {
        self.sample(frame, mode)
            .into_iter()
            .map(|s| Transform {
                translation: s.translation,
                rotation_deg: s.rotation_deg,
                scale: s.scale,
            })
            .collect()
    }

    /// The animated camera at `frame`: eye, target and field of view
    /// interpolated with the weights translation uses (linear or
    /// Catmull-Rom, the same control frames and tangents). None where the
    /// camera is not keyed.
    pub fn camera_at(&self, frame: u32, mode: Interpolation) -> Option<CameraSpec> {
        if !self.camera_keyed() {
            return None;
        }
        let cam = |i: usize| self.keys[i].camera.expect("keyed everywhere");
        Some(match self.weights(frame, mode) {
            Ok(i) => cam(i),
            Err((idx, w, _)) => {
                let c = idx.map(cam);
                let blend = |f: fn(&CameraSpec) -> Vec3| {
                    (0..4).fold(Vec3::ZERO, |acc, k| acc + f(&c[k]) * w[k])
                };
                let fov = (0..4).fold(0.0, |acc, k| acc + c[k].fov_deg * w[k]);
                CameraSpec {
                    eye: blend(|c| Vec3::from(c.eye)).into(),
                    target: blend(|c| Vec3::from(c.target)).into(),
                    fov_deg: fov.clamp(CameraSpec::MIN_FOV, CameraSpec::MAX_FOV),
                }
            }
        })
    }
}

/// Where `frame` falls among the sorted, unique `frames` and the weights on
/// the four control keys for translation and scale (indices into `frames`).
fn weights_in(
    frames: &[u32],
    frame: u32,
    mode: Interpolation,
    tangents: Tangents,
) -> Result<usize, ([usize; 4], Weights, f32)> {
    match curve::span(frames, frame) {
        Span::Key(i) => Ok(i),
        Span::Between { idx, t } => {
            let w = match (mode, tangents) {
                (Interpolation::Linear, _) => curve::linear_weights(t),
                (Interpolation::Cubic, Tangents::Uniform) => curve::catmull_rom_weights(t),
                (Interpolation::Cubic, Tangents::TimeAware) => {
                    curve::time_aware_weights(idx.map(|i| frames[i]), t)
                }
            };
            Err((idx, w, t))
        }
    }
}

/// Nodes per block of [`Timeline::for_each_local`]: its rotations are made
/// before the rest of each node.
const BLOCK: usize = SQUAD_BLOCK;
const LANES: usize = 4;

/// out[i] = slerp(a(i), b(i), t) for i < n, four per step: the steps are
/// independent, so the CPU overlaps their long chains of arithmetic.
/// Bit for bit what [`slerp`] gives one at a time.
#[inline(always)]
fn slerp_into(
    a: impl Fn(usize) -> Quat,
    b: impl Fn(usize) -> Quat,
    n: usize,
    t: f32,
    out: &mut [Quat],
) {
    for base in (0..n).step_by(LANES) {
        let lanes = LANES.min(n - base);
        let mut cos = [1.0f32; LANES];
        for (k, c) in cos.iter_mut().enumerate().take(lanes) {
            *c = a(base + k).dot(b(base + k));
        }
        let (wa, wb) = slerp_weights(Vec4::from_array(cos), t);
        for k in 0..lanes {
            out[base + k] = a(base + k) * wa[k] + b(base + k) * wb[k];
        }
    }
}

/// Every node's [`Squad`] on one segment, and the keyframes and frames they
/// were made from, so that the frames of a segment make them once. A
/// [`crate::anim::Pose`] keeps one.
#[derive(Clone, Debug, Default)]
pub(crate) struct SquadCache {
    made_from: Option<([Arc<Keyframe>; 4], [u32; 4], Tangents)>,
    squads: Vec<Squad>,
}

impl SquadCache {
    /// The squads of segment `idx` of `tl`, made now unless they are those
    /// of the last call. Holding the keyframes' `Arc`s makes pointer
    /// equality a safe test that nothing changed.
    fn squads(&mut self, tl: &Timeline, idx: [usize; 4]) -> &[Squad] {
        let keys = idx.map(|i| &tl.keys[i]);
        let frames = idx.map(|i| tl.frames[i]);
        let fresh = matches!(&self.made_from, Some((k, f, tangents))
            if *f == frames
                && *tangents == tl.tangents
                && k.iter().zip(keys).all(|(a, b)| Arc::ptr_eq(a, b)));
        if !fresh {
            self.squads.clear();
            self.squads
                .extend((0..tl.scene.len()).map(|n| tl.segment_squad(idx, frames, n)));
            self.made_from = Some((keys.map(Arc::clone), frames, tl.tangents));
        }
        &self.squads
    }
}
