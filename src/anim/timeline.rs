//! Keyframes over time and interpolation between them (spec §2.2).

use std::sync::{Arc, OnceLock};

use glam::{Quat, Vec3, Vec3A, Vec4};

use super::curve::{self, Interpolation, KeyShape, RotationCurve, Span, Tangents, Weights};
use super::rotation::{
    Squad, quat_to_euler_deg, slerp, slerp_weights, squad_control, squad_control_shaped, squad_into,
};
use super::scene::{Mesh, Scene, SceneError, Source, Transform, TreeEdit};
use super::stage_spec::CameraSpec;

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

/// A node's keyframed values as interpolation reads them: the quaternion
/// derived once from the Euler angles, and SIMD-friendly vectors, 48 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct KeyValue {
    rotation: Quat,
    translation: Vec3A,
    scale: Vec3A,
}

/// The nodes' transforms at one frame, in scene order, and the camera
/// where the timeline keys it. A keyframe holds every node (the spec's
/// "Keyframe it") or some of them ("Key selected"): a node it does not hold
/// is not keyed there, and its curve runs through its own keys only. Frame
/// 0 holds every node.
#[derive(Clone, Debug)]
pub struct Keyframe {
    /// One per scene node; a slot the keyframe does not hold is never read
    /// by interpolation.
    transforms: Vec<Transform>,
    values: Vec<KeyValue>,
    camera: Option<CameraSpec>,
    /// Which nodes the keyframe holds; None: every one.
    held: Option<Vec<bool>>,
    /// Each held node's key shape (tension, continuity, bias, hold); None:
    /// every one the default.
    shapes: Option<Vec<KeyShape>>,
    /// Per node, the morph target weights of its key (one per target of
    /// the mesh it draws; empty for a node without targets). Empty when no
    /// node of the scene has morph targets.
    weights: Vec<Box<[f32]>>,
}

/// Keyframes are equal when they hold the same nodes with the same
/// transforms and camera: what a slot not held contains does not count.
impl PartialEq for Keyframe {
    fn eq(&self, other: &Self) -> bool {
        self.camera == other.camera
            && self.transforms.len() == other.transforms.len()
            && (0..self.transforms.len()).all(|n| {
                self.transform(n) == other.transform(n)
                    && self.shape(n) == other.shape(n)
                    && self.weights(n) == other.weights(n)
            })
    }
}

impl Keyframe {
    pub fn new(transforms: Vec<Transform>) -> Self {
        let values = transforms
            .iter()
            .map(|t| KeyValue {
                rotation: t.rotation(),
                translation: t.translation.into(),
                scale: t.scale.into(),
            })
            .collect();
        Keyframe {
            transforms,
            values,
            camera: None,
            held: None,
            shapes: None,
            weights: Vec::new(),
        }
    }

    /// Node `node`'s morph target weights here (empty where the keyframe
    /// does not hold it, or its mesh has no targets).
    pub fn weights(&self, node: usize) -> &[f32] {
        match self.weights.get(node) {
            Some(w) if self.holds(node) => w,
            _ => &[],
        }
    }

    /// Node `node`'s key shape here (the default where it has none, or the
    /// keyframe does not hold it).
    pub fn shape(&self, node: usize) -> KeyShape {
        match &self.shapes {
            Some(s) if self.holds(node) => s[node],
            _ => KeyShape::DEFAULT,
        }
    }

    /// Whether some node's key here has a shape other than the default.
    pub fn has_shapes(&self) -> bool {
        self.shapes.is_some()
    }

    fn set_shape(&mut self, node: usize, shape: KeyShape) {
        let len = self.transforms.len();
        let shapes = self
            .shapes
            .get_or_insert_with(|| vec![KeyShape::DEFAULT; len]);
        shapes[node] = shape;
        if shapes.iter().all(KeyShape::is_default) {
            self.shapes = None;
        }
    }

    /// Every node's transform, in scene order, for a keyframe that holds
    /// every node (frame 0 always does); None for one that holds some.
    pub fn transforms(&self) -> Option<&[Transform]> {
        self.held.is_none().then_some(&self.transforms[..])
    }

    /// Node `node`'s transform, if this keyframe holds it.
    pub fn transform(&self, node: usize) -> Option<&Transform> {
        self.holds(node).then(|| &self.transforms[node])
    }

    /// Whether this keyframe keys node `node`.
    pub fn holds(&self, node: usize) -> bool {
        node < self.transforms.len() && self.held.as_ref().is_none_or(|h| h[node])
    }

