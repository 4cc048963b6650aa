//! The keyframe file: versioned, human-editable JSON.
//!
//! ```json
//! { "format": "inbetween-keyframes", "version": 1, "fps": 30,
//!   "nodes": [ { "name": "base", "mesh": { "shape": "cube" }, "children": [] } ],
//!   "keyframes": [ { "frame": 0, "nodes": { "base": { "rotation_deg": [0, 45, 0] } } } ] }
//! ```
//!
//! The hierarchy is declared once; every keyframe gives every node's transform
//! by name. Version 2 adds the scene's own meshes (see [`meshes`]);
//! a document without any is saved as version 1, byte for byte as before,
//! and version 1 files load unchanged. Loading checks everything the
//! [`Timeline`] assumes and reports the first problem with the file name (and
//! line and column where the JSON parser knows them). Saving writes a temporary file beside the target, syncs it and
//! renames it over the target, so a failed save never damages the old file.

use std::collections::HashSet;
use std::fmt;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use glam::Vec3;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::anim::curve::{KeyShape, RotationCurve, Tangents};
use crate::anim::document::{Clip, Clips, Document};
use crate::formats::MAX_FILE_BYTES;
use meshes::{MeshDataV2, MeshError, MeshFault};

pub(crate) mod meshes;
use crate::anim::scene::SceneError;
use crate::anim::scene::{Mesh, Scene, Transform};
use crate::anim::stage_spec::{CameraSpec, LightSpec, SkySpec};
use crate::anim::timeline::TimelineError;
use crate::anim::timeline::{DEFAULT_FPS, Timeline};
use crate::common::material::{Material, ParamValueError, Shader, ShaderRegistry, Shape, ShapeRef};

pub const FORMAT: &str = "inbetween-keyframes";
/// The newest version this build reads and writes; it reads every older one.
/// Version 6: a mesh may have morph targets (and a node's key their
/// weights) and a normal map with tangents; written only when a mesh has
/// one of them.
pub const VERSION: u64 = 6;
/// Version 5: a mesh may have texture coordinates and a base-colour
/// texture; written only when one does.
pub const VERSION_5: u64 = 5;
/// Version 4: a keyframe after frame 0 may hold some of the nodes (keys per
/// node); written only when one does.
pub const VERSION_4: u64 = 4;
/// The version with skins and clips, where every keyframe holds every node;
/// still written when every keyframe does.
pub const VERSION_3: u64 = 3;
/// The version with the scene's own meshes but no skins, still written when
/// no mesh has a skin.
pub const VERSION_2: u64 = 2;
/// The version without the scene's own meshes, still written when there are none.
pub const VERSION_1: u64 = 1;
/// Frames above this are refused (about 39 days at 30 fps).
pub const MAX_FRAME: u64 = 100_000_000;
/// How deep JSON arrays and objects may nest: serde_json's limit, which
/// keeps a hostile file from exhausting the stack. Nodes nest two levels per
/// generation (the node and its "children"), so a hierarchy can be about 60
/// generations deep; saving refuses anything deeper, so that every saved
/// file loads again.
pub const MAX_NESTING: usize = 127;
/// What the top of a keyframe file must be, for messages.
const WHAT_A_FILE_IS: &str = "a keyframe file: a JSON object { \"format\": \"inbetween-keyframes\", \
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
    /// A custom mesh that does not hold together; the text names the mesh.
    #[error("{0}")]
    Mesh(MeshError),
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
    fn new(path: &Path, problem: Problem) -> Self {
        FileError {
            path: path.to_path_buf(),
            position: None,
            problem,
        }
    }

    fn json(path: &Path, e: serde_json::Error) -> Self {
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

// ---- on-disk shapes -------------------------------------------------------

/// The top of the file, read first so that a file of another kind or
/// version is named as such before its fields are checked. Only an object
/// is one (serde's derive would also take an array).
struct Header {
    format: Option<Value>,
    version: Option<Value>,
}

impl<'de> Deserialize<'de> for Header {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Header;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(WHAT_A_FILE_IS)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Header, A::Error> {
                let mut header = Header {
                    format: None,
                    version: None,
                };
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "format" => header.format = Some(map.next_value()?),
                        "version" => header.version = Some(map.next_value()?),
                        _ => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                Ok(header)
            }
        }
        d.deserialize_map(V)
    }
}

