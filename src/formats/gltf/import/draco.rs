//! KHR_draco_mesh_compression: primitives whose vertices and triangles a
//! file stores as one Draco stream, decoded by `draco-core` (a pure-Rust
//! Draco decoder) and written, in each accessor's own component type,
//! into a buffer of their own that the primitive's accessors then name:
//! after this the rest of the import reads them as any other accessor.
//!
//! Bounds come from the file: the stream's view must lie in its buffer,
//! the decoder runs under [`MAX_COUNT`] points and faces and
//! [`MAX_FILE_BYTES`] of decoded values, and what it gives must be what
//! the accessors say (as many points as each attribute accessor's count,
//! three indices a face, its components, whole numbers where the accessor
//! holds integers); what does not fit is an error naming the file and
//! the primitive.
//! Specification: KhronosGroup/glTF, extensions/2.0/Khronos/KHR_draco_mesh_compression.

use std::path::Path;

use draco_core::{DataType, DecodeLimits, DecoderBuffer, Mesh, MeshDecoder};
use serde_json::{Value, json};

use crate::formats::MAX_FILE_BYTES;
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::MAX_COUNT;

/// The extension's name.
pub(super) const DRACO: &str = "KHR_draco_mesh_compression";

/// The accessors that Draco primitives fill from their streams: each
/// attribute the extension names, and the indices.
pub(super) fn filled_accessors(gltf: &gltf::Gltf) -> Vec<usize> {
    let mut out = Vec::new();
    for mesh in &gltf.document.as_json().meshes {
        for prim in &mesh.primitives {
            let Some(ext) = prim.extensions.as_ref().and_then(|e| e.others.get(DRACO)) else {
                continue;
            };
            let names = ext.get("attributes").and_then(Value::as_object);
            for (semantic, accessor) in &prim.attributes {
                let name = match semantic {
                    gltf::json::validation::Checked::Valid(s) => s.to_string(),
                    gltf::json::validation::Checked::Invalid => continue,
                };
                if names.is_some_and(|n| n.contains_key(&name)) {
                    out.push(accessor.value());
                }
            }
            out.extend(prim.indices.map(|i| i.value()));
        }
    }
    out
}

/// Where a decoded accessor's bytes were put in the new buffer.
struct Placed {
    accessor: usize,
    offset: usize,
    length: usize,
}

/// `gltf` with every Draco primitive decoded: the decoded values in a new
/// buffer (pushed on `buffers`) and the primitives' accessors pointing
/// into it. A file without any is given back as it is.
pub(super) fn inflate(
    gltf: gltf::Gltf,
    buffers: &mut Vec<Vec<u8>>,
    path: &Path,
) -> Result<gltf::Gltf, GltfError> {
    let any = gltf
        .meshes()
        .flat_map(|m| m.primitives())
        .any(|p| p.extension_value(DRACO).is_some());
    if !any {
        return Ok(gltf);
    }
    let mut json = serde_json::to_value(gltf.document.as_json())
        .map_err(|e| GltfError::invalid(path, "", format!("cannot be rewritten: {e}")))?;
    let mut out = Vec::new();
    let mut placed = Vec::new();
    for mesh in gltf.meshes() {
        for prim in mesh.primitives() {
            let Some(ext) = prim.extension_value(DRACO) else {
                continue;
            };
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
            let bad = |detail: String| GltfError::invalid(path, &at, format!("{DRACO}: {detail}"));
            let stream = stream_bytes(&gltf, buffers, ext).map_err(&bad)?;
            let decoded = decode(stream).map_err(&bad)?;
            let prim_json = &json["meshes"][mesh.index()]["primitives"][prim.index()];
            let wanted = accessors_to_fill(prim_json, ext).map_err(&bad)?;
            for (accessor, source) in wanted {
                let acc = &json["accessors"][accessor];
                let bytes = match source {
                    Source::Attribute(id) => attribute_bytes(&decoded, id, acc),
                    Source::Indices => index_bytes(&decoded, acc),
                }
                .map_err(|why| bad(format!("accessors[{accessor}]: {why}")))?;
                while out.len() % 4 != 0 {
                    out.push(0);
                }
                placed.push(Placed {
                    accessor,
                    offset: out.len(),
                    length: bytes.len(),
                });
                out.extend(bytes);
                if out.len() as u64 > MAX_FILE_BYTES {
                    return Err(bad(format!(
                        "its decoded values are more than the {} MiB inbetween reads",
                        MAX_FILE_BYTES >> 20
                    )));
                }
            }
        }
    }
    point_accessors(&mut json, buffers.len(), out.len(), &placed);
    buffers.push(out);
    let root: gltf::json::Root = serde_json::from_value(json)
        .map_err(|e| GltfError::invalid(path, "", format!("cannot be rewritten: {e}")))?;
    Ok(gltf::Gltf {
        document: gltf::Document::from_json_without_validation(root),
        blob: gltf.blob,
    })
}

