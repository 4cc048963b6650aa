//! Files in and out, each format a room of its own over the core
//! ([`crate::anim`]), which knows none of them:
//!
//! - [`keyframe`]: the keyframe file (`.json`), the document as it is;
//! - [`gltf`]: glTF 2.0 (`.gltf`, `.glb`) out and in;
//! - [`obj`]: Wavefront OBJ in;
//! - [`bvh`]: BVH motion capture in;
//! - [`open`]: any of them by its name, as the window and the CLI open files.

/// Files above this size are refused before reading, in every format: a
/// keyframe file for 10,000 nodes and 16 keyframes is about 32 MiB, one for
/// 1,000,000 nodes and 2 keyframes about 730 MiB (`inbetween generate`).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

pub mod bvh;
pub mod gltf;
pub mod keyframe;
pub mod obj;
pub mod open;
