//! Reading the editor: the document, the session, and what is derived
//! from them for the panel and the viewport (the pose, cameras, paths).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Mat4;

use super::snapshot::transform_in;
use super::{
    CameraState, Capture, Editor, Playback, PoseKey, Prompts, Selection, View, ViewCamera,
};
use crate::anim::{Document, Interpolation, KeyShape, Mesh, NodeId, Overrides, Pose, Transform};
use crate::app::history::History;
use crate::common::material::{Material, ShaderRegistry};
use crate::sink::frame_path;
use crate::view::stage::Camera;

impl Editor {
    pub fn doc(&self) -> &Document {
        self.history.doc()
    }

    /// The unkeyed edits at the current frame.
    pub fn overrides(&self) -> &Overrides {
        &self.history.current().overrides
    }

    pub fn history(&self) -> &History {
        &self.history
    }

    /// The shaders' parameter tables in use (see [`ShaderRegistry`]).
    pub fn shaders(&self) -> &ShaderRegistry {
        &self.shaders
    }

    /// What the title shows: the file's name, or what the document is
    /// while it has none ("embedded demo", "untitled").
    pub fn name(&self) -> String {
        self.path
            .as_deref()
            .and_then(|p| p.file_name())
            .map_or(self.unnamed.to_string(), |n| {
                n.to_string_lossy().into_owned()
            })
    }

    /// The selected node's index now.
    pub fn selected(&self) -> Option<usize> {
        self.selection
            .node
            .and_then(|id| self.doc().timeline.scene().index_of_id(id))
    }

    /// The hovered node's index now.
    pub fn hovered(&self) -> Option<usize> {
        self.selection
            .hover
            .and_then(|id| self.doc().timeline.scene().index_of_id(id))
    }

