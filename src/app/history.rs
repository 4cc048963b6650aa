//! Undo and redo. Each step keeps a snapshot of the state before it: the
//! document and the unkeyed edits. Snapshots are cheap because the timeline
//! shares its scene and keyframes between clones and copies only what an
//! edit changes (see [`crate::anim::Timeline`]): a transform or parameter
//! edit costs the one keyframe or the scene it touched, not the document.
//!
//! Edits of one gesture (a drag of a handle, a field or a slider) merge into
//! one step until [`History::seal`]; [`History::cancel`] undoes an open
//! gesture without leaving a redo step. The history is bounded by
//! [`Limits`]: the oldest steps go first.

use std::collections::{HashSet, VecDeque};
use std::sync::Arc;

use crate::anim::{Document, NodeId, Overrides};

/// The state undo and redo move between.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    doc: Document,
    /// Unkeyed edits, made at `edits_at`.
    pub overrides: Overrides,
    /// The frame the unkeyed edits were made at: undo and redo go back to it.
    /// Only meaningful while there are some; the current frame itself is the
    /// editor's (`Playback::frame`), not history.
    pub edits_at: u32,
    /// Changes whenever the document does, so that "saved" can be a number.
    doc_id: u64,
}

impl Snapshot {
    fn new(doc: Document) -> Snapshot {
        Snapshot {
            doc,
            overrides: Overrides::default(),
            edits_at: 0,
            doc_id: next_id(),
        }
    }

    pub fn doc(&self) -> &Document {
        &self.doc
    }

    /// Changes whenever the document does (for caches of what is derived from it).
    pub fn doc_id(&self) -> u64 {
        self.doc_id
    }

    /// The document, to change: marks it changed.
    pub fn doc_mut(&mut self) -> &mut Document {
        self.doc_id = next_id();
        &mut self.doc
    }
}

fn next_id() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// What makes consecutive edits one step: the same kind of edit of the same
/// thing, in one gesture.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MergeKey {
    /// A node's transform, by its identity.
    Transform(NodeId),
    Param(NodeId, String),
    /// A node's morph target weights at a frame.
    Weights(NodeId, u32),
    /// A drag of a node's keys in the graph editor.
    Keys(NodeId),
    /// A key's shape (tension, continuity, bias) dragged in the inspector.
    Shape(NodeId, Vec<u32>),
    /// A drag of a node by IK (its chain's joints).
    Ik(NodeId),
    Fps,
    Length,
    /// A strip's fade, dragged in its menu (the strip by its start frame).
    StripFade(u32),
}

/// How much history is kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub steps: usize,
    /// Bytes held by snapshots beyond what they share with their neighbours.
    pub bytes: usize,
}

impl Default for Limits {
    /// 1,000 steps or 256 MiB, whichever comes first.
    fn default() -> Self {
        Limits {
            steps: 1000,
            bytes: 256 << 20,
        }
    }
}

#[derive(Clone, Debug)]
struct Step {
    label: String,
    /// Undo stack: the state before the step. Redo stack: the state after.
    state: Snapshot,
    merge: Option<MergeKey>,
    bytes: usize,
}

#[derive(Clone, Debug)]
pub struct History {
    current: Snapshot,
    undo: VecDeque<Step>,
    redo: Vec<Step>,
    /// The newest undo step still takes edits of its gesture.
    open: bool,
    saved: Option<u64>,
    limits: Limits,
    bytes: usize,
}

/// Bytes `a` holds that `b` does not share.
fn unique_bytes(a: &Snapshot, b: &Snapshot) -> usize {
    let (ta, tb) = (&a.doc.timeline, &b.doc.timeline);
    let mut bytes = std::mem::size_of::<Snapshot>()
        + ta.frames().len() * (4 + std::mem::size_of::<usize>())
        + a.overrides.len() * std::mem::size_of::<(usize, crate::anim::Transform)>();
    if !Arc::ptr_eq(ta.shared_scene(), tb.shared_scene()) {
        bytes += ta.shared_scene().heap_bytes();
    }
    let theirs: HashSet<*const _> = tb.shared_keys().iter().map(Arc::as_ptr).collect();
    bytes += ta
        .shared_keys()
        .iter()
        .filter(|k| !theirs.contains(&Arc::as_ptr(k)))
        .map(|k| k.heap_bytes())
        .sum::<usize>();
    bytes
}

impl History {
    /// A history that starts at `doc`, which counts as saved.
    pub fn new(doc: Document) -> History {
        let current = Snapshot::new(doc);
        History {
            saved: Some(current.doc_id),
            current,
            undo: VecDeque::new(),
            redo: Vec::new(),
            open: false,
            limits: Limits::default(),
            bytes: 0,
        }
    }

    pub fn with_limits(mut self, limits: Limits) -> History {
        self.limits = limits;
        self.trim();
        self
    }

    pub fn current(&self) -> &Snapshot {
        &self.current
    }

