//! Reading accessors with every bound checked: the `gltf` crate validates
//! the JSON (indices, enums, required fields) but reads buffer bytes on
//! trust, so a wrong count or offset would panic or read garbage there.
//! Here a bad accessor is an error that names it.

use std::path::Path;

use gltf::accessor::{Accessor, DataType, Dimensions};

use super::GltfError;

/// Elements above this in one accessor are refused (a 268-million-vertex
/// mesh would not fit in memory anyway; a count this big is a broken file).
pub const MAX_COUNT: usize = 1 << 28;

/// The integer component types an accessor of floats may have besides
/// FLOAT: `types` normalised (mapped to [0, 1] or [−1, 1]), and as they
/// are where `plain` too.
#[derive(Clone, Copy, Debug)]
pub struct Ints {
    types: &'static [DataType],
    plain: bool,
}

const SMALL: [DataType; 4] = [DataType::I8, DataType::U8, DataType::I16, DataType::U16];
const SIGNED: [DataType; 2] = [DataType::I8, DataType::I16];

impl Ints {
    /// FLOAT only.
    pub const NONE: Ints = Ints {
        types: &[],
        plain: false,
    };
    /// Core glTF's texture coordinates, weights and rotations: normalised
    /// bytes and shorts (we take the signed ones as well).
    pub const NORMALIZED: Ints = Ints {
        types: &SMALL,
        plain: false,
    };
    /// KHR_mesh_quantization's positions and texture coordinates: bytes
    /// and shorts, normalised or not.
    pub const SMALL: Ints = Ints {
        types: &SMALL,
        plain: true,
    };
    /// KHR_mesh_quantization's morph target positions: signed bytes and
    /// shorts, normalised or not.
    pub const SIGNED: Ints = Ints {
        types: &SIGNED,
        plain: true,
    };
    /// KHR_mesh_quantization's normals and tangents (and their morph
    /// offsets): normalised signed bytes and shorts.
    pub const SIGNED_NORMALIZED: Ints = Ints {
        types: &SIGNED,
        plain: false,
    };

    fn allows(&self, t: DataType, normalized: bool) -> bool {
        t == DataType::F32 || ((normalized || self.plain) && self.types.contains(&t))
    }

    /// What an accessor of these may be, for an error: "FLOAT or
    /// normalized BYTE or SHORT".
    fn expected(&self) -> String {
        let names: Vec<&str> = self.types.iter().map(|t| component_name(*t)).collect();
        let list = match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => return "FLOAT".to_string(),
        };
        if self.plain {
            format!("FLOAT or {list}, normalized or not")
        } else {
            format!("FLOAT or normalized {list}")
        }
    }
}

/// The loaded bytes of every buffer, by index, and the file for errors.
pub struct Reader<'a> {
    pub path: &'a Path,
    pub buffers: &'a [Vec<u8>],
}

fn type_name(d: Dimensions) -> &'static str {
    match d {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    }
}

fn component_name(t: DataType) -> &'static str {
    match t {
        DataType::I8 => "BYTE",
        DataType::U8 => "UNSIGNED_BYTE",
        DataType::I16 => "SHORT",
        DataType::U16 => "UNSIGNED_SHORT",
        DataType::U32 => "UNSIGNED_INT",
        DataType::F32 => "FLOAT",
    }
}

/// One component at `at` in `bytes` as f64 (normalised integers mapped to
/// [0, 1] or [-1, 1] as glTF says).
fn component(bytes: &[u8], at: usize, t: DataType, normalized: bool) -> f64 {
    let b = &bytes[at..];
    let raw = match t {
        DataType::I8 => b[0] as i8 as f64,
        DataType::U8 => b[0] as f64,
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    };
    if !normalized {
        return raw;
    }
    match t {
        DataType::I8 => (raw / 127.0).max(-1.0),
        DataType::U8 => raw / 255.0,
        DataType::I16 => (raw / 32767.0).max(-1.0),
        DataType::U16 => raw / 65535.0,
        _ => raw,
    }
}

