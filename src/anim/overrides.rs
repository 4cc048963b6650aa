//! Unkeyed edits: local transforms (and a camera) that stand in for the
//! timeline's at the frame being edited, until "Keyframe it" records them.

use super::scene::Transform;
use super::stage_spec::CameraSpec;

/// Local transforms by node, sorted by node index (so a pose update walks
/// them alongside the nodes, one comparison per node), and the camera.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    edits: Vec<(usize, Transform)>,
    /// The camera moved to a view, not keyed yet.
    pub camera: Option<CameraSpec>,
}

impl Overrides {
    /// No edits: the timeline as it is.
    pub const NONE: Overrides = Overrides {
        edits: Vec::new(),
        camera: None,
    };

    pub fn get(&self, node: usize) -> Option<&Transform> {
        self.edits
            .binary_search_by_key(&node, |(n, _)| *n)
            .ok()
            .map(|i| &self.edits[i].1)
    }

    pub fn set(&mut self, node: usize, transform: Transform) {
        match self.edits.binary_search_by_key(&node, |(n, _)| *n) {
            Ok(i) => self.edits[i].1 = transform,
            Err(i) => self.edits.insert(i, (node, transform)),
        }
    }

    /// Drops node `node`'s edit, if it has one.
    pub fn remove(&mut self, node: usize) {
        if let Ok(i) = self.edits.binary_search_by_key(&node, |(n, _)| *n) {
            self.edits.remove(i);
        }
    }

    pub fn clear(&mut self) {
        self.edits.clear();
        self.camera = None;
    }

    pub fn is_empty(&self) -> bool {
        self.edits.is_empty() && self.camera.is_none()
    }

    /// How many nodes have an unkeyed edit.
    pub fn len(&self) -> usize {
        self.edits.len()
    }

    /// (node, transform), by node.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &Transform)> {
        self.edits.iter().map(|(n, t)| (*n, t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn set_keeps_nodes_sorted_and_replaces() {
        let t = |x: f32| Transform {
            translation: Vec3::splat(x),
            ..Transform::default()
        };
        let mut o = Overrides::default();
        o.set(5, t(5.0));
        o.set(1, t(1.0));
        o.set(3, t(3.0));
        o.set(1, t(10.0));
        let nodes: Vec<usize> = o.iter().map(|(n, _)| n).collect();
        assert_eq!(nodes, [1, 3, 5]);
        assert_eq!(o.get(1), Some(&t(10.0)));
        assert_eq!(o.get(2), None);
        assert_eq!(o.len(), 3);
        o.clear();
        assert!(o.is_empty());
    }
}
