//! inbetween: a keyframe animation player and editor with its own Vulkan renderer.
//!
//! Layers, in the direction data flows:
//! - [`anim`]: scene tree, keyframes, interpolation, poses, the file format
//!   (pure Rust, no Vulkan);
//! - [`material`]: the shapes and shaders a mesh can have, shared by both sides;
//! - [`view`]: the middle layer: stage, pose to draw list, picking;
//! - [`frame`]: the frame types it hands the renderer (no Vulkan in them);
//! - [`render`]: the Vulkan renderer (ash), headless and windowed;
//! - [`app`]: the editor and the window, over all of the above;
//! - [`sink`]: where rendered frames go (PNG frames, video, GIF).

pub mod anim;
pub mod app;
pub mod cli;
pub mod frame;
pub mod fsx;
pub mod geometry;
pub mod material;
pub mod render;
pub mod shader_source;
pub mod sink;
pub mod view;
