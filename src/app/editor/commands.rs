//! Commands: what the panel asks for, applied one by one. The dispatch and
//! the session's commands (history, selection, view, shaders) here; time
//! and capture in `time.rs`, the file in `files.rs`, document edits through
//! `edits.rs`.

use super::{Command, Editor, Message, ViewCamera};
use crate::anim::Mesh;
use crate::common::material::Shader;
use crate::common::shader_source::Decl;
use crate::view::stage::{Camera, Orbit, Stage};

impl Editor {
    pub fn apply(&mut self, command: Command) {
        self.apply_one(command);
        self.refresh_stage();
    }

    /// The stage (the shadow map's aim, the floor's height, the framing)
    /// follows the document: derived anew whenever the document changed,
    /// so an edit that moves geometry past the first bounds keeps its
    /// shadow and stays above the floor.
    pub(super) fn refresh_stage(&mut self) {
        let id = self.history.current().doc_id();
        if self.view.stage_of != id {
            self.view.stage = Stage::for_document(self.doc());
            self.view.stage_of = id;
        }
    }

    pub(super) fn apply_one(&mut self, command: Command) {
        match command {
            Command::Edit(edit) => self.edit(edit),
            Command::Undo => self.undo(),
            Command::Redo => self.redo(),
            Command::EndGesture => self.history.seal(),
            Command::CancelGesture => self.cancel_gesture(),
            Command::JumpTo(f) => self.go_to(f),
            Command::Step(n) => self.step(n),
            Command::JumpToStart => self.go_to(0),
            Command::JumpToEnd => self.go_to(self.last_frame()),
            Command::SelectKeyframe(k) => self.selection.key = k,
            Command::TogglePlay => self.toggle_play(),
            Command::Stop => self.stop(),
            Command::SetLoop(l) => self.playback.looping = l,
            Command::SetInterpolation(m) => self.playback.mode = m,
            Command::SetAutoKey(on) => self.playback.auto_key = on,
            Command::SetCapture(on) => self.set_capture(on),
            Command::SetCaptureDir(d) => self.set_capture_dir(d),
            Command::SetCaptureTo(t) => self.set_capture_to(t),
            Command::CaptureFailed(why) => self.capture_failed(&why),
            Command::Select(n) => self.selection.node = n.and_then(|i| self.id_of(i)),
            Command::SelectParent => self.select_parent(),
            Command::SelectChild => self.select_child(),
            Command::SelectMirror => self.select_mirror(),
            Command::CopyPose => self.copy_pose(),
            Command::Hover(n) => self.selection.hover = n.and_then(|i| self.id_of(i)),
            Command::New => self.file_new(),
            Command::Open(path) => self.file_open(path),
            Command::Save => self.file_save(),
            Command::SaveAs(path) => {
                let _ = self.save_to(&path);
            }
            Command::ExportGltf(path) => self.export_gltf(&path),
            Command::Quit => self.quit(),
            Command::Answer(answer) => self.answer(answer),
            Command::Orbit { yaw, pitch } => self.orbit().rotate(yaw, pitch),
            Command::Pan { dx, dy } => self.orbit().pan(dx, dy),
            Command::Zoom(f) => self.orbit().zoom(f),
            Command::FrameScene => self.view.camera = ViewCamera::Stage,
            Command::ToggleCameraView => self.toggle_camera_view(),
            Command::SetTool(t) => self.view.tool = t,
            Command::SetSpace(s) => self.view.space = s,
            Command::ToggleMotionPath => self.view.motion_path = !self.view.motion_path,
            Command::ToggleBones => self.view.bones = !self.view.bones,
            Command::ToggleOnionSkin => self.view.onion_skin = !self.view.onion_skin,
            Command::ToggleGraph => self.view.graph = !self.view.graph,
            Command::ToggleIk => self.view.ik = !self.view.ik,
            Command::SetIkRoot(node, on) => self.set_ik_root(node, on),
            Command::SetQuality(q) => self.view.policy.quality = q,
            Command::SetTargetFps(fps) => self.set_target_fps(fps),
            Command::ToggleHelp => self.prompts.show_help = !self.prompts.show_help,
            Command::DismissMessage => self.prompts.message = None,
            Command::ShaderReloaded {
                shader,
                decls,
                took,
            } => self.shader_reloaded(shader, &decls, took),
            Command::ShaderFailed(error) => self.shader_failed(error),
        }
    }

    fn undo(&mut self) {
        match self.history.undo() {
            Some(label) => {
                self.after_history();
                self.say(format!("undid: {label}"));
            }
            None => self.say("nothing to undo"),
        }
    }

    fn redo(&mut self) {
        match self.history.redo() {
            Some(label) => {
                self.after_history();
                self.say(format!("redid: {label}"));
            }
            None => self.say("nothing to redo"),
        }
    }