/// A keyframe's frame: a whole number, also when written as 12.0. Negative
/// ones are read, to be refused by name; ones past i64 read as i64::MAX, to
/// be refused as too late.
fn frame_number<'de, D: Deserializer<'de>>(d: D) -> Result<i64, D::Error> {
    struct V;
    impl Visitor<'_> for V {
        type Value = i64;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a whole frame number")
        }
        fn visit_i64<E>(self, v: i64) -> Result<i64, E> {
            Ok(v)
        }
        fn visit_u64<E>(self, v: u64) -> Result<i64, E> {
            Ok(i64::try_from(v).unwrap_or(i64::MAX))
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<i64, E> {
            if v.fract() == 0.0 {
                Ok(v as i64) // saturating
            } else {
                Err(E::invalid_type(serde::de::Unexpected::Float(v), &self))
            }
        }
    }
    d.deserialize_i64(V)
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a keyframe file (a JSON object)")]
struct FileV1 {
    format: String,
    version: u64,
    #[serde(default = "default_fps")]
    fps: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<u64>,
    #[serde(default, skip_serializing_if = "is_uniform")]
    tangents: Tangents,
    #[serde(default, skip_serializing_if = "is_slerp")]
    rotation: RotationCurve,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    camera: Option<CameraSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    light: Option<LightSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sky: Option<SkySpec>,
    /// Version 2: the scene's own meshes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    meshes: Vec<MeshDataV2>,
    nodes: Vec<NodeV1>,
    keyframes: Vec<KeyframeV1>,
    /// Version 3: the name of the clip `keyframes` hold, when there are clips.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    clip: Option<String>,
    /// Version 3: every clip by name, in order; the one named by `clip` has
    /// no keyframes of its own (they are the top-level ones).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    clips: Vec<ClipV3>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a clip: { \"name\": ..., \"fps\": 30, \"length\": 60, \"keyframes\": [ ... ] }"
)]
struct ClipV3 {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fps: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<u64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    keyframes: Vec<KeyframeV1>,
}

fn default_fps() -> f32 {
    DEFAULT_FPS
}

fn is_uniform(t: &Tangents) -> bool {
    *t == Tangents::Uniform
}

fn is_slerp(r: &RotationCurve) -> bool {
    *r == RotationCurve::Slerp
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a node: { \"name\": ..., \"mesh\": { ... }, \"children\": [ ... ] }"
)]
struct NodeV1 {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mesh: Option<MeshV1>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    children: Vec<NodeV1>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a mesh: { \"shape\": ..., \"shader\": ..., \"params\": { ... } }"
)]
struct MeshV1 {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<Shape>,
    /// Version 2: one of the file's own `meshes`, by index, instead of a shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    custom: Option<u32>,
    #[serde(default = "default_shader")]
    shader: Shader,
    #[serde(default, skip_serializing_if = "Entries::is_empty")]
    params: Entries<Value>,
}

fn default_shader() -> Shader {
    Shader::Lambert
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a keyframe: { \"frame\": N, \"nodes\": { \"node name\": { ... }, ... } }"
)]
struct KeyframeV1 {
    /// Signed so that a negative frame gets its own message.
    #[serde(deserialize_with = "frame_number")]
    frame: i64,
    /// An animated camera: in every keyframe or in none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    camera: Option<CameraSpec>,
    nodes: Entries<TransformV1>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a transform: { \"translation\": [x, y, z], \"rotation_deg\": [x, y, z], \
                 \"scale\": [x, y, z] }"
)]
struct TransformV1 {
    #[serde(default, skip_serializing_if = "is_zero")]
    translation: [f32; 3],
    #[serde(default, skip_serializing_if = "is_zero")]
    rotation_deg: [f32; 3],
    #[serde(default = "ones", skip_serializing_if = "is_one")]
    scale: [f32; 3],
    /// Version 4: the key's tension, continuity and bias (cubic mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tcb: Option<[f32; 3]>,
    /// Version 4: the value holds until the next key.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    hold: bool,
    /// Version 6: the weights of the node's morph targets, one per target
    /// of its mesh (none: the mesh's own).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    weights: Vec<f32>,
}

fn ones() -> [f32; 3] {
    [1.0; 3]
}

fn is_zero(v: &[f32; 3]) -> bool {
    *v == [0.0; 3]
}

fn is_one(v: &[f32; 3]) -> bool {
    *v == [1.0; 3]
}

/// A JSON object read in file order, keeping duplicate keys so that they can
/// be reported instead of silently overwritten.
struct Entries<T>(Vec<(String, T)>);

impl<T> Default for Entries<T> {
    fn default() -> Self {
        Entries(Vec::new())
    }
}

