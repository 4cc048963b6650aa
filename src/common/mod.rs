//! What several layers share and none owns, so that it sits below them all:
//!
//! - [`geometry`] and [`material`]: what a mesh is (the built-in shapes'
//!   triangles, custom meshes with their skins and textures; the shape, the
//!   shader and its parameters). The core and the formats build them, the
//!   renderer uploads and draws them.
//! - [`frame`]: what one frame hands the renderer (draws, camera, light,
//!   sky), written by [`crate::view`], drawn by [`crate::render`]; no Vulkan.
//! - [`atomic_file`]: files written whole or not at all, and read whole
//!   within a size limit; for the formats, the sinks and the editor.
//! - [`shader_source`]: GLSL to SPIR-V with glslang, and the `@param` lines
//!   of a material shader; for `build.rs` (which includes the file) and for
//!   live shader editing.

pub mod atomic_file;
pub mod frame;
pub mod geometry;
pub mod material;
pub mod shader_source;
