//! The keyframe file: versioned, human-editable JSON.
//!
//! ```json
//! { "format": "inbetween-keyframes", "version": 1, "fps": 30,
//!   "nodes": [ { "name": "base", "mesh": { "shape": "cube" }, "children": [] } ],
//!   "keyframes": [ { "frame": 0, "nodes": { "base": { "rotation_deg": [0, 45, 0] } } } ] }
//! ```
//!
//! The hierarchy is declared once; every keyframe gives every node's transform
//! by name. Version 2 adds the scene's own meshes (see [`meshes`]);
//! a document without any is saved as version 1, byte for byte as before,
//! and version 1 files load unchanged. Loading checks everything the
//! [`Timeline`](crate::anim::timeline::Timeline) assumes and reports the first problem with the file name (and
//! line and column where the JSON parser knows them). Saving writes a temporary file beside the target, syncs it and
//! renames it over the target, so a failed save never damages the old file.
//!
//! The rooms, from the bottom up: `version` (the format's name, versions
//! and limits), `error` ([`FileError`], [`Problem`]), [`meshes`] (the
//! file's own meshes), `schema` (the file as serde reads and writes it),
//! `checks` and `keys` (the keyframes and clips read into a timeline),
//! `read` (loading and parsing), `layout` (the JSON printer), `write` (the
//! document as the file) and `save` (the atomic save).

mod checks;
mod error;
mod keys;
mod layout;
pub(crate) mod meshes;
mod read;
mod save;
mod schema;
mod version;
mod write;

use std::path::Path;

use crate::anim::document::Document;

pub use error::{FileError, Problem};
pub use meshes::{MeshError, MeshFault};
pub use read::{load, load_in, parse, parse_in};
pub use save::{atomic_write, save, save_in};
pub use version::{
    FORMAT, MAX_FRAME, MAX_NESTING, VERSION, VERSION_1, VERSION_2, VERSION_3, VERSION_4, VERSION_5,
    VERSION_6, VERSION_7,
};
pub use write::{to_text, to_text_in};

/// The demo embedded in the binary (assets/robot-arm.json): what inbetween
/// plays when no file is given, and what tests and benchmarks start from.
pub const DEMO: &str = include_str!("../../../assets/robot-arm.json");
/// How errors and titles name the embedded demo.
pub const DEMO_NAME: &str = "<embedded demo: assets/robot-arm.json>";

impl Document {
    /// The embedded demo, parsed.
    pub fn demo() -> Document {
        parse(DEMO, Path::new(DEMO_NAME)).expect("the embedded demo is a valid keyframe file")
    }
}
