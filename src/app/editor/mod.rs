//! The editor: the state behind the window, changed only by [`Command`]s.
//! The panel draws this state and emits commands; the window loop calls
//! [`Editor::tick`] once per frame. No window, no Vulkan: tested on its own.
//!
//! Commands are of two kinds. An [`Edit`] changes the document (or the
//! unkeyed edits on top of it) and is undoable: it goes through the
//! [`History`]. Everything else is the session: playing, the frame, the
//! camera, the selection, capture; none of that touches the history.
//!
//! Here: the types and the state. Beside it: `read.rs` (what the panel and
//! the viewport read), `time.rs` (playing and capture), `commands.rs`
//! (applying commands), `files.rs` (new, open, save, quit and the question
//! about unsaved changes), `edits.rs` (document edits, dispatched),
//! `keys.rs` (keyframe edits), `snapshot.rs` (what edits read of a history
//! state), `graph.rs` (the graph editor's curves and drag), `ik.rs`
//! (posing by IK), `tree.rs` (tree surgery).

use std::path::PathBuf;
use std::sync::Arc;

use super::adaptive::{Policy, Quality};
use super::history::History;
use crate::anim::{
    Channel, Document, Interpolation, KeyShape, NodeId, Overrides, Pose, RotationCurve, Transform,
};
use crate::common::material::{Alpha, Shader, ShaderRegistry, Shape};
use crate::common::shader_source::Decl;
use crate::sink::Target;
use crate::view::stage::{Orbit, Stage};
pub use error::EditError;
pub use strips::StripEdit;

mod commands;
mod edits;
mod error;
mod files;
mod graph;
mod ik;
mod keys;
mod pose_tools;
mod read;
mod snapshot;
mod strips;
mod time;
mod tree;

/// A change of the document: undoable, one step per edit or per gesture.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Make the current pose, with the unkeyed edits, a keyframe here.
    KeyframeIt,
    /// Key the selected node's pose here (its unkeyed edit, or where it is),
    /// without keying the others.
    KeySelected,
    /// Take the selected node's key out of the keyframe at this frame (the
    /// keyframe goes if it held nothing else).
    UnkeySelected(u32),
    /// The graph editor's drag of some of a node's keys: each key's channel
    /// changed by `value` and each key moved by `frames` in time, both
    /// counted from where the drag began (its key at frame 0 keeps its time).
    DragKeys(KeyDrag),
    /// Drag node `node`'s origin to `target` (world) by turning the joints
    /// above it, up to its IK root ([`Editor::ik_chain`]): unkeyed edits of
    /// those joints, or keys with auto-key.
    PoseIk {
        node: usize,
        target: glam::Vec3,
    },
    /// The shape of node `node`'s keys at `frames`: tension, continuity,
    /// bias and hold.
    SetKeyShape {
        node: usize,
        frames: Vec<u32>,
        shape: KeyShape,
    },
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
    /// How node `node`'s material treats its alpha (glTF's alphaMode); a
    /// shader without an alpha ([`Shader::has_alpha`]) keeps it for later.
    SetAlpha {
        node: usize,
        alpha: Alpha,
    },
    /// The weights of node `node`'s morph targets at the current frame,
    /// keyed there (the node keyed with its pose there if it was not).
    SetWeights {
        node: usize,
        weights: Vec<f32>,
    },
    /// Pose a node at the current frame: an unkeyed edit, or with auto-key
    /// a keyframe.
    SetTransform {
        node: usize,
        transform: Transform,
    },
    /// A new node (a shape with the default shader, or an empty group) as the
    /// last child of `parent`, in front of the view at a size that fits it
    /// (the same transform in every keyframe).
    AddNode {
        parent: Option<usize>,
        shape: Option<Shape>,
    },
    /// Deletes the node and everything under it.
    DeleteNode(usize),
    /// Plays another of the document's clips (the timeline's keys go back
    /// to their own clip).
    PlayClip(String),
    /// Makes a clip and plays it: empty (the pose of this clip's frame 0)
    /// or a copy of the clip playing.
    NewClip {
        name: String,
        copy: bool,
    },
    RenameClip {
        from: String,
        to: String,
    },
    /// Deletes a clip (not the document's last); where it plays, its
    /// neighbour plays.
    DeleteClip(String),
    /// A change of the strip track, baked and played as the editor plays
    /// (linear or cubic).
    Strips(StripEdit),
    /// The copied pose at the current frame: on the nodes it came from, or
    /// mirrored onto the other side's.
    PastePose {
        mirrored: bool,
    },
    /// The selected node and everything under it (or every node) at rest.
    ResetPose,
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

