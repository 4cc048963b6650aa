//! One keyframe: the nodes' transforms at a frame (those it holds), their
//! quaternions as interpolation reads them, the keys' shapes and morph
//! target weights, and the camera where the timeline keys it.

use glam::{Quat, Vec3A};

use crate::anim::curve::KeyShape;
use crate::anim::scene::Transform;
use crate::anim::stage_spec::CameraSpec;

/// A node's keyframed values as interpolation reads them: the quaternion
/// derived once from the Euler angles, and SIMD-friendly vectors, 48 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct KeyValue {
    pub(super) rotation: Quat,
    pub(super) translation: Vec3A,
    pub(super) scale: Vec3A,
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
    pub(super) transforms: Vec<Transform>,
    pub(super) values: Vec<KeyValue>,
    pub(super) camera: Option<CameraSpec>,
    /// Which nodes the keyframe holds; None: every one.
    pub(super) held: Option<Vec<bool>>,
    /// Each held node's key shape (tension, continuity, bias, hold); None:
    /// every one the default.
    pub(super) shapes: Option<Vec<KeyShape>>,
    /// Per node, the morph target weights of its key (one per target of
    /// the mesh it draws; empty for a node without targets). Empty when no
    /// node of the scene has morph targets.
    pub(super) weights: Vec<Box<[f32]>>,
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

    pub(super) fn set_shape(&mut self, node: usize, shape: KeyShape) {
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
    pub(super) fn set(&mut self, node: usize, t: Transform) {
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
