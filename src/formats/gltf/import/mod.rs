//! glTF 2.0 in: the default scene's hierarchy, its meshes as the scene's own
//! meshes, and its animations fitted into keyframes (see [`super::fit`]).
//!
//! - Names: a node without one is `node<index>`; a name already taken gets
//!   `.001`, `.002`, ... as Blender names copies ([`Scene::unique_name`]).
//! - Meshes: the primitives of a glTF mesh that share a material become one
//!   mesh of ours; a mesh with several materials draws the first on the node
//!   and each further one on a child node `<node>.<material>`. Every mesh
//!   is normalised into [-1, 1]^3 with a `placement` back to its own
//!   coordinates ([`CustomMesh::normalized`]), so shaders see model space as
//!   they expect and the world pose is unchanged. A mesh we exported from a
//!   built-in shape (extras) comes back as that shape.
//! - Also imported: materials (base colour, roughness; our shader from
//!   extras), base-colour textures and normal maps, skins, morph targets
//!   and their weights, every animation (merged or as clips), the first
//!   camera, the first KHR_lights_punctual light. Warned once each and
//!   skipped: emissive, occlusion and metal/roughness maps, morph
//!   targets' TANGENT offsets, orthographic cameras, points and lines.

mod animation;
mod buffers;
mod builder;
mod channels;
mod extras;
mod material;
mod precheck;
mod stage;
mod texture;

use std::path::Path;

use glam::{Mat4, Quat, Vec3, Vec4};
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;
use serde_json::Value;

use super::GltfError;
use super::accessor::{Ints, Reader};
use super::curve::{Channel, NodeCurves};
use crate::anim::curve::Interpolation;
use crate::anim::document::Document;
use crate::anim::scene::Mesh;
use crate::common::geometry::{
    self, CustomMesh, Geometry, Influence, Morph, MorphTarget, Skin, Vertex,
};
use crate::common::material::{Material, Shader, Shape, ShapeRef};
pub use animation::MAX_FRAMES;
use builder::{BuiltScene, DrawnPart, PendingSkin, SceneBuilder, Warnings};
use extras::{our_extras, our_scene_extras};
pub(crate) use precheck::read_limited;
use texture::UvRead;

/// Choices for an import.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Frames per second to sample at; default: the file's (our extras), or
    /// the first of 30, 24, 25, 60, 50, 48, 120 on which the keys fall on frames.
    pub fps: Option<f32>,
    /// Which animation, by name or index; default: all of them when no two
    /// drive the same channel (they play together), else the first.
    pub animation: Option<String>,
    /// The interpolation the keys are fitted for; default: the one the file
    /// was exported with (our extras), else linear.
    pub mode: Option<Interpolation>,
}

/// An imported document, and what the import has to say about it.
#[derive(Debug)]
pub struct Imported {
    pub document: Document,
    /// One line each for what was skipped or changed.
    pub warnings: Vec<String>,
    /// The file's animations as `0 "walk"`, in order.
    pub animations: Vec<String>,
    /// The animations imported, by index: the one asked for, or every one
    /// when they drive disjoint channels (Blender's one action per object),
    /// else the first.
    pub imported: Vec<usize>,
    /// The interpolation the keyframes are fitted for: play them so.
    pub mode: Interpolation,
}

/// Reads a `.gltf` or `.glb` file (`formats::open::import` also takes `.obj`).
pub fn import(path: &Path, options: &Options) -> Result<Imported, GltfError> {
    let bytes = read_limited(path)?;
    import_bytes(&bytes, path, options)
}

