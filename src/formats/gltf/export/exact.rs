//! The exact animation: as few keys as reproduce ours, each node's own
//! (its holds made exact). Translation and scale LINEAR, or CUBICSPLINE
//! with our tangents; rotations slerped (squad as enough LINEAR keys);
//! morph weights as translation and scale.

use glam::{Quat, Vec3};
use serde_json::json;

use super::buffer::Builder;
use super::channels::{Channels, WeightTargets, weights_output};
use super::cubic::{cubic_tangents, cubic_weights};
use super::keys::{KeysWithHoldEnds, node_keys};
use super::schema::{Animation, Target};
use super::squad::dense_rotations;
use crate::anim::curve::{Interpolation, KeyShape, RotationCurve};
use crate::anim::scene::Transform;
use crate::anim::timeline::Timeline;
use crate::formats::gltf::EXTRAS_KEY;

/// The animation of `tl` as `mode` plays it; None for a still one.
/// `rotations`: every node's rotation at each of its keys
/// ([`rotation_tracks`](super::keys::rotation_tracks)); `base`: for a clip
/// other than the played one, the played one's frame 0, which the nodes
/// hold (a channel that never leaves it is left out).
pub(super) fn exact_animation(
    b: &mut Builder,
    tl: &Timeline,
    mode: Interpolation,
    rotations: &[Vec<Quat>],
    base: Option<&[Transform]>,
    targets: &WeightTargets,
) -> Option<Animation> {
    if tl.frames().len() < 2 {
        return None; // one keyframe: a still scene, all in the nodes
    }
    let clip = Clip {
        tl,
        mode,
        rotations,
        base,
        targets,
    };
    let mut channels = Channels::new(tl.fps());
    for node in 0..tl.scene().len() {
        let keys = NodeKeys::new(tl, node);
        clip.translation_and_scale(b, &mut channels, &keys);
        clip.rotation(b, &mut channels, &keys);
        clip.weights(b, &mut channels, &keys);
    }
    let how = match mode {
        Interpolation::Linear => "linear",
        Interpolation::Cubic => "cubic",
    };
    channels.animation(json!({ EXTRAS_KEY: {
        "interpolation": how,
        "tangents": tl.tangents(),
        "rotation": tl.rotation_curve(),
    } }))
}

/// What one clip's exact animation is written from (see [`exact_animation`]).
struct Clip<'a> {
    tl: &'a Timeline,
    mode: Interpolation,
    rotations: &'a [Vec<Quat>],
    base: Option<&'a [Transform]>,
    targets: &'a WeightTargets<'a>,
}

/// One node's keys, as its channels are written from them.
struct NodeKeys<'a> {
    node: usize,
    /// The frames of its own keys.
    frames: &'a [u32],
    /// Those in seconds.
    times: Vec<f32>,
    /// Its transform at each.
    transforms: Vec<Transform>,
    /// Each key's shape.
    shapes: Vec<KeyShape>,
    /// A held key keeps its value up to the frame before the next key:
    /// one more key there makes that exact at every frame.
    gltf_keys: KeysWithHoldEnds,
}

impl NodeKeys<'_> {
    fn new(tl: &Timeline, node: usize) -> NodeKeys<'_> {
        let fps = tl.fps();
        let frames = tl.node_frames(node);
        let shapes: Vec<KeyShape> = frames
            .iter()
            .map(|&f| tl.keyframe(f).expect("its own key").shape(node))
            .collect();
        NodeKeys {
            node,
            frames,
            times: frames.iter().map(|&f| f as f32 / fps).collect(),
            transforms: node_keys(tl, node).collect(),
            gltf_keys: KeysWithHoldEnds::new(frames, &shapes),
            shapes,
        }
    }
}