impl<T> Entries<T> {
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Entries<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Entries<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, T>()? {
                    out.push((k, v));
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

impl<T: Serialize> Serialize for Entries<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

// ---- loading --------------------------------------------------------------

/// Loads a keyframe file, its materials checked against the built-in
/// parameter tables.
pub fn load(path: &Path) -> Result<Document, FileError> {
    load_in(path, ShaderRegistry::builtin())
}

/// Loads a keyframe file, its materials checked against `tables`.
pub fn load_in(path: &Path, tables: &ShaderRegistry) -> Result<Document, FileError> {
    let bytes = crate::common::atomic_file::read_limited(path, MAX_FILE_BYTES)
        .map_err(|e| FileError::new(path, Problem::Read(e)))?
        .map_err(|size| FileError::new(path, Problem::TooLarge(size)))?;
    let text = String::from_utf8(bytes).map_err(|_| FileError::new(path, Problem::NotUtf8))?;
    parse_in(&text, path, tables)
}

/// The demo embedded in the binary (assets/robot-arm.json): what inbetween
/// plays when no file is given, and what tests and benchmarks start from.
pub const DEMO: &str = include_str!("../../../assets/robot-arm.json");
/// How errors and titles name the embedded demo.
pub const DEMO_NAME: &str = "<embedded demo: assets/robot-arm.json>";

impl Document {
    /// The embedded demo, parsed.
    pub fn demo() -> Document {
        parse(DEMO, Path::new(DEMO_NAME)).expect("the embedded demo is a valid keyframe file")
    }
}

/// Parses keyframe-file text; `origin` names it in errors. A UTF-8 byte
/// order mark at the start (some Windows editors write one) is skipped.
/// Materials are checked against the built-in parameter tables.
pub fn parse(text: &str, origin: &Path) -> Result<Document, FileError> {
    parse_in(text, origin, ShaderRegistry::builtin())
}

/// [`parse`], materials checked against `tables`.
pub fn parse_in(text: &str, origin: &Path, tables: &ShaderRegistry) -> Result<Document, FileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(FileError::new(origin, Problem::Empty));
    }
    let header: Header = serde_json::from_str(text).map_err(|e| FileError::json(origin, e))?;
    let fail = |problem| Err(FileError::new(origin, problem));
    match header.format {
        Some(Value::String(f)) if f == FORMAT => {}
        Some(other) => return fail(Problem::WrongFormat(other.to_string())),
        None => return fail(Problem::NoFormat),
    }
    match header.version {
        Some(Value::Number(n)) if matches!(n.as_u64(), Some(VERSION_1..=VERSION)) => {}
        Some(v) => return fail(Problem::UnsupportedVersion(v.to_string())),
        None => return fail(Problem::NoVersion),
    }
    let file: FileV1 = serde_json::from_str(text).map_err(|e| FileError::json(origin, e))?;
    build(file, tables).map_err(|problem| FileError::new(origin, problem))
}

fn vec3(v: [f32; 3], what: impl Fn() -> String) -> Result<Vec3, Problem> {
    let v = Vec3::from(v);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Problem::NotFinite {
            what: what(),
            value: v,
        })
    }
}

