//! Commands: what the panel asks for, applied one by one; the session
//! commands here, document edits through `edits.rs`.

use std::path::{Path, PathBuf};

use super::edits::first_line;
use super::{Answer, Command, Edit, Editor, Message, Pending, ViewCamera};
use crate::anim::{Document, Mesh};
use crate::common::material::Shader;
use crate::common::shader_source::Decl;
use crate::formats::{keyframe, open};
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
            Command::Undo => match self.history.undo() {
                Some(label) => {
                    self.after_history();
                    self.say(format!("undid: {label}"));
                }
                None => self.say("nothing to undo"),
            },
            Command::Redo => match self.history.redo() {
                Some(label) => {
                    self.after_history();
                    self.say(format!("redid: {label}"));
                }
                None => self.say("nothing to redo"),
            },
            Command::EndGesture => self.history.seal(),
            Command::CancelGesture => {
                if self.history.cancel() {
                    self.after_history();
                }
            }
            Command::JumpTo(f) => self.go_to(f),
            Command::Step(n) => {
                let f = (self.playback.frame as i64 + n).clamp(0, self.last_frame() as i64);
                self.go_to(f as u32);
            }
            Command::JumpToStart => self.go_to(0),
            Command::JumpToEnd => self.go_to(self.last_frame()),
            Command::SelectKeyframe(k) => self.selection.key = k,
            Command::TogglePlay => {
                if self.playback.playing {
                    self.stop();
                } else {
                    if self.playback.frame >= self.last_frame() && !self.capture.enabled {
                        self.go_to(0);
                    }
                    self.playback.playing = true;
                    self.playback.carry = 0.0;
                    self.capture.capturing = self.capture.enabled;
                    self.capture.captured_current = false;
                    if self.capture.capturing
                        && let Err(e) = std::fs::create_dir_all(self.capture.target.folder())
                    {
                        self.stop();
                        let dir = self.capture.target.folder().display();
                        self.fail(format!("cannot capture into {dir}: {e}"));
                    }
                }
            }
            Command::Stop => self.stop(),
            Command::SetLoop(l) => self.playback.looping = l,
            Command::SetInterpolation(m) => self.playback.mode = m,
            Command::SetAutoKey(on) => self.playback.auto_key = on,
            Command::SetCapture(on) => {
                self.capture.enabled = on;
                if !on {
                    self.capture.capturing = false;
                }
            }
            // Not while capturing: the frames so far went to the old target.
            Command::SetCaptureDir(d) if !self.capture.capturing => {
                self.capture.target = self.capture.target.in_folder(&d)
            }
            Command::SetCaptureTo(t) if !self.capture.capturing => self.capture.target = t,
            Command::SetCaptureDir(_) | Command::SetCaptureTo(_) => {
                self.say("the capture goes on where it started: stop it first")
            }
            Command::CaptureFailed(why) => {
                self.stop();
                self.fail(format!("capture stopped: {why}"));
            }
            Command::Select(n) => self.selection.node = n.and_then(|i| self.id_of(i)),
            Command::SelectParent => {
                let scene = self.doc().timeline.scene();
                if let Some(p) = self.selected().and_then(|n| scene.nodes()[n].parent) {
                    self.selection.node = Some(scene.id(p));
                }
            }
            Command::SelectChild => {
                let scene = self.doc().timeline.scene();
                if let Some(c) = self.selected().and_then(|n| scene.children(Some(n)).next()) {
                    self.selection.node = Some(scene.id(c));
                }
            }
            Command::Hover(n) => self.selection.hover = n.and_then(|i| self.id_of(i)),
            Command::New => {
                if self.has_unsaved_work() {
                    self.prompts.pending = Some(Pending::New);
                } else {
                    self.continue_with(Pending::New);
                }
            }
            Command::Open(path) => {
                if self.has_unsaved_work() {
                    self.prompts.pending = Some(Pending::Open(path));
                } else {
                    self.open(&path);
                }
            }
            Command::Save => match self.path.clone() {
                Some(p) => {
                    let _ = self.save_to(&p);
                }
                None => self.fail("no file yet: use File > Save As"),
            },
            Command::SaveAs(path) => {
                let _ = self.save_to(&path);
            }
            Command::ExportGltf(path) => {
                match crate::formats::gltf::save(self.doc(), &path, self.playback.mode) {
                    Ok(()) => self.say(format!("exported {}", path.display())),
                    Err(e) => self.fail(format!("not exported: {e}")),
                }
            }
            Command::Quit => {
                if self.has_unsaved_work() {
                    self.prompts.pending = Some(Pending::Quit);
                } else {
                    self.prompts.quit = true;
                }
            }
            Command::Answer(answer) => self.answer(answer),
            Command::Orbit { yaw, pitch } => self.orbit().rotate(yaw, pitch),
            Command::Pan { dx, dy } => self.orbit().pan(dx, dy),
            Command::Zoom(f) => self.orbit().zoom(f),
            Command::FrameScene => self.view.camera = ViewCamera::Stage,
            Command::ToggleCameraView => {
                self.view.camera = match self.view.camera {
                    ViewCamera::Stage => ViewCamera::Free(Orbit::from_camera(&self.view_camera())),
                    ViewCamera::Free(_) => ViewCamera::Stage,
                }
            }
            Command::SetTool(t) => self.view.tool = t,
            Command::SetSpace(s) => self.view.space = s,
            Command::ToggleMotionPath => self.view.motion_path = !self.view.motion_path,
            Command::ToggleBones => self.view.bones = !self.view.bones,
            Command::ToggleOnionSkin => self.view.onion_skin = !self.view.onion_skin,
            Command::ToggleGraph => self.view.graph = !self.view.graph,
            Command::ToggleIk => self.view.ik = !self.view.ik,
            Command::SetIkRoot(node, on) => {
                if node < self.doc().timeline.scene().len() {
                    let id = self.doc().timeline.scene().id(node);
                    if on {
                        self.view.ik_roots.insert(id);
                    } else {
                        self.view.ik_roots.remove(&id);
                    }
                }
            }
            Command::SetQuality(q) => self.view.policy.quality = q,
            Command::SetTargetFps(fps) => {
                self.view.policy.target_fps = if fps.is_finite() {
                    fps.clamp(1.0, 240.0)
                } else {
                    self.view.policy.target_fps
                }
            }
            Command::ToggleHelp => self.prompts.show_help = !self.prompts.show_help,
            Command::DismissMessage => self.prompts.message = None,
            Command::ShaderReloaded {
                shader,
                decls,
                took,
            } => self.shader_reloaded(shader, &decls, took),
            Command::ShaderFailed(error) => {
                self.fail(format!("shader not reloaded: {}", first_line(&error)));
                self.prompts.shader_error = Some(error);
            }
        }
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

    pub(super) fn answer(&mut self, answer: Answer) {
        let Some(pending) = self.prompts.pending.clone() else {
            return;
        };
        self.prompts.choosing_path = false;
        match answer {
            Answer::Cancel => self.prompts.pending = None,
            Answer::Discard => {
                self.prompts.pending = None;
                self.continue_with(pending);
            }
            // Saved: go on. An unkeyed pose is keyed first (the button says
            // so), or the save would not hold it. Without a file the window
            // asks where (Save As), and the pending action goes on after that
            // save; closing that dialog brings the question back.
            Answer::Save => {
                if self.has_unkeyed() {
                    self.edit(Edit::KeyframeIt);
                    self.history.seal();
                    if self.has_unkeyed() {
                        return; // not keyed: the message says why
                    }
                }
                match self.path.clone() {
                    Some(p) => {
                        let _ = self.save_to(&p);
                    }
                    None => {
                        self.prompts.choosing_path = true;
                        self.say("choose where to save it");
                    }
                }
            }
            Answer::NoPath => {}
        }
    }

    pub(super) fn continue_with(&mut self, pending: Pending) {
        match pending {
            Pending::Quit => self.prompts.quit = true,
            Pending::Open(p) => self.open(&p),
            Pending::New => {
                let was_armed = self.replace(Document::new_scene(), None);
                self.unnamed = "untitled";
                self.say(if was_armed {
                    "new document (Capture to file is off again)"
                } else {
                    "new document"
                });
            }
        }
    }

    /// Puts `doc` in place of the document, keeping the session's settings
    /// (interpolation, looping, auto-key, tool, axes, capture target).
    /// Capture is disarmed: the next Play must not write the new scene over
    /// the old one's frames. Returns whether it was armed.
    fn replace(&mut self, doc: Document, path: Option<PathBuf>) -> bool {
        let aspect = self.view.aspect;
        let (mode, looping, auto_key) = (
            self.playback.mode,
            self.playback.looping,
            self.playback.auto_key,
        );
        let (tool, space) = (self.view.tool, self.view.space);
        let target = self.capture.target.clone();
        let was_armed = self.capture.enabled;
        let shaders = std::mem::take(&mut self.shaders);
        *self = Editor::new(doc, path, aspect);
        self.shaders = shaders;
        self.playback.mode = mode;
        self.playback.looping = looping;
        self.playback.auto_key = auto_key;
        self.view.tool = tool;
        self.view.space = space;
        self.capture.target = target;
        was_armed
    }

    /// Replaces the document, or keeps everything as it was and says why not.
    pub(super) fn open(&mut self, path: &Path) {
        match open::open_in(path, &self.shaders) {
            Ok(opened) => {
                let doc = opened.document;
                // An import is saved beside its source, never over it.
                let save_path = match opened.kind {
                    open::Kind::Keyframes => path.to_path_buf(),
                    open::Kind::Imported => open::keyframe_path(path),
                };
                let was_armed = self.replace(doc, Some(save_path.clone()));
                let mut said = match opened.kind {
                    open::Kind::Keyframes => format!("opened {}", path.display()),
                    open::Kind::Imported => format!(
                        "imported {} (Save writes {}){}",
                        path.display(),
                        save_path.display(),
                        match opened.warnings.len() {
                            0 => String::new(),
                            n => format!("; {n} warnings: {}", opened.warnings.join("; ")),
                        }
                    ),
                };
                if was_armed {
                    said.push_str(" (Capture to file is off again)");
                }
                self.say(said);
            }
            Err(e) => self.fail(format!("not opened: {e}")),
        }
    }

    /// Saves as File > Save As does, and says how it went; a scripted run
    /// also gets the error, to fail with.
    pub fn save_to(&mut self, path: &Path) -> Result<(), keyframe::FileError> {
        match keyframe::save_in(self.doc(), path, &self.shaders) {
            Ok(()) => {
                self.path = Some(path.to_path_buf());
                self.history.mark_saved();
                self.prompts.choosing_path = false;
                self.say(format!("saved {}", path.display()));
                if let Some(pending) = self.prompts.pending.take() {
                    self.continue_with(pending);
                }
                Ok(())
            }
            Err(e) => {
                self.prompts.choosing_path = false;
                self.fail(format!("not saved: {e}"));
                Err(e)
            }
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