    /// The identity of node `node`, if there is one.
    pub(super) fn id_of(&self, node: usize) -> Option<NodeId> {
        let scene = self.doc().timeline.scene();
        (node < scene.len()).then(|| scene.id(node))
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Unsaved changes: the document differs from what was loaded or saved.
    pub fn is_dirty(&self) -> bool {
        self.history.is_dirty()
    }

    /// What quitting or opening another file would lose: unsaved changes, or
    /// a pose edited and not keyed (which no file holds until it is keyed).
    pub fn has_unsaved_work(&self) -> bool {
        self.is_dirty() || self.has_unkeyed()
    }

    /// Some node's pose, or the camera, is edited and not keyed.
    pub fn has_unkeyed(&self) -> bool {
        !self.overrides().is_empty()
    }

    pub fn playback(&self) -> &Playback {
        &self.playback
    }

    pub fn frame(&self) -> u32 {
        self.playback.frame
    }

    pub fn mode(&self) -> Interpolation {
        self.playback.mode
    }

    pub fn capture(&self) -> &Capture {
        &self.capture
    }

    pub fn selection(&self) -> &Selection {
        &self.selection
    }

    pub fn view(&self) -> &View {
        &self.view
    }

    pub fn prompts(&self) -> &Prompts {
        &self.prompts
    }

    pub fn node_name(&self, node: usize) -> &str {
        &self.doc().timeline.scene().nodes()[node].name
    }

    /// The last frame playback reaches.
    pub fn last_frame(&self) -> u32 {
        self.doc().timeline.length().saturating_sub(1)
    }

    /// A node's local transform as shown and edited: the unkeyed edit, or
    /// the timeline's at the current frame.
    pub fn transform(&self, node: usize) -> Transform {
        transform_in(
            self.history.current(),
            node,
            self.playback.frame,
            self.playback.mode,
        )
    }

    /// The names and current weights of the morph targets of the mesh node
    /// `node` draws (none for a node without).
    pub fn morph_weights(&self, node: usize) -> Vec<(String, f32)> {
        let pose = self.pose();
        let Some(morph) = self.doc().timeline.scene().morph_of(node) else {
            return Vec::new();
        };
        morph
            .targets
            .iter()
            .zip(pose.weights_of(node))
            .map(|(t, &w)| (t.name.clone(), w))
            .collect()
    }

    /// The node has an unkeyed edit (the panel marks its fields).
    pub fn is_unkeyed(&self, node: usize) -> bool {
        self.overrides().get(node).is_some()
    }

    /// The camera the window looks through.
    pub fn view_camera(&self) -> Camera {
        self.camera_for(self.view.aspect)
    }

    /// The camera for a picture of `aspect` (a capture): the document's
    /// camera at this frame, or the free camera as it is.
    pub fn camera_for(&self, aspect: f32) -> Camera {
        match self.view.camera {
            ViewCamera::Stage => self.document_camera(aspect),
            ViewCamera::Free(o) => o.camera(),
        }
    }

    /// The document's camera at the current frame: its unkeyed edit, the
    /// keyed camera, the still camera, or one framing the scene.
    pub fn document_camera(&self, aspect: f32) -> Camera {
        match self.overrides().camera {
            Some(c) => c.into(),
            None => self.view.stage.camera(
                &self.doc().timeline,
                self.playback.frame,
                self.playback.mode,
                aspect,
            ),
        }
    }

    /// What the document's camera is at this frame, for the viewport.
    pub fn camera_state(&self) -> CameraState {
        if self.overrides().camera.is_some() {
            CameraState::Unkeyed
        } else if self.doc().timeline.camera_keyed() {
            CameraState::Keyed
        } else if self.doc().camera.is_some() {
            CameraState::Still
        } else {
            CameraState::Framing
        }
    }

    /// Shader time: frame / fps while capturing (reproducible), else the wall clock.
    pub fn shader_time(&self) -> f32 {
        if self.capture.capturing {
            self.frame_time()
        } else {
            self.playback.clock as f32
        }
    }

    /// The current frame's own time, frame / fps: the shader time `render`
    /// and captures use, and the still viewport's.
    pub fn frame_time(&self) -> f32 {
        self.playback.frame as f32 / self.doc().timeline.fps()
    }

    /// Where a captured frame goes, when capturing PNG frames.
    pub fn capture_path(&self, frame: u32) -> PathBuf {
        frame_path(self.capture.target.folder(), frame)
    }

    /// The selected node and its material, when it has a mesh.
    pub fn selected_material(&self) -> Option<(usize, Material)> {
        let n = self.selected()?;
        self.mesh(n).map(|m| (n, m.material))
    }

    /// World matrices of every node at the current frame, unkeyed edits
    /// included: computed once for each state and shared by everything that
    /// asks in between (the window's draws, the handles, picking).
    pub fn pose(&self) -> Arc<Pose> {
        let key = PoseKey {
            doc: self.history.current().doc_id(),
            frame: self.playback.frame,
            mode: self.playback.mode,
            overrides: self.overrides().clone(),
        };
        let mut cache = self.pose_cache.borrow_mut();
        if let Some((k, pose)) = cache.as_ref()
            && *k == key
        {
            return Arc::clone(pose);
        }
        let mut pose = Pose::new(self.doc().timeline.scene());
        pose.update_with(
            &self.doc().timeline,
            self.playback.frame,
            self.playback.mode,
            self.overrides(),
        );
        let pose = Arc::new(pose);
        *cache = Some((key, Arc::clone(&pose)));
        pose
    }

    /// The world matrix of a node's parent at the current frame (identity for a root).
    pub fn parent_world(&self, node: usize) -> Mat4 {
        match self.doc().timeline.scene().nodes()[node].parent {
            Some(p) => self.pose().world(p),
            None => Mat4::IDENTITY,
        }
    }

    /// The shape of `node`'s own key at the current frame, if it has one.
    pub fn key_shape(&self, node: usize) -> Option<KeyShape> {
        let key = self.doc().timeline.keyframe(self.playback.frame)?;
        key.holds(node).then(|| key.shape(node))
    }

    /// The keys just before and just after the current frame (for the
    /// onion skin): the selected node's own, or any keyframe's.
    pub fn neighbouring_keys(&self) -> Vec<u32> {
        let tl = &self.doc().timeline;
        let frames = match self.selected() {
            Some(n) => tl.node_frames(n),
            None => tl.frames(),
        };
        let now = self.playback.frame;
        let before = frames.iter().rev().find(|&&f| f < now);
        let after = frames.iter().find(|&&f| f > now);
        before.into_iter().chain(after).copied().collect()
    }

    /// The skeletons of the skinned meshes at the current pose: each joint
    /// (its node and world position) with its parent's position where the
    /// parent is a joint too, so that a bone is drawn between them.
    pub fn bones(&self) -> Vec<(usize, glam::Vec3, Option<glam::Vec3>)> {
        let scene = self.doc().timeline.scene();
        let mut joints: Vec<usize> = scene
            .meshes()
            .iter()
            .filter_map(|m| m.skin.as_ref())
            .flat_map(|s| s.joints.iter().filter_map(|j| scene.index_of(j)))
            .collect();
        joints.sort_unstable();
        joints.dedup();
        let pose = self.pose();
        let at = |n: usize| pose.world(n).w_axis.truncate();
        joints
            .iter()
            .map(|&j| {
                let parent = scene.nodes()[j]
                    .parent
                    .filter(|p| joints.binary_search(p).is_ok());
                (j, at(j), parent.map(at))
            })
            .collect()
    }

    /// Where `node`'s origin is in the world at every frame, 0 to the last:
    /// its motion path, with the unkeyed edits at the current frame.
    pub fn motion_path(&self, node: usize) -> Vec<glam::Vec3> {
        let tl = &self.doc().timeline;
        let scene = tl.scene();
        let mut chain: Vec<usize> = scene.ancestors(node).collect();
        chain.reverse();
        chain.push(node);
        let (now, mode) = (self.playback.frame, self.playback.mode);
        (0..=self.last_frame())
            .map(|f| {
                let world = chain.iter().fold(Mat4::IDENTITY, |world, &n| {
                    let local = match self.overrides().get(n).filter(|_| f == now) {
                        Some(t) => t.matrix(),
                        None => {
                            let s = tl.sample_node(n, f, mode);
                            Mat4::from_scale_rotation_translation(
                                s.scale,
                                s.rotation,
                                s.translation,
                            )
                        }
                    };
                    world * local
                });
                world.w_axis.truncate()
            })
            .collect()
    }

    pub(super) fn mesh(&self, node: usize) -> Option<Mesh> {
        self.doc()
            .timeline
            .scene()
            .nodes()
            .get(node)
            .and_then(|n| n.mesh)
    }
}
