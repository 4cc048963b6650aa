//! EXT_meshopt_compression: buffer views whose bytes a file stores
//! compressed by meshoptimizer's codecs, decoded into the buffer the view
//! names (a fallback buffer with no data of its own where the file has
//! none, as `gltfpack -c` writes; the uncompressed copy of `gltfpack -cf`
//! where it has one), before any accessor reads them.
//!
//! The decoders are meshoptimizer's own (the `meshopt` crate builds its
//! C++), which check the compressed bytes against the sizes they are given
//! and return an error for what does not fit; the sizes come from the
//! file and are checked here first against the extension's rules (modes
//! ATTRIBUTES, TRIANGLES and INDICES; filters NONE, OCTAHEDRAL, QUATERNION
//! and EXPONENTIAL; the strides each allows), against the buffers'
//! lengths and against [`MAX_COUNT`]: the C++ asserts them rather than
//! returning an error.
//! Specification: KhronosGroup/glTF, extensions/2.0/Vendor/EXT_meshopt_compression.

use std::path::Path;

use serde_json::Value;

use crate::formats::MAX_FILE_BYTES;
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::MAX_COUNT;

/// The extension's name.
pub(super) const MESHOPT: &str = "EXT_meshopt_compression";

/// How a view's bytes are compressed (the extension's `mode`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    /// Vertex attributes: `count` elements of `byteStride` bytes.
    Attributes,
    /// A triangle list's indices (2 or 4 bytes each).
    Triangles,
    /// Any other index data (2 or 4 bytes each).
    Indices,
}

/// What is done to decoded attributes (the extension's `filter`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Filter {
    None,
    /// Unit vectors in octahedral encoding, 8 or 16 bits a component.
    Octahedral,
    /// Unit quaternions as three 16-bit components and the fourth's index.
    Quaternion,
    /// Floats as a shared 8-bit exponent and 24-bit mantissas.
    Exponential,
}

/// One compressed view, as its extension object says.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Compressed {
    /// The buffer holding the compressed bytes, and where.
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: Mode,
    filter: Filter,
}

/// Whether buffer `b` is a fallback buffer (`fallback: true`): its data,
/// where it has none, is what the compressed views decode into.
pub(super) fn is_fallback(b: &gltf::Buffer) -> bool {
    b.extension_value(MESHOPT)
        .and_then(|e| e.get("fallback"))
        .and_then(Value::as_bool)
        .unwrap_or(false)
}

/// A view's extension object read and checked against the extension's
/// rules; `at` names the view in errors.
fn compressed(ext: &Value, at: &str, path: &Path) -> Result<Compressed, GltfError> {
    let bad =
        |detail: String| GltfError::invalid(path, format!("{at}.extensions.{MESHOPT}"), detail);
    let int = |key: &str, default: Option<u64>| -> Result<usize, GltfError> {
        match ext.get(key) {
            Some(v) => v
                .as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| bad(format!("{key} is {v}, not a whole number"))),
            None => default
                .map(|n| n as usize)
                .ok_or_else(|| bad(format!("has no {key}"))),
        }
    };
    let text = |key: &str, default: &'static str| match ext.get(key) {
        Some(v) => v
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| bad(format!("{key} is {v}"))),
        None => Ok(default.to_string()),
    };
    let mode = match text("mode", "")?.as_str() {
        "ATTRIBUTES" => Mode::Attributes,
        "TRIANGLES" => Mode::Triangles,
        "INDICES" => Mode::Indices,
        other => {
            return Err(bad(format!(
                "mode `{other}` is none of ATTRIBUTES, TRIANGLES, INDICES"
            )));
        }
    };
    let filter = match text("filter", "NONE")?.as_str() {
        "NONE" => Filter::None,
        "OCTAHEDRAL" => Filter::Octahedral,
        "QUATERNION" => Filter::Quaternion,
        "EXPONENTIAL" => Filter::Exponential,
        other => {
            return Err(bad(format!(
                "filter `{other}` is none of NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL"
            )));
        }
    };
    let c = Compressed {
        buffer: int("buffer", None)?,
        offset: int("byteOffset", Some(0))?,
        length: int("byteLength", None)?,
        stride: int("byteStride", None)?,
        count: int("count", None)?,
        mode,
        filter,
    };
    if let Some(why) = broken_rule(&c) {
        return Err(bad(why));
    }
    Ok(c)
}

