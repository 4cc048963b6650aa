//! Meshes: one set of accessors per shape (built-in or the scene's own,
//! back in its own coordinates), and a glTF mesh per shape and material
//! pair pointing at it, with its material, its textures and its morph
//! targets.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use serde_json::{Value, json};

use super::buffer::Builder;
use super::material::{MaterialKey, Materials, TextureRefs};
use super::schema::ARRAY_BUFFER;
use super::texture::Textures;
use crate::anim::document::Document;
use crate::common::geometry::{self, Geometry, Skin, Texture};
use crate::common::material::{Material, Shader, Shape, ShapeRef};
use crate::formats::gltf::EXTRAS_KEY;

/// The glTF meshes written so far, and the geometry, materials and
/// textures they point at.
#[derive(Default)]
pub(super) struct Meshes {
    /// The accessors of each shape written so far.
    geometry: HashMap<ShapeRef, Option<ShapeAccessors>>,
    /// The morph targets of each custom mesh written so far: per target
    /// its POSITION offsets' accessor and its NORMAL offsets' (if any).
    targets_of: HashMap<u32, Vec<(usize, Option<usize>)>>,
    /// The glTF mesh of each shape and material written so far.
    by_pair: HashMap<(ShapeRef, MaterialKey), usize>,
    pub(super) json: Vec<Value>,
    pub(super) materials: Materials,
    pub(super) textures: Textures,
}

impl Meshes {
    /// The glTF mesh drawing `shape` with `material`; None for an empty mesh.
    pub(super) fn mesh(
        &mut self,
        b: &mut Builder,
        doc: &Document,
        shape: ShapeRef,
        material: &Material,
    ) -> Option<usize> {
        let scene = doc.timeline.scene();
        let key = self.material_key(b, doc, shape, material);
        if let Some(&m) = self.by_pair.get(&(shape, key)) {
            return Some(m);
        }
        let ShapeAccessors {
            position,
            normal,
            indices,
            skin,
            uv,
            tangent,
            color,
        } = (*self
            .geometry
            .entry(shape)
            .or_insert_with(|| write_geometry(b, doc, shape)))?;
        let mat = self.materials.material(key, material);
        let textures = key.textures;
        let mut attributes = json!({ "POSITION": position, "NORMAL": normal });
        if let Some(uv) = uv.filter(|_| textures.any()) {
            attributes["TEXCOORD_0"] = json!(uv);
        }
        if let Some(t) = tangent.filter(|_| textures.normal_map.is_some()) {
            attributes["TANGENT"] = json!(t);
        }
        if let Some(c) = color {
            attributes["COLOR_0"] = json!(c);
        }
        if let Some([joints, weights]) = skin {
            attributes["JOINTS_0"] = json!(joints);
            attributes["WEIGHTS_0"] = json!(weights);
        }
        let mut mesh = json!({
            "name": scene.shape_name(shape),
            "primitives": [{
                "attributes": attributes,
                "indices": indices,
                "material": mat,
            }],
        });
        if let ShapeRef::Custom(c) = shape
            && let Some(morph) = &scene.meshes()[c as usize].morph
        {
            let targets = self.targets(b, doc, c);
            mesh["primitives"][0]["targets"] = targets
                .iter()
                .map(|&(p, n)| match n {
                    Some(n) => json!({ "POSITION": p, "NORMAL": n }),
                    None => json!({ "POSITION": p }),
                })
                .collect();
            mesh["weights"] = json!(morph.weights);
            // Blender's importer and three.js name the targets from here.
            let names: Vec<&str> = morph.targets.iter().map(|t| t.name.as_str()).collect();
            mesh["extras"] = json!({ "targetNames": names });
        }
        if let ShapeRef::Builtin(s) = shape {
            mesh["extras"] = json!({ EXTRAS_KEY: { "shape": s.name() } });
        }
        self.json.push(mesh);
        let index = self.json.len() - 1;
        self.by_pair.insert((shape, key), index);
        Some(index)
    }

    /// The key of `material` drawing `shape`: a plane or a two-sided mesh
    /// is drawn from both sides; a lambert or pbr on a mesh with texture
    /// coordinates shows its texture and normal map, a pbr its other maps
    /// too (each written here, once).
    fn material_key(
        &mut self,
        b: &mut Builder,
        doc: &Document,
        shape: ShapeRef,
        material: &Material,
    ) -> MaterialKey {
        let scene = doc.timeline.scene();
        let (two_sided, mesh) = match shape {
            ShapeRef::Builtin(s) => (s == Shape::Plane, None),
            ShapeRef::Custom(c) => {
                let m = &scene.meshes()[c as usize];
                (m.two_sided, Some(m).filter(|m| !m.uvs.is_empty()))
            }
        };
        let mut refs = TextureRefs::default();
        let Some(m) = mesh.filter(|_| matches!(material.shader, Shader::Lambert | Shader::Pbr))
        else {
            return MaterialKey::new(material, two_sided, refs);
        };
        let mut texture =
            |t: &Option<Arc<Texture>>| t.as_ref().map(|t| self.textures.texture(b, t));
        refs.base_color = texture(&m.texture);
        if material.shader == Shader::Pbr {
            refs.metal_rough = texture(&m.maps.metal_rough);
            refs.occlusion = texture(&m.maps.occlusion);
            refs.emissive = texture(&m.maps.emissive);
        }
        refs.normal_map = m
            .normal_map
            .as_ref()
            .map(|n| (self.textures.texture(b, &n.texture), n.scale.to_bits()));
        MaterialKey::new(material, two_sided, refs)
    }

