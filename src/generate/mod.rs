//! Scenes built by code rather than read from a file: big grids of jointed
//! arms for measuring scale ([`grid`]), and the skinned creature that waves
//! ([`character`]). Both build on the core ([`crate::anim`]).

pub mod character;
mod framing;
pub mod grid;

pub use character::{Detail, creature, crowd};
pub use grid::{Spec, grid, key_frames};