    pub fn doc(&self) -> &Document {
        &self.current.doc
    }

    /// The state before the open gesture, if it is one of `key`'s.
    pub fn gesture_start(&self, key: &MergeKey) -> Option<&Snapshot> {
        let last = self.undo.back()?;
        (self.open && last.merge.as_ref() == Some(key)).then_some(&last.state)
    }

    /// Runs `edit` on the current state. On `Ok(label)` the result becomes
    /// current, as a new undo step (or merged into the open gesture when
    /// `merge` matches it); on `Err` nothing changes. A change that turns
    /// out to change nothing leaves no step.
    pub fn edit<E>(
        &mut self,
        merge: Option<MergeKey>,
        edit: impl FnOnce(&mut Snapshot) -> Result<String, E>,
    ) -> Result<(), E> {
        let mut next = self.current.clone();
        let label = edit(&mut next)?;
        let unchanged = next.overrides == self.current.overrides
            && (next.doc_id == self.current.doc_id || next.doc == self.current.doc);
        if unchanged {
            return Ok(());
        }
        let merging = merge.is_some() && self.gesture_start(merge.as_ref().unwrap()).is_some();
        let before = std::mem::replace(&mut self.current, next);
        self.clear_redo();
        if merging {
            let step = self.undo.back_mut().expect("gesture_start found it");
            step.label = label;
            self.bytes -= step.bytes;
            step.bytes = unique_bytes(&step.state, &self.current);
            self.bytes += step.bytes;
        } else {
            let bytes = unique_bytes(&before, &self.current);
            self.bytes += bytes;
            self.undo.push_back(Step {
                label,
                state: before,
                merge,
                bytes,
            });
        }
        self.open = true;
        self.trim();
        Ok(())
    }

    /// Changes every state in the history alike (current, undo and redo),
    /// without a step and without changing what counts as saved: for what
    /// is not an edit but a change of how the document is held (a shader's
    /// parameters edited in its source while the program runs).
    pub fn migrate(&mut self, f: impl Fn(&mut Document)) {
        f(&mut self.current.doc);
        for s in self.undo.iter_mut().chain(self.redo.iter_mut()) {
            f(&mut s.state.doc);
        }
    }

    /// Ends the gesture: the next edit starts a new step.
    pub fn seal(&mut self) {
        self.open = false;
    }

    /// Undoes the open gesture as if it never happened (no redo step).
    /// Returns whether there was one.
    pub fn cancel(&mut self) -> bool {
        if !self.open {
            return false;
        }
        self.open = false;
        match self.undo.pop_back() {
            Some(step) => {
                self.bytes -= step.bytes;
                self.current = step.state;
                true
            }
            None => false,
        }
    }

    /// Goes back one step; returns its label.
    pub fn undo(&mut self) -> Option<String> {
        let step = self.undo.pop_back()?;
        self.open = false;
        self.bytes -= step.bytes;
        let after = std::mem::replace(&mut self.current, step.state);
        let bytes = unique_bytes(&after, &self.current);
        self.bytes += bytes;
        self.redo.push(Step {
            label: step.label.clone(),
            state: after,
            merge: None,
            bytes,
        });
        Some(step.label)
    }

    /// Goes forward one step; returns its label.
    pub fn redo(&mut self) -> Option<String> {
        let step = self.redo.pop()?;
        self.open = false;
        self.bytes -= step.bytes;
        let before = std::mem::replace(&mut self.current, step.state);
        let bytes = unique_bytes(&before, &self.current);
        self.bytes += bytes;
        self.undo.push_back(Step {
            label: step.label.clone(),
            state: before,
            merge: None,
            bytes,
        });
        Some(step.label)
    }

