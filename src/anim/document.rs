//! The document: what a keyframe file holds and what the editor changes
//! through undoable edits. Formats (`file.rs` for our JSON, later glTF) read
//! and write it; nothing here knows about files.

use serde::{Deserialize, Serialize};

use super::timeline::Timeline;

/// A camera set in the document; without one the scene's bounds are framed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a camera: { \"eye\": [x, y, z], \"target\": [x, y, z], \"fov_deg\": 40 }"
)]
pub struct CameraSpec {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    #[serde(default = "default_fov")]
    pub fov_deg: f32,
}

fn default_fov() -> f32 {
    40.0
}

/// A point light set in the document; without one it sits above, in front
/// of and to the right of the scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a light: { \"position\": [x, y, z] }"
)]
pub struct LightSpec {
    pub position: [f32; 3],
}

/// The hierarchy with its meshes, the keyframes, and the stage settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub timeline: Timeline,
    pub camera: Option<CameraSpec>,
    pub light: Option<LightSpec>,
}