fn build(mut file: FileV1, tables: &ShaderRegistry) -> Result<Document, Problem> {
    if file.nodes.is_empty() {
        return Err(Problem::NoNodes);
    }
    if file.version == VERSION_1 && !file.meshes.is_empty() {
        return Err(Problem::MeshesNeedVersion2);
    }
    if file.version < VERSION_3 && file.meshes.iter().any(MeshDataV2::has_skin) {
        return Err(Problem::SkinsNeedVersion3(file.version));
    }
    if file.version < VERSION_5 && file.meshes.iter().any(MeshDataV2::has_texture) {
        return Err(Problem::TexturesNeedVersion5(file.version));
    }
    if file.version < VERSION && file.meshes.iter().any(MeshDataV2::needs_version_6) {
        return Err(Problem::MorphsNeedVersion6(file.version));
    }
    let mut scene = Scene::new();
    let mut joints: Vec<(String, String)> = Vec::new();
    for (i, m) in file.meshes.into_iter().enumerate() {
        let at = format!("mesh {i} `{}`", m.name());
        joints.extend(m.joints().iter().map(|j| (at.clone(), j.clone())));
        scene.add_mesh(m.build(&at).map_err(Problem::Mesh)?);
    }
    fn add(
        scene: &mut Scene,
        node: NodeV1,
        parent: Option<usize>,
        tables: &ShaderRegistry,
    ) -> Result<(), Problem> {
        let mesh = node.mesh.map(|m| mesh(&node.name, m, tables)).transpose()?;
        let index = scene.add(&node.name, parent, mesh)?;
        for child in node.children {
            add(scene, child, Some(index), tables)?;
        }
        Ok(())
    }
    for node in file.nodes {
        add(&mut scene, node, None, tables)?;
    }
    if let Some((at, joint)) = joints
        .into_iter()
        .find(|(_, j)| scene.index_of(j).is_none())
    {
        return Err(Problem::Mesh(MeshError {
            mesh: at,
            fault: MeshFault::JointNotANode(joint),
        }));
    }
    if file.version < VERSION_3 && (!file.clips.is_empty() || file.clip.is_some()) {
        return Err(Problem::ClipsNeedVersion3(file.version));
    }
    let clips = clips_of(
        &scene,
        std::mem::take(&mut file.clips),
        file.clip.as_deref(),
        (file.fps, file.tangents, file.rotation),
        file.version >= VERSION_4,
    )?;
    let partial = file.version >= VERSION_4;
    let (mut timeline, mut cameras) = timeline_of(
        scene,
        partial,
        file.keyframes,
        file.fps,
        file.length,
        file.tangents,
        file.rotation,
    )?;
    if cameras.iter().any(|(_, c)| c.is_some()) {
        if file.camera.is_some() {
            return Err(Problem::CameraKeyedAndFixed);
        }
        cameras.sort_by_key(|(f, _)| *f);
        let first = cameras[0].1;
        for (frame, camera) in &cameras {
            let camera = camera.ok_or(Problem::CameraNotKeyed(*frame))?;
            camera
                .check()
                .map_err(|why| Problem::BadKeyedCamera { frame: *frame, why })?;
            timeline.key_camera(*frame, camera, first.expect("checked above"))?;
        }
    }
    if let Some(c) = &file.camera {
        let eye = vec3(c.eye, || "camera eye".into())?;
        let target = vec3(c.target, || "camera target".into())?;
        if eye == target {
            return Err(Problem::CameraEyeIsTarget);
        }
        if !(c.fov_deg > 1.0 && c.fov_deg < 170.0) {
            return Err(Problem::BadFov(c.fov_deg));
        }
    }
    if let Some(l) = &file.light {
        vec3(l.position, || "light position".into())?;
        let c = vec3(l.color, || "light color".into())?;
        if c.min_element() < 0.0 {
            return Err(Problem::NegativeColor {
                what: "light color",
                value: c,
            });
        }
        if !(l.intensity.is_finite() && l.intensity >= 0.0) {
            return Err(Problem::BadIntensity(l.intensity));
        }
    }
    if let Some(s) = &file.sky {
        for (what, c) in [
            ("sky zenith", s.zenith),
            ("sky horizon", s.horizon),
            ("sky ground", s.ground),
        ] {
            let c = vec3(c, || what.into())?;
            if c.min_element() < 0.0 {
                return Err(Problem::NegativeColor { what, value: c });
            }
        }
    }
    Ok(Document {
        timeline,
        camera: file.camera,
        light: file.light,
        sky: file.sky,
        clips,
    })
}

/// Each keyframe's camera, if it keys one.
type KeyedCameras = Vec<(u32, Option<CameraSpec>)>;