    /// The accessors of custom mesh `c`'s morph targets, written once: the
    /// offsets back in the mesh's own coordinates (POSITION with its
    /// bounds, as glTF requires of a target's).
    fn targets(&mut self, b: &mut Builder, doc: &Document, c: u32) -> Vec<(usize, Option<usize>)> {
        if let Some(t) = self.targets_of.get(&c) {
            return t.clone();
        }
        let mesh = &doc.timeline.scene().meshes()[c as usize];
        let scale = mesh.placement.x_axis.x;
        let out: Vec<(usize, Option<usize>)> = mesh
            .morph
            .iter()
            .flat_map(|m| &m.targets)
            .map(|t| {
                let positions: Vec<f32> = t
                    .positions
                    .iter()
                    .flat_map(|d| (Vec3::from(*d) * scale).to_array())
                    .collect();
                let normals: Vec<f32> = t.normals.iter().flatten().copied().collect();
                (
                    b.floats(&positions, 3, Some(ARRAY_BUFFER), true),
                    (!normals.is_empty()).then(|| b.floats(&normals, 3, Some(ARRAY_BUFFER), false)),
                )
            })
            .collect();
        self.targets_of.insert(c, out.clone());
        out
    }
}

/// The accessors of a shape's geometry: POSITION, NORMAL, indices, and a
/// skinned mesh's JOINTS_0 and WEIGHTS_0.
#[derive(Clone, Copy)]
struct ShapeAccessors {
    position: usize,
    normal: usize,
    indices: usize,
    skin: Option<[usize; 2]>,
    /// TEXCOORD_0, for a mesh with texture coordinates.
    uv: Option<usize>,
    /// TANGENT, for a mesh with a normal map.
    tangent: Option<usize>,
    /// COLOR_0 (VEC4 floats), for a mesh with vertex colours.
    color: Option<usize>,
}

/// What a shape's accessors are written from.
struct ShapeData<'a> {
    geometry: &'a Geometry,
    /// From the shape's unit box back to its own coordinates.
    placement: Mat4,
    skin: Option<&'a Skin>,
    /// Texture coordinates per vertex, if any.
    uvs: &'a [[f32; 2]],
    /// Tangents per vertex, for a mesh with a normal map.
    tangents: &'a [[f32; 4]],
    /// Linear RGBA per vertex, if any.
    colors: &'a [[f32; 4]],
}

impl ShapeData<'_> {
    fn of(doc: &Document, shape: ShapeRef) -> ShapeData<'_> {
        match shape {
            ShapeRef::Builtin(s) => ShapeData {
                geometry: geometry::shape(s),
                placement: Mat4::IDENTITY,
                skin: None,
                uvs: &[],
                tangents: &[],
                colors: &[],
            },
            ShapeRef::Custom(c) => {
                let m = &doc.timeline.scene().meshes()[c as usize];
                let tangents = if m.normal_map.is_some() {
                    &m.tangents[..]
                } else {
                    &[]
                };
                ShapeData {
                    geometry: &m.geometry,
                    placement: m.placement,
                    skin: m.skin.as_ref(),
                    uvs: &m.uvs[..],
                    tangents,
                    colors: &m.colors[..],
                }
            }
        }
    }
}

/// Writes a shape's vertices and triangles: a custom mesh back in its own
/// coordinates, every normal of unit length (glTF requires it).
fn write_geometry(b: &mut Builder, doc: &Document, shape: ShapeRef) -> Option<ShapeAccessors> {
    let ShapeData {
        geometry: g,
        placement,
        skin,
        uvs,
        tangents,
        colors,
    } = ShapeData::of(doc, shape);
    if g.vertices.is_empty() || g.indices.len() < 3 {
        return None;
    }
    let mut positions = Vec::with_capacity(g.vertices.len() * 3);
    let mut normals = Vec::with_capacity(g.vertices.len() * 3);
    for v in &g.vertices {
        positions.extend(
            placement
                .transform_point3(Vec3::from(v.position))
                .to_array(),
        );
        // The placement scales uniformly, so normals keep their direction.
        let n = Vec3::from(v.normal).try_normalize().unwrap_or(Vec3::Y);
        normals.extend(n.to_array());
    }
    let triangles = &g.indices[..g.indices.len() / 3 * 3];
    Some(ShapeAccessors {
        position: b.floats(&positions, 3, Some(ARRAY_BUFFER), true),
        normal: b.floats(&normals, 3, Some(ARRAY_BUFFER), false),
        indices: b.indices(triangles),
        skin: skin.map(|s| {
            let weights: Vec<f32> = s.influences.iter().flat_map(|i| i.weights).collect();
            [
                b.joints(s.influences.iter().map(|i| i.joints)),
                b.floats(&weights, 4, Some(ARRAY_BUFFER), false),
            ]
        }),
        uv: (!uvs.is_empty()).then(|| {
            let flat: Vec<f32> = uvs.iter().flatten().copied().collect();
            b.floats(&flat, 2, Some(ARRAY_BUFFER), false)
        }),
        tangent: (!tangents.is_empty()).then(|| {
            let flat: Vec<f32> = tangents.iter().flatten().copied().collect();
            b.floats(&flat, 4, Some(ARRAY_BUFFER), false)
        }),
        color: (!colors.is_empty()).then(|| {
            let flat: Vec<f32> = colors.iter().flatten().copied().collect();
            b.floats(&flat, 4, Some(ARRAY_BUFFER), false)
        }),
    })
}
