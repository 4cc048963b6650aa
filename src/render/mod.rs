//! The Vulkan renderer, hand-written on ash with gpu-allocator. It draws a
//! flat list of [`Draw`]s with a camera, a light and a shader time into an
//! offscreen image or a swapchain image; it knows nothing of keyframes.

pub mod bindings;
pub mod context;
pub mod cull;
pub mod debug;
pub mod drawlist;
pub mod environment;
pub mod error;
pub mod guard;
pub mod headless;
pub mod inflight;
pub mod layout;
pub mod lod;
pub mod memory;
pub mod mesh;
pub mod noise;
pub mod offscreen;
pub mod output;
pub mod passes;
pub mod pipeline;
pub mod profile;
pub mod ranges;
pub mod renderer;
pub mod sampled;
pub mod shaders;
pub mod spirv;
pub mod swapchain;
pub mod targets;
pub mod texture;
pub mod volume_scale;
pub mod window;

pub use crate::common::frame::{Draw, FrameParams, Light, Mark, Settings, Shot, Sky};
pub use context::{Context, ContextOptions, WindowHandles};
pub use debug::Reports;
pub use error::{RenderError, Result};
pub use offscreen::{OFFSCREEN_FORMAT, Offscreen};
pub use output::Output;
pub use renderer::Renderer;
