//! The editor: the state behind the window, changed only by [`Command`]s.
//! The panel draws this state and emits commands; the window loop calls
//! [`Editor::tick`] once per frame. No window, no Vulkan: tested on its own.
//!
//! Commands are of two kinds. An [`Edit`] changes the document (or the
//! unkeyed edits on top of it) and is undoable: it goes through the
//! [`History`]. Everything else is the session: playing, the frame, the
//! camera, the selection, capture; none of that touches the history.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Mat4;

use super::history::{History, MergeKey, Snapshot};
use super::quality::{Policy, Quality};
use crate::anim::open;
use crate::anim::{
    CameraSpec, Document, EditNode, Interpolation, Mesh, Overrides, Pose, RotationCurve, Source,
    Transform, TreeEdit, file,
};
use crate::material::{Material, Shader, Shape};
use crate::sink::{Target, frame_path};
use crate::view::stage::{Camera, Orbit, Stage};

/// A change of the document: undoable, one step per edit or per gesture.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Make the current pose, with the unkeyed edits, a keyframe here.
    KeyframeIt,
    RemoveKeyframe(u32),
    /// Move a keyframe to another frame (frame 0 stays; an occupied frame is refused).
    MoveKeyframe {
        from: u32,
        to: u32,
    },
    SetShader {
        node: usize,
        shader: Shader,
    },
    SetParam {
        node: usize,
        name: String,
        value: Vec<f32>,
    },
    /// Pose a node at the current frame: an unkeyed edit, or with auto-key
    /// a keyframe.
    SetTransform {
        node: usize,
        transform: Transform,
    },
    /// A new node (a shape with the default shader, or an empty group) as the
    /// last child of `parent`, with the identity transform in every keyframe.
    AddNode {
        parent: Option<usize>,
        shape: Option<Shape>,
    },
    /// Deletes the node and everything under it.
    DeleteNode(usize),
    /// Plays another of the document's clips (the timeline's keys go back
    /// to their own clip).
    PlayClip(String),
    RenameNode {
        node: usize,
        name: String,
    },
    /// Copies the node and everything under it, keyframes included, as the
    /// last child of the same parent.
    DuplicateNode(usize),
    /// Moves a node (with its subtree) under another, as its last child.
    /// `keep_world` keeps where it is at the current frame.
    Reparent {
        node: usize,
        parent: Option<usize>,
        keep_world: bool,
    },
    SetFps(f32),
    SetLength(u32),
    /// Slerp (the spec) or squad for rotations in cubic mode: a file option.
    SetRotationCurve(RotationCurve),
    /// Move the document's camera to where the window looks from now: an
    /// unkeyed edit ("Keyframe it" keys it), or a key with auto-key.
    CameraToView,
    /// Stop animating the camera: it stays where it is at this frame.
    StillCamera,
}

