//! inbetween: a keyframe animation player and editor with its own Vulkan renderer.
//!
//! The layers, top to bottom; each imports only from the layers below it
//! (docs/architecture.md draws them and says where new work goes):
//! - [`cli`]: the command line (the one place for `anyhow`);
//! - [`app`]: the window and the editor: the editor's state and commands,
//!   the egui panel, the winit loop;
//! - [`view`]: the middle layer: a document at a frame as a stage and a draw
//!   list, and picking;
//! - [`render`]: the Vulkan renderer (ash), headless and windowed; it never
//!   sees keyframes;
//! - [`sink`]: where rendered frames go (PNG frames, video, GIF);
//! - [`formats`]: files in and out: the keyframe file, glTF, OBJ;
//! - [`generate`]: scenes built by code: the grid of arms, the creature;
//! - [`anim`]: the animation core: scene, keyframes, interpolation, poses,
//!   IK (pure Rust: no Vulkan, no window, no file format);
//! - [`common`]: what several layers share and none owns: a mesh's geometry
//!   and material, the frame handed to the renderer, atomic files, GLSL
//!   compilation.

pub mod anim;
pub mod app;
pub mod cli;
pub mod common;
pub mod formats;
pub mod generate;
pub mod render;
pub mod sink;
pub mod view;
