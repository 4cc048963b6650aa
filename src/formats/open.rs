//! Opening any file a user has: a keyframe file, or a glTF (`.gltf`,
//! `.glb`), OBJ or BVH (motion capture) file imported on the fly. Every command that takes a FILE
//! and the window's File > Open go through [`open`], so they accept the
//! same files and say the same things about them.

use std::path::{Path, PathBuf};

use super::bvh;
use super::gltf::{self, GltfError, Imported, Options};
use super::keyframe::{self, FileError};
use super::obj;
use crate::anim::document::Document;
use crate::common::material::ShaderRegistry;

/// What a file turned out to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// An inbetween keyframe file.
    Keyframes,
    /// A glTF, OBJ or BVH file, imported.
    Imported,
}

/// An opened document, what it came from, and what the import had to say.
#[derive(Debug)]
pub struct Opened {
    pub document: Document,
    pub kind: Kind,
    /// One line each for what an import skipped or changed (none for a
    /// keyframe file).
    pub warnings: Vec<String>,
    /// The name of the one animation an imported document plays when it
    /// has no clips (see [`Imported::playing`]).
    pub playing: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Keyframes(#[from] FileError),
    #[error(transparent)]
    Import(#[from] GltfError),
}

/// The extensions of the files imported rather than loaded.
pub const IMPORTED_EXTENSIONS: [&str; 4] = ["gltf", "glb", "obj", "bvh"];

/// Whether `path`'s extension is `ext`, in any case.
fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Whether `path` names a file to import (by its extension: `.gltf`,
/// `.glb`, `.obj`, `.bvh`, any case) rather than a keyframe file.
pub fn is_importable(path: &Path) -> bool {
    IMPORTED_EXTENSIONS.iter().any(|x| has_extension(path, x))
}

/// Opens `path`: a keyframe file as it is, a glTF or OBJ file imported with
/// the import's defaults (every animation that can play together, see
/// [`gltf::import`]).
pub fn open(path: &Path) -> Result<Opened, OpenError> {
    open_in(path, ShaderRegistry::builtin())
}

/// [`open`], a keyframe file's materials checked against `tables`.
pub fn open_in(path: &Path, tables: &ShaderRegistry) -> Result<Opened, OpenError> {
    if is_importable(path) {
        let imported = import(path, &Options::default())?;
        Ok(Opened {
            document: imported.document,
            kind: Kind::Imported,
            warnings: imported.warnings,
            playing: imported.playing,
        })
    } else {
        Ok(Opened {
            document: keyframe::load_in(path, tables)?,
            kind: Kind::Keyframes,
            warnings: Vec::new(),
            playing: None,
        })
    }
}

/// Imports a glTF (`.gltf`, `.glb`), OBJ (`.obj`) or BVH (`.bvh`) file, by
/// its extension. `options` are glTF's; a BVH file's fps is its own.
pub fn import(path: &Path, options: &Options) -> Result<Imported, GltfError> {
    if has_extension(path, "obj") {
        obj::import(path)
    } else if has_extension(path, "bvh") {
        bvh::import(path)
    } else {
        gltf::import(path, options)
    }
}

/// Where the keyframe file of an imported `source` is saved: beside it, as
/// `NAME.json` (never over the source itself).
pub fn keyframe_path(source: &Path) -> PathBuf {
    source.with_extension("json")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imports_go_by_extension_in_any_case() {
        for p in ["a.gltf", "b.GLB", "dir/c.Obj", "walk.Bvh"] {
            assert!(is_importable(Path::new(p)), "{p}");
        }
        for p in ["a.json", "b", "c.gltf.json", "glb"] {
            assert!(!is_importable(Path::new(p)), "{p}");
        }
    }

    #[test]
    fn a_glb_is_imported_and_a_keyframe_file_loaded() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let glb = open(&root.join("tests/blender/actions.glb")).unwrap();
        assert_eq!(glb.kind, Kind::Imported);
        assert!(glb.document.timeline.scene().index_of("orbiter").is_some());
        let json = open(&root.join("assets/robot-arm.json")).unwrap();
        assert_eq!(json.kind, Kind::Keyframes);
        assert!(json.warnings.is_empty());
        assert_eq!(
            json.document,
            keyframe::load(&root.join("assets/robot-arm.json")).unwrap()
        );
        // Errors name the file: text that is no keyframe file, a broken glTF.
        let e = open(&root.join("tests/blender/README.md"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("README.md"), "{e}");
        let e = open(&root.join("tests/gltf/bad/syntax.gltf"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a readable glTF file"), "{e}");
    }

    #[test]
    fn the_keyframe_file_of_an_import_sits_beside_it() {
        assert_eq!(
            keyframe_path(Path::new("models/fox.glb")),
            Path::new("models/fox.json")
        );
    }
}
