//! Morph target weights on the timeline: each key of a node that draws a
//! mesh with targets holds one weight per target, kept in step with the
//! scene's meshes, and interpolated among the node's keys as its
//! translation is.

use std::sync::Arc;

use super::Timeline;
use super::error::TimelineError;
use super::keyframe::Keyframe;
use super::sampling::NodeSpan;
use crate::anim::curve::Interpolation;

impl Timeline {
    /// Gives every key of every node that has morph targets as many
    /// weights as its mesh has targets (the mesh's own weights where a key
    /// has none yet, or had another mesh's), and none to the others.
    pub(super) fn conform_weights(&mut self) {
        let scene = Arc::clone(&self.scene);
        let targets: Vec<Option<&[f32]>> = (0..scene.len())
            .map(|n| scene.morph_of(n).map(|m| &m.weights[..]))
            .collect();
        let any = targets.iter().any(Option::is_some);
        for key in &mut self.keys {
            let fits = |k: &Keyframe| {
                if !any {
                    return k.weights.is_empty();
                }
                k.weights.len() == targets.len()
                    && k.weights
                        .iter()
                        .zip(&targets)
                        .all(|(w, t)| w.len() == t.map_or(0, <[f32]>::len))
            };
            if fits(key) {
                continue;
            }
            let key = Arc::make_mut(key);
            if !any {
                key.weights = Vec::new();
                continue;
            }
            key.weights.resize_with(targets.len(), Default::default);
            for (w, t) in key.weights.iter_mut().zip(&targets) {
                let want = t.unwrap_or(&[]);
                if w.len() != want.len() {
                    *w = want.into();
                }
            }
        }
    }

    /// Keys node `node`'s morph target weights at `frame`, where the node
    /// has a key (one weight per target of its mesh, finite).
    pub fn key_weights(
        &mut self,
        frame: u32,
        node: usize,
        weights: &[f32],
    ) -> Result<(), TimelineError> {
        let want = self.scene.morph_of(node).map_or(0, |m| m.targets.len());
        if weights.len() != want {
            return Err(TimelineError::WrongWeightCount {
                node,
                got: weights.len(),
                want,
            });
        }
        if !weights.iter().all(|w| w.is_finite()) {
            return Err(TimelineError::WeightNotFinite { node, frame });
        }
        let i = self.node_key(frame, node)?;
        if want > 0 {
            Arc::make_mut(&mut self.keys[i]).weights[node] = weights.into();
        }
        Ok(())
    }

    /// Whether some node draws a mesh with morph targets.
    pub fn has_morphs(&self) -> bool {
        self.keys[0].weights.iter().any(|w| !w.is_empty())
    }

    /// Node `node`'s morph target weights at `frame`, interpolated among
    /// its own keys as its translation is (the same span, weights, shapes
    /// and holds); empty for a node without targets.
    pub fn node_weights(&self, node: usize, frame: u32, mode: Interpolation) -> Vec<f32> {
        let mut out = Vec::new();
        self.node_weights_into(node, frame, mode, &mut out);
        out
    }

    /// [`Self::node_weights`], appended to `out`.
    pub fn node_weights_into(
        &self,
        node: usize,
        frame: u32,
        mode: Interpolation,
        out: &mut Vec<f32>,
    ) {
        if self.keys[0].weights(node).is_empty() {
            return;
        }
        match self.node_span(node, frame, mode) {
            NodeSpan::Key(i) => out.extend_from_slice(self.keys[i].weights(node)),
            NodeSpan::Between { keys, w, .. } => {
                let [a, b, c, d] = keys.map(|i| self.keys[i].weights(node));
                out.extend(
                    (0..a.len()).map(|t| a[t] * w[0] + b[t] * w[1] + c[t] * w[2] + d[t] * w[3]),
                );
            }
        }
    }
}
