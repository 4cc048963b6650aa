//! A primitive's attributes read: its triangles (strips and fans
//! unrolled), positions and normals (smooth ones where the file has none),
//! tangents, texture coordinates and vertex colours, each checked against
//! POSITION's count and read as KHR_mesh_quantization allows where the file
//! uses it.

use glam::Vec3;
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use super::builder::SceneBuilder;
use super::texture::UvRead;
use crate::common::geometry::{Geometry, Vertex};
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::Ints;

impl SceneBuilder<'_> {
    /// The integer types an attribute may hold: core glTF's, or
    /// KHR_mesh_quantization's where the file uses it.
    pub(super) fn allowed_ints(&self, core: Ints, quantized: Ints) -> Ints {
        if self.quantized { quantized } else { core }
    }

    /// A primitive's texture coordinates, one pair per vertex, as its
    /// material's textures read them ([`UvRead::of`]); none without.
    pub(super) fn uvs(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<[f32; 2]>, GltfError> {
        let read = UvRead::of(&prim.material(), self.path)?.read;
        let set = read.set;
        let Some(a) = prim.get(&gltf::Semantic::TexCoords(set)) else {
            return Ok(Vec::new());
        };
        let role = format!("TEXCOORD_{set} of {at}");
        let ints = self.allowed_ints(Ints::NORMALIZED, Ints::SMALL);
        let v = self.reader.floats(&a, &role, Dimensions::Vec2, ints)?;
        if v.len() != vertices * 2 {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!(
                    "TEXCOORD_{set} has {} elements, POSITION {vertices}",
                    v.len() / 2
                ),
            ));
        }
        let uvs: Vec<[f32; 2]> = v.chunks_exact(2).map(|c| read.map([c[0], c[1]])).collect();
        if uvs.iter().flatten().any(|f| !f.is_finite()) {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!("TEXCOORD_{set} is not finite (after its KHR_texture_transform, if any)"),
            ));
        }
        Ok(uvs)
    }

    /// A primitive's COLOR_0 as linear RGBA (an RGB one opaque), one per
    /// vertex; none without. glTF 2.0 §3.7.2.1: VEC3 or VEC4 of floats, or
    /// of normalised unsigned bytes or shorts.
    pub(super) fn colors(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<[f32; 4]>, GltfError> {
        let Some(a) = prim.get(&gltf::Semantic::Colors(0)) else {
            return Ok(Vec::new());
        };
        let role = format!("COLOR_0 of {at}");
        let n = match a.dimensions() {
            Dimensions::Vec3 => 3,
            Dimensions::Vec4 => 4,
            other => {
                return Err(GltfError::invalid(
                    self.path,
                    at,
                    format!("COLOR_0 is {other:?}, expected VEC3 or VEC4"),
                ));
            }
        };
        let v = self
            .reader
            .floats(&a, &role, a.dimensions(), Ints::NORMALIZED)?;
        if v.len() != vertices * n {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!("COLOR_0 has {} elements, POSITION {vertices}", v.len() / n),
            ));
        }
        if v.iter().any(|f| !f.is_finite()) {
            return Err(GltfError::invalid(self.path, at, "COLOR_0 is not finite"));
        }
        Ok(v.chunks_exact(n)
            .map(|c| {
                let alpha = if n == 4 { c[3] } else { 1.0 };
                [c[0], c[1], c[2], alpha].map(|f| f.clamp(0.0, 1.0))
            })
            .collect())
    }

    /// A primitive's TANGENT (xyz unit, w ±1), one per vertex; None where
    /// it has none.
    pub(super) fn tangents(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Option<Vec<[f32; 4]>>, GltfError> {
        let Some(a) = prim.get(&gltf::Semantic::Tangents) else {
            return Ok(None);
        };
        let v = self.reader.floats(
            &a,
            &format!("TANGENT of {at}"),
            Dimensions::Vec4,
            self.allowed_ints(Ints::NONE, Ints::SIGNED_NORMALIZED),
        )?;
        if v.len() != vertices * 4 {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!("TANGENT has {} elements, POSITION {vertices}", v.len() / 4),
            ));
        }
        Ok(Some(
            v.chunks_exact(4)
                .map(|c| {
                    let t = Vec3::new(c[0], c[1], c[2]).normalize_or(Vec3::X);
                    [t.x, t.y, t.z, if c[3] < 0.0 { -1.0 } else { 1.0 }]
                })
                .collect(),
        ))
    }

    /// A primitive's triangles; None (warned) for points and lines.
    pub(super) fn primitive_geometry(
        &mut self,
        prim: &gltf::Primitive,
        at: &str,
    ) -> Result<Option<Geometry>, GltfError> {
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.warnings
                .add("points and lines are not imported (only triangles)");
            return Ok(None);
        }
        let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
            self.warnings
                .add("a primitive without POSITION was skipped");
            return Ok(None);
        };
        let positions = self.reader.floats(
            &pos,
            &format!("POSITION of {at}"),
            Dimensions::Vec3,
            self.allowed_ints(Ints::NONE, Ints::SMALL),
        )?;
        let n = positions.len() / 3;
        let normals = match prim.get(&gltf::Semantic::Normals) {
            Some(a) => {
                let v = self.reader.floats(
                    &a,
                    &format!("NORMAL of {at}"),
                    Dimensions::Vec3,
                    self.allowed_ints(Ints::NONE, Ints::SIGNED_NORMALIZED),
                )?;
                if v.len() != positions.len() {
                    return Err(GltfError::invalid(
                        self.path,
                        at,
                        format!("NORMAL has {} elements, POSITION {n}", v.len() / 3),
                    ));
                }
                Some(v)
            }
            None => None,
        };
        let raw: Vec<u32> = match prim.indices() {
            Some(a) => self.reader.indices(&a, &format!("indices of {at}"), n)?,
            None => (0..n as u32).collect(),
        };
        let indices = triangles(&raw, mode);
        let points: Vec<Vec3> = positions.chunks(3).map(Vec3::from_slice).collect();
        let normals: Vec<Vec3> = match normals {
            Some(v) => v.chunks(3).map(Vec3::from_slice).collect(),
            None => smooth_normals(&points, &indices),
        };
        Ok(Some(geometry_of(&points, &normals, indices)))
    }
}

/// Triangle lists from strips and fans (glTF 2.0 §3.7.2.1 winding).
fn triangles(raw: &[u32], mode: Mode) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (0..raw.len().saturating_sub(2))
            .flat_map(|i| {
                if i % 2 == 0 {
                    [raw[i], raw[i + 1], raw[i + 2]]
                } else {
                    [raw[i + 1], raw[i], raw[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..raw.len().saturating_sub(1))
            .flat_map(|i| [raw[i], raw[i + 1], raw[0]])
            .collect(),
        _ => raw[..raw.len() / 3 * 3].to_vec(),
    }
}

/// Vertices from positions and normals (normalised; a zero normal points up).
pub(crate) fn geometry_of(points: &[Vec3], normals: &[Vec3], indices: Vec<u32>) -> Geometry {
    Geometry {
        vertices: points
            .iter()
            .zip(normals)
            .map(|(p, n)| Vertex {
                position: p.to_array(),
                normal: n.try_normalize().unwrap_or(Vec3::Y).to_array(),
            })
            .collect(),
        indices,
    }
}

/// Area-weighted vertex normals, for meshes that come without.
pub(crate) fn smooth_normals(points: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; points.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
        let face = (points[b] - points[a]).cross(points[c] - points[a]);
        n[a] += face;
        n[b] += face;
        n[c] += face;
    }
    n
}
