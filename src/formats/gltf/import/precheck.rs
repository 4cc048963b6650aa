//! Before a glTF file is built into a scene: its size, the extensions it
//! requires ([`READABLE`]), what the `gltf` crate would read unchecked
//! ([`precheck`]), and the crate's parse and schema validation, turned into
//! our errors ([`read_gltf`]).

use std::path::Path;

use serde_json::Value;

use super::draco::{self, DRACO};
use super::meshopt::MESHOPT;
use super::references;
use crate::formats::MAX_FILE_BYTES;
use crate::formats::gltf::GltfError;

/// Extensions a file may require that we can read it with: the first
/// punctual light is imported, a texture transform is applied to the
/// coordinates it moves (`UvRead`), quantized attributes are read
/// ([`QUANTIZATION`]), meshopt-compressed buffer views are decoded
/// ([`MESHOPT`]), Draco primitives are decoded ([`DRACO`]). The KHR_materials_* ones layer effects on the core
/// material (clear coat, sheen, refraction, ...) or pick among materials
/// (variants; the core one is the default) and lambert draws the core
/// base colour and texture without them. Any other required extension is
/// refused by name ([`precheck`]): a specular-glossiness material, for
/// one, keeps its colour where we would not read it.
pub(super) const READABLE: [&str; 17] = [
    "KHR_lights_punctual",
    QUANTIZATION,
    MESHOPT,
    DRACO,
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_texture_transform",
];

/// Attributes stored as bytes and shorts (positions, normals, tangents,
/// texture coordinates and morph offsets), read as the extension's table
/// allows (`Ints`); their scale and offset are the node's transform.
pub(super) const QUANTIZATION: &str = "KHR_mesh_quantization";

/// Reads a whole file, refusing one above [`MAX_FILE_BYTES`].
pub(crate) fn read_limited(path: &Path) -> Result<Vec<u8>, GltfError> {
    match crate::common::atomic_file::read_limited(path, MAX_FILE_BYTES) {
        Ok(Ok(bytes)) => Ok(bytes),
        Ok(Err(bytes)) => Err(GltfError::TooLarge {
            path: path.to_path_buf(),
            bytes,
        }),
        Err(source) => Err(GltfError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// glTF or GLB bytes, prechecked ([`precheck`]) and parsed; `path` names
/// the file in errors.
pub(super) fn read_gltf(bytes: &[u8], path: &Path) -> Result<gltf::Gltf, GltfError> {
    precheck(bytes, path)?;
    // The `gltf` crate's validation indexes some arrays unchecked; what
    // precheck does not catch still must not take the program down.
    std::panic::catch_unwind(|| parse(bytes))
        .map_err(|panic| GltfError::Parse {
            path: path.to_path_buf(),
            detail: format!(
                "the glTF reader failed on it ({})",
                panic
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| panic.downcast_ref::<&str>().copied())
                    .unwrap_or("a malformed file")
            ),
        })?
        .map_err(|e| parse_error(path, e))
}

fn parse_error(path: &Path, e: gltf::Error) -> GltfError {
    match e {
        gltf::Error::Validation(problems) => {
            let (at, what) = &problems[0];
            let more = match problems.len() {
                1 => String::new(),
                n => format!(" (and {} more problems)", n - 1),
            };
            GltfError::invalid(path, at.to_string(), format!("{what}{more}"))
        }
        gltf::Error::Deserialize(e) => GltfError::Parse {
            path: path.to_path_buf(),
            detail: format!("{e}"),
        },
        other => GltfError::Parse {
            path: path.to_path_buf(),
            detail: other.to_string(),
        },
    }
}

/// The `gltf` crate's parse and schema validation, less its refusal of
/// required extensions it has no feature for: which extensions a file may
/// require is [`precheck`]'s to say ([`READABLE`]), checked before.
fn parse(bytes: &[u8]) -> Result<gltf::Gltf, gltf::Error> {
    use gltf::json::validation::{Error, Validate};
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)?;
    let root = gltf.document.as_json();
    let draco = draco::filled_accessors(&gltf);
    let mut problems = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |at, error| {
        let at = at();
        let required = at.as_str().starts_with("extensionsRequired");
        // A Draco primitive's accessors have their data from its stream.
        let from_draco = draco
            .iter()
            .any(|a| at.as_str() == format!("accessors[{a}].bufferView"));
        let skip = (required && matches!(error, Error::Unsupported))
            || (from_draco && matches!(error, Error::Missing));
        if !skip {
            problems.push((at, error));
        }
    });
    if problems.is_empty() {
        Ok(gltf)
    } else {
        Err(gltf::Error::Validation(problems))
    }
}

/// The JSON of a .gltf, or of a GLB's first chunk; None when it is neither
/// (the reader then says what is wrong).
fn json_of(bytes: &[u8]) -> Option<Value> {
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        bytes.get(20..20usize.checked_add(len)?)?
    } else {
        bytes
    };
    serde_json::from_slice(text).ok()
}

/// What is refused before the `gltf` crate reads the file: an extension it
/// requires that is not [`READABLE`] (said here by name, not as the crate's
/// "Unsupported extension"); and what the crate would read unchecked
/// ([`references::check`]: gltf-json 1.4.1 indexes `accessors` by a
/// primitive's POSITION while validating, gltf 1.4.1 unwraps a channel's
/// target node, ...).
fn precheck(bytes: &[u8], path: &Path) -> Result<(), GltfError> {
    let Some(json) = json_of(bytes) else {
        return Ok(());
    };
    let required = json.get("extensionsRequired").and_then(Value::as_array);
    if let Some(ext) = required
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .find(|e| !READABLE.contains(e))
    {
        return Err(GltfError::Unsupported {
            path: path.to_path_buf(),
            detail: format!("the file requires the extension {ext}, which inbetween cannot read"),
        });
    }
    references::check(&json, path)
}