impl Clip<'_> {
    /// The node's translation and scale channels, where they move.
    fn translation_and_scale(&self, b: &mut Builder, channels: &mut Channels, keys: &NodeKeys) {
        let (tl, node, frames) = (self.tl, keys.node, keys.frames);
        let gltf_keys = &keys.gltf_keys;
        for (path, get) in [
            ("translation", (|t| t.translation) as fn(&Transform) -> Vec3),
            ("scale", |t| t.scale),
        ] {
            let values: Vec<Vec3> = keys.transforms.iter().map(get).collect();
            let own = self.base.map_or(values[0], |b| get(&b[node]));
            if values.iter().all(|v| *v == own) {
                continue; // constant: the node's own value says it
            }
            let (output, how): (Vec<f32>, _) = match self.mode {
                Interpolation::Linear => (
                    gltf_keys
                        .values(&values)
                        .iter()
                        .flat_map(|v| v.to_array())
                        .collect(),
                    "LINEAR",
                ),
                Interpolation::Cubic => {
                    let tangents =
                        cubic_tangents(&values, frames, &keys.times, tl.tangents(), &keys.shapes);
                    (
                        gltf_keys
                            .tangents(&values, &tangents, tl.fps())
                            .iter()
                            .flat_map(|&(a, v, o)| [a, v, o])
                            .flat_map(|v| v.to_array())
                            .collect(),
                        "CUBICSPLINE",
                    )
                }
            };
            let target = Target { node, path };
            channels.keyed(b, target, &output, 3, how, &gltf_keys.frames);
        }
    }

    /// The node's rotation channel, where it turns: slerp between its keys,
    /// or squad as enough LINEAR keys.
    fn rotation(&self, b: &mut Builder, channels: &mut Channels, keys: &NodeKeys) {
        let (tl, node) = (self.tl, keys.node);
        let track = &keys.gltf_keys.values(&self.rotations[node]);
        let own = self
            .base
            .map_or(keys.transforms[0].rotation_deg, |b| b[node].rotation_deg);
        if keys.transforms.iter().all(|k| k.rotation_deg == own) {
            return;
        }
        let target = Target {
            node,
            path: "rotation",
        };
        if self.mode == Interpolation::Cubic && tl.rotation_curve() == RotationCurve::Squad {
            // glTF has no squad: its LINEAR slerp through enough of our frames.
            let (frames, track) = dense_rotations(tl, node);
            let output: Vec<f32> = track.iter().flat_map(|q| q.to_array()).collect();
            channels.keyed(b, target, &output, 4, "LINEAR", &frames);
        } else {
            let output: Vec<f32> = track.iter().flat_map(|q| q.to_array()).collect();
            channels.keyed(b, target, &output, 4, "LINEAR", &keys.gltf_keys.frames);
        }
    }

    /// The node's morph weights channel (on the glTF node that draws its
    /// mesh), where they change.
    fn weights(&self, b: &mut Builder, channels: &mut Channels, keys: &NodeKeys) {
        let (tl, node, frames) = (self.tl, keys.node, keys.frames);
        if tl.scene().morph_of(node).is_none() {
            return;
        }
        let values: Vec<Vec<f32>> = frames
            .iter()
            .map(|&f| tl.keyframe(f).expect("its own key").weights(node).to_vec())
            .collect();
        if values
            .iter()
            .all(|v| v[..] == *self.targets.own(node, &values[0]))
        {
            return;
        }
        let gltf_keys = &keys.gltf_keys;
        let (output, how) = match self.mode {
            Interpolation::Linear => (weights_output(&[gltf_keys.values(&values)]), "LINEAR"),
            Interpolation::Cubic => (
                weights_output(&cubic_weights(
                    &values,
                    gltf_keys,
                    frames,
                    &keys.times,
                    tl,
                    &keys.shapes,
                )),
                "CUBICSPLINE",
            ),
        };
        let target = Target {
            node: self.targets.draws_at[node],
            path: "weights",
        };
        channels.keyed(b, target, &output, 1, how, &gltf_keys.frames);
    }
}
