//! Pose tools: copy the pose of the selected joint and everything under it
//! (or of the whole scene), paste it back as it was or mirrored onto the
//! other side's joints ([`crate::anim::mirror`]), reset to the rest pose,
//! select the other side's joint. A paste or reset is one undo step, keyed
//! only where the user keys (with auto-key on; otherwise unkeyed edits).

use super::{EditError, Editor};
use crate::anim::Transform;
use crate::anim::mirror::Mirror;
use crate::anim::pose::rest_world;

impl Editor {
    /// The selected node and everything under it, or every node.
    fn posed_nodes(&self) -> Vec<usize> {
        let scene = self.doc().timeline.scene();
        match self.selected() {
            Some(n) => scene.subtree(n).collect(),
            None => (0..scene.len()).collect(),
        }
    }

    /// How many nodes' pose Copy pose holds.
    pub fn pose_copied(&self) -> usize {
        self.pose_clipboard.len()
    }

    fn mirror(&self) -> Mirror {
        let tl = &self.doc().timeline;
        Mirror::new(tl.scene(), &rest_world(tl))
    }

    /// Copies the pose (as it is at this frame, unkeyed edits included) of
    /// the selected node and everything under it, or of every node.
    pub(super) fn copy_pose(&mut self) {
        let scene = self.doc().timeline.scene();
        self.pose_clipboard = self
            .posed_nodes()
            .into_iter()
            .map(|n| (scene.nodes()[n].name.clone(), self.transform(n)))
            .collect();
        let n = self.pose_clipboard.len();
        self.say(format!("copied the pose of {n} nodes"));
    }

    /// Selects the other side's joint (`hand.L` for `hand.R`).
    pub(super) fn select_mirror(&mut self) {
        if let Some(n) = self.selected() {
            let p = self.mirror().partner(n);
            self.selection.node = Some(self.doc().timeline.scene().id(p));
        }
    }

    /// The copied pose on the nodes it came from, or mirrored onto their
    /// partners (a node of neither side onto itself, reflected).
    pub(super) fn paste_pose(&mut self, mirrored: bool) -> Result<(), EditError> {
        if self.pose_clipboard.is_empty() {
            return Err(EditError::NothingCopied);
        }
        let scene = self.doc().timeline.scene();
        let mirror = mirrored.then(|| self.mirror());
        let poses: Vec<(usize, Transform)> = self
            .pose_clipboard
            .iter()
            .filter_map(|(name, t)| {
                let n = scene.index_of(name)?;
                Some(match &mirror {
                    Some(m) => {
                        let p = m.partner(n);
                        (p, m.mirrored(n, t, self.transform(p).rotation_deg))
                    }
                    None => (n, *t),
                })
            })
            .collect();
        let label = format!(
            "Paste pose{} ({} nodes)",
            if mirrored { " mirrored" } else { "" },
            poses.len()
        );
        self.pose_nodes(poses, label)
    }

    /// The selected node and everything under it (or every node) back at
    /// rest.
    pub(super) fn reset_pose(&mut self) -> Result<(), EditError> {
        let mirror = self.mirror();
        let poses: Vec<(usize, Transform)> = self
            .posed_nodes()
            .into_iter()
            .map(|n| (n, mirror.rest(n, self.transform(n).rotation_deg)))
            .collect();
        let label = format!("Reset {} nodes to rest", poses.len());
        self.pose_nodes(poses, label)
    }

    /// Poses `poses` at the current frame, one undo step: keyed with
    /// auto-key (with the other unkeyed edits), else unkeyed edits.
    fn pose_nodes(
        &mut self,
        poses: Vec<(usize, Transform)>,
        label: String,
    ) -> Result<(), EditError> {
        if poses.iter().any(|(_, t)| !t.is_finite()) {
            return Err(EditError::NotFinite);
        }
        let (frame, mode, auto_key) = (
            self.playback.frame,
            self.playback.mode,
            self.playback.auto_key,
        );
        self.history.edit(None, |s| {
            s.edits_at = frame;
            if auto_key {
                let mut keys: Vec<(usize, Transform)> = s
                    .overrides
                    .iter()
                    .map(|(n, t)| (n, *t))
                    .filter(|(n, _)| !poses.iter().any(|(p, _)| p == n))
                    .collect();
                keys.extend(poses.iter().copied());
                s.doc_mut().timeline.key_nodes_in(frame, &keys, mode)?;
                s.overrides.clear();
            } else {
                for &(n, t) in &poses {
                    s.overrides.set(n, t);
                }
            }
            Ok::<_, EditError>(label)
        })?;
        if auto_key {
            self.selection.key = Some(frame);
        }
        Ok(())
    }
}