/// Keyframes on `scene`, checked, as a timeline; and each keyframe's camera
/// (keyed into the timeline by the caller, who knows the still camera).
/// `partial`: a keyframe after frame 0 may hold some of the nodes.
fn timeline_of(
    scene: Scene,
    partial: bool,
    keyframes: Vec<KeyframeV1>,
    fps: f32,
    length: Option<u64>,
    tangents: Tangents,
    rotation: RotationCurve,
) -> Result<(Timeline, KeyedCameras), Problem> {
    let mut keys: Vec<(u32, Vec<Option<Transform>>)> = Vec::with_capacity(keyframes.len());
    let mut shapes: Vec<(u32, usize, KeyShape)> = Vec::new();
    let mut weights: Vec<(u32, usize, Vec<f32>)> = Vec::new();
    let mut seen = HashSet::with_capacity(keyframes.len());
    let mut cameras: Vec<(u32, Option<CameraSpec>)> = Vec::with_capacity(keyframes.len());
    for key in keyframes {
        if key.frame < 0 {
            return Err(Problem::NegativeFrame(key.frame));
        }
        if key.frame as u64 > MAX_FRAME {
            return Err(Problem::FrameTooLate(key.frame));
        }
        let frame = key.frame as u32;
        if !seen.insert(frame) {
            return Err(Problem::TwoKeyframes(frame));
        }
        let mut slots: Vec<Option<Transform>> = vec![None; scene.len()];
        for (name, t) in key.nodes.0 {
            let Some(i) = scene.index_of(&name) else {
                return Err(Problem::UnknownNode { frame, node: name });
            };
            if slots[i].is_some() {
                return Err(Problem::NodeTwice { frame, node: name });
            }
            let at = |field: &str| format!("keyframe at frame {frame}, node `{name}`, {field}");
            if t.tcb.is_some() || t.hold {
                if !partial {
                    return Err(Problem::ShapeNeedsVersion4 { frame, node: name });
                }
                let [tension, continuity, bias] = t.tcb.unwrap_or_default();
                let shape = KeyShape {
                    tension,
                    continuity,
                    bias,
                    hold: t.hold,
                };
                if !shape.is_valid() {
                    let value = [tension, continuity, bias];
                    return Err(Problem::BadShape {
                        frame,
                        node: name,
                        value,
                    });
                }
                shapes.push((frame, i, shape));
            }
            if !t.weights.is_empty() {
                weights.push((frame, i, t.weights));
            }
            slots[i] = Some(Transform {
                translation: vec3(t.translation, || at("translation"))?,
                rotation_deg: vec3(t.rotation_deg, || at("rotation_deg"))?,
                scale: vec3(t.scale, || at("scale"))?,
            });
        }
        let missing = |i: usize| Problem::MissingNode {
            frame,
            node: scene.nodes()[i].name.clone(),
        };
        if frame == 0 || !partial {
            if let Some(i) = slots.iter().position(Option::is_none) {
                return Err(missing(i));
            }
        } else if slots.iter().all(Option::is_none) {
            return Err(Problem::EmptyKeyframe(frame));
        }
        keys.push((frame, slots));
        cameras.push((frame, key.camera));
    }
    // In frame order, each keyframe goes at the end of the timeline's list:
    // loading stays linear in the number of keyframes too.
    keys.sort_unstable_by_key(|(f, _)| *f);
    let mut keys = keys.into_iter();
    let first = match keys.next() {
        Some((0, first)) => first
            .into_iter()
            .map(|t| t.expect("frame 0 is full"))
            .collect(),
        _ => return Err(Problem::NoFrameZero),
    };
    let mut timeline = Timeline::new(scene, first)?;
    timeline.set_fps(fps)?;
    timeline.set_tangents(tangents);
    timeline.set_rotation_curve(rotation);
    for (frame, slots) in keys {
        if slots.iter().all(Option::is_some) {
            timeline.set_keyframe(frame, slots.into_iter().flatten().collect())?;
        } else {
            let held: Vec<(usize, Transform)> = slots
                .into_iter()
                .enumerate()
                .filter_map(|(i, t)| Some((i, t?)))
                .collect();
            timeline.key_nodes(frame, &held)?;
        }
    }
    for (frame, node, shape) in shapes {
        timeline.set_key_shape(frame, node, shape)?;
    }
    for (frame, node, w) in weights {
        timeline
            .key_weights(frame, node, &w)
            .map_err(|e| Problem::BadWeights {
                frame,
                node: timeline.scene().nodes()[node].name.clone(),
                why: match e {
                    TimelineError::WrongWeightCount { got, want: 0, .. } => {
                        format!("{got} given, but the node's mesh has no morph targets")
                    }
                    TimelineError::WrongWeightCount { got, want, .. } => {
                        format!("{got} given, one per morph target of the node's mesh: {want}")
                    }
                    TimelineError::WeightNotFinite { .. } => "must be finite numbers".into(),
                    e => e.to_string(),
                },
            })?;
    }
    if let Some(length) = length {
        if length < timeline.min_length() as u64 {
            return Err(Problem::LengthTooShort {
                length,
                last: timeline.last_frame(),
            });
        }
        timeline.set_length(length.min(MAX_FRAME + 1) as u32);
    }
    Ok((timeline, cameras))
}