/// Everything the panel, the keyboard and the mouse can ask for.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Edit(Edit),
    Undo,
    Redo,
    /// The gesture (drag, field, slider) is over: the next edit is a new step.
    EndGesture,
    /// Esc or right-click during a drag: put back what the gesture changed.
    CancelGesture,
    /// Go to a frame (clamped to the animation).
    JumpTo(u32),
    /// Move by this many frames (arrow keys).
    Step(i64),
    JumpToStart,
    JumpToEnd,
    SelectKeyframe(Option<u32>),
    TogglePlay,
    Stop,
    SetLoop(bool),
    SetInterpolation(Interpolation),
    /// Edits at the current frame become a keyframe at once.
    SetAutoKey(bool),
    SetCapture(bool),
    /// Capture into this folder (PNG frames, or the video by its name).
    SetCaptureDir(PathBuf),
    /// Capture to PNG frames or to a video file.
    SetCaptureTo(Target),
    /// The capture's output failed (from the window): stop, and say why.
    CaptureFailed(String),
    Select(Option<usize>),
    /// The node under the cursor, for highlighting.
    Hover(Option<usize>),
    Open(PathBuf),
    Save,
    SaveAs(PathBuf),
    /// Writes the document as glTF 2.0 (.gltf or .glb), translation and
    /// scale as the current interpolation plays them. The document's own
    /// file and unsaved state are untouched.
    ExportGltf(PathBuf),
    /// Quit; asks first when there are unsaved changes.
    Quit,
    /// The answer to "save the unsaved changes?" before a quit or an open.
    Answer(Answer),
    Orbit {
        yaw: f32,
        pitch: f32,
    },
    Pan {
        dx: f32,
        dy: f32,
    },
    Zoom(f32),
    /// Look through the document's camera again (F).
    FrameScene,
    /// Between the document's camera and a free orbit from where it is (C).
    ToggleCameraView,
    SetTool(Tool),
    SetSpace(Space),
    ToggleMotionPath,
    ToggleBones,
    ToggleOnionSkin,
    /// View > Quality.
    SetQuality(Quality),
    /// The frame rate Adaptive quality holds (at least 1).
    SetTargetFps(f32),
    ToggleHelp,
    DismissMessage,
    /// A material shader was compiled anew from its edited source and is in
    /// use; `previous` are the names of the parameters it had before.
    ShaderReloaded {
        shader: Shader,
        previous: Vec<String>,
        /// What it took, from noticing the save to the new pipeline.
        took: std::time::Duration,
    },
    /// An edited shader did not compile (glslang's file:line message); the
    /// old one keeps drawing.
    ShaderFailed(String),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    Save,
    Discard,
    Cancel,
    /// The Save As dialog that a Save answer opened was closed without a
    /// file: the question is asked again.
    NoPath,
}

/// What a drag in the viewport does to the selected node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tool {
    /// Click to select; no handles.
    Select,
    #[default]
    Translate,
    Rotate,
    Scale,
}

/// The axes handles move along: the node's own, or its parent's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Space {
    #[default]
    Local,
    Parent,
}

/// Where the window looks from: the document's camera (keyed, still, or one
/// framing the scene), or a free orbit the mouse moved away from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewCamera {
    Stage,
    Free(Orbit),
}

/// The document's camera, as the viewport names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraState {
    /// Moved to a view at this frame, not keyed yet.
    Unkeyed,
    /// Animated: every keyframe holds it.
    Keyed,
    /// The file's camera, the same at every frame.
    Still,
    /// No camera of its own: one that frames the scene.
    Framing,
}

/// A line shown to the user until dismissed or replaced.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub text: String,
    pub error: bool,
}

/// What waits for an answer about unsaved changes.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    Quit,
    Open(PathBuf),
}

/// Time: the frame shown, how it moves, how it is interpolated.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    pub frame: u32,
    pub mode: Interpolation,
    pub playing: bool,
    pub looping: bool,
    pub auto_key: bool,
    /// Wall-clock seconds since start: shader time while not capturing.
    clock: f64,
    /// Fraction of a frame carried over between ticks while playing.
    carry: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Capture {
    /// "Capture to file" is checked.
    pub enabled: bool,
    /// PNG frames into a folder, or one video file.
    pub target: Target,
    /// Playing with capture on: frames advance one per tick and shader time
    /// is frame / fps.
    pub capturing: bool,
    /// While capturing: the current frame was handed out for writing.
    captured_current: bool,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    pub node: Option<usize>,
    pub key: Option<u32>,
    pub hover: Option<usize>,
}

/// The viewport: stage, camera, handles, overlays.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The document's camera and light.
    pub stage: Stage,
    pub camera: ViewCamera,
    /// Width / height of the viewport.
    pub aspect: f32,
    pub tool: Tool,
    pub space: Space,
    pub motion_path: bool,
    /// Draw the skeletons of skinned meshes (View > Bones).
    pub bones: bool,
    pub onion_skin: bool,
    /// How the viewport holds its frame rate (View > Quality).
    pub policy: Policy,
    /// The document (its `doc_id`) the stage was derived from.
    pub stage_of: u64,
}

/// Messages, questions and windows over the panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prompts {
    pub message: Option<Message>,
    /// The last shader compile error, until that shader compiles.
    pub shader_error: Option<String>,
    pub pending: Option<Pending>,
    /// The pending question was answered Save on a document without a file:
    /// the window asks where (Save As) instead of showing the question.
    pub choosing_path: bool,
    pub show_help: bool,
    /// Set once the user really quits.
    pub quit: bool,
}

