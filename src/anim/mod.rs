//! The animation core: scene tree, keyframes, interpolation, poses and the
//! keyframe file format. Pure Rust: no Vulkan, no window.

pub mod curve;
pub mod file;
pub mod pose;
pub mod rotation;
pub mod scene;
pub mod timeline;

pub use curve::{Interpolation, Tangents};
pub use pose::Pose;
pub use scene::{Mesh, Node, Scene, Transform};
pub use timeline::{Keyframe, Sample, Timeline, TimelineError};