/// The file's clips, checked: unique names, the top-level keyframes' clip
/// among them without keyframes of its own, every other one with its own
/// (each checked as the top-level ones are) and no camera.
fn clips_of(
    scene: &Scene,
    clips: Vec<ClipV3>,
    active: Option<&str>,
    (fps, tangents, rotation): (f32, Tangents, RotationCurve),
    partial: bool,
) -> Result<Clips, Problem> {
    if clips.is_empty() {
        return match active {
            Some(name) => Err(Problem::Clip {
                clip: name.to_string(),
                why: "is named by \"clip\" but \"clips\" does not list it".into(),
            }),
            None => Ok(Clips::default()),
        };
    }
    let Some(active) = active else {
        return Err(Problem::Clip {
            clip: clips[0].name.clone(),
            why: "\"clips\" needs \"clip\": the name of the clip the top-level keyframes hold"
                .into(),
        });
    };
    let mut out = Clips::default();
    for (i, c) in clips.into_iter().enumerate() {
        let fail = |why: String| Problem::Clip {
            clip: c.name.clone(),
            why,
        };
        if c.name.is_empty() || out.all.iter().any(|o| o.name == c.name) {
            return Err(fail("a clip's name must be new and not empty".into()));
        }
        if c.name == active {
            if !c.keyframes.is_empty() || c.fps.is_some() || c.length.is_some() {
                return Err(fail(
                    "is the clip the top-level keyframes hold: it has no keyframes, fps or length of its own"
                        .into(),
                ));
            }
            out.active = i;
            out.all.push(Clip {
                name: c.name,
                fps,
                length: 0,
                keys: Vec::new(),
                shapes: Vec::new(),
                weights: Vec::new(),
            });
            continue;
        }
        let (tl, cameras) = timeline_of(
            scene.clone(),
            partial,
            c.keyframes,
            c.fps.unwrap_or(fps),
            c.length,
            tangents,
            rotation,
        )
        .map_err(|p| fail(p.to_string()))?;
        if cameras.iter().any(|(_, cam)| cam.is_some()) {
            return Err(fail("keys a camera; clips key nodes only".into()));
        }
        out.all.push(Clip::of(&c.name, &tl));
    }
    if !out.all.iter().any(|c| c.name == active) {
        return Err(Problem::Clip {
            clip: active.to_string(),
            why: "is named by \"clip\" but \"clips\" does not list it".into(),
        });
    }
    Ok(out)
}

fn mesh(node: &str, m: MeshV1, tables: &ShaderRegistry) -> Result<Mesh, Problem> {
    let mut material = Material::new_in(tables, m.shader);
    material
        .set_params_json_in(tables, m.params.0.iter().map(|(k, v)| (k.as_str(), v)))
        .map_err(|source| Problem::Param {
            node: node.to_string(),
            source,
        })?;
    let shape = match (m.shape, m.custom) {
        (Some(s), None) => s.into(),
        (None, Some(c)) => ShapeRef::Custom(c),
        (Some(_), Some(_)) => return Err(Problem::ShapeAndCustom(node.to_string())),
        (None, None) => return Err(Problem::NoShape(node.to_string())),
    };
    Ok(Mesh { shape, material })
}

// ---- saving ---------------------------------------------------------------

fn to_file(doc: &Document, tables: &ShaderRegistry) -> FileV1 {
    let tl = &doc.timeline;
    let scene = tl.scene();
    fn node(scene: &Scene, i: usize, tables: &ShaderRegistry) -> NodeV1 {
        let n = &scene.nodes()[i];
        NodeV1 {
            name: n.name.clone(),
            mesh: n.mesh.map(|m| MeshV1 {
                shape: m.shape.builtin(),
                custom: match m.shape {
                    ShapeRef::Custom(c) => Some(c),
                    ShapeRef::Builtin(_) => None,
                },
                shader: m.material.shader,
                params: Entries(m.material.params_json_in(tables).into_iter().collect()),
            }),
            children: scene
                .children(Some(i))
                .map(|c| node(scene, c, tables))
                .collect(),
        }
    }
    FileV1 {
        format: FORMAT.into(),
        version: if scene
            .meshes()
            .iter()
            .any(|m| m.morph.is_some() || m.normal_map.is_some())
        {
            VERSION
        } else if scene
            .meshes()
            .iter()
            .any(|m| !m.uvs.is_empty() || m.texture.is_some())
        {
            VERSION_5
        } else if partial_keys(doc) {
            VERSION_4
        } else if !doc.clips.all.is_empty() || scene.meshes().iter().any(|m| m.skin.is_some()) {
            VERSION_3
        } else if !scene.meshes().is_empty() {
            VERSION_2
        } else {
            VERSION_1
        },
        fps: tl.fps(),
        length: Some(tl.length() as u64),
        tangents: tl.tangents(),
        rotation: tl.rotation_curve(),
        camera: doc.camera,
        light: doc.light,
        sky: doc.sky,
        meshes: scene.meshes().iter().map(|m| MeshDataV2::of(m)).collect(),
        nodes: scene
            .children(None)
            .map(|r| node(scene, r, tables))
            .collect(),
        keyframes: tl
            .frames()
            .iter()
            .map(|&frame| {
                let key = tl.keyframe(frame).expect("listed frame");
                KeyframeV1 {
                    frame: frame as i64,
                    camera: key.camera().copied(),
                    nodes: Entries(
                        scene
                            .nodes()
                            .iter()
                            .enumerate()
                            .filter_map(|(i, n)| {
                                let mut t = transform_v1(key.transform(i)?);
                                shape_v1(&mut t, key.shape(i));
                                t.weights = key.weights(i).to_vec();
                                Some((n.name.clone(), t))
                            })
                            .collect(),
                    ),
                }
            })
            .collect(),
        clip: doc.active_clip().map(str::to_string),
        clips: clips_to_file(doc),
    }
}

