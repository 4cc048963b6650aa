//! inbetween: a keyframe animation player and editor with its own Vulkan renderer.
//!
//! Layers, in the direction data flows:
//! - [`anim`]: scene tree, keyframes, interpolation, poses, the file format
//!   (pure Rust, no Vulkan);
//! - [`material`]: the shapes and shaders a mesh can have, shared by both sides;
//! - [`sink`]: where rendered frames go (PNG frames, video, GIF).

pub mod anim;
pub mod app;
pub mod cli;
pub mod frame;
pub mod framer;
pub mod fsx;
pub mod geometry;
pub mod material;
pub mod pick;
pub mod render;
pub mod shader_source;
pub mod sink;
pub mod stage;