pub struct Editor {
    history: History,
    /// Where the document was loaded from or last saved to.
    path: Option<PathBuf>,
    playback: Playback,
    capture: Capture,
    selection: Selection,
    view: View,
    prompts: Prompts,
    /// The last pose computed, and what it was computed for.
    pose_cache: std::cell::RefCell<Option<(PoseKey, Arc<Pose>)>>,
}

/// What a pose is of: the document, the frame, the interpolation and the
/// unkeyed edits.
#[derive(Debug, PartialEq)]
struct PoseKey {
    doc: u64,
    frame: u32,
    mode: Interpolation,
    overrides: Overrides,
}

impl Editor {
    pub fn new(doc: Document, path: Option<PathBuf>, aspect: f32) -> Editor {
        Editor {
            view: View {
                stage: Stage::for_document(&doc),
                camera: ViewCamera::Stage,
                aspect,
                tool: Tool::default(),
                space: Space::default(),
                motion_path: true,
                bones: true,
                onion_skin: false,
                policy: Policy::default(),
                stage_of: 0,
            },
            history: History::new(doc),
            path,
            playback: Playback {
                frame: 0,
                mode: Interpolation::Linear,
                playing: false,
                looping: true,
                auto_key: false,
                clock: 0.0,
                carry: 0.0,
            },
            capture: Capture {
                enabled: false,
                target: Target::Frames(PathBuf::from("capture")),
                capturing: false,
                captured_current: false,
            },
            selection: Selection::default(),
            pose_cache: std::cell::RefCell::new(None),
            prompts: Prompts::default(),
        }
    }

    // ---- reading ----------------------------------------------------------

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
        let n = self.selection.node?;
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

