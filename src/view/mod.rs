//! The middle layer: what a document looks like at a frame, between the core
//! ([`crate::anim`]) and the renderer ([`crate::render`]). Neither keyframes
//! nor Vulkan objects cross it: the core's pose comes in, frame types
//! ([`crate::common::frame`]) go out.
//!
//! - [`stage`]: camera, light, sky and bounds, derived from the document;
//! - [`framer`]: a pose and a stage to the frame's draw list;
//! - [`pick`]: which node a ray through the view hits, on the CPU.

pub mod framer;
pub mod pick;
pub mod stage;
