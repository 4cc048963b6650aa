//! Document edits: each one undoable step through the history.

use super::{Edit, EditError, Editor, ViewCamera};
use crate::anim::{CameraSpec, Interpolation, Mesh, RotationCurve, Transform};
use crate::app::history::{MergeKey, Snapshot};

impl Editor {
    pub(super) fn edit(&mut self, edit: Edit) {
        let (frame, mode) = (self.playback.frame, self.playback.mode);
        // The camera keyframes had before the camera was keyed.
        let still: CameraSpec = self.view.stage.still_camera(self.view.aspect).into();
        let result = match edit {
            Edit::KeyframeIt => self.history.edit(None, |s| {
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
            }),
            Edit::KeySelected => match self.selected() {
                None => Err(EditError::NothingSelected),
                Some(node) => {
                    let name = self.node_name(node).to_string();
                    self.history.edit(None, |s| {
                        let t = pose_of(s, node, frame, mode);
                        s.doc_mut()
                            .timeline
                            .key_nodes_in(frame, &[(node, t)], mode)?;
                        s.overrides.remove(node);
                        Ok(format!("Key {name} at frame {frame}"))
                    })
                }
            },
            Edit::UnkeySelected(f) => match self.selected() {
                None => Err(EditError::NothingSelected),
                Some(node) => {
                    let name = self.node_name(node).to_string();
                    self.history.edit(None, |s| {
                        s.doc_mut().timeline.unkey_nodes(f, &[node])?;
                        Ok(format!("Remove the key of {name} at frame {f}"))
                    })
                }
            },
            Edit::DragKeys(drag) => self.drag_keys(drag),
            Edit::PoseIk { node, target } => self.pose_ik(node, target),
            Edit::SetKeyShape {
                node,
                frames,
                shape,
            } => {
                if node >= self.doc().timeline.scene().len() {
                    Err(EditError::NoNode(node))
                } else {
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
            }
            Edit::RemoveKeyframe(f) => self.history.edit(None, |s| {
                s.doc_mut().timeline.remove_keyframe(f)?;
                Ok(format!("Remove Keyframe {f}"))
            }),
            Edit::MoveKeyframe { from, to } => {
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
            Edit::SetShader { node, shader } => match self.mesh(node) {
                Some(mesh) => {
                    let name = self.node_name(node).to_string();
                    let material = mesh.material.with_shader_in(&self.shaders, shader);
                    self.history.edit(None, |s| {
                        s.doc_mut()
                            .timeline
                            .set_mesh(node, Some(Mesh { material, ..mesh }));
                        Ok(format!("Shader of {name}: {}", shader.name()))
                    })
                }
                None => Err(EditError::NoMesh(node)),
            },
            Edit::SetParam { node, name, value } => match self.mesh(node) {
                Some(mut mesh) => {
                    let label = format!("Change {name} of {}", self.node_name(node));
                    let key = MergeKey::Param(self.doc().timeline.scene().id(node), name.clone());
                    let tables = &self.shaders;
                    self.history.edit(Some(key), |s| {
                        mesh.material.set_in(tables, &name, &value)?;
                        s.doc_mut().timeline.set_mesh(node, Some(mesh));
                        Ok(label)
                    })
                }
                None => Err(EditError::NoMesh(node)),
            },
            Edit::SetWeights { node, weights } => {
                if node >= self.doc().timeline.scene().len() {
                    Err(EditError::NoNode(node))
                } else {
                    let name = self.node_name(node).to_string();
                    let key = MergeKey::Weights(self.doc().timeline.scene().id(node), frame);
                    self.history.edit(Some(key), |s| {
                        if !s
                            .doc()
                            .timeline
                            .keyframe(frame)
                            .is_some_and(|k| k.holds(node))
                        {
                            let t = pose_of(s, node, frame, mode);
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
            Edit::SetTransform { node, transform } => self.set_transform(node, transform),
            Edit::AddNode { parent, shape } => self.add_node(parent, shape),
            Edit::DeleteNode(node) => self.delete_node(node),
            Edit::PlayClip(name) => self.history.edit(None, |s| {
                s.doc_mut().play_clip(&name)?;
                s.overrides.clear();
                Ok(format!("Play clip {name}"))
            }),
            Edit::RenameNode { node, name } => self.rename(node, name),
            Edit::DuplicateNode(node) => self.duplicate(node),
            Edit::Reparent {
                node,
                parent,
                keep_world,
            } => self.reparent(node, parent, keep_world),
            Edit::SetFps(fps) => self.history.edit(Some(MergeKey::Fps), |s| {
                s.doc_mut().timeline.set_fps(fps)?;
                Ok(format!("Set fps to {fps}"))
            }),
            Edit::SetRotationCurve(curve) => self.history.edit(None, |s| {
                s.doc_mut().timeline.set_rotation_curve(curve);
                Ok(match curve {
                    RotationCurve::Slerp => "Rotations by slerp".to_string(),
                    RotationCurve::Squad => "Smooth rotations (squad)".to_string(),
                })
            }),
            Edit::CameraToView => {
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
            Edit::StillCamera => {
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
            Edit::SetLength(length) => {
                let min = self.doc().timeline.min_length();
                if length < min {
                    Err(EditError::TooShort {
                        last: self.doc().timeline.last_frame(),
                        min,
                    })
                } else {
                    self.history.edit(Some(MergeKey::Length), |s| {
                        s.doc_mut().timeline.set_length(length);
                        Ok(format!("Set length to {length}"))
                    })
                }
            }
        };
        match result {
            Ok(()) => {
                // What the status line said was about the document before
                // this edit ("saved", "redid: ..."): it no longer holds.
                self.prompts.message = None;
                self.after_history();
            }
            Err(e) => self.fail(e.to_string()),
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
}

pub(super) fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or(text)
}

/// A node's local transform in a snapshot: its unkeyed edit, or the timeline's.
pub(super) fn transform_in(
    s: &Snapshot,
    node: usize,
    frame: u32,
    mode: Interpolation,
) -> Transform {
    match s.overrides.get(node) {
        Some(t) => *t,
        None => {
            let x = s.doc().timeline.sample_node(node, frame, mode);
            Transform {
                translation: x.translation,
                rotation_deg: x.rotation_deg,
                scale: x.scale,
            }
        }
    }
}

/// Keys the camera at `frame` (a keyframe there). The first time, the other
/// keyframes get the camera the document had until now, `still`, and the
/// document's still camera goes: the keyed one wins.
pub(super) fn key_camera(
    s: &mut Snapshot,
    frame: u32,
    camera: CameraSpec,
    still: CameraSpec,
) -> Result<(), EditError> {
    let doc = s.doc_mut();
    let elsewhere = doc.camera.unwrap_or(still);
    doc.timeline.key_camera(frame, camera, elsewhere)?;
    doc.camera = None;
    Ok(())
}

/// Every node's transform as "Keyframe it" stores it.
/// Node `node`'s pose at `frame`: its unkeyed edit, or where the timeline has it.
fn pose_of(s: &Snapshot, node: usize, frame: u32, mode: Interpolation) -> Transform {
    s.overrides.get(node).copied().unwrap_or_else(|| {
        let at = s.doc().timeline.sample_node(node, frame, mode);
        Transform {
            translation: at.translation,
            rotation_deg: at.rotation_deg,
            scale: at.scale,
        }
    })
}

pub(super) fn keyed_pose(s: &Snapshot, frame: u32, mode: Interpolation) -> Vec<Transform> {
    let mut pose = s.doc().timeline.transforms_at(frame, mode);
    for (n, t) in s.overrides.iter() {
        pose[n] = *t;
    }
    pose
}

/// What an edit of a transform did, for its undo label.
pub(super) fn verb(from: &Transform, to: &Transform) -> &'static str {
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