    fn cancel_gesture(&mut self) {
        if self.history.cancel() {
            self.after_history();
        }
    }

    fn select_parent(&mut self) {
        let scene = self.doc().timeline.scene();
        if let Some(p) = self.selected().and_then(|n| scene.nodes()[n].parent) {
            self.selection.node = Some(scene.id(p));
        }
    }

    fn select_child(&mut self) {
        let scene = self.doc().timeline.scene();
        if let Some(c) = self.selected().and_then(|n| scene.children(Some(n)).next()) {
            self.selection.node = Some(scene.id(c));
        }
    }

    fn toggle_camera_view(&mut self) {
        self.view.camera = match self.view.camera {
            ViewCamera::Stage => ViewCamera::Free(Orbit::from_camera(&self.view_camera())),
            ViewCamera::Free(_) => ViewCamera::Stage,
        }
    }

    fn set_ik_root(&mut self, node: usize, on: bool) {
        if node < self.doc().timeline.scene().len() {
            let id = self.doc().timeline.scene().id(node);
            if on {
                self.view.ik_roots.insert(id);
            } else {
                self.view.ik_roots.remove(&id);
            }
        }
    }

    fn set_target_fps(&mut self, fps: f32) {
        self.view.policy.target_fps = if fps.is_finite() {
            fps.clamp(1.0, 240.0)
        } else {
            self.view.policy.target_fps
        }
    }

    fn shader_failed(&mut self, error: String) {
        self.fail(format!("shader not reloaded: {}", first_line(&error)));
        self.prompts.shader_error = Some(error);
    }

    /// The edited shader's parameters are now `decls`. Parameters new to it
    /// start at their defaults in every mesh that uses it, in every state of
    /// the history (the parameters it had kept their slots, so their values
    /// stay as they are).
    pub(super) fn shader_reloaded(
        &mut self,
        shader: Shader,
        decls: &[Decl],
        took: std::time::Duration,
    ) {
        let before = self.shaders.clone();
        self.shaders.set_params(shader, decls);
        let added: Vec<_> = self
            .shaders
            .params(shader)
            .iter()
            .filter(|p| before.param(shader, &p.name).is_none())
            .cloned()
            .collect();
        if !added.is_empty() {
            self.history.migrate(|doc| {
                let meshes: Vec<(usize, Mesh)> = doc
                    .timeline
                    .scene()
                    .nodes()
                    .iter()
                    .enumerate()
                    .filter_map(|(i, n)| n.mesh.map(|m| (i, m)))
                    .filter(|(_, m)| m.material.shader == shader)
                    .collect();
                for (i, mut m) in meshes {
                    for p in &added {
                        m.material.params[p.offset..p.offset + p.len()]
                            .copy_from_slice(&p.default[..p.len()]);
                    }
                    doc.timeline.set_mesh(i, Some(m));
                }
            });
        }
        if self
            .prompts
            .shader_error
            .as_ref()
            .is_some_and(|e| e.contains(&shader.file_name()))
        {
            self.prompts.shader_error = None;
        }
        self.say(format!(
            "reloaded {} in {} ms",
            shader.file_name(),
            took.as_millis()
        ));
    }

    /// Mouse moves turn the stage camera into a free orbit from where it is.
    pub(super) fn orbit(&mut self) -> &mut Orbit {
        if let ViewCamera::Stage = self.view.camera {
            self.view.camera = ViewCamera::Free(Orbit::from_camera(&self.view_camera()));
        }
        match &mut self.view.camera {
            ViewCamera::Free(o) => o,
            ViewCamera::Stage => unreachable!("made free above"),
        }
    }

    /// After undo, redo or a cancelled gesture: show the frame the restored
    /// unkeyed edits belong to, and keep the selection on real nodes.
    pub(super) fn after_history(&mut self) {
        self.view.stage.camera = self.doc().camera.map(Camera::from);
        let current = self.history.current();
        if !current.overrides.is_empty() {
            self.playback.frame = current.edits_at;
        }
        self.playback.frame = self.playback.frame.min(self.last_frame());
        if self.selected().is_none() {
            self.selection.node = None;
        }
        if self.hovered().is_none() {
            self.selection.hover = None;
        }
        if let Some(k) = self.selection.key
            && self.doc().timeline.keyframe(k).is_none()
        {
            self.selection.key = None;
        }
    }

    pub fn set_aspect(&mut self, aspect: f32) {
        if aspect.is_finite() && aspect > 0.0 {
            self.view.aspect = aspect;
        }
    }

    pub(super) fn say(&mut self, text: impl Into<String>) {
        self.prompts.message = Some(Message {
            text: text.into(),
            error: false,
        });
    }

    pub(super) fn fail(&mut self, text: impl Into<String>) {
        self.prompts.message = Some(Message {
            text: text.into(),
            error: true,
        });
    }
}

/// The first line of a compiler's messages, for the status line.
fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or(text)
}