impl Reader<'_> {
    fn err(&self, a: &Accessor, role: &str, detail: String) -> GltfError {
        GltfError::invalid(
            self.path,
            format!("accessors[{}] ({role})", a.index()),
            detail,
        )
    }

    /// The bytes of a buffer view and where a run of `count` elements of
    /// `size` bytes, `offset` into it, lies: (bytes, start, stride).
    fn span<'b>(
        &'b self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        size: usize,
        stride: Option<usize>,
        fail: impl Fn(String) -> GltfError,
    ) -> Result<(&'b [u8], usize, usize), GltfError> {
        let buffer = view.buffer().index();
        let data = &self.buffers[buffer];
        let (v_start, v_len) = (view.offset() as u64, view.length() as u64);
        if v_start + v_len > data.len() as u64 {
            return Err(fail(format!(
                "bufferViews[{}] ends at byte {} but buffers[{buffer}] has {} bytes",
                view.index(),
                v_start + v_len,
                data.len()
            )));
        }
        let stride = stride.unwrap_or(size);
        if stride < size {
            return Err(fail(format!(
                "bufferViews[{}] has byteStride {stride}, less than the {size}-byte element",
                view.index()
            )));
        }
        if count > 0 {
            let end = offset as u64 + (count as u64 - 1) * stride as u64 + size as u64;
            if end > v_len {
                return Err(fail(format!(
                    "{count} elements of {size} bytes from byte {offset} run past the end of \
                     bufferViews[{}] ({v_len} bytes)",
                    view.index()
                )));
            }
        }
        Ok((data, (v_start + offset as u64) as usize, stride))
    }

    /// The accessor's elements as `width`-component f32 vectors, flattened.
    /// `dims` is the one type allowed; floats always, and the integer
    /// component types `ints` names.
    pub fn floats(
        &self,
        a: &Accessor,
        role: &str,
        dims: Dimensions,
        ints: Ints,
    ) -> Result<Vec<f32>, GltfError> {
        let ok = ints.allows(a.data_type(), a.normalized());
        self.read(a, role, dims, ok, &ints.expected())
    }

    /// Joint indices (JOINTS_n): unsigned bytes or shorts, not normalised,
    /// as exact whole numbers.
    pub fn joints(&self, a: &Accessor, role: &str) -> Result<Vec<f32>, GltfError> {
        let ok = !a.normalized() && matches!(a.data_type(), DataType::U8 | DataType::U16);
        self.read(
            a,
            role,
            Dimensions::Vec4,
            ok,
            "UNSIGNED_BYTE or UNSIGNED_SHORT",
        )
    }

    /// The accessor's elements, when its component type is `ok` (else an
    /// error that says it was not `expected`).
    fn read(
        &self,
        a: &Accessor,
        role: &str,
        dims: Dimensions,
        ok: bool,
        expected: &str,
    ) -> Result<Vec<f32>, GltfError> {
        let fail = |d: String| self.err(a, role, d);
        if a.dimensions() != dims {
            return Err(fail(format!(
                "type is {}, expected {}",
                type_name(a.dimensions()),
                type_name(dims)
            )));
        }
        let t = a.data_type();
        if !ok {
            return Err(fail(format!(
                "componentType is {}{}, expected {expected}",
                if a.normalized() { "normalized " } else { "" },
                component_name(t)
            )));
        }
        let count = a.count();
        if count > MAX_COUNT {
            return Err(fail(format!(
                "count {count} is more than the {MAX_COUNT} elements inbetween reads"
            )));
        }
        let width = dims.multiplicity();
        let csize = t.size();
        let size = width * csize;
        // The bytes are checked before anything the count asks for is allocated.
        let span = match a.view() {
            Some(view) => Some(self.span(&view, a.offset(), count, size, view.stride(), fail)?),
            None => None,
        };
        let mut out = vec![0f32; count * width];
        if let Some((bytes, start, stride)) = span {
            for (i, e) in out.chunks_mut(width).enumerate() {
                for (k, c) in e.iter_mut().enumerate() {
                    *c = component(bytes, start + i * stride + k * csize, t, a.normalized()) as f32;
                }
            }
        }
        if let Some(sparse) = a.sparse() {
            let n = sparse.count();
            if n > count {
                return Err(fail(format!(
                    "sparse count {n} is more than the accessor's {count}"
                )));
            }
            let idx = sparse.indices();
            let it = match idx.index_type() {
                gltf::accessor::sparse::IndexType::U8 => DataType::U8,
                gltf::accessor::sparse::IndexType::U16 => DataType::U16,
                gltf::accessor::sparse::IndexType::U32 => DataType::U32,
            };
            let (ib, istart, _) = self.span(&idx.view(), idx.offset(), n, it.size(), None, fail)?;
            let vals = sparse.values();
            let (vb, vstart, _) = self.span(&vals.view(), vals.offset(), n, size, None, fail)?;
            for s in 0..n {
                let i = component(ib, istart + s * it.size(), it, false) as usize;
                if i >= count {
                    return Err(fail(format!(
                        "sparse index {i} is outside the {count} elements"
                    )));
                }
                for k in 0..width {
                    out[i * width + k] =
                        component(vb, vstart + s * size + k * csize, t, a.normalized()) as f32;
                }
            }
        }
        if let Some(bad) = out.iter().find(|v| !v.is_finite()) {
            return Err(fail(format!("holds {bad}, not a finite number")));
        }
        Ok(out)
    }

    /// Triangle indices: unsigned bytes, shorts or ints, each below `vertices`.
    pub fn indices(
        &self,
        a: &Accessor,
        role: &str,
        vertices: usize,
    ) -> Result<Vec<u32>, GltfError> {
        let fail = |d: String| self.err(a, role, d);
        if a.dimensions() != Dimensions::Scalar {
            return Err(fail(format!(
                "type is {}, expected SCALAR",
                type_name(a.dimensions())
            )));
        }
        let t = a.data_type();
        if !matches!(t, DataType::U8 | DataType::U16 | DataType::U32) {
            return Err(fail(format!(
                "componentType is {}, expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
                component_name(t)
            )));
        }
        let count = a.count();
        if count > MAX_COUNT {
            return Err(fail(format!(
                "count {count} is more than the {MAX_COUNT} elements inbetween reads"
            )));
        }
        if a.sparse().is_some() {
            return Err(fail("sparse index accessors are not supported".into()));
        }
        let Some(view) = a.view() else {
            return Err(fail("has no bufferView".into()));
        };
        let (bytes, start, stride) =
            self.span(&view, a.offset(), count, t.size(), view.stride(), fail)?;
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let v = component(bytes, start + i * stride, t, false) as u32;
            if v as usize >= vertices {
                return Err(fail(format!(
                    "index {v} at {i} is outside the {vertices} vertices"
                )));
            }
            out.push(v);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The glTF 2.0 spec's normalised-integer equations: c / (2ⁿ⁻¹ − 1)
    /// for signed types, clamped at −1; c / (2ⁿ − 1) for unsigned ones.
    #[test]
    fn normalized_integers_map_to_the_unit_range_as_gltf_says() {
        let i8s = [127u8, 64, 0x80, 0x81];
        let got: Vec<f64> = (0..4)
            .map(|k| component(&i8s, k, DataType::I8, true))
            .collect();
        assert_eq!(got, [1.0, 64.0 / 127.0, -1.0, -1.0]);
        assert_eq!(component(&[51], 0, DataType::U8, true), 0.2);
        assert_eq!(component(&[255], 0, DataType::U8, true), 1.0);
        let i16s = [0x00, 0x80, 0xff, 0x3f];
        assert_eq!(component(&i16s, 0, DataType::I16, true), -1.0);
        assert_eq!(component(&i16s, 2, DataType::I16, true), 16383.0 / 32767.0);
        assert_eq!(component(&[0xff, 0xff], 0, DataType::U16, true), 1.0);
        assert_eq!(
            component(&[0x00, 0x40], 0, DataType::U16, true),
            16384.0 / 65535.0
        );
        // Not normalised: the integer itself; floats and u32 as they are.
        assert_eq!(component(&[0x80], 0, DataType::I8, false), -128.0);
        assert_eq!(component(&[0x00, 0x80], 0, DataType::I16, false), -32768.0);
        assert_eq!(component(&[7, 0, 0, 0], 0, DataType::U32, true), 7.0);
        let f = 0.375f32.to_le_bytes();
        assert_eq!(component(&f, 0, DataType::F32, true), 0.375);
    }
}
