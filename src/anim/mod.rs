//! The animation core: scene tree, keyframes, interpolation, poses, inverse
//! kinematics, the document. Pure Rust: no Vulkan, no window, and no file
//! format: the formats ([`crate::formats`]) and the generators
//! ([`crate::generate`]) build on it.

pub mod channel;
pub mod clips;
pub mod curve;
pub mod document;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod ik;
pub mod mirror;
pub mod overrides;
pub mod pose;
pub mod retarget;
pub mod rotation;
pub mod scene;
pub mod stage_spec;
pub mod strips;
pub mod timeline;

pub use channel::{Channel, Property};
pub use clips::{Clip, ClipError, Clips, FIRST_CLIP};
pub use curve::{Interpolation, KeyShape, RotationCurve, Tangents};
pub use document::Document;
pub use overrides::Overrides;
pub use pose::Pose;
pub use scene::{EditNode, Mesh, Node, NodeId, Scene, SceneError, Source, Transform, TreeEdit};
pub use stage_spec::{CameraSpec, LightSpec, SkySpec};
pub use timeline::{Keyframe, Sample, Timeline, TimelineError};
