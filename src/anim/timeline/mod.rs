//! Keyframes over time and interpolation between them (spec §2.2).
//!
//! Here: the [`Timeline`] data (its scene, keyframes and settings), the
//! per-node index of its keys, and what reads them as they are. Beside it:
//! `keyframe.rs` (one keyframe's values), `error.rs` ([`TimelineError`]),
//! `weights.rs` (morph target weights), `scene_edits.rs` (mesh, name and
//! tree edits), `key_edits.rs` (keying, unkeying and moving keys, the
//! camera's keys) and `sampling.rs` (interpolation at a frame, apart from
//! the data as ozz-animation keeps its sampling job: the spans, the
//! blocks of slerps and the squad cache a pose keeps).

use std::sync::{Arc, OnceLock};

use glam::{Quat, Vec3};

use super::curve::{RotationCurve, Tangents};
use super::scene::{Scene, Transform};

pub use error::TimelineError;
pub use keyframe::Keyframe;

mod error;
mod key_edits;
mod keyframe;
pub(crate) mod sampling;
mod scene_edits;
mod weights;

/// The frames per second of a new timeline.
pub const DEFAULT_FPS: f32 = 30.0;

/// One node's interpolated local transform. `rotation_deg` is what the spec's
/// Scene API returns; `rotation` is the quaternion it was computed from, and
/// what the model matrix is built from (no lossy Euler round trip).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub translation: Vec3,
    pub rotation: Quat,
    pub rotation_deg: Vec3,
    pub scale: Vec3,
}

/// The hierarchy, its keyframes, fps and length.
///
/// Invariants: a keyframe at frame 0 always exists and holds every node;
/// every keyframe has one transform slot per scene node and holds at least
/// one node; `frames` is sorted and unique; either every keyframe holds a
/// camera (an animated camera) or none does; `tracks` is None when every
/// keyframe holds every node and otherwise lists each node's own keys.
///
/// The scene and each keyframe are shared (`Arc`) between clones and copied
/// only when changed, so the editor's undo history, which keeps a clone per
/// step, pays for what a step changed and not for the whole timeline.
#[derive(Clone, Debug)]
pub struct Timeline {
    scene: Arc<Scene>,
    frames: Vec<u32>,
    keys: Vec<Arc<Keyframe>>,
    fps: f32,
    length: u32,
    tangents: Tangents,
    rotation: RotationCurve,
    /// Derived from `keys` on first use after a change (loading adds
    /// keyframes one by one without rebuilding it each time).
    tracks: OnceLock<Option<Arc<Tracks>>>,
}

/// Timelines are equal when their scene, keyframes and settings are:
/// `tracks` is derived from the keyframes.
impl PartialEq for Timeline {
    fn eq(&self, other: &Self) -> bool {
        self.scene == other.scene
            && self.frames == other.frames
            && self.keys == other.keys
            && self.fps == other.fps
            && self.length == other.length
            && self.tangents == other.tangents
            && self.rotation == other.rotation
    }
}

/// Each node's own keys, where some keyframe does not hold every node.
#[derive(Clone, Debug, PartialEq, Default)]
struct Tracks {
    /// Per node: the frames of the keyframes that hold it, ascending.
    frames: Vec<Vec<u32>>,
    /// Per node: those keyframes' indices in `Timeline::keys`.
    keys: Vec<Vec<usize>>,
}

impl Timeline {
    /// A timeline whose frame 0 holds `first`.
    pub fn new(scene: Scene, first: Vec<Transform>) -> Result<Self, TimelineError> {
        let mut tl = Timeline {
            scene: Arc::new(scene),
            frames: Vec::new(),
            keys: Vec::new(),
            fps: DEFAULT_FPS,
            length: 1,
            tangents: Tangents::Uniform,
            rotation: RotationCurve::Slerp,
            tracks: OnceLock::new(),
        };
        tl.set_keyframe(0, first)?;
        tl.conform_weights();
        Ok(tl)
    }

