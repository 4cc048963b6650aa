//! Files in and out, each format a room of its own over the core
//! ([`crate::anim`]), which knows none of them:
//!
//! - [`keyframe`]: the keyframe file (`.json`), the document as it is;
//! - [`gltf`]: glTF 2.0 (`.gltf`, `.glb`) out and in;
//! - [`obj`]: Wavefront OBJ in;
//! - [`open`]: any of them by its name, as the window and the CLI open files.

pub mod gltf;
pub mod keyframe;
pub mod obj;
pub mod open;