/// Which of the extension's rules `c` breaks, if any: ATTRIBUTES strides
/// are a multiple of 4 up to 256, index strides 2 or 4, a triangle list's
/// count a multiple of 3, filters only on attributes and each on its own
/// strides; and no more than [`MAX_COUNT`] elements.
fn broken_rule(c: &Compressed) -> Option<String> {
    let (s, n) = (c.stride, c.count);
    if n > MAX_COUNT {
        return Some(format!(
            "count {n} is more than the {MAX_COUNT} elements inbetween reads"
        ));
    }
    let why = match (c.mode, c.filter) {
        (Mode::Attributes, _) if s == 0 || s % 4 != 0 || s > 256 => {
            "ATTRIBUTES needs a byteStride that is a multiple of 4, from 4 to 256"
        }
        (Mode::Triangles | Mode::Indices, _) if s != 2 && s != 4 => {
            "indices need a byteStride of 2 or 4"
        }
        (Mode::Triangles, _) if n % 3 != 0 => "TRIANGLES needs a count that is a multiple of 3",
        (Mode::Triangles | Mode::Indices, f) if f != Filter::None => {
            "a filter is only for ATTRIBUTES"
        }
        (_, Filter::Octahedral) if s != 4 && s != 8 => "OCTAHEDRAL needs a byteStride of 4 or 8",
        (_, Filter::Quaternion) if s != 8 => "QUATERNION needs a byteStride of 8",
        _ => return None,
    };
    Some(format!("{why}, not {s} (count {n})"))
}

/// `words` (native 32-bit words, so the filters see aligned data) as
/// little-endian bytes, the first `len`.
fn bytes_of(words: &[u32], len: usize) -> Vec<u8> {
    let mut out: Vec<u8> = words.iter().flat_map(|w| w.to_ne_bytes()).collect();
    out.truncate(len);
    out
}

/// `c`'s elements decoded from `src` (its compressed bytes): `count`
/// elements of `stride` bytes; or why they do not decode.
fn decode(c: &Compressed, src: &[u8]) -> Result<Vec<u8>, String> {
    let size = c.count * c.stride;
    let fail = |code: meshopt::Error| format!("the compressed data does not decode ({code})");
    let out = match c.mode {
        Mode::Attributes => {
            let mut words = vec![0u32; size / 4];
            // SAFETY: `words` holds `count * stride` bytes, what the decoder
            // writes at most; it reads at most `src.len()` bytes of `src`;
            // the stride is a multiple of 4 from 4 to 256 and the count
            // at most MAX_COUNT (`broken_rule`), as the decoder requires.
            let code = unsafe {
                meshopt::ffi::meshopt_decodeVertexBuffer(
                    words.as_mut_ptr().cast(),
                    c.count,
                    c.stride,
                    src.as_ptr(),
                    src.len(),
                )
            };
            if code != 0 {
                return Err(fail(meshopt::Error::Native(code)));
            }
            filtered(c, &mut words);
            bytes_of(&words, size)
        }
        Mode::Triangles | Mode::Indices => {
            let decoded: Result<Vec<u8>, meshopt::Error> = match (c.mode, c.stride) {
                (Mode::Triangles, 2) => meshopt::decode_index_buffer::<u16>(src, c.count)
                    .map(|v| v.iter().flat_map(|i| i.to_le_bytes()).collect()),
                (Mode::Triangles, _) => meshopt::decode_index_buffer::<u32>(src, c.count)
                    .map(|v| v.iter().flat_map(|i| i.to_le_bytes()).collect()),
                (_, 2) => meshopt::decode_index_sequence::<u16>(src, c.count)
                    .map(|v| v.iter().flat_map(|i| i.to_le_bytes()).collect()),
                _ => meshopt::decode_index_sequence::<u32>(src, c.count)
                    .map(|v| v.iter().flat_map(|i| i.to_le_bytes()).collect()),
            };
            decoded.map_err(fail)?
        }
    };
    Ok(out)
}

/// `c`'s filter undone on its decoded attributes, in place.
fn filtered(c: &Compressed, words: &mut [u32]) {
    let (n, stride) = (c.count, c.stride);
    // What every filter below relies on: `words` holds `count * stride`
    // bytes, which the filter reads and writes in place.
    debug_assert!(words.len() * 4 >= n * stride);
    let data = words.as_mut_ptr().cast();
    match c.filter {
        Filter::None => {}
        // SAFETY: `data` holds `n * stride` bytes (above); the stride is 4
        // or 8, the two the octahedral filter takes (`broken_rule`).
        Filter::Octahedral => unsafe { meshopt::ffi::meshopt_decodeFilterOct(data, n, stride) },
        // SAFETY: `data` holds `n * stride` bytes (above); the stride is
        // 8, the one the quaternion filter takes (`broken_rule`).
        Filter::Quaternion => unsafe { meshopt::ffi::meshopt_decodeFilterQuat(data, n, stride) },
        // SAFETY: `data` holds `n * stride` bytes (above); the stride is a
        // multiple of 4, as the exponential filter needs (`broken_rule`).
        Filter::Exponential => unsafe { meshopt::ffi::meshopt_decodeFilterExp(data, n, stride) },
    }
}