/// A new buffer of `length` bytes at index `buffer`, a view for each
/// placed accessor, and each accessor pointed at its view.
fn point_accessors(json: &mut Value, buffer: usize, length: usize, placed: &[Placed]) {
    if !json["buffers"].is_array() {
        json["buffers"] = json!([]);
    }
    if !json["bufferViews"].is_array() {
        json["bufferViews"] = json!([]);
    }
    if let Some(b) = json["buffers"].as_array_mut() {
        b.push(json!({ "byteLength": length }));
    }
    for p in placed {
        let view = json["bufferViews"].as_array().map_or(0, Vec::len);
        if let Some(v) = json["bufferViews"].as_array_mut() {
            v.push(json!({ "buffer": buffer, "byteOffset": p.offset, "byteLength": p.length }));
        }
        let acc = &mut json["accessors"][p.accessor];
        acc["bufferView"] = json!(view);
        acc["byteOffset"] = json!(0);
    }
}

/// The Draco stream's bytes: the extension's bufferView, in its buffer.
fn stream_bytes<'a>(
    gltf: &gltf::Gltf,
    buffers: &'a [Vec<u8>],
    ext: &Value,
) -> Result<&'a [u8], String> {
    let index = ext
        .get("bufferView")
        .and_then(Value::as_u64)
        .ok_or_else(|| "has no bufferView".to_string())?;
    let view = usize::try_from(index)
        .ok()
        .and_then(|i| gltf.views().nth(i))
        .ok_or_else(|| format!("bufferView {index} does not exist"))?;
    let start = view.offset();
    buffers
        .get(view.buffer().index())
        .and_then(|b| b.get(start..start.checked_add(view.length())?))
        .ok_or_else(|| {
            format!(
                "bufferViews[{index}] ({} bytes from byte {start}) runs past the end of buffers[{}]",
                view.length(),
                view.buffer().index()
            )
        })
}

/// The stream decoded as a triangle mesh, within inbetween's limits.
fn decode(stream: &[u8]) -> Result<Mesh, String> {
    let limits = DecodeLimits::default()
        .with_max_points(MAX_COUNT as u64)
        .with_max_faces(MAX_COUNT as u64 / 3)
        .with_max_decoded_bytes(MAX_FILE_BYTES);
    let mut buffer = DecoderBuffer::new(stream).with_limits(limits);
    let mut mesh = Mesh::new();
    MeshDecoder::new()
        .decode(&mut buffer, &mut mesh)
        .map_err(|e| format!("the Draco stream does not decode ({e})"))?;
    Ok(mesh)
}

/// What fills an accessor: a Draco attribute (its unique id) or the faces.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    Attribute(u32),
    Indices,
}

