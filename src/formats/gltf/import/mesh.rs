//! A glTF mesh as our meshes: its primitives read and merged per material
//! ([`MaterialPart`]), each part a mesh of the scene's own (normalised,
//! textured, normal-mapped, vertex-coloured, morphed, skinned) or, for a
//! mesh we exported from a built-in shape, that shape again; read once per
//! skin it is drawn with.

use std::sync::Arc;

use glam::Vec3;
use serde_json::Value;

use super::builder::{DrawnPart, PendingSkin, SceneBuilder};
use super::extras::our_extras;
use super::morph::extras_target_names;
use super::texture::UvRead;
use crate::common::geometry::{
    self, CustomMesh, Geometry, Influence, Morph, MorphTarget, NormalMap, PbrMaps, Texture,
};
use crate::common::material::{Material, Shader, Shape, ShapeRef};
use crate::formats::gltf::GltfError;

/// A glTF mesh's primitives of one material, merged (morph offsets in the
/// file's units).
struct MaterialPart {
    /// The glTF material's index; None for the default material.
    material: Option<usize>,
    /// The triangles.
    geometry: Geometry,
    /// Drawn from both sides (as the part's first primitive's material says).
    two_sided: bool,
    /// The skin's influences per vertex; none where the mesh is not skinned.
    influences: Vec<Influence>,
    /// The texture coordinates per vertex, or none.
    uvs: Vec<[f32; 2]>,
    /// The vertex colours (COLOR_0), or none.
    colors: Vec<[f32; 4]>,
    targets: Vec<MorphTarget>,
    /// The file's tangents, where every primitive merged has them.
    tangents: Option<Vec<[f32; 4]>>,
}

impl MaterialPart {
    /// `other`'s vertices and triangles after this part's.
    fn merge(&mut self, other: MaterialPart) {
        // Tangents from the file where every primitive has them.
        self.tangents = match (self.tangents.take(), other.tangents) {
            (Some(mut a), Some(b)) => {
                a.extend(b);
                Some(a)
            }
            _ => None,
        };
        let into = &mut self.geometry;
        let g = other.geometry;
        let (had, adds) = (into.vertices.len(), g.vertices.len());
        let base = had as u32;
        into.vertices.extend_from_slice(&g.vertices);
        into.indices.extend(g.indices.iter().map(|i| i + base));
        self.influences.extend(other.influences);
        // Coordinates for all or none of the vertices.
        let (into_uvs, uvs) = (&mut self.uvs, other.uvs);
        match (into_uvs.is_empty(), uvs.is_empty()) {
            (true, true) => {}
            (false, true) => into_uvs.resize(had + adds, [0.0; 2]),
            (true, false) => {
                into_uvs.resize(had, [0.0; 2]);
                into_uvs.extend(uvs);
            }
            (false, false) => into_uvs.extend(uvs),
        }
        // Colours for all or none of the vertices: glTF's white without.
        let (into_colors, colors) = (&mut self.colors, other.colors);
        if !(into_colors.is_empty() && colors.is_empty()) {
            into_colors.resize(had, [1.0; 4]);
            match colors.is_empty() {
                true => into_colors.resize(had + adds, [1.0; 4]),
                false => into_colors.extend(colors),
            }
        }
        for (into, t) in self.targets.iter_mut().zip(other.targets) {
            into.positions.extend(t.positions);
            // Normal offsets for all or none of the vertices.
            match (into.normals.is_empty(), t.normals.is_empty()) {
                (true, true) => {}
                (false, true) => into.normals.resize(had + adds, [0.0; 3]),
                (true, false) => {
                    into.normals.resize(had, [0.0; 3]);
                    into.normals.extend(t.normals);
                }
                (false, false) => into.normals.extend(t.normals),
            }
        }
    }
}

/// The maps a part draws with.
#[derive(Default)]
struct PartMaps {
    texture: Option<Arc<Texture>>,
    normal_map: Option<NormalMap>,
    pbr: PbrMaps,
}

impl PartMaps {
    fn is_empty(&self) -> bool {
        self.texture.is_none() && self.normal_map.is_none() && self.pbr.is_empty()
    }
}

/// What every part of one glTF mesh shares as it becomes our meshes.
struct MeshContext<'r, 'a> {
    mesh: &'r gltf::Mesh<'a>,
    /// The glTF skin's index it is drawn with.
    skin: Option<usize>,
    /// `mesh<index>` where the mesh has no name.
    name: String,
    /// The mesh has one part (one material).
    single: bool,
    /// The built-in shape our export made it from (our extras).
    hint: Option<Shape>,
    /// Its primitives' materials, in order.
    materials: Vec<gltf::Material<'a>>,
    /// Its morph targets' names, where the file gives them.
    target_names: Vec<String>,
}