    /// Whether this keyframe holds every node.
    pub fn holds_all(&self) -> bool {
        self.held.is_none()
    }

    /// Keys node `node` here with `t`.
    fn set(&mut self, node: usize, t: Transform) {
        self.transforms[node] = t;
        self.values[node] = KeyValue {
            rotation: t.rotation(),
            translation: t.translation.into(),
            scale: t.scale.into(),
        };
        if let Some(h) = &mut self.held {
            h[node] = true;
            if h.iter().all(|&b| b) {
                self.held = None;
            }
        }
    }

    /// The camera at this keyframe, where the timeline keys it.
    pub fn camera(&self) -> Option<&CameraSpec> {
        self.camera.as_ref()
    }

    /// Bytes this keyframe holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        self.transforms.len() * std::mem::size_of::<Transform>()
            + self.values.len() * std::mem::size_of::<KeyValue>()
            + self.weights.len() * std::mem::size_of::<Box<[f32]>>()
            + self
                .weights
                .iter()
                .map(|w| std::mem::size_of_val(&**w))
                .sum::<usize>()
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimelineError {
    #[error("frame 0 is the first keyframe and cannot be removed")]
    RemoveFrameZero,
    #[error("there is no keyframe at frame {0}")]
    NoKeyframe(u32),
    #[error("a keyframe has {got} node transforms but the scene has {want} nodes")]
    WrongNodeCount { got: usize, want: usize },
    #[error("frame 0 holds every node: its keys cannot be removed")]
    UnkeyFrameZero,
    #[error("there is no node {0}")]
    NoNode(usize),
    #[error("tension, continuity and bias are numbers from -1 to 1")]
    BadShape,
    #[error("node {node} has no key at frame {frame}")]
    NoNodeKey { node: usize, frame: u32 },
    #[error("node {node} already has a key at frame {frame}")]
    NodeKeyExists { node: usize, frame: u32 },
    #[error("a transform at frame {0} is not finite")]
    NotFinite(u32),
    #[error("node {node} has {want} morph targets, so a key of it has {want} weights, not {got}")]
    WrongWeightCount {
        node: usize,
        got: usize,
        want: usize,
    },
    #[error("a morph target weight of node {node} at frame {frame} is not finite")]
    WeightNotFinite { node: usize, frame: u32 },
    #[error("fps must be a positive number, not {0}")]
    BadFps(f32),
    #[error("frame 0 is the first keyframe and stays where it is")]
    MoveFrameZero,
    #[error("there is already a keyframe at frame {0}")]
    KeyframeExists(u32),
    #[error("the camera at frame {0} is not a camera: {1}")]
    BadCamera(u32, &'static str),
    #[error(transparent)]
    Scene(#[from] SceneError),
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

/// Where a frame falls for one node: on key index `i` of `Timeline::keys`,
/// or between four control keys (indices into `Timeline::keys`, their
/// frames), with the weights for translation and scale and slerp's t.
enum NodeSpan {
    Key(usize),
    Between {
        keys: [usize; 4],
        frames: [u32; 4],
        w: Weights,
        t: f32,
    },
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

    /// Gives every key of every node that has morph targets as many
    /// weights as its mesh has targets (the mesh's own weights where a key
    /// has none yet, or had another mesh's), and none to the others.
    fn conform_weights(&mut self) {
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

    /// The index in `keys` of node `node`'s own key at `frame`.
    fn node_key(&self, frame: u32, node: usize) -> Result<usize, TimelineError> {
        self.frames
            .binary_search(&frame)
            .ok()
            .filter(|&i| self.keys[i].holds(node))
            .ok_or(TimelineError::NoNodeKey { node, frame })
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

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Changes a node's mesh (shape, shader, parameters).
    pub fn set_mesh(&mut self, node: usize, mesh: Option<Mesh>) {
        Arc::make_mut(&mut self.scene).set_mesh(node, mesh);
        self.conform_weights();
    }

    /// Renames a node; the name must be new and not empty.
    pub fn rename(&mut self, node: usize, name: &str) -> Result<(), TimelineError> {
        if node >= self.scene.len() {
            return Err(SceneError::NoNode(node).into());
        }
        if self.scene.nodes()[node].name == name {
            return Ok(());
        }
        let mut scene = (*self.scene).clone();
        scene.rename(node, name)?;
        self.scene = Arc::new(scene);
        Ok(())
    }

    /// Replaces the hierarchy with an edited one. Every keyframe is rebuilt to
    /// match it: a node from the old tree keeps its keys, a new node is keyed
    /// at frame 0 only (so it stays where it was made until it is keyed
    /// elsewhere). `retransform(key, node, t)` may change a carried-over
    /// transform (to keep a world pose on reparenting).
    pub fn edit_hierarchy(
        &mut self,
        edit: &TreeEdit,
        mut retransform: impl FnMut(usize, usize, Transform) -> Transform,
    ) -> Result<(), TimelineError> {
        let (scene, sources) = edit.build()?;
        let mut keys = Vec::with_capacity(self.keys.len());
        for (k, key) in self.keys.iter().enumerate() {
            let transforms: Vec<Transform> = sources
                .iter()
                .enumerate()
                .map(|(n, s)| match *s {
                    Source::Old(i) => retransform(k, n, key.transforms[i]),
                    Source::New(t) => t,
                })
                .collect();
            if !transforms.iter().all(Transform::is_finite) {
                return Err(TimelineError::NotFinite(self.frames[k]));
            }
            let mut rebuilt = Keyframe::new(transforms);
            rebuilt.camera = key.camera;
            if !key.weights.is_empty() {
                rebuilt.weights = sources
                    .iter()
                    .map(|s| match *s {
                        Source::Old(i) => key.weights[i].clone(),
                        Source::New(_) => Box::default(),
                    })
                    .collect();
            }
            for (n, s) in sources.iter().enumerate() {
                if let Source::Old(i) = *s
                    && !key.shape(i).is_default()
                {
                    rebuilt.set_shape(n, key.shape(i));
                }
            }
            if k > 0 {
                let held: Vec<bool> = sources
                    .iter()
                    .map(|s| match *s {
                        Source::Old(i) => key.holds(i),
                        Source::New(_) => false,
                    })
                    .collect();
                if !held.iter().all(|&h| h) {
                    rebuilt.held = Some(held);
                }
            }
            keys.push(Arc::new(rebuilt));
        }
        self.scene = Arc::new(scene);
        self.keys = keys;
        // A keyframe that held only deleted nodes goes (unless it keys the camera).
        let camera = self.camera_keyed();
        let mut i = 1;
        while i < self.keys.len() {
            if !camera && !(0..self.scene.len()).any(|n| self.keys[i].holds(n)) {
                self.keys.remove(i);
                self.frames.remove(i);
            } else {
                i += 1;
            }
        }
        self.reindex();
        self.conform_weights();
        Ok(())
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

    /// Gives node `node`'s key at `frame` a shape (tension, continuity,
    /// bias and hold for cubic mode; the hold also in linear mode).
    pub fn set_key_shape(
        &mut self,
        frame: u32,
        node: usize,
        shape: KeyShape,
    ) -> Result<(), TimelineError> {
        if !shape.is_valid() {
            return Err(TimelineError::BadShape);
        }
        let i = self.node_key(frame, node)?;
        Arc::make_mut(&mut self.keys[i]).set_shape(node, shape);
        self.reindex();
        Ok(())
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

    /// Adds a keyframe, or replaces the one at the same frame. A node with
    /// morph targets that had no key there gets its weights' value there
    /// when played linearly (see [`Self::set_keyframe_in`]).
    pub fn set_keyframe(
        &mut self,
        frame: u32,
        transforms: Vec<Transform>,
    ) -> Result<(), TimelineError> {
        self.set_keyframe_in(frame, transforms, Interpolation::Linear)
    }

    /// [`Self::set_keyframe`], new keys' morph target weights as `mode`
    /// plays them there (what a player of that mode shows does not change).
    pub fn set_keyframe_in(
        &mut self,
        frame: u32,
        transforms: Vec<Transform>,
        mode: Interpolation,
    ) -> Result<(), TimelineError> {
        if transforms.len() != self.scene.len() {
            return Err(TimelineError::WrongNodeCount {
                got: transforms.len(),
                want: self.scene.len(),
            });
        }
        if !transforms.iter().all(Transform::is_finite) {
            return Err(TimelineError::NotFinite(frame));
        }
        let mut key = Keyframe::new(transforms);
        // An animated camera stays keyed everywhere: a replaced keyframe
        // keeps its camera, a new one gets the camera's path at its frame.
        // ...and its keys keep their shapes. Morph target weights: those of
        // the node's key there, else their curve's linear value.
        key.camera = match self.frames.binary_search(&frame) {
            Ok(i) => {
                key.shapes = self.keys[i].shapes.clone();
                self.keys[i].camera
            }
            Err(_) => self.camera_at(frame, Interpolation::Linear),
        };
        if self.keys.first().is_some_and(|k| !k.weights.is_empty()) {
            key.weights = (0..self.scene.len())
                .map(|n| self.node_weights(n, frame, mode).into())
                .collect();
        }
        self.insert(frame, key);
        Ok(())
    }

    /// Puts `key` at `frame` (replacing any keyframe there).
    fn insert(&mut self, frame: u32, key: Keyframe) {
        let key = Arc::new(key);
        match self.frames.binary_search(&frame) {
            Ok(i) => self.keys[i] = key,
            Err(i) => {
                self.frames.insert(i, frame);
                self.keys.insert(i, key);
            }
        }
        self.length = self.length.max(frame + 1);
        self.reindex();
    }

    /// Keys some nodes at `frame` ("Key selected"): each `(node, transform)`
    /// goes into the keyframe there, which is made (holding only these
    /// nodes) where there is none. The other nodes' keys do not change. A
    /// node with morph targets not keyed there before gets its weights'
    /// value there played linearly (see [`Self::key_nodes_in`]).
    pub fn key_nodes(
        &mut self,
        frame: u32,
        keys: &[(usize, Transform)],
    ) -> Result<(), TimelineError> {
        self.key_nodes_in(frame, keys, Interpolation::Linear)
    }

    /// [`Self::key_nodes`], new keys' morph target weights as `mode` plays
    /// them there.
    pub fn key_nodes_in(
        &mut self,
        frame: u32,
        keys: &[(usize, Transform)],
        mode: Interpolation,
    ) -> Result<(), TimelineError> {
        if let Some(&(n, _)) = keys.iter().find(|(n, _)| *n >= self.scene.len()) {
            return Err(TimelineError::NoNode(n));
        }
        if !keys.iter().all(|(_, t)| t.is_finite()) {
            return Err(TimelineError::NotFinite(frame));
        }
        if keys.is_empty() {
            return Ok(());
        }
        let mut key = match self.frames.binary_search(&frame) {
            Ok(i) => (*self.keys[i]).clone(),
            Err(_) => {
                let rest = &self.keys[0];
                let mut key = Keyframe::new(rest.transforms.clone());
                key.weights = rest.weights.clone();
                key.held = Some(vec![false; self.scene.len()]);
                key.camera = self.camera_at(frame, Interpolation::Linear);
                key
            }
        };
        let fresh: Vec<(usize, Box<[f32]>)> = if self.has_morphs() {
            keys.iter()
                .filter(|&&(n, _)| !key.holds(n))
                .map(|&(n, _)| (n, self.node_weights(n, frame, mode).into()))
                .collect()
        } else {
            Vec::new()
        };
        for &(n, t) in keys {
            key.set(n, t);
        }
        for (n, w) in fresh {
            key.weights[n] = w;
        }
        self.insert(frame, key);
        Ok(())
    }

    /// Moves some of node `node`'s keys in time, all at once: each
    /// `(from, to)` takes its key at `from` to `to`. Its key at frame 0
    /// stays, and a frame where the node keeps another key is refused
    /// (nothing is overwritten); on a refusal nothing changes.
    pub fn move_node_keys(
        &mut self,
        node: usize,
        moves: &[(u32, u32)],
    ) -> Result<(), TimelineError> {
        if node >= self.scene.len() {
            return Err(TimelineError::NoNode(node));
        }
        let moves: Vec<(u32, u32)> = moves.iter().copied().filter(|(f, t)| f != t).collect();
        let mut keys = Vec::with_capacity(moves.len());
        for &(from, _) in &moves {
            if from == 0 {
                return Err(TimelineError::MoveFrameZero);
            }
            match self.keyframe(from) {
                Some(k) if k.holds(node) => {
                    keys.push((k.transforms[node], k.shape(node), k.weights(node).to_vec()))
                }
                _ => return Err(TimelineError::NoNodeKey { node, frame: from }),
            }
        }
        let leaving: Vec<u32> = moves.iter().map(|m| m.0).collect();
        let mut landing: Vec<u32> = Vec::with_capacity(moves.len());
        for &(_, to) in &moves {
            let kept = self.node_frames(node).contains(&to) && !leaving.contains(&to);
            if kept || landing.contains(&to) {
                return Err(TimelineError::NodeKeyExists { node, frame: to });
            }
            landing.push(to);
        }
        for &from in &leaving {
            self.unkey_nodes(from, &[node])?;
        }
        for (&(_, to), (t, shape, weights)) in moves.iter().zip(keys) {
            self.key_nodes(to, &[(node, t)])?;
            self.set_key_shape(to, node, shape)?;
            self.key_weights(to, node, &weights)?;
        }
        Ok(())
    }

    /// Takes some nodes' keys out of the keyframe at `frame`; the keyframe
    /// goes when it holds no node any more (and does not key the camera).
    /// Frame 0 keeps every node's key.
    pub fn unkey_nodes(&mut self, frame: u32, nodes: &[usize]) -> Result<(), TimelineError> {
        if frame == 0 {
            return Err(TimelineError::UnkeyFrameZero);
        }
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        if let Some(&n) = nodes.iter().find(|&&n| n >= self.scene.len()) {
            return Err(TimelineError::NoNode(n));
        }
        let len = self.scene.len();
        let key = Arc::make_mut(&mut self.keys[i]);
        for &n in nodes {
            key.set_shape(n, KeyShape::DEFAULT);
        }
        let held = key.held.get_or_insert_with(|| vec![true; len]);
        for &n in nodes {
            held[n] = false;
        }
        if held.iter().all(|&h| h) {
            key.held = None;
        }
        if !self.camera_keyed() && !(0..len).any(|n| self.keys[i].holds(n)) {
            self.frames.remove(i);
            self.keys.remove(i);
        }
        self.reindex();
        Ok(())
    }

    /// Whether the keyframes hold a camera (the camera is animated).
    pub fn camera_keyed(&self) -> bool {
        self.keys.first().is_some_and(|k| k.camera.is_some())
    }

    /// Keys the camera at the keyframe at `frame`. Where the camera was not
    /// keyed yet, every other keyframe gets `elsewhere` (the still camera
    /// until now), so that it is keyed everywhere.
    pub fn key_camera(
        &mut self,
        frame: u32,
        camera: CameraSpec,
        elsewhere: CameraSpec,
    ) -> Result<(), TimelineError> {
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        for (c, f) in [(&camera, frame), (&elsewhere, frame)] {
            c.check().map_err(|e| TimelineError::BadCamera(f, e))?;
        }
        if !self.camera_keyed() {
            for key in &mut self.keys {
                Arc::make_mut(key).camera = Some(elsewhere);
            }
        }
        Arc::make_mut(&mut self.keys[i]).camera = Some(camera);
        Ok(())
    }

    /// Stops keying the camera: no keyframe holds one any more.
    pub fn unkey_camera(&mut self) {
        if self.camera_keyed() {
            for key in &mut self.keys {
                Arc::make_mut(key).camera = None;
            }
        }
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

    /// Removes a keyframe. Frame 0 is refused, as is a frame with no keyframe.
    pub fn remove_keyframe(&mut self, frame: u32) -> Result<(), TimelineError> {
        if frame == 0 {
            return Err(TimelineError::RemoveFrameZero);
        }
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        self.frames.remove(i);
        self.keys.remove(i);
        self.reindex();
        Ok(())
    }

    /// Moves the keyframe at `from` to `to`. Frame 0 stays, and a frame that
    /// already has a keyframe is refused (nothing is overwritten by a drag).
    pub fn move_keyframe(&mut self, from: u32, to: u32) -> Result<(), TimelineError> {
        if from == 0 {
            return Err(TimelineError::MoveFrameZero);
        }
        let i = self
            .frames
            .binary_search(&from)
            .map_err(|_| TimelineError::NoKeyframe(from))?;
        if from == to {
            return Ok(());
        }
        if self.frames.binary_search(&to).is_ok() {
            return Err(TimelineError::KeyframeExists(to));
        }
        self.frames.remove(i);
        let key = self.keys.remove(i);
        let j = self.frames.binary_search(&to).unwrap_err();
        self.frames.insert(j, to);
        self.keys.insert(j, key);
        self.length = self.length.max(to + 1);
        self.reindex();
        Ok(())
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
    fn node_span(&self, node: usize, frame: u32, mode: Interpolation) -> NodeSpan {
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
const BLOCK: usize = super::rotation::SQUAD_BLOCK;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A keyframe answers for a node past its end as for one it does not
    /// hold: not held, no transform, the default shape, no weights.
    #[test]
    fn a_node_past_the_end_is_not_held() {
        let k = Keyframe::new(vec![Transform::default(); 2]);
        assert!(k.holds(1) && !k.holds(2));
        assert_eq!(k.transform(2), None);
        assert_eq!(k.shape(2), KeyShape::DEFAULT);
        assert!(k.weights(2).is_empty());
    }
}