/// Imports glTF or GLB bytes; `path` names the file in errors and is where
/// relative buffer URIs are looked up.
pub fn import_bytes(bytes: &[u8], path: &Path, options: &Options) -> Result<Imported, GltfError> {
    let gltf = precheck::read_gltf(bytes, path)?;
    let buffers = buffers::load_buffers(&gltf, path)?;
    let reader = Reader {
        path,
        buffers: &buffers,
    };
    let mut warnings = Warnings::default();
    let built = build_scene(&gltf, &reader, &mut warnings)?;
    material::warn_of_maps_not_read(&gltf, &mut warnings);

    let animations = animation::animation_list(&gltf);
    let groups =
        animation::groups_to_import(&gltf, options.animation.as_deref(), &animations, path)?;
    let scene_extras = our_scene_extras(&gltf);
    let anim_extras = groups
        .first()
        .and_then(|g| g.first())
        .and_then(|a| our_extras(a.extras()));
    let read = channels::read_groups(&groups, &built, &reader, &mut warnings)?;
    let playback = animation::playback(
        options.fps,
        options.mode,
        &read,
        scene_extras.as_ref(),
        anim_extras.as_ref(),
        path,
    )?;
    let mut timelines =
        animation::fit_timelines(&built.scene, &groups, &read.groups, &playback, path)?;
    let mut timeline = timelines.remove(0);
    animation::set_scene_length(&mut timeline, scene_extras.as_ref());
    let clips = animation::clips(&groups, &timelines, playback.fps);

    let mut document = Document {
        timeline,
        camera: None,
        light: None,
        sky: None,
        clips,
    };
    stage::stage_from(
        &gltf,
        &built.from_gltf,
        &mut document,
        scene_extras.as_ref(),
    );
    Ok(Imported {
        document,
        warnings: warnings.into_lines(),
        animations,
        imported: groups
            .first()
            .map(|g| g.iter().map(|a| a.index()).collect())
            .unwrap_or_default(),
        mode: playback.mode,
    })
}

/// The default scene's nodes as our scene, with their meshes, skins and
/// morph targets.
fn build_scene(
    gltf: &gltf::Gltf,
    reader: &Reader,
    warnings: &mut Warnings,
) -> Result<BuiltScene, GltfError> {
    let path = reader.path;
    let mut builder = SceneBuilder::new(gltf, reader, warnings);
    let roots = scene_roots(gltf, path)?;
    builder.hierarchy(gltf, &roots)?;
    builder.bind_skins(gltf)?;
    if builder.scene.is_empty() {
        return Err(GltfError::invalid(path, "scene", "has no nodes"));
    }
    if builder.renamed > 0 {
        let n = builder.renamed;
        builder.warnings.add(format!(
            "{n} repeated or missing node names were made unique (`name.001`, ...)"
        ));
    }
    Ok(builder.finish())
}

/// The default scene's root nodes (the first scene's, or every node no
/// other holds); every node must have at most one parent.
fn scene_roots(gltf: &gltf::Gltf, path: &Path) -> Result<Vec<usize>, GltfError> {
    let mut parent: Vec<Option<usize>> = vec![None; gltf.nodes().len()];
    for node in gltf.nodes() {
        for child in node.children() {
            let c = child.index();
            if let Some(p) = parent[c] {
                return Err(GltfError::invalid(
                    path,
                    format!("nodes[{c}]"),
                    format!("is a child of both nodes[{p}] and nodes[{}]", node.index()),
                ));
            }
            if c == node.index() {
                return Err(GltfError::invalid(
                    path,
                    format!("nodes[{c}]"),
                    "is its own child",
                ));
            }
            parent[c] = Some(node.index());
        }
    }
    let roots: Vec<usize> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(s) => s.nodes().map(|n| n.index()).collect(),
        None => (0..parent.len()).filter(|&i| parent[i].is_none()).collect(),
    };
    for &r in &roots {
        if let Some(p) = parent[r] {
            return Err(GltfError::invalid(
                path,
                format!("nodes[{r}]"),
                format!("is a root of the scene and a child of nodes[{p}]"),
            ));
        }
    }
    Ok(roots)
}

/// A glTF mesh's primitives of one material, merged: the material, the
/// triangles, drawn from both sides, the skin's influences, the texture
/// coordinates per vertex and the morph targets (offsets in the file's
/// units).
type Part = (
    Option<usize>,
    Geometry,
    bool,
    Vec<Influence>,
    Vec<[f32; 2]>,
    Vec<MorphTarget>,
    Option<Vec<[f32; 4]>>,
);

