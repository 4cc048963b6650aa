//! The editor: the state behind the window, changed only by [`Command`]s.
//! The panel draws this state and emits commands; the window loop calls
//! [`Editor::tick`] once per frame. No window, no Vulkan: tested on its own.

use std::path::{Path, PathBuf};

use crate::anim::Document;
use crate::anim::file;
use crate::anim::{Interpolation, Mesh, Overrides, Transform};
use crate::capture::frame_path;
use crate::material::{Material, Shader};
use crate::stage::{Camera, Orbit, Stage};

/// Everything the panel, the keyboard and the mouse can ask for.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Go to a frame (clamped to the animation).
    JumpTo(u32),
    /// Move by this many frames (arrow keys).
    Step(i64),
    JumpToStart,
    JumpToEnd,
    /// Make the current edited pose a keyframe at the current frame.
    KeyframeIt,
    SelectKeyframe(Option<u32>),
    RemoveKeyframe(u32),
    TogglePlay,
    Stop,
    SetLoop(bool),
    SetInterpolation(Interpolation),
    SetCapture(bool),
    SetCaptureDir(PathBuf),
    Select(Option<usize>),
    SetShader {
        node: usize,
        shader: Shader,
    },
    SetParam {
        node: usize,
        name: String,
        value: Vec<f32>,
    },
    EditTransform {
        node: usize,
        transform: Transform,
    },
    Open(PathBuf),
    Save,
    SaveAs(PathBuf),
    /// Quit; asks first when there are unsaved changes.
    Quit,
    /// Answer to "discard unsaved changes?" for a pending quit or open.
    ConfirmDiscard(bool),
    Orbit {
        yaw: f32,
        pitch: f32,
    },
    Pan {
        dx: f32,
        dy: f32,
    },
    Zoom(f32),
    FrameScene,
    ToggleHelp,
    DismissMessage,
}

/// Where the window looks from: the document's camera (its own, or one
/// framing the scene), or a free orbit the mouse moved away from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewCamera {
    Stage,
    Free(Orbit),
}

/// A line shown to the user until dismissed or replaced.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub text: String,
    pub error: bool,
}

/// What waits for "discard unsaved changes?".
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    Quit,
    Open(PathBuf),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Capture {
    /// "Capture to file" is checked.
    pub enabled: bool,
    pub dir: PathBuf,
}

pub struct Editor {
    pub doc: Document,
    /// Where the document was loaded from or last saved to.
    pub path: Option<PathBuf>,
    /// Unsaved changes.
    pub dirty: bool,
    pub frame: u32,
    /// The user's unkeyed edits at the current frame, on top of the
    /// interpolated pose; "Keyframe it" stores them.
    pub overrides: Overrides,
    pub selected_node: Option<usize>,
    pub selected_key: Option<u32>,
    pub mode: Interpolation,
    pub playing: bool,
    pub looping: bool,
    pub capture: Capture,
    /// Capturing: playing with "Capture to file" on. Frames advance one per
    /// tick and shader time is frame / fps.
    pub capturing: bool,
    pub message: Option<Message>,
    pub pending: Option<Pending>,
    /// The document's camera and light.
    pub stage: Stage,
    /// Where the window looks from.
    pub camera: ViewCamera,
    pub show_help: bool,
    /// Set once the user really quits.
    pub quit: bool,
    aspect: f32,
    /// Wall-clock seconds since start: shader time while not capturing.
    clock: f64,
    /// Fraction of a frame carried over between ticks while playing.
    carry: f64,
    /// While capturing: the current frame was handed out for writing.
    captured_current: bool,
}

impl Editor {
    pub fn new(doc: Document, path: Option<PathBuf>, aspect: f32) -> Editor {
        Editor {
            overrides: Overrides::default(),
            stage: Stage::for_document(&doc),
            camera: ViewCamera::Stage,
            doc,
            path,
            dirty: false,
            frame: 0,
            selected_node: None,
            selected_key: None,
            mode: Interpolation::Linear,
            playing: false,
            looping: true,
            capture: Capture {
                enabled: false,
                dir: PathBuf::from("capture"),
            },
            capturing: false,
            message: None,
            pending: None,
            show_help: false,
            quit: false,
            aspect,
            clock: 0.0,
            carry: 0.0,
            captured_current: false,
        }
    }

    fn say(&mut self, text: impl Into<String>) {
        self.message = Some(Message {
            text: text.into(),
            error: false,
        });
    }

    fn fail(&mut self, text: impl Into<String>) {
        self.message = Some(Message {
            text: text.into(),
            error: true,
        });
    }

    /// The last frame playback reaches.
    pub fn last_frame(&self) -> u32 {
        self.doc.timeline.length().saturating_sub(1)
    }

