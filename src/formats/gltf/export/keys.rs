//! A node's own keys as glTF gets them: its transforms in frame order, its
//! rotations as sign-continuous quaternions, and its key frames with every
//! hold made exact ([`KeysWithHoldEnds`]).

use glam::{Quat, Vec3};

use crate::anim::curve::KeyShape;
use crate::anim::scene::Transform;
use crate::anim::timeline::Timeline;

/// Every node's rotation at each of its keys, as quaternions from our Euler
/// conversion, [`sign_matched`] so that a plain slerp between them takes
/// the shorter arc, as ours does.
pub(super) fn rotation_tracks(tl: &Timeline) -> Vec<Vec<Quat>> {
    (0..tl.scene().len())
        .map(|node| sign_matched(node_keys(tl, node).map(|t| t.rotation())))
        .collect()
}

/// `rotations`, each the sign nearer the one before (q and −q are the same
/// rotation), so consecutive ones are never more than a half turn apart in
/// 4D: a slerp between two, or a lerp of their components, takes the
/// shorter arc.
pub(super) fn sign_matched(rotations: impl Iterator<Item = Quat>) -> Vec<Quat> {
    let mut track: Vec<Quat> = Vec::with_capacity(rotations.size_hint().0);
    for mut q in rotations {
        if let Some(prev) = track.last()
            && prev.dot(q) < 0.0
        {
            q = -q;
        }
        track.push(q);
    }
    track
}

/// Node `node`'s transforms at its own keys, in frame order.
pub(super) fn node_keys(tl: &Timeline, node: usize) -> impl Iterator<Item = Transform> + '_ {
    tl.node_frames(node).iter().map(move |&f| {
        *tl.keyframe(f)
            .and_then(|k| k.transform(node))
            .expect("a node's own key holds it")
    })
}

/// A node's keys for glTF with its holds made exact: after each held key
/// that is more than a frame before the next, one more key at the frame
/// before the next, with the held value (no frame falls between it and the
/// next key, so what glTF does there is never seen).
pub(super) struct KeysWithHoldEnds {
    pub(super) frames: Vec<u32>,
    /// Per key of `frames`: the key of the node it stands for, and whether
    /// it is the added end of a hold.
    from: Vec<(usize, bool)>,
}

impl KeysWithHoldEnds {
    pub(super) fn new(frames: &[u32], shapes: &[KeyShape]) -> KeysWithHoldEnds {
        let mut out = KeysWithHoldEnds {
            frames: Vec::with_capacity(frames.len()),
            from: Vec::with_capacity(frames.len()),
        };
        for (k, &f) in frames.iter().enumerate() {
            out.frames.push(f);
            out.from.push((k, false));
            if shapes[k].hold
                && let Some(&next) = frames.get(k + 1)
                && next > f + 1
            {
                out.frames.push(next - 1);
                out.from.push((k, true));
            }
        }
        out
    }

    /// Values per key of `frames` from the node's values per key.
    pub(super) fn values<T: Clone>(&self, values: &[T]) -> Vec<T> {
        self.from.iter().map(|&(k, _)| values[k].clone()).collect()
    }

    /// CUBICSPLINE (in-tangent, value, out-tangent) per key from the node's
    /// values and tangents: flat across a hold, then a straight line to the
    /// next key in the frame before it.
    pub(super) fn tangents(
        &self,
        values: &[Vec3],
        tangents: &[(Vec3, Vec3)],
        fps: f32,
    ) -> Vec<(Vec3, Vec3, Vec3)> {
        let mut out: Vec<(Vec3, Vec3, Vec3)> = self
            .from
            .iter()
            .map(|&(k, added)| match added {
                false => (tangents[k].0, values[k], tangents[k].1),
                true => (Vec3::ZERO, values[k], (values[k + 1] - values[k]) * fps),
            })
            .collect();
        for i in 0..out.len() {
            if self.from[i].1 {
                out[i - 1].2 = Vec3::ZERO;
                out[i + 1].0 = out[i].2;
            }
        }
        out
    }
}