    pub fn undo_label(&self) -> Option<&str> {
        self.undo.back().map(|s| s.label.as_str())
    }

    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }

    /// The document as it is now is what the file holds.
    pub fn mark_saved(&mut self) {
        self.saved = Some(self.current.doc_id);
    }

    /// The document differs from the saved one: undoing back to the saved
    /// state makes it clean again.
    pub fn is_dirty(&self) -> bool {
        self.saved != Some(self.current.doc_id)
    }

    /// Steps that can be undone, redone, and the bytes they hold.
    pub fn usage(&self) -> (usize, usize, usize) {
        (self.undo.len(), self.redo.len(), self.bytes)
    }

    fn clear_redo(&mut self) {
        for s in self.redo.drain(..) {
            self.bytes -= s.bytes;
        }
    }

    fn trim(&mut self) {
        while self.undo.len() > self.limits.steps
            || (self.bytes > self.limits.bytes && !self.undo.is_empty())
        {
            let old = self.undo.pop_front().expect("not empty");
            self.bytes -= old.bytes;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::{Scene, Timeline, Transform};
    use glam::Vec3;

    fn doc(nodes: usize, keys: u32) -> Document {
        let mut scene = Scene::new();
        for i in 0..nodes {
            scene.add(&format!("n{i}"), None, None).unwrap();
        }
        let mut timeline = Timeline::new(scene, vec![Transform::default(); nodes]).unwrap();
        for k in 1..keys {
            timeline
                .set_keyframe(k * 10, vec![Transform::default(); nodes])
                .unwrap();
        }
        Document::from(timeline)
    }

    fn nudge(h: &mut History, node: usize, x: f32, merge: bool) {
        let key = merge.then(|| MergeKey::Transform(h.doc().timeline.scene().id(node)));
        h.edit::<()>(key, |s| {
            let t = Transform {
                translation: Vec3::X * x,
                ..Transform::default()
            };
            s.overrides.set(node, t);
            Ok(format!("Move n{node}"))
        })
        .unwrap();
    }

    #[test]
    fn a_gesture_is_one_step_until_sealed_and_cancel_restores() {
        let mut h = History::new(doc(3, 2));
        for x in 1..5 {
            nudge(&mut h, 1, x as f32, true);
        }
        assert_eq!(h.usage().0, 1, "one drag, one step");
        h.seal();
        nudge(&mut h, 1, 9.0, true);
        assert_eq!(h.usage().0, 2);
        assert!(h.cancel());
        assert_eq!(h.current().overrides.get(1).unwrap().translation.x, 4.0);
        assert_eq!(h.usage(), (1, 0, h.usage().2));
        assert!(!h.cancel(), "nothing open any more");
        assert_eq!(h.undo().as_deref(), Some("Move n1"));
        assert!(h.current().overrides.is_empty());
        assert_eq!(h.redo_label(), Some("Move n1"));
        h.redo();
        assert_eq!(h.current().overrides.get(1).unwrap().translation.x, 4.0);
    }

    #[test]
    fn dirty_is_the_distance_from_the_saved_document() {
        let mut h = History::new(doc(2, 1));
        assert!(!h.is_dirty());
        h.edit::<()>(None, |s| {
            s.doc_mut().timeline.set_fps(12.0).unwrap();
            Ok("Set fps".into())
        })
        .unwrap();
        assert!(h.is_dirty());
        h.undo();
        assert!(!h.is_dirty(), "back at the saved state");
        h.redo();
        h.mark_saved();
        assert!(!h.is_dirty());
        h.undo();
        assert!(h.is_dirty(), "the saved state is now the later one");
        // unkeyed edits are not the document
        h.redo();
        nudge(&mut h, 0, 1.0, false);
        assert!(!h.is_dirty());
        // an edit that changes nothing leaves no step
        let steps = h.usage().0;
        h.edit::<()>(None, |s| {
            s.doc_mut();
            Ok("nothing".into())
        })
        .unwrap();
        assert_eq!(h.usage().0, steps);
    }

    #[test]
    fn a_new_edit_drops_the_redo_steps_and_limits_bound_the_rest() {
        let mut h = History::new(doc(2, 1)).with_limits(Limits {
            steps: 3,
            bytes: usize::MAX,
        });
        for x in 0..5 {
            nudge(&mut h, 0, x as f32 + 1.0, false);
        }
        assert_eq!(h.usage().0, 3, "the oldest went first");
        h.undo();
        h.undo();
        assert_eq!(h.usage().1, 2);
        nudge(&mut h, 1, 1.0, false);
        assert_eq!(h.usage().1, 0);
        let mut tight = History::new(doc(100, 4)).with_limits(Limits {
            steps: 100,
            bytes: 20_000,
        });
        for k in 0..20 {
            tight
                .edit::<()>(None, |s| {
                    let frame = (k % 4) * 10;
                    let t = Transform {
                        scale: Vec3::splat(k as f32 + 2.0),
                        ..Transform::default()
                    };
                    s.doc_mut()
                        .timeline
                        .set_keyframe(frame, vec![t; 100])
                        .unwrap();
                    Ok("Keyframe".into())
                })
                .unwrap();
        }
        let (steps, _, bytes) = tight.usage();
        assert!(
            bytes <= 20_000 && steps < 20,
            "{steps} steps, {bytes} bytes"
        );
    }

    #[test]
    fn a_keyframe_edit_of_a_big_document_costs_one_keyframe() {
        let mut h = History::new(doc(10_000, 16));
        let moved = Transform {
            translation: Vec3::Y,
            ..Transform::default()
        };
        h.edit::<()>(None, |s| {
            s.doc_mut()
                .timeline
                .set_keyframe(50, vec![moved; 10_000])
                .unwrap();
            Ok("Keyframe".into())
        })
        .unwrap();
        let (_, _, bytes) = h.usage();
        // The step keeps the old keyframe 50 (one keyframe: 84 bytes a node),
        // not the 16 of them.
        assert!(bytes < 1_000_000, "{bytes}");
        assert!(bytes > 10_000 * 80, "{bytes}");
    }
}