    /// A node's local transform as shown and edited: the unkeyed edit, or
    /// the timeline's at the current frame.
    pub fn transform(&self, node: usize) -> Transform {
        match self.overrides.get(node) {
            Some(t) => *t,
            None => {
                let s = self.doc.timeline.sample_node(node, self.frame, self.mode);
                Transform {
                    translation: s.translation,
                    rotation_deg: s.rotation_deg,
                    scale: s.scale,
                }
            }
        }
    }

    /// Every node's transform as "Keyframe it" stores it.
    fn keyed_pose(&self) -> Vec<Transform> {
        let mut pose = self.doc.timeline.transforms_at(self.frame, self.mode);
        for (n, t) in self.overrides.iter() {
            pose[n] = *t;
        }
        pose
    }

    /// The camera the window looks through, for a picture of `aspect`.
    pub fn view_camera(&self) -> Camera {
        match self.camera {
            ViewCamera::Stage => self.stage.camera(self.aspect),
            ViewCamera::Free(o) => o.camera(),
        }
    }

    /// The camera for a picture of another aspect (a capture): the stage's
    /// framing at that aspect, or the free camera as it is.
    pub fn camera_for(&self, aspect: f32) -> Camera {
        match self.camera {
            ViewCamera::Stage => self.stage.camera(aspect),
            ViewCamera::Free(o) => o.camera(),
        }
    }

    /// Mouse moves turn the stage camera into a free orbit from where it is.
    fn orbit(&mut self) -> &mut Orbit {
        if let ViewCamera::Stage = self.camera {
            self.camera = ViewCamera::Free(Orbit::from_camera(&self.view_camera()));
        }
        match &mut self.camera {
            ViewCamera::Free(o) => o,
            ViewCamera::Stage => unreachable!("made free above"),
        }
    }

    /// Unkeyed edits belong to the frame they were made at.
    fn go_to(&mut self, frame: u32) {
        let frame = frame.min(self.last_frame());
        if frame != self.frame {
            self.overrides.clear();
        }
        self.frame = frame;
    }

    /// Shader time: frame / fps while capturing (reproducible), else the wall clock.
    pub fn shader_time(&self) -> f32 {
        if self.capturing {
            self.frame as f32 / self.doc.timeline.fps()
        } else {
            self.clock as f32
        }
    }

    /// Where a captured frame goes.
    pub fn capture_path(&self, frame: u32) -> PathBuf {
        frame_path(&self.capture.dir, frame)
    }

    /// Advances time by `dt` seconds. Returns the frame to capture, if this
    /// tick shows one that must be written.
    pub fn tick(&mut self, dt: f64) -> Option<u32> {
        self.clock += dt;
        if !self.playing {
            return None;
        }
        if self.capturing {
            // Every frame is written, so exactly one frame per tick: the
            // first tick writes the frame playback started from, each later
            // one moves on by one frame and writes that.
            if self.captured_current {
                if self.frame >= self.last_frame() {
                    self.stop();
                    let dir = self.capture.dir.display().to_string();
                    self.say(format!("captured up to frame {} into {dir}", self.frame));
                    return None;
                }
                self.go_to(self.frame + 1);
            }
            self.captured_current = true;
            return Some(self.frame);
        }
        self.carry += dt * self.doc.timeline.fps() as f64;
        let steps = self.carry.floor();
        self.carry -= steps;
        if steps >= 1.0 {
            let next = self.frame as u64 + steps as u64;
            if next > self.last_frame() as u64 {
                if self.looping {
                    let len = self.last_frame() as u64 + 1;
                    self.go_to((next % len) as u32);
                } else {
                    self.go_to(self.last_frame());
                    self.playing = false;
                }
            } else {
                self.go_to(next as u32);
            }
        }
        None
    }

