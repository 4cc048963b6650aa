//! What the graph editor shows of a node, and its drag of keys: a node's
//! nine channels sampled as playback samples them, with rotations as
//! continuous Euler degrees (running on past ±180° as the handles store
//! them), and its own keys' values.

use super::{EditError, Editor, KeyDrag};
use crate::anim::rotation::euler_near;
use crate::anim::{Channel, TimelineError, Transform};
use crate::app::history::MergeKey;

impl Editor {
    /// Node `node`'s channels (in the order of [`Channel::ALL`]) at each of
    /// `frames` (ascending), sampled as playback samples them. Rotation is
    /// the node's stored Euler angles on its own keys and runs on from the
    /// key before in between, so a curve crosses ±180° without a jump.
    pub fn channel_curves(&self, node: usize, frames: &[u32]) -> Vec<[f32; 9]> {
        let tl = &self.doc().timeline;
        let mode = self.playback.mode;
        let own = tl.node_frames(node);
        let start = frames.first().copied().unwrap_or(0);
        let before = own.partition_point(|&f| f <= start).saturating_sub(1);
        let mut reference = key_of(tl, node, own[before]).rotation_deg;
        frames
            .iter()
            .map(|&f| {
                let s = tl.sample_node(node, f, mode);
                let rotation = match tl.keyframe(f).and_then(|k| k.transform(node)) {
                    Some(t) => t.rotation_deg,
                    None => euler_near(s.rotation, reference),
                };
                reference = rotation;
                Channel::values(&Transform {
                    translation: s.translation,
                    rotation_deg: rotation,
                    scale: s.scale,
                })
            })
            .collect()
    }

    /// Node `node`'s own keys: each frame with the key's nine values.
    pub fn channel_keys(&self, node: usize) -> Vec<(u32, [f32; 9])> {
        let tl = &self.doc().timeline;
        tl.node_frames(node)
            .iter()
            .map(|&f| (f, Channel::values(&key_of(tl, node, f))))
            .collect()
    }

    pub(super) fn drag_keys(&mut self, drag: KeyDrag) -> Result<(), EditError> {
        let KeyDrag {
            node,
            keys,
            frames,
            value,
        } = drag;
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        if !value.is_finite() {
            return Err(EditError::NotFinite);
        }
        let name = self.node_name(node).to_string();
        let merge = MergeKey::Keys(self.doc().timeline.scene().id(node));
        // Counted from where the drag began: the state before its first step.
        let start = self.history.gesture_start(&merge).map(|s| s.doc().clone());
        let label = match (keys.as_slice(), frames) {
            ([(f, c)], 0) => format!("Change {} of {name} at frame {f}", c.name()),
            (_, 0) => format!("Change {} keys of {name}", keys.len()),
            _ => format!("Move keys of {name}"),
        };
        self.history.edit(Some(merge), |s| {
            if let Some(doc) = start {
                *s.doc_mut() = doc;
            }
            let tl = &mut s.doc_mut().timeline;
            // The values first, at the keys' frames as they were...
            let mut frames_of: Vec<u32> = keys.iter().map(|k| k.0).collect();
            frames_of.sort_unstable();
            frames_of.dedup();
            for &f in &frames_of {
                let Some(mut t) = tl.keyframe(f).and_then(|k| k.transform(node)).copied() else {
                    return Err(TimelineError::NoNodeKey { node, frame: f }.into());
                };
                for (_, c) in keys.iter().filter(|k| k.0 == f) {
                    t = c.set(&t, c.get(&t) + value);
                }
                tl.key_nodes(f, &[(node, t)])?;
            }
            // ...then the keys in time, all at once (frame 0 keeps its time).
            if frames != 0 {
                let moves: Vec<(u32, u32)> = frames_of
                    .iter()
                    .filter(|&&f| f != 0)
                    .map(|&f| (f, (f as i64 + frames).clamp(0, u32::MAX as i64) as u32))
                    .collect();
                tl.move_node_keys(node, &moves)?;
            }
            Ok::<_, EditError>(label)
        })
    }
}

/// Node `node`'s key at frame `f`, one of its own.
fn key_of(tl: &crate::anim::Timeline, node: usize, f: u32) -> Transform {
    *tl.keyframe(f)
        .and_then(|k| k.transform(node))
        .expect("a node's own frame holds its key")
}
