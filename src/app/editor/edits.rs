//! Document edits: each one undoable step through the history. Here the
//! dispatch of an [`Edit`] to the method that makes it (keyframes in
//! `keys.rs`, the graph editor's drag in `graph.rs`, IK in `ik.rs`, the
//! tree in `tree.rs`), and the edits of a node's transform, its material,
//! the camera and the document's settings.

use super::snapshot::{key_camera, keyed_pose, transform_in};
use super::{Edit, EditError, Editor, ViewCamera};
use crate::anim::{CameraSpec, Mesh, RotationCurve, Transform};
use crate::app::history::MergeKey;
use crate::common::material::{Alpha, Shader};

impl Editor {
    /// Makes `edit`: the status line's message goes with it (it was about
    /// the document before), or says why it was refused.
    pub(super) fn edit(&mut self, edit: Edit) {
        match self.make(edit) {
            Ok(()) => {
                // What the status line said was about the document before
                // this edit ("saved", "redid: ..."): it no longer holds.
                self.prompts.message = None;
                self.after_history();
            }
            Err(e) => self.fail(e.to_string()),
        }
    }

    /// The edit, by the method that makes it.
    fn make(&mut self, edit: Edit) -> Result<(), EditError> {
        match edit {
            Edit::KeyframeIt => self.keyframe_it(),
            Edit::KeySelected => self.key_selected(),
            Edit::UnkeySelected(f) => self.unkey_selected(f),
            Edit::DragKeys(drag) => self.drag_keys(drag),
            Edit::PoseIk { node, target } => self.pose_ik(node, target),
            Edit::SetKeyShape {
                node,
                frames,
                shape,
            } => self.set_key_shape(node, frames, shape),
            Edit::RemoveKeyframe(f) => self.remove_keyframe(f),
            Edit::MoveKeyframe { from, to } => self.move_keyframe(from, to),
            Edit::SetShader { node, shader } => self.set_shader(node, shader),
            Edit::SetParam { node, name, value } => self.set_param(node, name, value),
            Edit::SetAlpha { node, alpha } => self.set_alpha(node, alpha),
            Edit::SetWeights { node, weights } => self.set_weights(node, weights),
            Edit::SetTransform { node, transform } => self.set_transform(node, transform),
            Edit::AddNode { parent, shape } => self.add_node(parent, shape),
            Edit::DeleteNode(node) => self.delete_node(node),
            Edit::PlayClip(name) => self.play_clip(name),
            Edit::NewClip { name, copy } => self.new_clip(name, copy),
            Edit::RenameClip { from, to } => self.rename_clip(from, to),
            Edit::DeleteClip(name) => self.delete_clip(name),
            Edit::Strips(edit) => self.edit_strips(edit),
            Edit::PastePose { mirrored } => self.paste_pose(mirrored),
            Edit::ResetPose => self.reset_pose(),
            Edit::RenameNode { node, name } => self.rename(node, name),
            Edit::DuplicateNode(node) => self.duplicate(node),
            Edit::Reparent {
                node,
                parent,
                keep_world,
            } => self.reparent(node, parent, keep_world),
            Edit::SetFps(fps) => self.set_fps(fps),
            Edit::SetRotationCurve(curve) => self.set_rotation_curve(curve),
            Edit::CameraToView => self.camera_to_view(),
            Edit::StillCamera => self.still_camera(),
            Edit::SetLength(length) => self.set_length(length),
        }
    }

    pub(super) fn set_transform(
        &mut self,
        node: usize,
        transform: Transform,
    ) -> Result<(), EditError> {
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        if !transform.is_finite() {
            return Err(EditError::NotFinite);
        }
        let (frame, mode, auto_key) = (
            self.playback.frame,
            self.playback.mode,
            self.playback.auto_key,
        );
        let key = MergeKey::Transform(self.doc().timeline.scene().id(node));
        let start = match self.history.gesture_start(&key) {
            Some(s) => transform_in(s, node, frame, mode),
            None => self.transform(node),
        };
        let label = format!("{} {}", verb(&start, &transform), self.node_name(node));
        self.history.edit(Some(key), |s| {
            s.edits_at = frame;
            if auto_key {
                // Keys the node posed and the other nodes' unkeyed edits,
                // nothing else: the rest keep their own curves.
                let mut keys: Vec<(usize, Transform)> =
                    s.overrides.iter().map(|(n, t)| (n, *t)).collect();
                keys.retain(|(n, _)| *n != node);
                keys.push((node, transform));
                s.doc_mut().timeline.key_nodes_in(frame, &keys, mode)?;
                s.overrides.clear();
            } else {
                s.overrides.set(node, transform);
            }
            Ok::<_, EditError>(label)
        })?;
        if auto_key {
            self.selection.key = Some(frame);
        }
        Ok(())
    }

    fn set_shader(&mut self, node: usize, shader: Shader) -> Result<(), EditError> {
        let Some(mesh) = self.mesh(node) else {
            return Err(EditError::NoMesh(node));
        };
        let name = self.node_name(node).to_string();
        let material = mesh.material.with_shader_in(&self.shaders, shader);
        self.history.edit(None, |s| {
            s.doc_mut()
                .timeline
                .set_mesh(node, Some(Mesh { material, ..mesh }));
            Ok(format!("Shader of {name}: {}", shader.name()))
        })
    }