    /// The keyframes just before and just after the current frame (for the
    /// onion skin).
    pub fn neighbouring_keys(&self) -> Vec<u32> {
        let frames = self.doc().timeline.frames();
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

    fn mesh(&self, node: usize) -> Option<Mesh> {
        self.doc()
            .timeline
            .scene()
            .nodes()
            .get(node)
            .and_then(|n| n.mesh)
    }

    // ---- time -------------------------------------------------------------

    /// Advances time by `dt` seconds. Returns the frame to capture, if this
    /// tick shows one that must be written.
    pub fn tick(&mut self, dt: f64) -> Option<u32> {
        self.playback.clock += dt;
        if !self.playback.playing {
            return None;
        }
        if self.capture.capturing {
            // Every frame is written, so exactly one frame per tick: the
            // first tick writes the frame playback started from, each later
            // one moves on by one frame and writes that.
            if self.capture.captured_current {
                if self.playback.frame >= self.last_frame() {
                    self.stop();
                    let to = self.capture.target.to_string();
                    let frame = self.playback.frame;
                    self.say(format!("captured up to frame {frame} into {to}"));
                    return None;
                }
                self.go_to(self.playback.frame + 1);
            }
            self.capture.captured_current = true;
            return Some(self.playback.frame);
        }
        self.playback.carry += dt * self.doc().timeline.fps() as f64;
        let steps = self.playback.carry.floor();
        self.playback.carry -= steps;
        if steps >= 1.0 {
            let next = self.playback.frame as u64 + steps as u64;
            let last = self.last_frame() as u64;
            if next > last {
                if self.playback.looping {
                    self.go_to((next % (last + 1)) as u32);
                } else {
                    self.go_to(last as u32);
                    self.playback.playing = false;
                }
            } else {
                self.go_to(next as u32);
            }
        }
        None
    }

    /// Unkeyed edits belong to the frame they were made at: leaving it
    /// discards them, as one undoable step (Ctrl+Z brings them back).
    fn go_to(&mut self, frame: u32) {
        let frame = frame.min(self.last_frame());
        if frame != self.playback.frame && !self.overrides().is_empty() {
            let at = self.playback.frame;
            let _ = self.history.edit::<()>(None, |s| {
                s.overrides.clear();
                Ok(format!("Discard unkeyed edits at frame {at}"))
            });
            self.history.seal();
            self.say(format!(
                "unkeyed edits at frame {at} discarded (Ctrl+Z brings them back)"
            ));
        }
        if frame != self.playback.frame {
            self.history.seal();
        }
        self.playback.frame = frame;
        self.history.current_mut_untracked().frame = frame;
    }

    fn stop(&mut self) {
        self.playback.playing = false;
        self.capture.capturing = false;
    }

    // ---- commands ---------------------------------------------------------

    pub fn apply(&mut self, command: Command) {
        self.apply_one(command);
        self.refresh_stage();
    }

    /// The stage (the shadow map's aim, the floor's height, the framing)
    /// follows the document: derived anew whenever the document changed,
    /// so an edit that moves geometry past the first bounds keeps its
    /// shadow and stays above the floor.
    fn refresh_stage(&mut self) {
        let id = self.history.current().doc_id();
        if self.view.stage_of != id {
            self.view.stage = Stage::for_document(self.doc());
            self.view.stage_of = id;
        }
    }

    fn apply_one(&mut self, command: Command) {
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
            Command::Select(n) => {
                self.selection.node = n.filter(|&i| i < self.doc().timeline.scene().len())
            }
            Command::Hover(n) => {
                self.selection.hover = n.filter(|&i| i < self.doc().timeline.scene().len())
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
                match crate::anim::gltf::save(self.doc(), &path, self.playback.mode) {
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
                previous,
                took,
            } => self.shader_reloaded(shader, &previous, took),
            Command::ShaderFailed(error) => {
                self.fail(format!("shader not reloaded: {}", first_line(&error)));
                self.prompts.shader_error = Some(error);
            }
        }
    }

    /// Parameters new to an edited shader start at their defaults in every
    /// mesh that uses it, in every state of the history (the parameters it
    /// had kept their slots, so their values stay as they are).
    fn shader_reloaded(&mut self, shader: Shader, previous: &[String], took: std::time::Duration) {
        let added: Vec<_> = shader
            .params()
            .iter()
            .filter(|p| !previous.iter().any(|n| n == p.name))
            .copied()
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
    fn orbit(&mut self) -> &mut Orbit {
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
    fn after_history(&mut self) {
        self.view.stage.camera = self.doc().camera.map(Camera::from);
        let current = self.history.current();
        if !current.overrides.is_empty() {
            self.playback.frame = current.frame;
        }
        self.playback.frame = self.playback.frame.min(self.last_frame());
        let frame = self.playback.frame;
        self.history.current_mut_untracked().frame = frame;
        let len = self.doc().timeline.scene().len();
        self.selection.node = self.selection.node.filter(|&n| n < len);
        self.selection.hover = self.selection.hover.filter(|&n| n < len);
        if let Some(k) = self.selection.key
            && self.doc().timeline.keyframe(k).is_none()
        {
            self.selection.key = None;
        }
    }

    fn answer(&mut self, answer: Answer) {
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

    fn continue_with(&mut self, pending: Pending) {
        match pending {
            Pending::Quit => self.prompts.quit = true,
            Pending::Open(p) => self.open(&p),
        }
    }

    /// Replaces the document, or keeps everything as it was and says why not.
    fn open(&mut self, path: &Path) {
        match open::open(path) {
            Ok(opened) => {
                let doc = opened.document;
                // An import is saved beside its source, never over it.
                let save_path = match opened.kind {
                    open::Kind::Keyframes => path.to_path_buf(),
                    open::Kind::Imported => open::keyframe_path(path),
                };
                let aspect = self.view.aspect;
                let (mode, looping, auto_key) = (
                    self.playback.mode,
                    self.playback.looping,
                    self.playback.auto_key,
                );
                let (tool, space) = (self.view.tool, self.view.space);
                let target = self.capture.target.clone();
                let was_armed = self.capture.enabled;
                *self = Editor::new(doc, Some(save_path.clone()), aspect);
                self.playback.mode = mode;
                self.playback.looping = looping;
                self.playback.auto_key = auto_key;
                self.view.tool = tool;
                self.view.space = space;
                // Capture is disarmed: the next Play must not write the new
                // scene over the old one's frames.
                self.capture.target = target;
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
    pub fn save_to(&mut self, path: &Path) -> Result<(), file::FileError> {
        match file::save(self.doc(), path) {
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

    fn say(&mut self, text: impl Into<String>) {
        self.prompts.message = Some(Message {
            text: text.into(),
            error: false,
        });
    }

    fn fail(&mut self, text: impl Into<String>) {
        self.prompts.message = Some(Message {
            text: text.into(),
            error: true,
        });
    }

    // ---- edits ------------------------------------------------------------

    fn edit(&mut self, edit: Edit) {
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
                s.doc_mut()
                    .timeline
                    .set_keyframe(frame, pose)
                    .map_err(|e| e.to_string())?;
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
            Edit::RemoveKeyframe(f) => self.history.edit(None, |s| {
                s.doc_mut()
                    .timeline
                    .remove_keyframe(f)
                    .map_err(|e| e.to_string())?;
                Ok(format!("Remove Keyframe {f}"))
            }),
            Edit::MoveKeyframe { from, to } => {
                let moved = self.history.edit(None, |s| {
                    s.doc_mut()
                        .timeline
                        .move_keyframe(from, to)
                        .map_err(|e| e.to_string())?;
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
                    let material = mesh.material.with_shader(shader);
                    self.history.edit(None, |s| {
                        s.doc_mut()
                            .timeline
                            .set_mesh(node, Some(Mesh { material, ..mesh }));
                        Ok(format!("Shader of {name}: {}", shader.name()))
                    })
                }
                None => Err(format!("node {node} has no mesh")),
            },
            Edit::SetParam { node, name, value } => match self.mesh(node) {
                Some(mut mesh) => {
                    let label = format!("Change {name} of {}", self.node_name(node));
                    let key = MergeKey::Param(node, name.clone());
                    self.history.edit(Some(key), |s| {
                        mesh.material
                            .set(&name, &value)
                            .map_err(|e| e.to_string())?;
                        s.doc_mut().timeline.set_mesh(node, Some(mesh));
                        Ok(label)
                    })
                }
                None => Err(format!("node {node} has no mesh")),
            },
            Edit::SetTransform { node, transform } => self.set_transform(node, transform),
            Edit::AddNode { parent, shape } => self.add_node(parent, shape),
            Edit::DeleteNode(node) => self.delete_node(node),
            Edit::PlayClip(name) => self.history.edit(None, |s| {
                s.doc_mut().play_clip(&name).map_err(|e| e.to_string())?;
                s.overrides.clear();
                s.frame = s.frame.min(s.doc().timeline.length().saturating_sub(1));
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
                s.doc_mut()
                    .timeline
                    .set_fps(fps)
                    .map_err(|e| e.to_string())?;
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
                    s.frame = frame;
                    if auto_key {
                        let pose = keyed_pose(s, frame, mode);
                        s.doc_mut()
                            .timeline
                            .set_keyframe(frame, pose)
                            .map_err(|e| e.to_string())?;
                        key_camera(s, frame, camera, still)?;
                        s.overrides.clear();
                    } else {
                        s.overrides.camera = Some(camera);
                    }
                    Ok::<_, String>("Camera to view".to_string())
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
                        return Err("the camera is not animated".to_string());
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
                    Err(format!(
                        "the animation has a keyframe at frame {}: it is at least {min} frames long",
                        self.doc().timeline.last_frame()
                    ))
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
            Err(e) => self.fail(e),
        }
    }

    fn set_transform(&mut self, node: usize, transform: Transform) -> Result<(), String> {
        if node >= self.doc().timeline.scene().len() {
            return Err(format!("there is no node {node}"));
        }
        if !transform.is_finite() {
            return Err("a transform must be finite numbers".into());
        }
        let (frame, mode, auto_key) = (
            self.playback.frame,
            self.playback.mode,
            self.playback.auto_key,
        );
        let key = MergeKey::Transform(node);
        let start = match self.history.gesture_start(&key) {
            Some(s) => transform_in(s, node, frame, mode),
            None => self.transform(node),
        };
        let label = format!("{} {}", verb(&start, &transform), self.node_name(node));
        self.history.edit(Some(key), |s| {
            s.frame = frame;
            if auto_key {
                let mut pose = keyed_pose(s, frame, mode);
                pose[node] = transform;
                s.doc_mut()
                    .timeline
                    .set_keyframe(frame, pose)
                    .map_err(|e| e.to_string())?;
                s.overrides.clear();
            } else {
                s.overrides.set(node, transform);
            }
            Ok::<_, String>(label)
        })?;
        if auto_key {
            self.selection.key = Some(frame);
        }
        Ok(())
    }

    /// Runs a hierarchy edit as one step: the tree edit, the keyframes
    /// rebuilt to match, the unkeyed edits and the selection carried over.
    /// `fix(node, t)` may change a carried-over transform (by its new index),
    /// in every keyframe and in the unkeyed edits.
    fn restructure(
        &mut self,
        label: String,
        edit: TreeEdit,
        fix: impl Fn(usize, Transform) -> Transform,
        select: Option<String>,
    ) -> Result<(), String> {
        let (scene, sources) = edit.build().map_err(|e| e.to_string())?;
        let selected =
            select.or_else(|| self.selection.node.map(|n| self.node_name(n).to_string()));
        self.history.edit(None, |s| {
            s.doc_mut()
                .timeline
                .edit_hierarchy(&edit, |_, n, t| fix(n, t))
                .map_err(|e| e.to_string())?;
            let mut moved = Overrides::default();
            for (n, src) in sources.iter().enumerate() {
                if let Source::Old(i) = src
                    && let Some(t) = s.overrides.get(*i)
                {
                    moved.set(n, fix(n, *t));
                }
            }
            s.overrides = moved;
            Ok::<_, String>(label)
        })?;
        self.selection.node = selected.and_then(|name| scene.index_of(&name));
        Ok(())
    }

    fn add_node(&mut self, parent: Option<usize>, shape: Option<Shape>) -> Result<(), String> {
        let scene = self.doc().timeline.scene();
        if parent.is_some_and(|p| p >= scene.len()) {
            return Err("there is no such parent node".into());
        }
        let name = scene.unique_name(shape.map_or("empty", Shape::name), &[]);
        let mut edit = TreeEdit::of(scene);
        edit.nodes.push(EditNode {
            name: name.clone(),
            parent,
            mesh: shape.map(|shape| Mesh {
                shape: shape.into(),
                material: Material::new(Shader::Lambert),
            }),
            source: Source::New(Transform::default()),
        });
        self.restructure(format!("Add {name}"), edit, |_, t| t, Some(name))
    }

    fn delete_node(&mut self, node: usize) -> Result<(), String> {
        let scene = self.doc().timeline.scene();
        if node >= scene.len() {
            return Err(format!("there is no node {node}"));
        }
        let gone = scene.subtree(node);
        if gone.len() == scene.len() {
            return Err("the scene needs at least one node".into());
        }
        let name = self.node_name(node).to_string();
        let mut edit = TreeEdit::empty_of(scene);
        // Old index -> index in the edit, for the nodes that stay.
        let mut at = vec![usize::MAX; scene.len()];
        for (i, n) in scene.nodes().iter().enumerate() {
            if gone.contains(&i) {
                continue;
            }
            at[i] = edit.nodes.len();
            edit.nodes.push(EditNode {
                name: n.name.clone(),
                parent: n.parent.map(|p| at[p]),
                mesh: n.mesh,
                source: Source::Old(i),
            });
        }
        let keep = self
            .selection
            .node
            .filter(|s| !gone.contains(s))
            .map(|s| self.node_name(s).to_string());
        let result = self.restructure(format!("Delete {name}"), edit, |_, t| t, keep.clone());
        if keep.is_none() {
            self.selection.node = None;
        }
        result
    }

    fn rename(&mut self, node: usize, name: String) -> Result<(), String> {
        if node >= self.doc().timeline.scene().len() {
            return Err(format!("there is no node {node}"));
        }
        let name = name.trim().to_string();
        let old = self.node_name(node).to_string();
        if name == old {
            return Ok(());
        }
        if name.is_empty() {
            return Err(format!("`{old}` keeps its name: a node needs a name"));
        }
        if self.doc().timeline.scene().index_of(&name).is_some() {
            return Err(format!(
                "`{old}` keeps its name: another node is called `{name}`"
            ));
        }
        self.history.edit(None, |s| {
            s.doc_mut()
                .timeline
                .rename(node, &name)
                .map_err(|e| e.to_string())?;
            Ok(format!("Rename {old} to {name}"))
        })
    }

    fn duplicate(&mut self, node: usize) -> Result<(), String> {
        let scene = self.doc().timeline.scene();
        if node >= scene.len() {
            return Err(format!("there is no node {node}"));
        }
        let mut edit = TreeEdit::of(scene);
        let mut names: Vec<String> = Vec::new();
        let first = edit.nodes.len();
        for i in scene.subtree(node) {
            let n = &scene.nodes()[i];
            let name = scene.unique_name(&n.name, &names);
            names.push(name.clone());
            // The copy of the top hangs where the original does; the rest
            // hang off the copies of their parents.
            let parent = if i == node {
                n.parent
            } else {
                n.parent.map(|p| first + (p - node))
            };
            edit.nodes.push(EditNode {
                name,
                parent,
                mesh: n.mesh,
                source: Source::Old(i),
            });
        }
        let top = names[0].clone();
        let label = format!("Duplicate {}", self.node_name(node));
        self.restructure(label, edit, |_, t| t, Some(top))
    }

    fn reparent(
        &mut self,
        node: usize,
        parent: Option<usize>,
        keep_world: bool,
    ) -> Result<(), String> {
        let scene = self.doc().timeline.scene();
        if node >= scene.len() || parent.is_some_and(|p| p >= scene.len()) {
            return Err("there is no such node".into());
        }
        let name = self.node_name(node).to_string();
        if let Some(p) = parent
            && scene.subtree(node).contains(&p)
        {
            return Err(format!(
                "`{name}` cannot move under `{}`, which is inside it",
                self.node_name(p)
            ));
        }
        if scene.nodes()[node].parent == parent {
            return Ok(());
        }
        // Keeping the world pose at this frame: one correction for every
        // keyframe, from the old parent's space into the new one's.
        let correction = if keep_world {
            let pose = self.pose();
            let old = scene.nodes()[node]
                .parent
                .map_or(Mat4::IDENTITY, |p| pose.world(p));
            let new = parent.map_or(Mat4::IDENTITY, |p| pose.world(p));
            Some(new.inverse() * old)
        } else {
            None
        };
        let mut edit = TreeEdit::of(scene);
        edit.nodes[node].parent = parent;
        edit.move_last(node);
        let label = format!(
            "Reparent {name} under {}",
            parent.map_or("the scene root", |p| self.node_name(p))
        );
        // The moved node is the one whose new parent is `parent` and whose
        // name is `name`; find its new index from the built scene.
        let new_index = edit.build().map_err(|e| e.to_string())?.0.index_of(&name);
        let fix = |t: Transform| -> Transform {
            match correction {
                Some(c) => Transform::from_matrix(c * t.matrix()).unwrap_or(t),
                None => t,
            }
        };
        self.restructure(
            label,
            edit,
            |n, t| if Some(n) == new_index { fix(t) } else { t },
            Some(name),
        )
    }
}

fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or(text)
}

/// A node's local transform in a snapshot: its unkeyed edit, or the timeline's.
fn transform_in(s: &Snapshot, node: usize, frame: u32, mode: Interpolation) -> Transform {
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
fn key_camera(
    s: &mut Snapshot,
    frame: u32,
    camera: CameraSpec,
    still: CameraSpec,
) -> Result<(), String> {
    let doc = s.doc_mut();
    let elsewhere = doc.camera.unwrap_or(still);
    doc.timeline
        .key_camera(frame, camera, elsewhere)
        .map_err(|e| e.to_string())?;
    doc.camera = None;
    Ok(())
}

/// Every node's transform as "Keyframe it" stores it.
fn keyed_pose(s: &Snapshot, frame: u32, mode: Interpolation) -> Vec<Transform> {
    let mut pose = s.doc().timeline.transforms_at(frame, mode);
    for (n, t) in s.overrides.iter() {
        pose[n] = *t;
    }
    pose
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
