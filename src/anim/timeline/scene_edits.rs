//! Edits of the timeline's scene: a node's mesh, its name, and the
//! hierarchy itself, with every keyframe rebuilt to match.

use std::sync::Arc;

use super::Timeline;
use super::error::TimelineError;
use super::keyframe::Keyframe;
use crate::anim::scene::{Mesh, SceneError, Source, Transform, TreeEdit};

impl Timeline {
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
}