    /// The index in `keys` of node `node`'s own key at `frame`.
    fn node_key(&self, frame: u32, node: usize) -> Result<usize, TimelineError> {
        self.frames
            .binary_search(&frame)
            .ok()
            .filter(|&i| self.keys[i].holds(node))
            .ok_or(TimelineError::NoNodeKey { node, frame })
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Forgets `tracks` after the keyframes changed: the next read rebuilds them.
    fn reindex(&mut self) {
        self.tracks = OnceLock::new();
    }

    /// Each node's own keys; None while every keyframe holds every node.
    fn tracks(&self) -> Option<&Tracks> {
        self.tracks.get_or_init(|| self.build_tracks()).as_deref()
    }

    fn build_tracks(&self) -> Option<Arc<Tracks>> {
        if self.keys.iter().all(|k| k.holds_all() && !k.has_shapes()) {
            return None;
        }
        let n = self.scene.len();
        let mut tracks = Tracks {
            frames: vec![Vec::new(); n],
            keys: vec![Vec::new(); n],
        };
        for (i, (key, &f)) in self.keys.iter().zip(&self.frames).enumerate() {
            for node in (0..n).filter(|&node| key.holds(node)) {
                tracks.frames[node].push(f);
                tracks.keys[node].push(i);
            }
        }
        Some(Arc::new(tracks))
    }

    /// Whether some keyframe holds only some of the nodes.
    pub fn has_partial_keys(&self) -> bool {
        self.keys.iter().any(|k| !k.holds_all())
    }

    /// Whether some key has a shape other than the default.
    pub fn has_key_shapes(&self) -> bool {
        self.keys.iter().any(|k| k.has_shapes())
    }

    /// The frames at which node `node` is keyed, ascending (frame 0 first).
    pub fn node_frames(&self, node: usize) -> &[u32] {
        match self.tracks() {
            Some(t) => &t.frames[node],
            None => &self.frames,
        }
    }

    pub fn fps(&self) -> f32 {
        self.fps
    }

    pub fn set_fps(&mut self, fps: f32) -> Result<(), TimelineError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(TimelineError::BadFps(fps));
        }
        self.fps = fps;
        Ok(())
    }

    /// Number of frames: playback covers 0..length. At least 1, and at
    /// least the last keyframe: a keyframe at frame `length` itself closes a
    /// loop (playback wraps from `length − 1` onto frame 0, which it should
    /// equal, so the loop has neither a hold nor a jump).
    pub fn length(&self) -> u32 {
        self.length
    }

    /// The shortest length the keyframes allow.
    pub fn min_length(&self) -> u32 {
        self.last_frame().max(1)
    }

    /// Sets the length, but never below [`Self::min_length`].
    pub fn set_length(&mut self, length: u32) {
        self.length = length.max(self.min_length());
    }

    pub fn last_frame(&self) -> u32 {
        *self.frames.last().expect("frame 0 always exists")
    }

    pub fn tangents(&self) -> Tangents {
        self.tangents
    }

    pub fn set_tangents(&mut self, tangents: Tangents) {
        self.tangents = tangents;
    }

    /// How rotations are interpolated in cubic mode.
    pub fn rotation_curve(&self) -> RotationCurve {
        self.rotation
    }

    pub fn set_rotation_curve(&mut self, rotation: RotationCurve) {
        self.rotation = rotation;
    }

    /// Keyframe frames, ascending; the first is always 0.
    pub fn frames(&self) -> &[u32] {
        &self.frames
    }

    /// Every node's transform at frame 0 (which holds every node).
    pub fn rest(&self) -> &[Transform] {
        &self.keys[0].transforms
    }

    pub fn keyframe(&self, frame: u32) -> Option<&Keyframe> {
        self.frames
            .binary_search(&frame)
            .ok()
            .map(|i| &*self.keys[i])
    }

    /// Whether the keyframes hold a camera (the camera is animated).
    pub fn camera_keyed(&self) -> bool {
        self.keys.first().is_some_and(|k| k.camera.is_some())
    }

    /// The keyframe values, shared: the undo history compares these to tell
    /// what a step changed.
    pub fn shared_keys(&self) -> &[Arc<Keyframe>] {
        &self.keys
    }

    /// The hierarchy, shared (see [`Self::shared_keys`]).
    pub fn shared_scene(&self) -> &Arc<Scene> {
        &self.scene
    }
}
