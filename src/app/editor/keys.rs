//! Keyframe edits: Keyframe it, keying and unkeying the selected node,
//! removing and moving keyframes, the shape of keys and the morph weights
//! keyed at a frame; each one undoable step.

use super::snapshot::{key_camera, keyed_pose, transform_in};
use super::{EditError, Editor};
use crate::anim::{CameraSpec, KeyShape};
use crate::app::history::MergeKey;

impl Editor {
    /// Makes the pose on screen, with the unkeyed edits (and the camera's),
    /// a keyframe of every node here.
    pub(super) fn keyframe_it(&mut self) -> Result<(), EditError> {
        let (frame, mode) = (self.playback.frame, self.playback.mode);
        // The camera keyframes had before the camera was keyed.
        let still: CameraSpec = self.view.stage.still_camera(self.view.aspect).into();
        self.history.edit(None, |s| {
            let replaced = s.doc().timeline.keyframe(frame).is_some();
            let pose = keyed_pose(s, frame, mode);
            let camera = s
                .overrides
                .camera
                .or_else(|| s.doc().timeline.camera_at(frame, mode));
            s.doc_mut().timeline.set_keyframe_in(frame, pose, mode)?;
            if let Some(c) = camera {
                key_camera(s, frame, c, still)?;
            }
            s.overrides.clear();
            Ok(if replaced {
                format!("Replace Keyframe {frame}")
            } else {
                format!("Keyframe frame {frame}")
            })
        })
    }

    /// Keys the selected node's pose here, and no other node.
    pub(super) fn key_selected(&mut self) -> Result<(), EditError> {
        let (frame, mode) = (self.playback.frame, self.playback.mode);
        let Some(node) = self.selected() else {
            return Err(EditError::NothingSelected);
        };
        let name = self.node_name(node).to_string();
        self.history.edit(None, |s| {
            let t = transform_in(s, node, frame, mode);
            s.doc_mut()
                .timeline
                .key_nodes_in(frame, &[(node, t)], mode)?;
            s.overrides.remove(node);
            Ok(format!("Key {name} at frame {frame}"))
        })
    }

    /// Takes the selected node's key out of the keyframe at `frame`.
    pub(super) fn unkey_selected(&mut self, frame: u32) -> Result<(), EditError> {
        let Some(node) = self.selected() else {
            return Err(EditError::NothingSelected);
        };
        let name = self.node_name(node).to_string();
        self.history.edit(None, |s| {
            s.doc_mut().timeline.unkey_nodes(frame, &[node])?;
            Ok(format!("Remove the key of {name} at frame {frame}"))
        })
    }

    /// The shape of node `node`'s keys at `frames`; a gesture of the same
    /// keys is one step.
    pub(super) fn set_key_shape(
        &mut self,
        node: usize,
        frames: Vec<u32>,
        shape: KeyShape,
    ) -> Result<(), EditError> {
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        let name = self.node_name(node).to_string();
        let id = self.doc().timeline.scene().id(node);
        let key = MergeKey::Shape(id, frames.clone());
        let label = match frames.as_slice() {
            [f] => format!("Shape the key of {name} at frame {f}"),
            _ => format!("Shape {} keys of {name}", frames.len()),
        };
        self.history.edit(Some(key), |s| {
            for &f in &frames {
                s.doc_mut().timeline.set_key_shape(f, node, shape)?;
            }
            Ok::<_, EditError>(label)
        })
    }

    pub(super) fn remove_keyframe(&mut self, frame: u32) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().timeline.remove_keyframe(frame)?;
            Ok(format!("Remove Keyframe {frame}"))
        })
    }

    /// Moves the keyframe at `from` to `to`; the selection goes with it.
    pub(super) fn move_keyframe(&mut self, from: u32, to: u32) -> Result<(), EditError> {
        let moved = self.history.edit(None, |s| {
            s.doc_mut().timeline.move_keyframe(from, to)?;
            Ok(format!("Move Keyframe {from} to {to}"))
        });
        // The selection goes with the key; a refused move leaves it on
        // the key that stayed (not on the one it was dropped onto).
        if moved.is_ok() && self.selection.key == Some(from) {
            self.selection.key = Some(to);
        }
        moved
    }

    /// Keys node `node`'s morph weights at the current frame, keying its
    /// pose there first where the keyframe does not hold it.
    pub(super) fn set_weights(&mut self, node: usize, weights: Vec<f32>) -> Result<(), EditError> {
        let (frame, mode) = (self.playback.frame, self.playback.mode);
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        let name = self.node_name(node).to_string();
        let key = MergeKey::Weights(self.doc().timeline.scene().id(node), frame);
        self.history.edit(Some(key), |s| {
            if !s
                .doc()
                .timeline
                .keyframe(frame)
                .is_some_and(|k| k.holds(node))
            {
                let t = transform_in(s, node, frame, mode);
                s.doc_mut()
                    .timeline
                    .key_nodes_in(frame, &[(node, t)], mode)?;
                s.overrides.remove(node);
            }
            s.doc_mut().timeline.key_weights(frame, node, &weights)?;
            Ok::<_, EditError>(format!("Key the shape keys of {name} at frame {frame}"))
        })
    }
}