    pub fn apply(&mut self, command: Command) {
        match command {
            Command::JumpTo(f) => self.go_to(f),
            Command::Step(n) => {
                let f = (self.frame as i64 + n).clamp(0, self.last_frame() as i64);
                self.go_to(f as u32);
            }
            Command::JumpToStart => self.go_to(0),
            Command::JumpToEnd => self.go_to(self.last_frame()),
            Command::KeyframeIt => {
                match self
                    .doc
                    .timeline
                    .set_keyframe(self.frame, self.keyed_pose())
                {
                    Ok(()) => {
                        self.overrides.clear();
                        self.dirty = true;
                        self.selected_key = Some(self.frame);
                        self.say(format!("keyframe at frame {}", self.frame));
                    }
                    Err(e) => self.fail(e.to_string()),
                }
            }
            Command::SelectKeyframe(k) => self.selected_key = k,
            Command::RemoveKeyframe(f) => match self.doc.timeline.remove_keyframe(f) {
                Ok(()) => {
                    self.dirty = true;
                    if self.selected_key == Some(f) {
                        self.selected_key = None;
                    }
                    self.say(format!("removed the keyframe at frame {f}"));
                }
                Err(e) => self.fail(e.to_string()),
            },
            Command::TogglePlay => {
                if self.playing {
                    self.stop();
                } else {
                    if self.frame >= self.last_frame() && !self.capture.enabled {
                        self.go_to(0);
                    }
                    self.playing = true;
                    self.carry = 0.0;
                    self.capturing = self.capture.enabled;
                    self.captured_current = false;
                    if self.capturing
                        && let Err(e) = std::fs::create_dir_all(&self.capture.dir)
                    {
                        self.playing = false;
                        self.capturing = false;
                        let dir = self.capture.dir.display();
                        self.fail(format!("cannot capture into {dir}: {e}"));
                    }
                }
            }
            Command::Stop => self.stop(),
            Command::SetLoop(l) => self.looping = l,
            Command::SetInterpolation(m) => self.mode = m,
            Command::SetCapture(on) => {
                self.capture.enabled = on;
                if !on {
                    self.capturing = false;
                }
            }
            Command::SetCaptureDir(d) => self.capture.dir = d,
            Command::Select(n) => {
                self.selected_node = n.filter(|&i| i < self.doc.timeline.scene().len())
            }
            Command::SetShader { node, shader } => {
                if let Some(mesh) = self.mesh(node) {
                    let material = mesh.material.with_shader(shader);
                    self.set_mesh(node, Mesh { material, ..mesh });
                }
            }
            Command::SetParam { node, name, value } => {
                if let Some(mut mesh) = self.mesh(node) {
                    match mesh.material.set(&name, &value) {
                        Ok(()) => self.set_mesh(node, mesh),
                        Err(e) => self.fail(e),
                    }
                }
            }
            Command::EditTransform { node, transform } => {
                if node < self.doc.timeline.scene().len() && transform.is_finite() {
                    self.overrides.set(node, transform);
                }
            }
            Command::Open(path) => {
                if self.dirty {
                    self.pending = Some(Pending::Open(path));
                } else {
                    self.open(&path);
                }
            }
            Command::Save => match self.path.clone() {
                Some(p) => self.save(&p),
                None => self.fail("no file yet: use File > Save As"),
            },
            Command::SaveAs(path) => self.save(&path),
            Command::Quit => {
                if self.dirty {
                    self.pending = Some(Pending::Quit);
                } else {
                    self.quit = true;
                }
            }
            Command::ConfirmDiscard(yes) => match (self.pending.take(), yes) {
                (Some(Pending::Quit), true) => self.quit = true,
                (Some(Pending::Open(p)), true) => self.open(&p),
                _ => {}
            },
            Command::Orbit { yaw, pitch } => self.orbit().rotate(yaw, pitch),
            Command::Pan { dx, dy } => self.orbit().pan(dx, dy),
            Command::Zoom(f) => self.orbit().zoom(f),
            Command::FrameScene => self.camera = ViewCamera::Stage,
            Command::ToggleHelp => self.show_help = !self.show_help,
            Command::DismissMessage => self.message = None,
        }
    }

    fn stop(&mut self) {
        self.playing = false;
        self.capturing = false;
    }

    fn mesh(&self, node: usize) -> Option<Mesh> {
        self.doc
            .timeline
            .scene()
            .nodes()
            .get(node)
            .and_then(|n| n.mesh)
    }

    fn set_mesh(&mut self, node: usize, mesh: Mesh) {
        if self.mesh(node) != Some(mesh) {
            self.doc.timeline.set_mesh(node, Some(mesh));
            self.dirty = true;
        }
    }

    /// Replaces the document, or keeps everything as it was and says why not.
    fn open(&mut self, path: &Path) {
        match file::load(path) {
            Ok(doc) => {
                let aspect = self.aspect;
                let capture = self.capture.clone();
                let (mode, looping) = (self.mode, self.looping);
                *self = Editor::new(doc, Some(path.to_path_buf()), aspect);
                self.capture = capture;
                self.mode = mode;
                self.looping = looping;
                self.say(format!("opened {}", path.display()));
            }
            Err(e) => self.fail(format!("not opened: {e}")),
        }
    }

    fn save(&mut self, path: &Path) {
        match file::save(&self.doc, path) {
            Ok(()) => {
                self.path = Some(path.to_path_buf());
                self.dirty = false;
                self.say(format!("saved {}", path.display()));
            }
            Err(e) => self.fail(format!("not saved: {e}")),
        }
    }

    /// The material of the selected node, when it has a mesh.
    pub fn selected_material(&self) -> Option<(usize, Material)> {
        let n = self.selected_node?;
        self.mesh(n).map(|m| (n, m.material))
    }

    pub fn set_aspect(&mut self, aspect: f32) {
        if aspect.is_finite() && aspect > 0.0 {
            self.aspect = aspect;
        }
    }
}
