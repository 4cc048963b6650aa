//! Where a glTF file's bytes live: its buffers (the GLB chunk, a base64
//! data URI, or a file beside the glTF file; meshopt-compressed views
//! decoded into them) and the URIs of its buffers and images,
//! percent-decoded and read relative to the file.

use std::path::{Path, PathBuf};

use base64::Engine;

use super::meshopt;
use super::precheck::read_limited;
use crate::formats::gltf::GltfError;

/// `s` with every RFC 3986 `%XX` escape decoded (a `%` that starts none
/// stays as it is).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// What a buffer's or image's URI holds: a base64 data URI's bytes, or a
/// file's, relative to the glTF file (`at` names the part in errors).
pub(super) fn uri_bytes(uri: &str, path: &Path, at: &str) -> Result<Vec<u8>, GltfError> {
    if uri.starts_with("data:") {
        let (_, data) = uri
            .split_once(";base64,")
            .ok_or_else(|| GltfError::invalid(path, at, "a data URI that is not base64"))?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| GltfError::invalid(path, at, format!("bad base64 data: {e}")));
    }
    if uri.contains("://") {
        return Err(GltfError::invalid(
            path,
            at,
            format!("{uri} is a URL; inbetween reads only files"),
        ));
    }
    let file: PathBuf = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(percent_decode(uri));
    read_limited(&file).map_err(|e| {
        let why = match e {
            GltfError::Read { source, .. } => source.to_string(),
            GltfError::TooLarge { bytes, .. } => format!("{bytes} bytes is too large"),
            other => other.to_string(),
        };
        GltfError::invalid(path, at, format!("cannot read {}: {why}", file.display()))
    })
}

/// Every buffer's bytes: the GLB chunk, a base64 data URI, or a file
/// beside the glTF file (each must hold at least its byteLength), or for
/// an EXT_meshopt_compression fallback buffer without any, zeros; then
/// the compressed views decoded into them ([`meshopt::decode_views`]).
pub(super) fn load_buffers(gltf: &gltf::Gltf, path: &Path) -> Result<Vec<Vec<u8>>, GltfError> {
    let mut out = Vec::new();
    for buffer in gltf.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin if meshopt::is_fallback(&buffer) => {
                meshopt::fallback_bytes(buffer.length(), &at, path)?
            }
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                GltfError::invalid(
                    path,
                    &at,
                    "refers to the GLB binary chunk, which the file lacks",
                )
            })?,
            gltf::buffer::Source::Uri(uri) => uri_bytes(uri, path, &at)?,
        };
        if (data.len() as u64) < buffer.length() as u64 {
            return Err(GltfError::invalid(
                path,
                &at,
                format!(
                    "byteLength is {} but only {} bytes are there",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    meshopt::decode_views(gltf, &mut out, path)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 3986 percent-encoding: %XX is the byte XX (so multi-byte UTF-8
    /// decodes), and a % that starts no escape stays as it is.
    #[test]
    fn percent_escapes_decode_and_stray_percent_signs_stay() {
        for (uri, want) in [
            ("a%20b.bin", "a b.bin"),
            ("%41%42", "AB"),
            ("%e2%82%AC", "\u{20ac}"),
            ("100%", "100%"),
            ("x%2", "x%2"),
            ("%4", "%4"),
            ("%zz%", "%zz%"),
            ("", ""),
        ] {
            assert_eq!(percent_decode(uri), want, "{uri}");
        }
    }
}