    fn set_param(&mut self, node: usize, name: String, value: Vec<f32>) -> Result<(), EditError> {
        let Some(mut mesh) = self.mesh(node) else {
            return Err(EditError::NoMesh(node));
        };
        let label = format!("Change {name} of {}", self.node_name(node));
        let key = MergeKey::Param(self.doc().timeline.scene().id(node), name.clone());
        let tables = &self.shaders;
        self.history.edit(Some(key), |s| {
            mesh.material.set_in(tables, &name, &value)?;
            s.doc_mut().timeline.set_mesh(node, Some(mesh));
            Ok(label)
        })
    }

    fn set_alpha(&mut self, node: usize, alpha: Alpha) -> Result<(), EditError> {
        let Some(mut mesh) = self.mesh(node) else {
            return Err(EditError::NoMesh(node));
        };
        let name = self.node_name(node).to_string();
        mesh.material.alpha = alpha;
        self.history.edit(None, |s| {
            s.doc_mut().timeline.set_mesh(node, Some(mesh));
            Ok(format!("Alpha of {name}: {}", alpha.gltf_name()))
        })
    }

    fn play_clip(&mut self, name: String) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().play_clip(&name)?;
            s.overrides.clear();
            Ok(format!("Play clip {name}"))
        })
    }

    fn new_clip(&mut self, name: String, copy: bool) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().new_clip(&name, copy)?;
            s.overrides.clear();
            Ok(if copy {
                format!("New clip {name}, a copy")
            } else {
                format!("New clip {name}")
            })
        })
    }

    fn rename_clip(&mut self, from: String, to: String) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().rename_clip(&from, &to)?;
            Ok(format!("Rename clip {from} to {to}"))
        })
    }

    fn delete_clip(&mut self, name: String) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().delete_clip(&name)?;
            s.overrides.clear();
            Ok(format!("Delete clip {name}"))
        })
    }

    fn set_fps(&mut self, fps: f32) -> Result<(), EditError> {
        self.history.edit(Some(MergeKey::Fps), |s| {
            s.doc_mut().timeline.set_fps(fps)?;
            Ok(format!("Set fps to {fps}"))
        })
    }

    fn set_rotation_curve(&mut self, curve: RotationCurve) -> Result<(), EditError> {
        self.history.edit(None, |s| {
            s.doc_mut().timeline.set_rotation_curve(curve);
            Ok(match curve {
                RotationCurve::Slerp => "Rotations by slerp".to_string(),
                RotationCurve::Squad => "Smooth rotations (squad)".to_string(),
            })
        })
    }

    fn set_length(&mut self, length: u32) -> Result<(), EditError> {
        let min = self.doc().timeline.min_length();
        if length < min {
            return Err(EditError::TooShort {
                last: self.doc().timeline.last_frame(),
                min,
            });
        }
        self.history.edit(Some(MergeKey::Length), |s| {
            s.doc_mut().timeline.set_length(length);
            Ok(format!("Set length to {length}"))
        })
    }

    /// The document's camera to where the window looks from: an unkeyed
    /// edit, or a key with auto-key; the view then looks through it.
    fn camera_to_view(&mut self) -> Result<(), EditError> {
        let (frame, mode) = (self.playback.frame, self.playback.mode);
        // The camera keyframes had before the camera was keyed.
        let still: CameraSpec = self.view.stage.still_camera(self.view.aspect).into();
        let camera: CameraSpec = self.view_camera().into();
        let auto_key = self.playback.auto_key;
        let r = self.history.edit(None, |s| {
            s.edits_at = frame;
            if auto_key {
                let pose = keyed_pose(s, frame, mode);
                s.doc_mut().timeline.set_keyframe_in(frame, pose, mode)?;
                key_camera(s, frame, camera, still)?;
                s.overrides.clear();
            } else {
                s.overrides.camera = Some(camera);
            }
            Ok::<_, EditError>("Camera to view".to_string())
        });
        if r.is_ok() {
            self.view.camera = ViewCamera::Stage;
        }
        r
    }

    /// Stops animating the camera: still where it is at this frame.
    fn still_camera(&mut self) -> Result<(), EditError> {
        let frame = self.playback.frame;
        let camera: CameraSpec = self.document_camera(self.view.aspect).into();
        self.history.edit(None, |s| {
            if !s.doc().timeline.camera_keyed() {
                return Err(EditError::CameraNotAnimated);
            }
            s.doc_mut().timeline.unkey_camera();
            s.doc_mut().camera = Some(camera);
            s.overrides.camera = None;
            Ok(format!(
                "Stop animating the camera (still as at frame {frame})"
            ))
        })
    }
}

/// What an edit of a transform did, for its undo label.
fn verb(from: &Transform, to: &Transform) -> &'static str {
    let moved = from.translation != to.translation;
    let turned = from.rotation_deg != to.rotation_deg;
    let scaled = from.scale != to.scale;
    match (moved, turned, scaled) {
        (true, false, false) => "Move",
        (false, true, false) => "Rotate",
        (false, false, true) => "Scale",
        _ => "Transform",
    }
}
