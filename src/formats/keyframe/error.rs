//! What can go wrong with a keyframe file: [`FileError`] names the file and
//! where, [`Problem`] says what, each check of the loader and the saver with
//! its own variant and message.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::meshes::MeshError;
use super::version::{FORMAT, MAX_FRAME, MAX_NESTING, VERSION, VERSION_1};
use crate::anim::scene::SceneError;
use crate::anim::timeline::TimelineError;
use crate::common::material::ParamValueError;
use crate::formats::MAX_FILE_BYTES;

/// What the top of a keyframe file must be, for messages.
pub(super) const WHAT_A_FILE_IS: &str = "a keyframe file: a JSON object { \"format\": \"inbetween-keyframes\", \
                              \"version\": 1, \"nodes\": [...], \"keyframes\": [...] }";

/// A file that could not be loaded or saved: which file, where, and why.
#[derive(Debug, thiserror::Error)]
pub struct FileError {
    pub path: PathBuf,
    /// 1-based line and column, where the JSON parser gives them.
    pub position: Option<(usize, usize)>,
    pub problem: Problem,
}

/// What is wrong with a keyframe file (or with saving one).
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    #[error("cannot read: {0}")]
    Read(io::Error),
    #[error("the file is empty; expected {WHAT_A_FILE_IS}")]
    Empty,
    #[error("not UTF-8 text")]
    NotUtf8,
    #[error("file is {0} bytes; keyframe files are limited to {limit} MiB", limit = MAX_FILE_BYTES >> 20)]
    TooLarge(u64),
    /// What the JSON parser said, without its position (that is in
    /// [`FileError::position`]).
    #[error("{0}")]
    Json(String),
    #[error("JSON nested deeper than {MAX_NESTING} levels")]
    TooDeep,
    #[error(
        "the hierarchy nests {0} levels of JSON deep, more than the {MAX_NESTING} a keyframe file \
         may hold (the file would not load again); flatten the deepest chain of nodes"
    )]
    TooDeepToSave(usize),
    #[error("not an inbetween keyframe file: \"format\" is {0}, expected \"{FORMAT}\"")]
    /// With the JSON of the "format" found.
    WrongFormat(String),
    #[error("not an inbetween keyframe file: no \"format\": \"{FORMAT}\" at the top")]
    NoFormat,
    #[error(
        "file version {0} is not supported; this build reads versions {VERSION_1} to {VERSION}"
    )]
    /// With the JSON of the "version" found.
    UnsupportedVersion(String),
    #[error("no \"version\" at the top")]
    NoVersion,
    #[error("the scene has no nodes")]
    NoNodes,
    #[error("keyframe frame {0} is negative")]
    NegativeFrame(i64),
    #[error("keyframe frame {0} is beyond the last allowed frame {MAX_FRAME}")]
    FrameTooLate(i64),
    #[error("two keyframes at frame {0}")]
    TwoKeyframes(u32),
    #[error("keyframe at frame {frame}: unknown node `{node}`")]
    UnknownNode { frame: u32, node: String },
    #[error("keyframe at frame {frame} lists node `{node}` twice")]
    NodeTwice { frame: u32, node: String },
    #[error("keyframe at frame {frame} has no transform for node `{node}`{}", if *.frame == 0 { " (frame 0 holds every node)" } else { " (keys for some of the nodes need version 4)" })]
    MissingNode { frame: u32, node: String },
    #[error("keyframe at frame {0} keys no node")]
    EmptyKeyframe(u32),
    #[error("keyframe at frame {frame}, node `{node}`: \"tcb\" and \"hold\" need version 4")]
    ShapeNeedsVersion4 { frame: u32, node: String },
    #[error(
        "keyframe at frame {frame}, node `{node}`, tcb: {value:?} must be three numbers from -1 to 1"
    )]
    BadShape {
        frame: u32,
        node: String,
        value: [f32; 3],
    },
    /// `what` says where: "keyframe at frame 3, node `arm`, scale", "camera eye".
    #[error("{what}: {value} is not a finite number")]
    NotFinite { what: String, value: Vec3 },
    #[error("no keyframe at frame 0 (every animation starts with one)")]
    NoFrameZero,
    #[error("length {length} ends before the keyframe at frame {last}")]
    LengthTooShort { length: u64, last: u32 },
    #[error("\"meshes\" needs version 2 (this file says version 1)")]
    MeshesNeedVersion2,
    #[error("a mesh's \"skin\" needs version 3 (this file says version {0})")]
    SkinsNeedVersion3(u64),
    #[error("a mesh's \"uvs\" and \"texture\" need version 5 (this file says version {0})")]
    TexturesNeedVersion5(u64),
    #[error(
        "a mesh's \"morph\" targets and \"normal_map\" need version 6 (this file says version {0})"
    )]
    MorphsNeedVersion6(u64),
    #[error(
        "a mesh's \"colors\", \"metal_rough_map\", \"occlusion_map\", \"emissive_map\", \
         \"jpeg\" textures and shared \"images\" need version 7 (this file says version {0})"
    )]
    MapsNeedVersion7(u64),
    #[error("node `{node}`: \"alpha\" needs version 7 (this file says version {version})")]
    AlphaNeedsVersion7 { node: String, version: u64 },
    #[error("keyframe at frame {frame}, node `{node}`, weights: {why}")]
    BadWeights {
        frame: u32,
        node: String,
        why: String,
    },
    #[error("\"clips\" need version 3 (this file says version {0})")]
    ClipsNeedVersion3(u64),
    #[error("clip `{clip}`: {why}")]
    Clip { clip: String, why: String },
    #[error("\"strips\" need version 8 (this file says version {0})")]
    StripsNeedVersion8(u64),
    #[error("\"strips\": {0}")]
    Strips(String),
    /// A custom mesh that does not hold together; the text names the mesh.
    /// (Boxed: a fault can hold an image decoder's error, and every
    /// [`FileError`] would be as large.)
    #[error("{0}")]
    Mesh(Box<MeshError>),
    #[error("node `{0}`: a mesh has a \"shape\" or a \"custom\" mesh, not both")]
    ShapeAndCustom(String),
    #[error("node `{0}`: a mesh needs a \"shape\" (or, in version 2, a \"custom\" mesh)")]
    NoShape(String),
    #[error("the keyframes key the camera, so there is no top-level camera (remove one)")]
    CameraKeyedAndFixed,
    #[error("keyframe at frame {0} has no camera; an animated camera is keyed in every keyframe")]
    CameraNotKeyed(u32),
    #[error("keyframe at frame {frame}, camera: {why}")]
    BadKeyedCamera { frame: u32, why: &'static str },
    /// `what` names the colour: "light color", "sky zenith".
    #[error("{what} {value} has a negative part")]
    NegativeColor { what: &'static str, value: Vec3 },
    #[error("light intensity {0} must be a number >= 0")]
    BadIntensity(f32),
    #[error("camera eye and target are the same point")]
    CameraEyeIsTarget,
    #[error("camera fov_deg {0} is outside (1, 170)")]
    BadFov(f32),
    /// A mesh's parameter that does not set: not numbers, or against a
    /// rule of its shader.
    #[error("node `{node}`: {source}")]
    Param {
        node: String,
        source: ParamValueError,
    },
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// What the timeline refused (fps, for one).
    #[error(transparent)]
    Timeline(#[from] TimelineError),
    #[error("cannot save ({0})")]
    Save(io::Error),
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((line, column)) = self.position {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": {}", self.problem)
    }
}

impl FileError {
    pub(super) fn new(path: &Path, problem: Problem) -> Self {
        FileError {
            path: path.to_path_buf(),
            position: None,
            problem,
        }
    }

    pub(super) fn json(path: &Path, e: serde_json::Error) -> Self {
        let position = (e.line() > 0).then(|| (e.line(), e.column()));
        // serde_json appends " at line L column C"; we print the position ourselves.
        let text = e.to_string();
        let text = match text.rfind(" at line ") {
            Some(i) if position.is_some() => text[..i].to_string(),
            _ => text,
        };
        // serde_json's words for its depth limit name no limit; ours do.
        let problem = if text == "recursion limit exceeded" {
            Problem::TooDeep
        } else {
            Problem::Json(text)
        };
        FileError {
            path: path.to_path_buf(),
            position,
            problem,
        }
    }
}
