//! glTF 2.0: the document out to `.gltf`/`.glb` ([`export`]) and glTF (or
//! OBJ, see [`super::obj`]) files in ([`import`]), with the animation
//! reproduced to within 1e-4 both ways. See docs/gltf.md.
//!
//! What glTF cannot hold of ours travels in `extras.inbetween` objects: the
//! shader and its parameters on each material, the built-in shape on each
//! mesh, fps, length, camera and light on the scene, the interpolation and
//! tangents on the animation. Other tools keep or drop them; we read them
//! back, so a round trip keeps everything.

mod accessor;
pub(crate) mod curve;
pub mod export;
pub(crate) mod fit;
pub mod import;

use std::path::{Path, PathBuf};

use crate::formats::MAX_FILE_BYTES;

pub use export::{Curves, Format, export, export_with, save, save_with};
pub use import::{Imported, Options, import, import_bytes};

/// The key under `extras` where our own data lives.
pub(crate) const EXTRAS_KEY: &str = "inbetween";

/// A glTF (or OBJ) file that could not be read or written: which file, and why.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: file is {bytes} bytes; the limit is {} MiB", path.display(), MAX_FILE_BYTES >> 20)]
    TooLarge { path: PathBuf, bytes: u64 },
    /// Not JSON, not GLB, or JSON that does not fit the glTF schema.
    #[error("{}: not a readable glTF file: {detail}", path.display())]
    Parse { path: PathBuf, detail: String },
    /// Valid JSON that breaks a rule of glTF: `at` names the element
    /// (`accessors[3]`, `nodes[0] "arm"`).
    #[error("{}: {at}: {detail}", path.display())]
    Invalid {
        path: PathBuf,
        at: String,
        detail: String,
    },
    #[error("{}: node `{node}`: its matrix {why}, so it has no translation, rotation and scale", path.display())]
    Matrix {
        path: PathBuf,
        node: String,
        why: &'static str,
    },
    #[error("{}: no animation `{wanted}`; the file has {}", path.display(), list_or_none(available))]
    NoAnimation {
        path: PathBuf,
        wanted: String,
        available: Vec<String>,
    },
    #[error("{}: {detail}", path.display())]
    Unsupported { path: PathBuf, detail: String },
}

fn list_or_none(items: &[String]) -> String {
    if items.is_empty() {
        "no animations".into()
    } else {
        items.join(", ")
    }
}

impl GltfError {
    pub(crate) fn invalid(path: &Path, at: impl Into<String>, detail: impl Into<String>) -> Self {
        GltfError::Invalid {
            path: path.to_path_buf(),
            at: at.into(),
            detail: detail.into(),
        }
    }
}