/// The accessors of `prim` (its JSON) that the stream fills: each
/// attribute the extension names, and the indices.
fn accessors_to_fill(prim: &Value, ext: &Value) -> Result<Vec<(usize, Source)>, String> {
    let index = |v: &Value, what: &str| {
        v.as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| format!("{what} is {v}, not an index"))
    };
    let mut out = Vec::new();
    let names = ext
        .get("attributes")
        .and_then(Value::as_object)
        .ok_or_else(|| "has no attributes".to_string())?;
    for (name, id) in names {
        let id = index(id, &format!("attribute {name}'s id"))?;
        let id = u32::try_from(id).map_err(|_| format!("attribute {name}'s id is {id}"))?;
        let accessor = prim["attributes"]
            .get(name)
            .ok_or_else(|| format!("names {name}, which the primitive does not have"))?;
        out.push((index(accessor, name)?, Source::Attribute(id)));
    }
    if let Some(i) = prim.get("indices") {
        out.push((index(i, "indices")?, Source::Indices));
    }
    Ok(out)
}

/// How many components an accessor of JSON `acc` has, and its component
/// type and count.
fn layout(acc: &Value) -> Result<(usize, u64, usize), String> {
    let n = match acc["type"].as_str() {
        Some("SCALAR") => 1,
        Some("VEC2") => 2,
        Some("VEC3") => 3,
        Some("VEC4") => 4,
        other => return Err(format!("type {other:?} is not one a mesh attribute has")),
    };
    let component = acc["componentType"].as_u64().unwrap_or(0);
    let count = acc["count"]
        .as_u64()
        .and_then(|c| usize::try_from(c).ok())
        .unwrap_or(0);
    Ok((n, component, count))
}

/// `value` as one component of type `component`, little-endian: a float
/// as itself, an integer only where it is a whole number in range.
fn put(out: &mut Vec<u8>, component: u64, value: f32) -> Result<(), String> {
    let whole = |lo: f32, hi: f32| {
        if value.fract() == 0.0 && (lo..=hi).contains(&value) {
            Ok(value)
        } else {
            Err(format!(
                "Draco gives {value}, which componentType {component} does not hold"
            ))
        }
    };
    match component {
        5126 => out.extend(value.to_le_bytes()),
        5120 => out.extend((whole(-128.0, 127.0)? as i8).to_le_bytes()),
        5121 => out.push(whole(0.0, 255.0)? as u8),
        5122 => out.extend((whole(-32768.0, 32767.0)? as i16).to_le_bytes()),
        5123 => out.extend((whole(0.0, 65535.0)? as u16).to_le_bytes()),
        other => return Err(format!("componentType {other} is not one an attribute has")),
    }
    Ok(())
}

/// Attribute `id` of `mesh`, every point's value, in accessor `acc`'s
/// layout: its components, its component type, its count of points.
fn attribute_bytes(mesh: &Mesh, id: u32, acc: &Value) -> Result<Vec<u8>, String> {
    let a = mesh
        .attribute_by_unique_id(id)
        .ok_or_else(|| format!("the Draco stream has no attribute {id}"))?;
    let (n, component, count) = layout(acc)?;
    let points = mesh.num_points();
    if count != points {
        return Err(format!(
            "count {count}, but the Draco stream decodes {points} points"
        ));
    }
    if a.num_components() as usize != n {
        return Err(format!(
            "{n} components, but Draco attribute {id} has {}",
            a.num_components()
        ));
    }
    let float = matches!(a.data_type(), DataType::Float32 | DataType::Float64);
    if float != (component == 5126) {
        return Err(format!(
            "componentType {component}, but Draco attribute {id} is {:?}",
            a.data_type()
        ));
    }
    let mut out = Vec::with_capacity(points * n * 4);
    for v in a.read_f32s(points, n) {
        put(&mut out, component, v)?;
    }
    Ok(out)
}