impl SceneBuilder<'_> {
    fn unique(&mut self, base: &str) -> String {
        let name = self.scene.unique_name(base, &[]);
        if name != base {
            self.renamed += 1;
        }
        name
    }

    fn hierarchy(&mut self, gltf: &gltf::Gltf, roots: &[usize]) -> Result<(), GltfError> {
        let nodes: Vec<gltf::Node> = gltf.nodes().collect();
        // Depth-first, iteratively: (glTF node, our parent).
        let mut stack: Vec<(usize, Option<usize>)> =
            roots.iter().rev().map(|&r| (r, None)).collect();
        while let Some((g, parent)) = stack.pop() {
            if self.from_gltf[g].is_some() {
                return Err(GltfError::invalid(
                    self.path,
                    format!("nodes[{g}]"),
                    "is reached twice from the scene",
                ));
            }
            let node = &nodes[g];
            // Our export's root node drawing the skinned mesh of a node
            // with a parent: the mesh goes back onto that node.
            if parent.is_none()
                && let Some(target) = our_extras(node.extras())
                    .and_then(|v| v.get("mesh_of").and_then(Value::as_str).map(str::to_string))
                    .and_then(|n| self.scene.index_of(&n))
                && self.scene.nodes()[target].mesh.is_none()
                && let Some(m) = node.mesh()
            {
                let groups = self.mesh(&m, node.skin().map(|s| s.index()))?;
                if let Some(DrawnPart {
                    shape, material, ..
                }) = groups.into_iter().next()
                {
                    self.scene.set_mesh(target, Some(Mesh { shape, material }));
                    self.drawn_by[g].push(target);
                    self.fixed_weights(node, target)?;
                }
                continue;
            }
            let base = match node.name() {
                Some(n) if !n.is_empty() => n.to_string(),
                _ => {
                    self.renamed += 1;
                    format!("node{g}")
                }
            };
            let name = self.unique(&base);
            let (t, r, s) = trs(node, &name, self.path)?;
            let groups = match node.mesh() {
                Some(m) => self.mesh(&m, node.skin().map(|s| s.index()))?,
                None => Vec::new(),
            };
            let mut groups = groups.into_iter();
            let first = groups.next().map(
                |DrawnPart {
                     shape, material, ..
                 }| Mesh { shape, material },
            );
            let index = self
                .scene
                .add(&name, parent, first)
                .expect("unique names in depth-first order");
            self.from_gltf[g] = Some(index);
            self.curves.push(NodeCurves::fixed(t, r, s));
            if first.is_some() {
                self.drawn_by[g].push(index);
                self.fixed_weights(node, index)?;
            }
            for DrawnPart {
                shape,
                material,
                label,
            } in groups
            {
                let child = self.unique(&format!("{name}.{label}"));
                let c = self
                    .scene
                    .add(&child, Some(index), Some(Mesh { shape, material }))
                    .expect("unique names in depth-first order");
                self.curves
                    .push(NodeCurves::fixed(Vec3::ZERO, Quat::IDENTITY, Vec3::ONE));
                self.drawn_by[g].push(c);
                self.fixed_weights(node, c)?;
            }
            if node.camera().is_some_and(|c| {
                matches!(c.projection(), gltf::camera::Projection::Orthographic(_))
            }) {
                self.warnings
                    .add("orthographic cameras are not imported (only perspective ones)");
            }
            let children: Vec<usize> = node.children().map(|c| c.index()).collect();
            stack.extend(children.into_iter().rev().map(|c| (c, Some(index))));
        }
        Ok(())
    }

    /// The morph target weights our node `ours` (drawing glTF node
    /// `node`'s mesh) has where no animation drives them: the node's own
    /// (glTF's node.weights), else its mesh's.
    fn fixed_weights(&mut self, node: &gltf::Node, ours: usize) -> Result<(), GltfError> {
        let Some(morph) = self.scene.morph_of(ours) else {
            return Ok(());
        };
        let weights = match node.weights() {
            Some(w) if w.len() != morph.targets.len() => {
                return Err(GltfError::invalid(
                    self.path,
                    format!("nodes[{}].weights", node.index()),
                    format!(
                        "has {} weights, but its mesh has {} morph targets",
                        w.len(),
                        morph.targets.len()
                    ),
                ));
            }
            Some(w) => w.to_vec(),
            None => morph.weights.clone(),
        };
        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
            return Err(GltfError::invalid(
                self.path,
                format!("nodes[{}].weights[{i}]", node.index()),
                "is not a finite number",
            ));
        }
        self.curves[ours].weights = weights
            .into_iter()
            .map(|w| Channel::Fixed(Vec4::new(w, 0.0, 0.0, 0.0)))
            .collect();
        Ok(())
    }

    /// A primitive's morph targets: per target its POSITION offsets and
    /// NORMAL offsets (empty where the target has none), one per vertex.
    fn targets(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<MorphTarget>, GltfError> {
        let mut out = Vec::new();
        for (t, target) in prim.morph_targets().enumerate() {
            let read =
                |a: Option<gltf::Accessor>, what: &str| -> Result<Vec<[f32; 3]>, GltfError> {
                    let Some(a) = a else {
                        return Ok(Vec::new());
                    };
                    let role = format!("targets[{t}].{what} of {at}");
                    let ints = match what {
                        "POSITION" => self.allowed(Ints::NONE, Ints::SIGNED),
                        _ => self.allowed(Ints::NONE, Ints::SIGNED_NORMALIZED),
                    };
                    let v = self.reader.floats(&a, &role, Dimensions::Vec3, ints)?;
                    if v.len() / 3 != vertices {
                        return Err(GltfError::invalid(
                            self.path,
                            at,
                            format!(
                                "targets[{t}].{what} has {} elements, POSITION {vertices}",
                                v.len() / 3
                            ),
                        ));
                    }
                    Ok(v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
                };
            let mut positions = read(target.positions(), "POSITION")?;
            if positions.is_empty() {
                positions = vec![[0.0; 3]; vertices];
            }
            out.push(MorphTarget {
                name: format!("target{t}"),
                positions,
                normals: read(target.normals(), "NORMAL")?,
            });
        }
        Ok(out)
    }

    /// The (shape, material, label) groups a glTF mesh draws, read once
    /// for each skin it is drawn with (`skin`: a glTF skin's index).
    fn mesh(
        &mut self,
        mesh: &gltf::Mesh,
        skin: Option<usize>,
    ) -> Result<Vec<DrawnPart>, GltfError> {
        if let Some(done) = self.meshes.get(&(mesh.index(), skin)) {
            return Ok(done.clone());
        }
        let mut groups: Vec<Part> = Vec::new();
        for prim in mesh.primitives() {
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
            let Some(g) = self.primitive(&prim, &at)? else {
                continue;
            };
            let targets = self.targets(&prim, &at, g.vertices.len())?;
            let tangents = self.tangents(&prim, &at, g.vertices.len())?;
            if prim.morph_targets().any(|t| t.tangents().is_some()) {
                self.warnings.add(
                    "morph targets' TANGENT offsets are not imported (positions and normals are)",
                );
            }
            let influences = match skin {
                Some(_) => self.influences(&prim, &at, g.vertices.len())?,
                None => Vec::new(),
            };
            let uvs = self.uvs(&prim, &at, g.vertices.len())?;
            let key = prim.material().index();
            if let Some((.., first, _)) = groups.first()
                && first.len() != targets.len()
            {
                return Err(GltfError::invalid(
                    self.path,
                    &at,
                    format!(
                        "has {} morph targets, the mesh's first primitive {}",
                        targets.len(),
                        first.len()
                    ),
                ));
            }
            match groups.iter_mut().find(|(k, ..)| *k == key) {
                Some((_, into, _, inf, into_uvs, into_targets, into_tangents)) => {
                    // Tangents from the file where every primitive has them.
                    *into_tangents = match (into_tangents.take(), tangents) {
                        (Some(mut a), Some(b)) => {
                            a.extend(b);
                            Some(a)
                        }
                        _ => None,
                    };
                    let (had, adds) = (into.vertices.len(), g.vertices.len());
                    let base = had as u32;
                    into.vertices.extend_from_slice(&g.vertices);
                    into.indices.extend(g.indices.iter().map(|i| i + base));
                    inf.extend(influences);
                    // Coordinates for all or none of the vertices.
                    match (into_uvs.is_empty(), uvs.is_empty()) {
                        (true, true) => {}
                        (false, true) => into_uvs.resize(had + adds, [0.0; 2]),
                        (true, false) => {
                            into_uvs.resize(had, [0.0; 2]);
                            into_uvs.extend(uvs);
                        }
                        (false, false) => into_uvs.extend(uvs),
                    }
                    for (into, t) in into_targets.iter_mut().zip(targets) {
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
                None => groups.push((
                    key,
                    g,
                    prim.material().double_sided(),
                    influences,
                    uvs,
                    targets,
                    tangents,
                )),
            }
        }
        let hint = our_extras(mesh.extras())
            .and_then(|v| v.get("shape").and_then(Value::as_str).map(str::to_string))
            .and_then(|s| Shape::ALL.into_iter().find(|b| b.name() == s));
        let name = mesh
            .name()
            .map_or_else(|| format!("mesh{}", mesh.index()), str::to_string);
        let single = groups.len() == 1;
        let mut out = Vec::new();
        let all_materials: Vec<gltf::Material> = mesh.primitives().map(|p| p.material()).collect();
        let names: Vec<String> = ours_or_blender_target_names(mesh);
        let defaults = mesh.weights().map(<[f32]>::to_vec);
        for (k, (key, g, two_sided, influences, uvs, mut targets, tangents)) in
            groups.into_iter().enumerate()
        {
            let gltf_material = all_materials.iter().find(|m| m.index() == key);
            let material = gltf_material
                .map(|m| self.material(m))
                .unwrap_or_else(|| Material::new(Shader::Lambert));
            let (texture, normal_map) = match gltf_material {
                Some(m) if material.shader == Shader::Lambert => {
                    (self.base_color(m)?, self.normal_map(m)?)
                }
                _ => (None, None),
            };
            // A normal map needs coordinates to be read at: the mesh's one
            // set (the base colour's, where it has one).
            let sets_differ = match gltf_material {
                Some(m) => UvRead::of(m, self.path)?.normal_map_reads_others,
                None => false,
            };
            let normal_map = normal_map.filter(|_| {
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
            });
            let shape = match hint {
                Some(s)
                    if single
                        && skin.is_none()
                        && texture.is_none()
                        && normal_map.is_none()
                        && targets.is_empty()
                        && same_geometry(&g, geometry::shape(s)) =>
                {
                    ShapeRef::Builtin(s)
                }
                _ => {
                    let mesh_name = if single {
                        name.clone()
                    } else {
                        format!("{name}.{k}")
                    };
                    let mut custom = CustomMesh::normalized(&mesh_name, g, two_sided);
                    if texture.is_some() || normal_map.is_some() {
                        // Texture coordinates only with a texture to look up.
                        let uvs = if uvs.is_empty() {
                            vec![[0.0; 2]; custom.geometry.vertices.len()]
                        } else {
                            uvs
                        };
                        custom = custom.textured(uvs, texture.clone());
                    }
                    if let Some(map) = normal_map {
                        let tangents = tangents.unwrap_or_else(|| {
                            geometry::tangents_of(&custom.geometry, &custom.uvs)
                        });
                        custom = custom.normal_mapped(map, tangents);
                    }
                    if !targets.is_empty() {
                        let weights = match &defaults {
                            Some(w) if w.len() != targets.len() => {
                                return Err(GltfError::invalid(
                                    self.path,
                                    format!("meshes[{}].weights", mesh.index()),
                                    format!(
                                        "has {} weights for {} morph targets",
                                        w.len(),
                                        targets.len()
                                    ),
                                ));
                            }
                            Some(w) => w.clone(),
                            None => vec![0.0; targets.len()],
                        };
                        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
                            return Err(GltfError::invalid(
                                self.path,
                                format!("meshes[{}].weights[{i}]", mesh.index()),
                                "is not a finite number",
                            ));
                        }
                        for (t, name) in targets.iter_mut().zip(&names) {
                            t.name = name.clone();
                        }
                        custom = custom.morphed(Morph { targets, weights });
                    }
                    let index = self.scene.add_mesh(custom);
                    if let Some(skin) = skin {
                        self.skinned.push(PendingSkin {
                            mesh: index,
                            skin,
                            influences,
                        });
                    }
                    ShapeRef::Custom(index)
                }
            };
            let label = all_materials
                .iter()
                .find(|m| m.index() == key)
                .and_then(|m| m.name())
                .map_or_else(|| format!("material{k}"), str::to_string);
            out.push(DrawnPart {
                shape,
                material,
                label,
            });
        }
        self.meshes.insert((mesh.index(), skin), out.clone());
        Ok(out)
    }

    /// The integer types an attribute may hold: core glTF's, or
    /// KHR_mesh_quantization's where the file uses it.
    fn allowed(&self, core: Ints, quantized: Ints) -> Ints {
        if self.quantized { quantized } else { core }
    }

    /// A primitive's texture coordinates, one pair per vertex, as its
    /// material's textures read them ([`UvRead::of`]); none without.
    fn uvs(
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
        let ints = self.allowed(Ints::NORMALIZED, Ints::SMALL);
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

    /// A primitive's TANGENT (xyz unit, w ±1), one per vertex; None where
    /// it has none.
    fn tangents(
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
            self.allowed(Ints::NONE, Ints::SIGNED_NORMALIZED),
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

    /// A skinned primitive's joints and weights per vertex: JOINTS_0 and
    /// WEIGHTS_0, and JOINTS_1/WEIGHTS_1 where there are more than four,
    /// folded to the four largest (renormalised). A vertex with no weight
    /// at all is an error.
    fn influences(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<Influence>, GltfError> {
        let mut sets = Vec::new();
        for set in 0..2 {
            let (j, w) = (
                prim.get(&gltf::Semantic::Joints(set)),
                prim.get(&gltf::Semantic::Weights(set)),
            );
            let (j, w) = match (j, w) {
                (Some(j), Some(w)) => (j, w),
                (None, None) => break,
                _ => {
                    return Err(GltfError::invalid(
                        self.path,
                        at,
                        format!("has only one of JOINTS_{set} and WEIGHTS_{set}"),
                    ));
                }
            };
            let joints = self.reader.joints(&j, &format!("JOINTS_{set} of {at}"))?;
            let weights = self.reader.floats(
                &w,
                &format!("WEIGHTS_{set} of {at}"),
                Dimensions::Vec4,
                Ints::NORMALIZED,
            )?;
            for (name, n) in [("JOINTS", joints.len()), ("WEIGHTS", weights.len())] {
                if n / 4 != vertices {
                    return Err(GltfError::invalid(
                        self.path,
                        at,
                        format!("{name}_{set} has {} elements, POSITION {vertices}", n / 4),
                    ));
                }
            }
            sets.push((joints, weights));
        }
        if sets.is_empty() {
            return Err(GltfError::invalid(
                self.path,
                at,
                "is drawn by a skinned node but has no JOINTS_0 and WEIGHTS_0",
            ));
        }
        (0..vertices)
            .map(|v| {
                let pairs = sets
                    .iter()
                    .flat_map(|(j, w)| (0..4).map(move |k| (j[v * 4 + k] as u16, w[v * 4 + k])));
                Influence::strongest(pairs).ok_or_else(|| {
                    GltfError::invalid(
                        self.path,
                        at,
                        format!("vertex {v} has no positive joint weight"),
                    )
                })
            })
            .collect()
    }

    /// Gives each skinned mesh its skin, now that every joint has its name.
    fn bind_skins(&mut self, gltf: &gltf::Gltf) -> Result<(), GltfError> {
        for PendingSkin {
            mesh,
            skin,
            influences,
        } in std::mem::take(&mut self.skinned)
        {
            let skin = gltf.skins().nth(skin).expect("a skin the file has");
            let at = format!("skins[{}]", skin.index());
            let mut joints = Vec::new();
            for j in skin.joints() {
                let Some(ours) = self.from_gltf[j.index()] else {
                    return Err(GltfError::invalid(
                        self.path,
                        &at,
                        format!("joint nodes[{}] is not in the scene", j.index()),
                    ));
                };
                joints.push(self.scene.nodes()[ours].name.clone());
            }
            if joints.is_empty() || joints.len() > u16::MAX as usize {
                return Err(GltfError::invalid(
                    self.path,
                    &at,
                    format!("has {} joints; 1 to {} are allowed", joints.len(), u16::MAX),
                ));
            }
            let inverse_bind = match skin.inverse_bind_matrices() {
                Some(a) => {
                    let m = self.reader.floats(
                        &a,
                        &format!("inverseBindMatrices of {at}"),
                        Dimensions::Mat4,
                        Ints::NONE,
                    )?;
                    if m.len() / 16 < joints.len() {
                        return Err(GltfError::invalid(
                            self.path,
                            &at,
                            format!(
                                "{} inverse bind matrices for {} joints",
                                m.len() / 16,
                                joints.len()
                            ),
                        ));
                    }
                    m.chunks(16)
                        .take(joints.len())
                        .map(Mat4::from_cols_slice)
                        .collect()
                }
                None => vec![Mat4::IDENTITY; joints.len()],
            };
            // Weightless slots were dropped by `Influence::strongest` (their
            // joint is 0, which every skin has), so every joint here weighs.
            if let Some(bad) = influences
                .iter()
                .flat_map(|i| i.joints)
                .find(|&j| j as usize >= joints.len())
            {
                return Err(GltfError::invalid(
                    self.path,
                    &at,
                    format!(
                        "a vertex names joint {bad}, but the skin has {}",
                        joints.len()
                    ),
                ));
            }
            self.scene.set_skin(
                mesh,
                Skin {
                    joints,
                    inverse_bind,
                    influences,
                },
            );
        }
        Ok(())
    }

    /// A primitive's triangles; None (warned) for points and lines.
    fn primitive(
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
            self.allowed(Ints::NONE, Ints::SMALL),
        )?;
        let n = positions.len() / 3;
        let normals = match prim.get(&gltf::Semantic::Normals) {
            Some(a) => {
                let v = self.reader.floats(
                    &a,
                    &format!("NORMAL of {at}"),
                    Dimensions::Vec3,
                    self.allowed(Ints::NONE, Ints::SIGNED_NORMALIZED),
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

/// The names of a mesh's morph targets where the file gives them: the
/// `targetNames` of the mesh's extras (Blender's exporter and three.js
/// both use it), else none.
fn ours_or_blender_target_names(mesh: &gltf::Mesh) -> Vec<String> {
    mesh.extras()
        .as_ref()
        .and_then(|raw| serde_json::from_str::<Value>(raw.get()).ok())
        .and_then(|v| v.get("targetNames").cloned())
        .and_then(|v| serde_json::from_value::<Vec<String>>(v).ok())
        .unwrap_or_default()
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

/// A node's translation, rotation and scale; a matrix is decomposed, and
/// one that T·R·S cannot hold is an error.
fn trs(node: &gltf::Node, name: &str, path: &Path) -> Result<(Vec3, Quat, Vec3), GltfError> {
    let fail = |why| GltfError::Matrix {
        path: path.to_path_buf(),
        node: name.to_string(),
        why,
    };
    match node.transform() {
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let r = Quat::from_array(rotation);
            let r = if r.length() > 1e-6 {
                r.normalize()
            } else {
                Quat::IDENTITY
            };
            Ok((Vec3::from(translation), r, Vec3::from(scale)))
        }
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            if !m.is_finite() {
                return Err(fail("is not finite"));
            }
            if (m.row(3) - Vec4::W).abs().max_element() > 1e-6 {
                return Err(fail("is projective (its last row is not 0 0 0 1)"));
            }
            if m.determinant().abs() < 1e-12 {
                return Err(fail("is singular (a zero scale)"));
            }
            let (s, r, t) = m.to_scale_rotation_translation();
            let back = Mat4::from_scale_rotation_translation(s, r, t);
            let size = m.abs().to_cols_array().into_iter().fold(1f32, f32::max);
            if (back - m)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0f32, f32::max)
                > 1e-4 * size
            {
                return Err(fail("has shear"));
            }
            Ok((t, r.normalize(), s))
        }
    }
}