fn transform_v1(t: &Transform) -> TransformV1 {
    TransformV1 {
        translation: t.translation.into(),
        rotation_deg: t.rotation_deg.into(),
        scale: t.scale.into(),
        tcb: None,
        hold: false,
        weights: Vec::new(),
    }
}

/// A key's shape in the file: only where it is not the default.
fn shape_v1(t: &mut TransformV1, shape: KeyShape) {
    if !shape.is_smooth() {
        t.tcb = Some([shape.tension, shape.continuity, shape.bias]);
    }
    t.hold = shape.hold;
}

/// Whether some keyframe, of the timeline or of a clip, holds only some of
/// the scene's nodes: the file needs version 4.
fn partial_keys(doc: &Document) -> bool {
    let scene = doc.timeline.scene();
    doc.timeline.has_partial_keys()
        || doc.timeline.has_key_shapes()
        || doc.clips.all.iter().any(|c| !c.shapes.is_empty())
        || doc.clips.all.iter().any(|c| {
            c.keys.iter().skip(1).any(|(_, named)| {
                let present = named.iter().filter(|(m, _)| scene.index_of(m).is_some());
                present.count() < scene.len()
            })
        })
}

/// The document's clips for the file. Frame 0 of a clip holds every node of
/// the scene (a node added since the clip was played keeps the timeline's
/// frame-0 transform; one deleted is left out); a later keyframe holds the
/// nodes the clip keys there, which is every node below version 4.
fn clips_to_file(doc: &Document) -> Vec<ClipV3> {
    let tl = &doc.timeline;
    let scene = tl.scene();
    let rest = tl.rest();
    let partial = partial_keys(doc);
    doc.clips
        .all
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if i == doc.clips.active {
                return ClipV3 {
                    name: c.name.clone(),
                    fps: None,
                    length: None,
                    keyframes: Vec::new(),
                };
            }
            ClipV3 {
                name: c.name.clone(),
                fps: Some(c.fps),
                length: Some(c.length as u64),
                keyframes: c
                    .keys
                    .iter()
                    .map(|(frame, named)| {
                        let mut t: Vec<Option<Transform>> = if *frame == 0 || !partial {
                            rest.iter().copied().map(Some).collect()
                        } else {
                            vec![None; rest.len()]
                        };
                        for (n, tr) in named {
                            if let Some(k) = scene.index_of(n) {
                                t[k] = Some(*tr);
                            }
                        }
                        let shape = |n: &str| {
                            c.shapes
                                .iter()
                                .find(|(f, m, _)| f == frame && m == n)
                                .map_or(KeyShape::DEFAULT, |s| s.2)
                        };
                        KeyframeV1 {
                            frame: *frame as i64,
                            camera: None,
                            nodes: Entries(
                                scene
                                    .nodes()
                                    .iter()
                                    .zip(&t)
                                    .filter_map(|(n, t)| {
                                        let mut v = transform_v1(t.as_ref()?);
                                        shape_v1(&mut v, shape(&n.name));
                                        v.weights = c
                                            .weights
                                            .iter()
                                            .find(|(f, m, _)| f == frame && *m == n.name)
                                            .map_or_else(Vec::new, |w| w.2.clone());
                                        Some((n.name.clone(), v))
                                    })
                                    .collect(),
                            ),
                        }
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The file's text: JSON indented by two spaces, with arrays of numbers and
/// short objects kept on one line so that keyframes stay readable.
/// Materials are written with the built-in parameter tables.
pub fn to_text(doc: &Document) -> String {
    to_text_in(doc, ShaderRegistry::builtin())
}

/// [`to_text`], materials written with the parameters of `tables`.
pub fn to_text_in(doc: &Document, tables: &ShaderRegistry) -> String {
    layout(&to_value(doc, tables))
}

fn to_value(doc: &Document, tables: &ShaderRegistry) -> Value {
    let mut value = serde_json::to_value(to_file(doc, tables)).expect("keyframe file serialises");
    tidy_numbers(&mut value);
    value
}

fn layout(value: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, value, 0, 0);
    out.push('\n');
    out
}

/// Levels of arrays and objects, as serde_json counts them for its limit.
fn nesting(value: &Value) -> usize {
    match value {
        Value::Array(items) => 1 + items.iter().map(nesting).max().unwrap_or(0),
        Value::Object(map) => 1 + map.values().map(nesting).max().unwrap_or(0),
        _ => 0,
    }
}

/// Every float in the file comes from an f32; give it the f32's shortest
/// decimal form, so that 0.1 is saved as 0.1 and not 0.10000000149011612.
/// Parsing it back gives the same f32.
fn tidy_numbers(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or_default() as f32;
            if let Some(tidy) = x
                .to_string()
                .parse::<f64>()
                .ok()
                .and_then(serde_json::Number::from_f64)
            {
                *n = tidy;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(tidy_numbers),
        Value::Object(map) => map.values_mut().for_each(tidy_numbers),
        _ => {}
    }
}

fn inline(value: &Value) -> String {
    match value {
        Value::Array(items) => {
            let parts: Vec<_> = items.iter().map(inline).collect();
            format!("[{}]", parts.join(", "))
        }
        Value::Object(map) if map.is_empty() => "{}".to_string(),
        Value::Object(map) => {
            let parts: Vec<_> = map
                .iter()
                .map(|(k, v)| format!("{}: {}", Value::String(k.clone()), inline(v)))
                .collect();
            format!("{{ {} }}", parts.join(", "))
        }
        scalar => scalar.to_string(),
    }
}

/// Lines are kept within this many bytes where they can be.
const WIDTH: usize = 120;

/// Writes `value` starting at byte `column` of a line whose items are
/// indented `indent` levels.
fn write_value(out: &mut String, value: &Value, indent: usize, column: usize) {
    // Inline what fits on the line and holds no object: transforms, colours,
    // parameter lists. Lists of nodes and keyframes are always expanded.
    let holds_object = match value {
        Value::Array(items) => items.iter().any(Value::is_object),
        Value::Object(map) => map
            .values()
            .any(|v| v.is_object() || v.as_array().is_some_and(|a| a.iter().any(Value::is_object))),
        _ => false,
    };
    if !holds_object {
        let flat = inline(value);
        if column + flat.len() <= WIDTH || !(value.is_array() || value.is_object()) {
            out.push_str(&flat);
            return;
        }
    }
    let pad = "  ".repeat(indent + 1);
    match value {
        Value::Array(items) => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad);
                write_value(out, item, indent + 1, pad.len());
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(indent));
            out.push(']');
        }
        Value::Object(map) => {
            out.push_str("{\n");
            for (i, (k, v)) in map.iter().enumerate() {
                let key = Value::String(k.clone()).to_string();
                out.push_str(&pad);
                out.push_str(&key);
                out.push_str(": ");
                write_value(out, v, indent + 1, pad.len() + key.len() + 2);
                out.push_str(if i + 1 < map.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(indent));
            out.push('}');
        }
        _ => unreachable!("scalars are written inline above"),
    }
}

/// Saves atomically: nothing at `path` changes unless the whole file was written.
/// A hierarchy too deep to load again is refused (see [`MAX_NESTING`]).
/// Materials are written with the built-in parameter tables.
pub fn save(doc: &Document, path: &Path) -> Result<(), FileError> {
    save_in(doc, path, ShaderRegistry::builtin())
}

/// [`save`], materials written with the parameters of `tables`.
pub fn save_in(doc: &Document, path: &Path, tables: &ShaderRegistry) -> Result<(), FileError> {
    let value = to_value(doc, tables);
    let depth = nesting(&value);
    if depth > MAX_NESTING {
        return Err(FileError::new(path, Problem::TooDeepToSave(depth)));
    }
    let text = layout(&value);
    atomic_write(path, |w| w.write_all(text.as_bytes()))
}

/// [`crate::common::atomic_file::write_atomically`], with the error naming the file.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> Result<(), FileError> {
    crate::common::atomic_file::write_atomically(path, write)
        .map_err(|e| FileError::new(path, Problem::Save(e)))
}