/// `mesh`'s triangles as three indices a face, in accessor `acc`'s
/// component type (unsigned byte, short or int).
fn index_bytes(mesh: &Mesh, acc: &Value) -> Result<Vec<u8>, String> {
    let (n, component, count) = layout(acc)?;
    let faces = mesh.faces();
    if n != 1 || count != faces.len() * 3 {
        return Err(format!(
            "{count} indices, but the Draco stream decodes {} triangles",
            faces.len()
        ));
    }
    let most = match component {
        5121 => u8::MAX as u32,
        5123 => u16::MAX as u32,
        5125 => u32::MAX,
        other => return Err(format!("componentType {other} is not one indices have")),
    };
    let mut out = Vec::with_capacity(count * 4);
    let points = mesh.num_points();
    for i in faces.iter().flatten().map(|p| p.0) {
        if i as usize >= points {
            return Err(format!("index {i} is past the stream's {points} points"));
        }
        if i > most {
            return Err(format!("index {i} does not fit componentType {component}"));
        }
        match component {
            5121 => out.push(i as u8),
            5123 => out.extend((i as u16).to_le_bytes()),
            _ => out.extend(i.to_le_bytes()),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_component_is_written_in_its_type_and_refused_where_it_does_not_fit() {
        let mut out = Vec::new();
        put(&mut out, 5126, -1.5).unwrap();
        put(&mut out, 5121, 255.0).unwrap();
        put(&mut out, 5123, 65535.0).unwrap();
        put(&mut out, 5120, -128.0).unwrap();
        put(&mut out, 5122, -32768.0).unwrap();
        let mut want = (-1.5f32).to_le_bytes().to_vec();
        want.push(255);
        want.extend(65535u16.to_le_bytes());
        want.push(0x80);
        want.extend((-32768i16).to_le_bytes());
        assert_eq!(out, want);
        for (component, v) in [
            (5121, 256.0),
            (5121, -1.0),
            (5121, 0.5),
            (5123, 65536.0),
            (5120, 128.0),
            (5122, -32769.0),
        ] {
            let e = put(&mut Vec::new(), component, v).unwrap_err();
            assert!(e.contains("does not hold"), "{component} {v}: {e}");
        }
        assert!(
            put(&mut Vec::new(), 5125, 1.0)
                .unwrap_err()
                .contains("not one an attribute has")
        );
    }

    #[test]
    fn an_accessors_layout_is_its_components_type_and_count() {
        let acc = |t: &str| json!({"type": t, "componentType": 5126, "count": 7});
        for (t, n) in [("SCALAR", 1), ("VEC2", 2), ("VEC3", 3), ("VEC4", 4)] {
            assert_eq!(layout(&acc(t)).unwrap(), (n, 5126, 7));
        }
        assert!(layout(&acc("MAT4")).is_err());
    }

    #[test]
    fn the_accessors_to_fill_are_the_named_attributes_and_the_indices() {
        let prim = json!({"attributes": {"POSITION": 3, "NORMAL": 4, "COLOR_0": 9},
            "indices": 2});
        let ext = json!({"bufferView": 0, "attributes": {"POSITION": 0, "NORMAL": 1}});
        let mut got = accessors_to_fill(&prim, &ext).unwrap();
        got.sort_by_key(|g| g.0);
        assert_eq!(
            got,
            [
                (2, Source::Indices),
                (3, Source::Attribute(0)),
                (4, Source::Attribute(1))
            ]
        );
        let ext = json!({"attributes": {"TANGENT": 2}});
        assert!(
            accessors_to_fill(&prim, &ext)
                .unwrap_err()
                .contains("names TANGENT, which the primitive does not have")
        );
        let ext = json!({"attributes": {"POSITION": -1}});
        assert!(
            accessors_to_fill(&prim, &ext)
                .unwrap_err()
                .contains("not an index")
        );
        assert!(
            accessors_to_fill(&prim, &json!({}))
                .unwrap_err()
                .contains("has no attributes")
        );
    }

    #[test]
    fn what_is_not_a_draco_stream_does_not_decode() {
        for stream in [
            &b""[..],
            b"DRACO",
            &[0u8; 64],
            b"DRACO\x02\x02\x01\x01\x00\x00",
        ] {
            assert!(decode(stream).unwrap_err().contains("does not decode"));
        }
    }
    #[test]
    fn triangles_become_indices_of_the_accessors_type_and_must_fit_it() {
        let mut mesh = Mesh::new();
        mesh.set_num_points(300);
        mesh.set_num_faces(2);
        mesh.set_faces_from_flat_indices(&[0, 1, 299, 2, 3, 4]);
        let acc = |component: u64, count: u64| json!({"type": "SCALAR", "componentType": component, "count": count});
        let want16: Vec<u8> = [0u16, 1, 299, 2, 3, 4]
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        assert_eq!(index_bytes(&mesh, &acc(5123, 6)).unwrap(), want16);
        let want32: Vec<u8> = [0u32, 1, 299, 2, 3, 4]
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        assert_eq!(index_bytes(&mesh, &acc(5125, 6)).unwrap(), want32);
        let e = index_bytes(&mesh, &acc(5121, 6)).unwrap_err();
        assert!(
            e.contains("index 299 does not fit componentType 5121"),
            "{e}"
        );
        let e = index_bytes(&mesh, &acc(5123, 9)).unwrap_err();
        assert!(
            e.contains("9 indices, but the Draco stream decodes 2 triangles"),
            "{e}"
        );
        let e = index_bytes(&mesh, &acc(5126, 6)).unwrap_err();
        assert!(e.contains("not one indices have"), "{e}");
        mesh.set_num_points(299);
        let e = index_bytes(&mesh, &acc(5123, 6)).unwrap_err();
        assert!(
            e.contains("index 299 is past the stream's 299 points"),
            "{e}"
        );
        // Bytes hold indices up to 255, the largest included.
        mesh.set_num_points(300);
        mesh.set_faces_from_flat_indices(&[0, 1, 255, 2, 3, 4]);
        assert_eq!(
            index_bytes(&mesh, &acc(5121, 6)).unwrap(),
            [0, 1, 255, 2, 3, 4]
        );
    }

    /// Each decoded accessor starts on a multiple of four bytes of the new
    /// buffer, as glTF asks of an accessor (its offset a multiple of its
    /// component's size, §3.6.2.4), whatever came before it.
    #[test]
    fn decoded_accessors_start_four_bytes_aligned() {
        let name = "tests/blender/compressed/textured-draco.glb";
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        let gltf =
            gltf::Gltf::from_slice_without_validation(&std::fs::read(&path).unwrap()).unwrap();
        let mut buffers = vec![gltf.blob.clone().unwrap()];
        let inflated = inflate(gltf, &mut buffers, &path).unwrap();
        let new = buffers.len() - 1;
        let offsets: Vec<usize> = inflated
            .accessors()
            .filter_map(|a| a.view().map(|v| (v, a.offset())))
            .filter(|(v, _)| v.buffer().index() == new)
            .map(|(v, at)| v.offset() + at)
            .collect();
        assert!(offsets.len() >= 3, "{offsets:?}");
        assert!(offsets.iter().all(|o| o % 4 == 0), "{offsets:?}");
    }

    #[test]
    fn placed_accessors_name_new_views_of_a_new_buffer() {
        let mut json = json!({"accessors": [{"count": 1}, {"count": 2, "byteOffset": 8}],
            "bufferViews": [{"buffer": 0, "byteLength": 4}]});
        let placed = [
            Placed {
                accessor: 1,
                offset: 0,
                length: 12,
            },
            Placed {
                accessor: 0,
                offset: 12,
                length: 4,
            },
        ];
        point_accessors(&mut json, 1, 16, &placed);
        assert_eq!(json["buffers"], json!([{"byteLength": 16}]));
        assert_eq!(
            json["bufferViews"],
            json!([{"buffer": 0, "byteLength": 4},
                {"buffer": 1, "byteOffset": 0, "byteLength": 12},
                {"buffer": 1, "byteOffset": 12, "byteLength": 4}])
        );
        assert_eq!(
            json["accessors"][1],
            json!({"count": 2, "byteOffset": 0, "bufferView": 1})
        );
        assert_eq!(
            json["accessors"][0],
            json!({"count": 1, "byteOffset": 0, "bufferView": 2})
        );
    }
}