impl SceneBuilder<'_> {
    /// The parts a glTF mesh draws, one per material, read once for each
    /// skin it is drawn with (`skin`: a glTF skin's index).
    pub(super) fn mesh(
        &mut self,
        mesh: &gltf::Mesh,
        skin: Option<usize>,
    ) -> Result<Vec<DrawnPart>, GltfError> {
        if let Some(done) = self.meshes.get(&(mesh.index(), skin)) {
            return Ok(done.clone());
        }
        let parts = self.material_parts(mesh, skin)?;
        let cx = MeshContext {
            mesh,
            skin,
            hint: our_extras(mesh.extras())
                .and_then(|v| v.get("shape").and_then(Value::as_str).map(str::to_string))
                .and_then(|s| Shape::ALL.into_iter().find(|b| b.name() == s)),
            name: mesh
                .name()
                .map_or_else(|| format!("mesh{}", mesh.index()), str::to_string),
            single: parts.len() == 1,
            materials: mesh.primitives().map(|p| p.material()).collect(),
            target_names: extras_target_names(mesh),
        };
        let mut out = Vec::new();
        for (k, part) in parts.into_iter().enumerate() {
            out.push(self.draw_part(&cx, k, part)?);
        }
        self.meshes.insert((mesh.index(), skin), out.clone());
        Ok(out)
    }

    /// A glTF mesh's primitives, merged per material, in the order the
    /// materials first appear; every primitive has as many morph targets.
    fn material_parts(
        &mut self,
        mesh: &gltf::Mesh,
        skin: Option<usize>,
    ) -> Result<Vec<MaterialPart>, GltfError> {
        let mut parts: Vec<MaterialPart> = Vec::new();
        for prim in mesh.primitives() {
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
            let Some(part) = self.read_primitive(&prim, &at, skin)? else {
                continue;
            };
            if let Some(first) = parts.first()
                && first.targets.len() != part.targets.len()
            {
                return Err(GltfError::invalid(
                    self.path,
                    &at,
                    format!(
                        "has {} morph targets, the mesh's first primitive {}",
                        part.targets.len(),
                        first.targets.len()
                    ),
                ));
            }
            match parts.iter_mut().find(|p| p.material == part.material) {
                Some(into) => into.merge(part),
                None => parts.push(part),
            }
        }
        Ok(parts)
    }

    /// One primitive (at `at`) as a part of its own; None (warned) where
    /// it draws no triangles.
    fn read_primitive(
        &mut self,
        prim: &gltf::Primitive,
        at: &str,
        skin: Option<usize>,
    ) -> Result<Option<MaterialPart>, GltfError> {
        let Some(g) = self.primitive_geometry(prim, at)? else {
            return Ok(None);
        };
        let targets = self.morph_targets(prim, at, g.vertices.len())?;
        let tangents = self.tangents(prim, at, g.vertices.len())?;
        if prim.morph_targets().any(|t| t.tangents().is_some()) {
            self.warnings
                .add("morph targets' TANGENT offsets are not imported (positions and normals are)");
        }
        let influences = match skin {
            Some(_) => self.influences(prim, at, g.vertices.len())?,
            None => Vec::new(),
        };
        let uvs = self.uvs(prim, at, g.vertices.len())?;
        let colors = self.colors(prim, at, g.vertices.len())?;
        Ok(Some(MaterialPart {
            material: prim.material().index(),
            geometry: g,
            two_sided: prim.material().double_sided(),
            influences,
            uvs,
            colors,
            targets,
            tangents,
        }))
    }

    /// Part `k` of `cx.mesh` as it is drawn: its material, its textures, and
    /// its shape (a built-in one, or a mesh added to the scene).
    fn draw_part(
        &mut self,
        cx: &MeshContext,
        k: usize,
        part: MaterialPart,
    ) -> Result<DrawnPart, GltfError> {
        let gltf_material = cx.materials.iter().find(|m| m.index() == part.material);
        let material = gltf_material
            .map(|m| self.material(m))
            .unwrap_or_else(|| Material::new(Shader::Lambert));
        let maps = match gltf_material {
            Some(m) => self.part_maps(m, material.shader, &part.uvs)?,
            None => PartMaps::default(),
        };
        let shape = match cx.hint {
            Some(s)
                if cx.single
                    && cx.skin.is_none()
                    && maps.is_empty()
                    && part.colors.is_empty()
                    && part.targets.is_empty()
                    && same_geometry(&part.geometry, geometry::shape(s)) =>
            {
                ShapeRef::Builtin(s)
            }
            _ => ShapeRef::Custom(self.custom_mesh(cx, k, part, maps)?),
        };
        let label = gltf_material
            .and_then(|m| m.name())
            .map_or_else(|| format!("material{k}"), str::to_string);
        Ok(DrawnPart {
            shape,
            material,
            label,
        })
    }

    /// The maps a part of material `m` drawn with `shader` reads: lambert
    /// and pbr read the base colour and the normal map, pbr its other maps
    /// too; each only where it reads the coordinates the mesh keeps (the
    /// base colour's) and the part has some (`uvs`), warned where not.
    fn part_maps(
        &mut self,
        m: &gltf::Material,
        shader: Shader,
        uvs: &[[f32; 2]],
    ) -> Result<PartMaps, GltfError> {
        if !matches!(shader, Shader::Lambert | Shader::Pbr) {
            return Ok(PartMaps::default());
        }
        let reads = UvRead::of(m, self.path)?;
        let texture = self.base_color(m)?;
        let normal_map = self
            .normal_map(m)?
            .filter(|_| self.normal_map_readable(reads.normal_map_reads_others, uvs));
        let pbr = if shader == Shader::Pbr {
            for map in &reads.pbr_maps_reading_others {
                self.warnings.add(format!(
                    "a material's {} on other texture coordinates than its base colour \
                     was skipped (a mesh keeps one set)",
                    map.gltf_name()
                ));
            }
            self.pbr_maps(m, &reads.pbr_maps_reading_others)?
        } else {
            PbrMaps::default()
        };
        Ok(PartMaps {
            texture,
            normal_map,
            pbr,
        })
    }

    /// Whether a part's normal map can be drawn: it reads the coordinates
    /// the mesh keeps (not `sets_differ`) and the part has some (`uvs`).
    /// Warned where not.
    fn normal_map_readable(&mut self, sets_differ: bool, uvs: &[[f32; 2]]) -> bool {
        if sets_differ {
            self.warnings.add(
                "a normal map on other texture coordinates than its base colour was \
                 skipped (a mesh keeps one set)",
            );
            return false;
        }
        let ok = !uvs.is_empty();
        if !ok {
            self.warnings
                .add("a normal map of a mesh without texture coordinates was skipped");
        }
        ok
    }

    /// Part `k` of `cx.mesh` as a mesh of the scene's own, normalised, with
    /// its maps, vertex colours, morph targets and (waiting for the
    /// hierarchy) its skin; its index.
    fn custom_mesh(
        &mut self,
        cx: &MeshContext,
        k: usize,
        part: MaterialPart,
        maps: PartMaps,
    ) -> Result<u32, GltfError> {
        let mesh_name = if cx.single {
            cx.name.clone()
        } else {
            format!("{}.{k}", cx.name)
        };
        let MaterialPart {
            geometry,
            two_sided,
            influences,
            uvs,
            colors,
            mut targets,
            tangents,
            ..
        } = part;
        let PartMaps {
            texture,
            normal_map,
            pbr,
        } = maps;
        let mut custom = CustomMesh::normalized(&mesh_name, geometry, two_sided).colored(colors);
        if texture.is_some() || normal_map.is_some() || !pbr.is_empty() {
            // Texture coordinates only with a texture to look up.
            let uvs = if uvs.is_empty() {
                vec![[0.0; 2]; custom.geometry.vertices.len()]
            } else {
                uvs
            };
            custom = custom.textured(uvs, texture.clone()).with_maps(pbr);
        }
        if let Some(map) = normal_map {
            let tangents =
                tangents.unwrap_or_else(|| geometry::tangents_of(&custom.geometry, &custom.uvs));
            custom = custom.normal_mapped(map, tangents);
        }
        if !targets.is_empty() {
            let weights = self.default_weights(cx.mesh, targets.len())?;
            for (t, name) in targets.iter_mut().zip(&cx.target_names) {
                t.name = name.clone();
            }
            custom = custom.morphed(Morph { targets, weights });
        }
        let index = self.scene.add_mesh(custom);
        if let Some(skin) = cx.skin {
            self.skinned.push(PendingSkin {
                mesh: index,
                skin,
                influences,
            });
        }
        Ok(index)
    }
}

/// The same triangles as a built-in shape, to within 1e-4.
fn same_geometry(a: &Geometry, b: &Geometry) -> bool {
    a.indices == b.indices
        && a.vertices.len() == b.vertices.len()
        && a.vertices.iter().zip(&b.vertices).all(|(x, y)| {
            (Vec3::from(x.position) - Vec3::from(y.position))
                .abs()
                .max_element()
                < 1e-4
        })
}
