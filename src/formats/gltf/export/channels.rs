//! One glTF animation being written: its samplers and channels and the key
//! times they share; and where morph weights go ([`WeightTargets`]).

use std::collections::HashMap;

use serde_json::Value;

use super::buffer::Builder;
use super::schema::{Animation, Channel, Sampler, Target};
use crate::anim::timeline::Timeline;

/// The samplers and channels of one animation, so far.
pub(super) struct Channels {
    fps: f32,
    samplers: Vec<Sampler>,
    channels: Vec<Channel>,
    /// Key times are shared by the channels of the nodes keyed at the same
    /// frames (every node, where every keyframe holds every node).
    inputs: HashMap<Vec<u32>, usize>,
}

impl Channels {
    /// None yet, for a timeline at `fps`.
    pub(super) fn new(fps: f32) -> Channels {
        Channels {
            fps,
            samplers: Vec::new(),
            channels: Vec::new(),
            inputs: HashMap::new(),
        }
    }

    /// A channel driving `target` with `output` (`width` floats a key,
    /// interpolated as `interpolation` says) at the times of `frames`
    /// (whose accessor is written once).
    pub(super) fn keyed(
        &mut self,
        b: &mut Builder,
        target: Target,
        output: &[f32],
        width: usize,
        interpolation: &'static str,
        frames: &[u32],
    ) {
        let fps = self.fps;
        let input = *self.inputs.entry(frames.to_vec()).or_insert_with(|| {
            let times: Vec<f32> = frames.iter().map(|&f| f as f32 / fps).collect();
            b.floats(&times, 1, None, true)
        });
        let output = b.floats(output, width, None, false);
        self.push(input, output, interpolation, target);
    }

    /// A channel driving `target` with the accessors `input` (times) and
    /// `output` (values).
    pub(super) fn push(
        &mut self,
        input: usize,
        output: usize,
        interpolation: &'static str,
        target: Target,
    ) {
        self.samplers.push(Sampler {
            input,
            output,
            interpolation,
        });
        self.channels.push(Channel {
            sampler: self.samplers.len() - 1,
            target,
        });
    }

    /// The animation, with our `extras`; None without a channel.
    pub(super) fn animation(self, extras: Value) -> Option<Animation> {
        if self.channels.is_empty() {
            return None;
        }
        Some(Animation {
            name: "animation".into(),
            samplers: self.samplers,
            channels: self.channels,
            extras,
        })
    }
}

/// Where morph target weights go in an export: per node, the glTF node
/// that draws its mesh; and for a clip other than the played one, the
/// played timeline, whose frame-0 weights the nodes hold (a clip's channel
/// that never leaves them is left out).
pub(super) struct WeightTargets<'a> {
    pub(super) draws_at: &'a [usize],
    pub(super) own: Option<&'a Timeline>,
}

impl WeightTargets<'_> {
    /// Node `node`'s weights where no channel drives them, given the
    /// clip's own first ones.
    pub(super) fn own<'a>(&'a self, node: usize, first: &'a [f32]) -> &'a [f32] {
        match self.own {
            Some(tl) => tl.keyframe(0).expect("frame 0").weights(node),
            None => first,
        }
    }
}

/// glTF's layout of a weights output: per key all the targets' values
/// (with CUBICSPLINE: all in-tangents, all values, all out-tangents).
pub(super) fn weights_output(per_key: &[Vec<Vec<f32>>]) -> Vec<f32> {
    per_key.iter().flatten().flatten().copied().collect()
}