/// A fallback buffer's bytes where the file has none: zeros for the
/// views to decode into, no more than a file may hold.
pub(super) fn fallback_bytes(length: usize, at: &str, path: &Path) -> Result<Vec<u8>, GltfError> {
    if length as u64 > MAX_FILE_BYTES {
        return Err(GltfError::invalid(
            path,
            at,
            format!(
                "a fallback buffer of {length} bytes is more than the {} MiB inbetween reads",
                MAX_FILE_BYTES >> 20
            ),
        ));
    }
    Ok(vec![0; length])
}

/// Every compressed view of `gltf` decoded into the buffer it names
/// (`buffers`, loaded): errors name the view.
pub(super) fn decode_views(
    gltf: &gltf::Gltf,
    buffers: &mut [Vec<u8>],
    path: &Path,
) -> Result<(), GltfError> {
    for view in gltf.views() {
        let Some(ext) = view.extension_value(MESHOPT) else {
            continue;
        };
        let at = format!("bufferViews[{}]", view.index());
        let c = compressed(ext, &at, path)?;
        let bad = |detail: String| GltfError::invalid(path, &at, detail);
        let src = buffers
            .get(c.buffer)
            .and_then(|b| b.get(c.offset..c.offset.checked_add(c.length)?))
            .ok_or_else(|| {
                bad(format!(
                    "its {} compressed bytes from byte {} run past the end of buffers[{}]",
                    c.length, c.offset, c.buffer
                ))
            })?;
        let size = c.count * c.stride;
        if size > view.length() {
            return Err(bad(format!(
                "{} elements of {} bytes do not fit its byteLength {}",
                c.count,
                c.stride,
                view.length()
            )));
        }
        let decoded = decode(&c, src).map_err(|why| bad(format!("{MESHOPT}: {why}")))?;
        let target = view.buffer().index();
        let start = view.offset();
        let into = buffers[target]
            .get_mut(start..start + size)
            .ok_or_else(|| {
                bad(format!(
                    "ends at byte {} but buffers[{target}] has fewer",
                    start + size
                ))
            })?;
        into.copy_from_slice(&decoded);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parsed(ext: Value) -> Result<Compressed, String> {
        compressed(&ext, "bufferViews[3]", Path::new("f.glb")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_extension_object_is_read_with_its_defaults() {
        let c = parsed(json!({"buffer": 1, "byteLength": 40, "byteStride": 8,
            "count": 5, "mode": "ATTRIBUTES"}))
        .unwrap();
        assert_eq!(
            c,
            Compressed {
                buffer: 1,
                offset: 0,
                length: 40,
                stride: 8,
                count: 5,
                mode: Mode::Attributes,
                filter: Filter::None,
            }
        );
        let c = parsed(json!({"buffer": 0, "byteOffset": 12, "byteLength": 9,
            "byteStride": 4, "count": 6, "mode": "INDICES"}))
        .unwrap();
        assert_eq!((c.offset, c.mode), (12, Mode::Indices));
    }

    #[test]
    fn each_rule_of_the_extension_is_an_error_naming_the_view() {
        let base = json!({"buffer": 0, "byteLength": 4, "byteStride": 8, "count": 3,
            "mode": "ATTRIBUTES"});
        for (change, want) in [
            (json!({"mode": "LINES"}), "mode `LINES` is none of"),
            (json!({"filter": "COLOR"}), "filter `COLOR` is none of"),
            (
                json!({"byteStride": 6}),
                "a multiple of 4, from 4 to 256, not 6",
            ),
            (json!({"byteStride": 260}), "from 4 to 256, not 260"),
            (json!({"byteStride": 0}), "from 4 to 256, not 0"),
            (
                json!({"mode": "TRIANGLES", "byteStride": 8}),
                "2 or 4, not 8",
            ),
            (json!({"mode": "INDICES", "byteStride": 1}), "2 or 4, not 1"),
            (
                json!({"mode": "TRIANGLES", "byteStride": 2, "count": 4}),
                "multiple of 3",
            ),
            (
                json!({"mode": "INDICES", "byteStride": 2, "filter": "OCTAHEDRAL"}),
                "only for ATTRIBUTES",
            ),
            (
                json!({"filter": "OCTAHEDRAL", "byteStride": 12}),
                "4 or 8, not 12",
            ),
            (
                json!({"filter": "QUATERNION", "byteStride": 4}),
                "QUATERNION needs a byteStride of 8",
            ),
            (json!({"count": 1u64 << 40}), "is more than the"),
            (json!({"count": MAX_COUNT + 1}), "is more than the"),
            (json!({"count": -1}), "count is -1, not a whole number"),
            (json!({"count": null}), "count is null"),
            (json!({"buffer": "x"}), "buffer is \"x\""),
        ] {
            let mut ext = base.clone();
            for (k, v) in change.as_object().unwrap() {
                ext[k] = v.clone();
            }
            let e = parsed(ext.clone()).unwrap_err();
            assert!(
                e.starts_with("f.glb: bufferViews[3].extensions.EXT_meshopt_compression: ")
                    && e.contains(want),
                "{ext}: `{e}` should say `{want}`"
            );
        }
        let mut no_count = base.clone();
        no_count.as_object_mut().unwrap().remove("count");
        assert!(parsed(no_count).unwrap_err().contains("has no count"));
        for ok in [
            json!({"filter": "OCTAHEDRAL", "byteStride": 4}),
            json!({"filter": "EXPONENTIAL", "byteStride": 12}),
            json!({"mode": "TRIANGLES", "byteStride": 4, "count": 6}),
            json!({"byteStride": 256}),
            json!({"count": MAX_COUNT}),
        ] {
            let mut ext = base.clone();
            for (k, v) in ok.as_object().unwrap() {
                ext[k] = v.clone();
            }
            assert!(parsed(ext.clone()).is_ok(), "{ext}");
        }
    }

    /// A fallback buffer is zeros, up to the most a file may hold (its
    /// pages untouched, so even that costs no memory here), and refused
    /// past it, naming it.
    #[test]
    fn a_fallback_buffer_is_zeros_up_to_the_most_a_file_holds() {
        let path = Path::new("f.glb");
        assert_eq!(fallback_bytes(3, "buffers[1]", path).unwrap(), [0, 0, 0]);
        let most = MAX_FILE_BYTES as usize;
        assert_eq!(
            fallback_bytes(most, "buffers[1]", path).unwrap().len(),
            most
        );
        let e = fallback_bytes(most + 1, "buffers[1]", path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("buffers[1]") && e.contains("more than the 1024 MiB"),
            "{e}"
        );
    }

    /// Round trips through meshoptimizer's encoders: what they write, the
    /// decoder gives back; what is cut short or flipped is an error or
    /// other bytes, never a crash.
    #[test]
    fn encoded_attributes_and_indices_decode_and_broken_ones_are_refused() {
        let verts: Vec<[u16; 4]> = (0..100u16).map(|i| [i, i * 3, 7, i ^ 5]).collect();
        let enc = meshopt::encode_vertex_buffer(&verts).unwrap();
        let c = Compressed {
            buffer: 0,
            offset: 0,
            length: enc.len(),
            stride: 8,
            count: 100,
            mode: Mode::Attributes,
            filter: Filter::None,
        };
        let want: Vec<u8> = verts
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        assert_eq!(decode(&c, &enc).unwrap(), want);
        assert!(
            decode(&c, &enc[..enc.len() / 2])
                .unwrap_err()
                .contains("does not decode")
        );
        assert!(decode(&c, &[]).is_err());

        let tris: Vec<u32> = (0..30).map(|i| (i * 7) % 20).collect();
        let enc = meshopt::encode_index_buffer(&tris, 20).unwrap();
        let t = Compressed {
            length: enc.len(),
            stride: 4,
            count: 30,
            mode: Mode::Triangles,
            ..c
        };
        let want: Vec<u8> = tris.iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(decode(&t, &enc).unwrap(), want);
        let t16 = Compressed { stride: 2, ..t };
        let want16: Vec<u8> = tris
            .iter()
            .flat_map(|&v| (v as u16).to_le_bytes())
            .collect();
        assert_eq!(decode(&t16, &enc).unwrap(), want16);
        assert!(decode(&t, &enc[..8]).is_err());

        let seq = meshopt::encode_index_sequence(&tris, 20).unwrap();
        let s = Compressed {
            length: seq.len(),
            mode: Mode::Indices,
            ..t
        };
        assert_eq!(decode(&s, &seq).unwrap(), want);
        assert!(decode(&s, &seq[..4]).is_err());
    }

    /// The filters undo what meshoptimizer's filter encoders do: unit
    /// vectors from octahedral bytes and shorts, unit quaternions, floats
    /// from the exponential encoding, each within its encoding's step.
    #[test]
    fn the_filters_give_back_unit_vectors_quaternions_and_floats() {
        let at = |filter, stride, count| Compressed {
            buffer: 0,
            offset: 0,
            length: 0,
            stride,
            count,
            mode: Mode::Attributes,
            filter,
        };
        let dirs: Vec<[f32; 4]> = (0..50)
            .map(|i| {
                let (a, b) = (i as f32 * 0.37, i as f32 * 0.91);
                [a.cos() * b.sin(), a.sin() * b.sin(), b.cos(), 0.0]
            })
            .collect();
        let words_of = |bytes: Vec<u8>| -> Vec<u32> {
            bytes
                .chunks(4)
                .map(|c| u32::from_ne_bytes(c.try_into().unwrap()))
                .collect()
        };
        // 8-bit octahedral, stride 4.
        let enc: Vec<[i8; 4]> = meshopt::encode_filter_oct(&dirs, 8);
        let mut words = words_of(enc.iter().flatten().map(|&b| b as u8).collect());
        filtered(&at(Filter::Octahedral, 4, 50), &mut words);
        let out = bytes_of(&words, 200);
        for (d, v) in dirs.iter().zip(out.chunks(4)) {
            let got = [0, 1, 2].map(|k| v[k] as i8 as f32 / 127.0);
            for k in 0..3 {
                assert!((got[k] - d[k]).abs() < 0.03, "{d:?} {got:?}");
            }
        }
        // 16-bit octahedral, stride 8.
        let enc: Vec<[i16; 4]> = meshopt::encode_filter_oct(&dirs, 16);
        let mut words = words_of(enc.iter().flatten().flat_map(|v| v.to_ne_bytes()).collect());
        filtered(&at(Filter::Octahedral, 8, 50), &mut words);
        let out = bytes_of(&words, 400);
        for (d, v) in dirs.iter().zip(out.chunks(8)) {
            let got =
                [0, 1, 2].map(|k| i16::from_ne_bytes([v[2 * k], v[2 * k + 1]]) as f32 / 32767.0);
            for k in 0..3 {
                assert!((got[k] - d[k]).abs() < 1e-3, "{d:?} {got:?}");
            }
        }
        // Quaternions, 12 bits.
        let quats: Vec<[f32; 4]> = dirs
            .iter()
            .map(|d| {
                let h = 0.4f32;
                [d[0] * h.sin(), d[1] * h.sin(), d[2] * h.sin(), h.cos()]
            })
            .collect();
        let enc = meshopt::encode_filter_quat(&quats, 12);
        let mut words = words_of(enc.iter().flatten().flat_map(|v| v.to_ne_bytes()).collect());
        filtered(&at(Filter::Quaternion, 8, 50), &mut words);
        let out = bytes_of(&words, 400);
        for (q, v) in quats.iter().zip(out.chunks(8)) {
            let got: Vec<f32> = (0..4)
                .map(|k| i16::from_ne_bytes([v[2 * k], v[2 * k + 1]]) as f32 / 32767.0)
                .collect();
            let same = (0..4).all(|k| (got[k] - q[k]).abs() < 2e-3);
            let flipped = (0..4).all(|k| (got[k] + q[k]).abs() < 2e-3);
            assert!(same || flipped, "{q:?} {got:?}");
        }
        // Exponential, 3 floats a vertex (stride 12), 24-bit mantissas.
        let floats: Vec<[f32; 3]> = (0..50)
            .map(|i| [i as f32 * 0.125 - 3.0, 1e3 + i as f32, -1e-3 * i as f32])
            .collect();
        let enc = meshopt::encode_filter_exp(&floats, 24, meshopt::EncodeExpMode::Separate);
        let mut words: Vec<u32> = enc.iter().flatten().copied().collect();
        filtered(&at(Filter::Exponential, 12, 50), &mut words);
        for (f, w) in floats.iter().flatten().zip(&words) {
            let got = f32::from_bits(*w);
            assert!((got - f).abs() <= f.abs() * 1e-6, "{f} {got}");
        }
    }
}
