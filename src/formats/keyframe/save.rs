//! Saving a keyframe file atomically, refusing a hierarchy too deep to load.

use std::fs::File;
use std::io::{self, Write};
use std::path::Path;

use serde_json::Value;

use super::error::{FileError, Problem};
use super::layout::layout;
use super::version::MAX_NESTING;
use super::write::to_value;
use crate::anim::document::Document;
use crate::common::material::ShaderRegistry;

/// Saves atomically: nothing at `path` changes unless the whole file was written.
/// A hierarchy too deep to load again is refused (see [`MAX_NESTING`]).
/// Materials are written with the built-in parameter tables.
pub fn save(doc: &Document, path: &Path) -> Result<(), FileError> {
    save_in(doc, path, ShaderRegistry::builtin())
}

/// [`save`], materials written with the parameters of `tables`.
pub fn save_in(doc: &Document, path: &Path, tables: &ShaderRegistry) -> Result<(), FileError> {
    let value = to_value(doc, tables);
    let depth = nesting_depth(&value);
    if depth > MAX_NESTING {
        return Err(FileError::new(path, Problem::TooDeepToSave(depth)));
    }
    let text = layout(&value);
    atomic_write(path, |w| w.write_all(text.as_bytes()))
}

/// [`crate::common::atomic_file::write_atomically`], with the error naming the file.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> Result<(), FileError> {
    crate::common::atomic_file::write_atomically(path, write)
        .map_err(|e| FileError::new(path, Problem::Save(e)))
}

/// Levels of arrays and objects, as serde_json counts them for its limit.
fn nesting_depth(value: &Value) -> usize {
    match value {
        Value::Array(items) => 1 + items.iter().map(nesting_depth).max().unwrap_or(0),
        Value::Object(map) => 1 + map.values().map(nesting_depth).max().unwrap_or(0),
        _ => 0,
    }
}