/// Keys of one node dragged in the graph editor; see [`Edit::DragKeys`].
#[derive(Clone, Debug, PartialEq)]
pub struct KeyDrag {
    pub node: usize,
    /// The keys by their frame when the drag began, and the channel of each.
    pub keys: Vec<(u32, Channel)>,
    pub frames: i64,
    pub value: f32,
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
    /// Walk the tree from the selection: to its parent, to its first child.
    SelectParent,
    SelectChild,
    /// Select the other side's joint (`hand.R` for `hand.L`).
    SelectMirror,
    /// Copy the pose of the selected node and everything under it (or of
    /// every node) for a paste.
    CopyPose,
    /// The node under the cursor, for highlighting.
    Hover(Option<usize>),
    /// File > New: a scene of one cube; asks first when there is unsaved work.
    New,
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
    /// View > Graph editor: the selected node's curves above the strip.
    ToggleGraph,
    /// The move handle poses by IK (the chain above the node follows).
    ToggleIk,
    /// Marks a node as an IK root (chains stop there), or unmarks it.
    SetIkRoot(usize, bool),
    /// View > Quality.
    SetQuality(Quality),
    /// The frame rate Adaptive quality holds (at least 1).
    SetTargetFps(f32),
    ToggleHelp,
    DismissMessage,
    /// A material shader was compiled anew from its edited source and is in
    /// use; `decls` are its parameters now.
    ShaderReloaded {
        shader: Shader,
        decls: Vec<Decl>,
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
    New,
}

/// Time: the frame shown, how it moves, how it is interpolated.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    /// The current frame: its one owner (history keeps only the frame that
    /// unkeyed edits were made at, to return there on undo).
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
    /// The selected node, by identity (it stays selected through tree
    /// edits); [`Editor::selected`] gives its index now.
    pub node: Option<NodeId>,
    pub key: Option<u32>,
    /// The node under the cursor ([`Editor::hovered`]).
    pub hover: Option<NodeId>,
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
    /// The graph editor is open (View > Graph editor).
    pub graph: bool,
    /// The move handle poses by IK.
    pub ik: bool,
    /// Nodes marked as IK roots (a posing aid of the session, not saved).
    pub ik_roots: std::collections::HashSet<NodeId>,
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
    /// What the document is called while it has no path: the embedded
    /// demo, or a File > New document.
    unnamed: &'static str,
    playback: Playback,
    capture: Capture,
    selection: Selection,
    view: View,
    prompts: Prompts,
    /// The last pose computed, and what it was computed for.
    pose_cache: std::cell::RefCell<Option<(PoseKey, Arc<Pose>)>>,
    /// The shaders' parameter tables this session edits, opens and saves
    /// with: the built-in ones, and those of shaders edited while it runs.
    shaders: ShaderRegistry,
    /// The pose Copy pose took: local transforms by node name.
    pose_clipboard: Vec<(String, Transform)>,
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
                graph: false,
                ik: false,
                ik_roots: Default::default(),
                policy: Policy::default(),
                stage_of: 0,
            },
            history: History::new(doc),
            path,
            unnamed: "embedded demo",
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
            shaders: ShaderRegistry::default(),
            pose_clipboard: Vec::new(),
        }
    }
}
