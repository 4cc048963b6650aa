//! The document as glTF 2.0: hierarchy, meshes, materials and one animation
//! that a viewer plays exactly as `inbetween sample` samples it.
//!
//! - Every node keeps its frame-0 translation, rotation and scale.
//! - Geometry is shared: one set of accessors per shape (built-in or the
//!   scene's own); a glTF mesh per shape and material pair points at it.
//!   The scene's own meshes are written in their original coordinates (the
//!   `placement` folded back into the vertices), so a viewer, and our own
//!   import, see them where they were and the node hierarchy stays ours.
//! - Translation and scale: `LINEAR` in linear mode; in cubic mode
//!   `CUBICSPLINE`, whose Hermite tangents are our Catmull-Rom's: per key and
//!   segment, the unit-segment tangent divided by the segment's duration
//!   (glTF multiplies it back), so on uneven keys a key's in- and
//!   out-tangents differ. Rotation: `LINEAR` (slerp), the quaternions made
//!   sign-continuous so even a viewer that does not take the shorter arc
//!   takes ours. glTF holds the last key, as we do.

mod buffer;
mod schema;

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use serde_json::{Map, Value, json};

use super::{EXTRAS_KEY, GltfError};
use crate::anim::curve::{Interpolation, KeyShape, RotationCurve, Tangents, chord_scales};
use crate::anim::document::Document;
use crate::anim::rotation::{angle_between, slerp};
use crate::anim::scene::Transform;
use crate::anim::timeline::Timeline;
use crate::common::geometry::{self, Filter, Texture, Wrap};
use crate::common::material::{Material, Shader, ShaderRegistry, ShapeRef};
use buffer::{Builder, glb_file, gltf_file};
use schema::{ARRAY_BUFFER, Animation, Channel, Node, Root, Sampler, Target};

/// Which container to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// JSON with the buffer embedded as a base64 data URI: one file.
    Gltf,
    /// Binary glTF: the JSON and the buffer in one container.
    Glb,
}

impl Format {
    /// By the file's extension (`.gltf` or `.glb`, any case).
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

/// The glTF of a document and its one binary buffer (not yet referenced by
/// a URI).
pub struct Exported {
    root: Root,
    bin: Vec<u8>,
}

impl Exported {
    /// The bytes of a `.gltf` or `.glb` file.
    pub fn to_bytes(self, format: Format) -> Vec<u8> {
        match format {
            Format::Gltf => gltf_file(self.root, &self.bin),
            Format::Glb => glb_file(&self.root, self.bin),
        }
    }
}

/// Writes `doc` to `path` as `.gltf` or `.glb` (by its extension),
/// atomically; `mode` picks LINEAR or CUBICSPLINE for translation and scale.
pub fn save(doc: &Document, path: &Path, mode: Interpolation) -> Result<(), GltfError> {
    save_with(doc, path, mode, Curves::Exact)
}

/// How the animation's curves go out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curves {
    /// As few keys as reproduce ours exactly: LINEAR, CUBICSPLINE with our
    /// tangents, slerp rotations (what the glTF spec's sampler plays).
    Exact,
    /// A LINEAR key at every frame, sampled from our curves: what plays the
    /// same in importers that ignore CUBICSPLINE tangents or lerp
    /// quaternion components (Blender's), exact at every frame.
    Baked,
}

/// [`save`], with the curves written as `curves` says.
pub fn save_with(
    doc: &Document,
    path: &Path,
    mode: Interpolation,
    curves: Curves,
) -> Result<(), GltfError> {
    let format = Format::of(path).ok_or_else(|| GltfError::Unsupported {
        path: path.to_path_buf(),
        detail: "the output must end in .gltf or .glb".into(),
    })?;
    let bytes = export_with(doc, mode, curves).to_bytes(format);
    crate::common::atomic_file::write_atomically(path, |f| f.write_all(&bytes)).map_err(|source| {
        GltfError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// The glTF of a document; `mode` picks how translation and scale are
/// interpolated (rotation is always LINEAR, i.e. slerp).
pub fn export(doc: &Document, mode: Interpolation) -> Exported {
    export_with(doc, mode, Curves::Exact)
}

/// [`export`], with the curves written as `curves` says.
pub fn export_with(doc: &Document, mode: Interpolation, curves: Curves) -> Exported {
    let tl = &doc.timeline;
    let scene = tl.scene();
    let mut b = Builder::default();
    let mut meshes = Meshes::default();
    let first = tl.rest();
    let rotations = rotation_tracks(tl);

    let mut nodes: Vec<Node> = Vec::with_capacity(scene.len());
    // Skinned meshes of nodes that have a parent, drawn from extra root nodes.
    let mut lifted: Vec<Node> = Vec::new();
    // Per node, the glTF node that draws its mesh (what weights target):
    // the node itself, or (as `!lifted`) its lifted one.
    let mut draws_at: Vec<usize> = (0..scene.len()).collect();
    for (i, node) in scene.nodes().iter().enumerate() {
        // Frame 0's weights, where they are not the mesh's own.
        let weights = scene
            .morph_of(i)
            .map(|m| (tl.keyframe(0).expect("frame 0").weights(i), &m.weights))
            .filter(|(w, own)| w != own)
            .map(|(w, _)| w.to_vec());
        let (t, q) = (first[i], rotations[i][0]);
        let mut mesh = node
            .mesh
            .and_then(|m| meshes.mesh(&mut b, doc, m.shape, &m.material));
        let mut skin = node.mesh.and_then(|m| meshes.skin(&mut b, doc, m.shape));
        // A skinned mesh ignores its node's transform, and glTF validators
        // warn where it has a parent (whose transform looks as if it should
        // move it): such a mesh is drawn by a root node of its own that our
        // import folds back onto its node (extras `mesh_of`).
        let mut own_weights = weights;
        if skin.is_some() && node.parent.is_some() {
            draws_at[i] = !lifted.len();
            lifted.push(Node {
                name: format!("{} (skinned mesh)", node.name),
                translation: None,
                rotation: None,
                scale: None,
                mesh: mesh.take(),
                skin: skin.take(),
                weights: own_weights.take(),
                children: Vec::new(),
                extras: Some(json!({ EXTRAS_KEY: { "mesh_of": node.name } })),
            });
        }
        nodes.push(Node {
            name: node.name.clone(),
            translation: (t.translation != Vec3::ZERO).then(|| t.translation.to_array()),
            rotation: (q != Quat::IDENTITY).then(|| q.to_array()),
            scale: (t.scale != Vec3::ONE).then(|| t.scale.to_array()),
            mesh,
            skin,
            weights: own_weights,
            children: scene.children(Some(i)).collect(),
            extras: None,
        });
    }
    let mut roots: Vec<usize> = scene.children(None).collect();
    roots.extend(nodes.len()..nodes.len() + lifted.len());
    for at in &mut draws_at {
        if *at >= scene.len() {
            *at = nodes.len() + !*at;
        }
    }
    nodes.extend(lifted);

    // A channel that never changes is left to the node's own value, the
    // played clip's frame 0; another clip's is written unless it is that.
    let write = |b: &mut Builder, clip: &Timeline, rotations: &[Vec<Quat>]| {
        let base = (!std::ptr::eq(clip, tl)).then_some(first);
        let targets = WeightTargets {
            draws_at: &draws_at,
            own: base.map(|_| tl),
        };
        match curves {
            Curves::Exact => animation(b, clip, mode, rotations, base, &targets),
            Curves::Baked => baked_animation(b, clip, mode, base, &targets),
        }
    };
    // One glTF animation per clip, named after it (the clip the timeline
    // plays first); without clips, one.
    let mut animations: Vec<Animation> = Vec::new();
    let names = doc.clip_names();
    if names.is_empty() {
        animations.extend(write(&mut b, tl, &rotations));
    }
    for (i, name) in names.iter().enumerate() {
        let other;
        let (clip_tl, clip_rotations) = if i == doc.clips.active {
            (tl, None)
        } else {
            let mut d = doc.clone();
            if d.play_clip(name).is_err() {
                continue; // a clip the timeline cannot hold (none in a loaded file)
            }
            other = d.timeline;
            (&other, Some(rotation_tracks(&other)))
        };
        let r = clip_rotations.as_deref().unwrap_or(&rotations);
        // Every clip is written, a still one too: its name must survive.
        let mut a = write(&mut b, clip_tl, r).unwrap_or_else(|| still_animation(&mut b, clip_tl));
        // Marked as a clip: our import keeps it one even when it drives
        // other channels than the rest (which would merge them).
        a.extras[EXTRAS_KEY]["clip"] = json!(true);
        a.extras[EXTRAS_KEY]["length"] = json!(clip_tl.length());
        animations.push(Animation {
            name: name.clone(),
            ..a
        });
    }
    // The played clip first (an importer plays the first), the rest in order.
    if let Some(i) = animations
        .iter()
        .position(|a| Some(a.name.as_str()) == doc.active_clip())
    {
        animations[..=i].rotate_right(1);
    }

    let mut scene_extras = Map::new();
    scene_extras.insert("fps".into(), json!(tl.fps()));
    scene_extras.insert("length".into(), json!(tl.length()));
    if let Some(c) = &doc.camera {
        scene_extras.insert("camera".into(), json!(c));
    }
    if let Some(l) = &doc.light {
        scene_extras.insert("light".into(), json!(l));
    }
    if let Some(sky) = &doc.sky {
        scene_extras.insert("sky".into(), json!(sky));
    }
    let root = Root {
        asset: json!({ "version": "2.0", "generator": concat!("inbetween ", env!("CARGO_PKG_VERSION")) }),
        scene: 0,
        scenes: vec![
            json!({ "name": "Scene", "nodes": roots, "extras": { EXTRAS_KEY: scene_extras } }),
        ],
        nodes,
        meshes: meshes.json,
        materials: meshes.materials,
        textures: meshes.textures,
        images: meshes.images,
        samplers: meshes.samplers,
        skins: meshes.skins,
        animations,
        buffers: b.buffers(),
        buffer_views: b.views,
        accessors: b.accessors,
    };
    Exported { root, bin: b.bin }
}

// ---- meshes and materials -------------------------------------------------

/// A material's identity in the export: two of ours with the same key are
/// one glTF material.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct MaterialKey {
    shader: Shader,
    /// Its parameters' bits.
    params: [u32; 16],
    /// Drawn from both sides.
    two_sided: bool,
    /// The base-colour texture, a glTF texture index.
    base_color_texture: Option<usize>,
    /// The normal map: a glTF texture index and its scale's bits.
    normal_map: Option<(usize, u32)>,
}

#[derive(Default)]
struct Meshes {
    /// The accessors of each shape written so far.
    geometry: HashMap<ShapeRef, Option<ShapeAccessors>>,
    /// The glTF skin of each skinned mesh written so far.
    skin_of: HashMap<u32, usize>,
    /// The morph targets of each custom mesh written so far: per target
    /// its POSITION offsets' accessor and its NORMAL offsets' (if any).
    targets_of: HashMap<u32, Vec<(usize, Option<usize>)>>,
    skins: Vec<Value>,
    by_pair: HashMap<(ShapeRef, MaterialKey), usize>,
    by_material: HashMap<MaterialKey, usize>,
    json: Vec<Value>,
    materials: Vec<Value>,
    /// The glTF texture of each of our textures written so far (by address).
    texture_of: HashMap<*const Texture, usize>,
    textures: Vec<Value>,
    images: Vec<Value>,
    samplers: Vec<Value>,
}

impl Meshes {
    /// The glTF texture of `t` (its image as PNG in the buffer, its
    /// sampler), written once.
    fn texture(&mut self, b: &mut Builder, t: &std::sync::Arc<Texture>) -> usize {
        if let Some(&i) = self.texture_of.get(&std::sync::Arc::as_ptr(t)) {
            return i;
        }
        let mut png = crate::formats::keyframe::meshes::png_of(t);
        let length = png.len();
        png.resize(length.div_ceil(4) * 4, 0);
        let view = b.view(png.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]), None);
        b.views[view].byte_length = length;
        self.images
            .push(json!({ "name": t.name, "bufferView": view, "mimeType": "image/png" }));
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => 10497,
            Wrap::MirroredRepeat => 33648,
            Wrap::ClampToEdge => 33071,
        };
        let s = t.sampler;
        let mag = match s.magnify {
            Filter::Nearest => 9728,
            Filter::Linear => 9729,
        };
        let min = match (s.minify, s.mipmaps) {
            (Filter::Nearest, false) => 9728,
            (Filter::Linear, false) => 9729,
            (Filter::Nearest, true) => 9986,
            (Filter::Linear, true) => 9987,
        };
        self.samplers.push(json!({
            "magFilter": mag, "minFilter": min, "wrapS": wrap(s.wrap_u), "wrapT": wrap(s.wrap_v),
        }));
        self.textures.push(json!({
            "source": self.images.len() - 1, "sampler": self.samplers.len() - 1,
        }));
        let index = self.textures.len() - 1;
        self.texture_of.insert(std::sync::Arc::as_ptr(t), index);
        index
    }

    /// The glTF mesh drawing `shape` with `material`; None for an empty mesh.
    fn mesh(
        &mut self,
        b: &mut Builder,
        doc: &Document,
        shape: ShapeRef,
        material: &Material,
    ) -> Option<usize> {
        let scene = doc.timeline.scene();
        let two_sided = match shape {
            ShapeRef::Builtin(s) => s == crate::common::material::Shape::Plane,
            ShapeRef::Custom(c) => scene.meshes()[c as usize].two_sided,
        };
        let texture = match shape {
            ShapeRef::Custom(c) if material.shader == Shader::Lambert => {
                let m = &scene.meshes()[c as usize];
                m.texture
                    .as_ref()
                    .filter(|_| !m.uvs.is_empty())
                    .map(|t| self.texture(b, t))
            }
            _ => None,
        };
        let normal_map = match shape {
            ShapeRef::Custom(c) if material.shader == Shader::Lambert => {
                let m = &scene.meshes()[c as usize];
                m.normal_map
                    .as_ref()
                    .filter(|_| !m.uvs.is_empty())
                    .map(|n| (self.texture(b, &n.texture), n.scale.to_bits()))
            }
            _ => None,
        };
        let key = MaterialKey {
            shader: material.shader,
            params: material.params.map(f32::to_bits),
            two_sided,
            base_color_texture: texture,
            normal_map,
        };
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
        } = (*self
            .geometry
            .entry(shape)
            .or_insert_with(|| write_geometry(b, doc, shape)))?;
        let next = self.materials.len();
        let mat = *self.by_material.entry(key).or_insert(next);
        if mat == next {
            let mut m = material_json(material, two_sided);
            if let Some(t) = texture {
                m["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": t });
            }
            if let Some((t, scale)) = normal_map {
                m["normalTexture"] = json!({ "index": t, "scale": f32::from_bits(scale) });
            }
            self.materials.push(m);
        }
        let mut attributes = json!({ "POSITION": position, "NORMAL": normal });
        if let Some(uv) = uv.filter(|_| texture.is_some() || normal_map.is_some()) {
            attributes["TEXCOORD_0"] = json!(uv);
        }
        if let Some(t) = tangent.filter(|_| normal_map.is_some()) {
            attributes["TANGENT"] = json!(t);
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
}

impl Meshes {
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

    /// The glTF skin of a node drawing `shape`, if the shape is a skinned
    /// mesh: its joints (our nodes keep their indices in the export) and
    /// inverse bind matrices, written once per mesh.
    fn skin(&mut self, b: &mut Builder, doc: &Document, shape: ShapeRef) -> Option<usize> {
        let ShapeRef::Custom(c) = shape else {
            return None;
        };
        if let Some(&s) = self.skin_of.get(&c) {
            return Some(s);
        }
        let scene = doc.timeline.scene();
        let skin = scene.meshes()[c as usize].skin.as_ref()?;
        let joints: Vec<usize> = skin
            .joints
            .iter()
            .map(|j| scene.index_of(j))
            .collect::<Option<_>>()?;
        let matrices: Vec<f32> = skin
            .inverse_bind
            .iter()
            .flat_map(Mat4::to_cols_array)
            .collect();
        let ibm = b.floats(&matrices, 16, None, false);
        self.skins
            .push(json!({ "joints": joints, "inverseBindMatrices": ibm }));
        let index = self.skins.len() - 1;
        self.skin_of.insert(c, index);
        Some(index)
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
}

/// Writes a shape's vertices and triangles: a custom mesh back in its own
/// coordinates, every normal of unit length (glTF requires it).
fn write_geometry(b: &mut Builder, doc: &Document, shape: ShapeRef) -> Option<ShapeAccessors> {
    let (g, placement, skin, uvs, tangents) = match shape {
        ShapeRef::Builtin(s) => (geometry::shape(s), Mat4::IDENTITY, None, &[][..], &[][..]),
        ShapeRef::Custom(c) => {
            let m = &doc.timeline.scene().meshes()[c as usize];
            let tangents = if m.normal_map.is_some() {
                &m.tangents[..]
            } else {
                &[]
            };
            (
                &m.geometry,
                m.placement,
                m.skin.as_ref(),
                &m.uvs[..],
                tangents,
            )
        }
    };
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
    })
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * t).clamp(0.0, 1.0))
}

fn scale(c: [f32; 3], s: f32) -> [f32; 3] {
    c.map(|v| (v * s).clamp(0.0, 1.0))
}

/// What a PBR viewer can show of one of our materials: glTF's
/// metallic-roughness factors (metallic is always 0).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PbrFactors {
    base_color: [f32; 3],
    emissive: [f32; 3],
    roughness: f32,
}

/// The PBR factors that look most like a material's shader. A parameter
/// the shader lacks (its table can be edited while the program runs)
/// counts as mid grey, or 1.
fn pbr_factors(m: &Material) -> PbrFactors {
    let c = |name: &str| -> [f32; 3] {
        match m.get(name) {
            Some(&[r, g, b]) => [r, g, b],
            _ => [0.5; 3],
        }
    };
    let s = |name: &str| m.get(name).map_or(1.0, |v| v[0]);
    const BLACK: [f32; 3] = [0.0; 3];
    let (base_color, emissive, roughness) = match m.shader {
        // Blinn-Phong exponent to a GGX roughness: α² ≈ 2 / (n + 2).
        Shader::Lambert => (
            c("color"),
            BLACK,
            (2.0 / (s("shininess") + 2.0)).sqrt().sqrt(),
        ),
        Shader::Fire | Shader::Flame => {
            let flame = mix(c("color2"), c("color1"), 0.5);
            (flame, scale(flame, s("intensity").min(1.0)), 1.0)
        }
        Shader::Clouds => (mix(c("sky"), c("cloud"), s("coverage")), BLACK, 0.9),
        Shader::Marble => (mix(c("base"), c("vein"), 0.2), BLACK, 0.3),
        Shader::Lava => (
            mix(c("hot"), c("crust"), s("crust_amount")),
            scale(
                c("hot"),
                (1.0 - s("crust_amount")) * (s("glow") * 0.5).min(1.0),
            ),
            0.8,
        ),
        Shader::Plasma => (
            mix(c("core"), c("color"), 0.5),
            scale(c("color"), (s("rim") * 0.5).min(1.0)),
            0.5,
        ),
    };
    PbrFactors {
        base_color,
        emissive,
        roughness,
    }
}

fn material_json(m: &Material, two_sided: bool) -> Value {
    let PbrFactors {
        base_color: base,
        emissive,
        roughness,
    } = pbr_factors(m);
    let mut out = json!({
        "name": m.shader.name(),
        "pbrMetallicRoughness": {
            "baseColorFactor": [base[0], base[1], base[2], 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": roughness.clamp(0.0, 1.0),
        },
        "extras": { EXTRAS_KEY: { "shader": m.shader.name(), "params": m.params_json_in(ShaderRegistry::builtin()) } },
    });
    if emissive != [0.0; 3] {
        out["emissiveFactor"] = json!(emissive);
    }
    if two_sided {
        out["doubleSided"] = json!(true);
    }
    out
}

// ---- the animation --------------------------------------------------------

/// Every node's rotation at each of its keys, as quaternions from our Euler
/// conversion, each the sign nearer the one before (q and −q are the same
/// rotation), so consecutive keys are never more than a half turn apart
/// in 4D and a plain slerp between them takes the shorter arc, as ours does.
fn rotation_tracks(tl: &Timeline) -> Vec<Vec<Quat>> {
    (0..tl.scene().len())
        .map(|node| {
            let mut track: Vec<Quat> = Vec::with_capacity(tl.node_frames(node).len());
            for t in node_keys(tl, node) {
                let mut q = t.rotation();
                if let Some(prev) = track.last()
                    && prev.dot(q) < 0.0
                {
                    q = -q;
                }
                track.push(q);
            }
            track
        })
        .collect()
}

/// Node `node`'s transforms at its own keys, in frame order.
fn node_keys(tl: &Timeline, node: usize) -> impl Iterator<Item = Transform> + '_ {
    tl.node_frames(node).iter().map(move |&f| {
        *tl.keyframe(f)
            .and_then(|k| k.transform(node))
            .expect("a node's own key holds it")
    })
}

/// Largest angle (radians) between our squad and the slerp through the
/// frames [`dense_rotations`] keeps, at any frame.
pub const SQUAD_TOLERANCE: f32 = 2e-5;

/// A node's rotation under squad (cubic mode) as frames and quaternions for
/// glTF's LINEAR: every keyframe, and in each segment between keys the
/// fewest evenly spread frames (1, 2, 4, … parts, up to every frame) with
/// which slerp between them stays within [`SQUAD_TOLERANCE`] of our squad at
/// every frame. Signs follow each other, as in [`rotation_tracks`].
fn dense_rotations(tl: &Timeline, node: usize) -> (Vec<u32>, Vec<Quat>) {
    let at = |f: u32| tl.sample_node(node, f, Interpolation::Cubic).rotation;
    let keys = tl.node_frames(node);
    let mut frames = vec![0];
    for pair in keys.windows(2) {
        let (f0, f1) = (pair[0], pair[1]);
        let ours: Vec<Quat> = (f0..=f1).map(at).collect();
        let gap = f1 - f0;
        let mut parts = 1;
        let pick = |parts: u32| -> Vec<u32> {
            let mut v: Vec<u32> = (0..=parts).map(|j| f0 + (j * gap) / parts).collect();
            v.dedup();
            v
        };
        let fits = |kept: &[u32]| {
            kept.windows(2).all(|w| {
                let (a, b) = (ours[(w[0] - f0) as usize], ours[(w[1] - f0) as usize]);
                (w[0]..=w[1]).all(|f| {
                    let t = (f - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(slerp(a, b, t), ours[(f - f0) as usize]) <= SQUAD_TOLERANCE
                })
            })
        };
        while parts < gap && !fits(&pick(parts)) {
            parts = (parts * 2).min(gap);
        }
        frames.extend(pick(parts).into_iter().skip(1));
    }
    let mut track: Vec<Quat> = Vec::with_capacity(frames.len());
    for &f in &frames {
        let mut q = at(f);
        if let Some(prev) = track.last()
            && prev.dot(q) < 0.0
        {
            q = -q;
        }
        track.push(q);
    }
    (frames, track)
}

/// Hermite tangents that make glTF's CUBICSPLINE our Catmull-Rom: for each
/// key, (in-tangent, out-tangent) in value per second.
///
/// For the segment from key k to k+1 our curve is the cubic Hermite with
/// unit-segment tangents M1 = −a·P0 + (a − ½)·P1 + ½·P2 and
/// M2 = −½·P1 + (½ − b)·P2 + b·P3 on the control keys (k−1, k, k+1, k+2;
/// the spec repeats an end key where there is none), with a and b half of
/// [`chord_scales`]: ½ for the spec's uniform tangents, h/(2·h0) and
/// h/(2·h3) for time-aware ones (see
/// [`crate::anim::curve::time_aware_weights`]). glTF evaluates
/// p(s) = h00·v_k + h10·td·b_k + h01·v_{k+1} + h11·td·a_{k+1}, with td the
/// segment's duration in seconds, so b_k = M1 / td and a_{k+1} = M2 / td.
fn cubic_tangents(
    values: &[Vec3],
    frames: &[u32],
    times: &[f32],
    tangents: Tangents,
    shapes: &[KeyShape],
) -> Vec<(Vec3, Vec3)> {
    let n = values.len();
    let mut out = vec![(Vec3::ZERO, Vec3::ZERO); n];
    for k in 0..n.saturating_sub(1) {
        let (i0, i1, i2, i3) = (k.saturating_sub(1), k, k + 1, (k + 2).min(n - 1));
        let (from, to) = (&shapes[i1], &shapes[i2]);
        let (r0, r3) = chord_scales(
            [i0, i1, i2, i3].map(|i| frames[i]),
            tangents == Tangents::TimeAware,
        );
        if !(from.is_smooth() && to.is_smooth()) {
            // Kochanek-Bartels: each chord's share as the keys' shapes say
            // (crate::anim::curve::tcb_weights), time-aware chords as slopes.
            let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
            let (a, b) = from.outgoing();
            let (c, d) = to.incoming();
            let m1 = (p1 - p0) * (a * r0) + (p2 - p1) * b;
            let m2 = (p2 - p1) * c + (p3 - p2) * (d * r3);
            let td = times[k + 1] - times[k];
            out[k].1 = m1 / td;
            out[k + 1].0 = m2 / td;
            continue;
        }
        // Catmull-Rom: half of each end chord (exactly ½ for uniform tangents).
        let (a, b) = (0.5 * r0, 0.5 * r3);
        let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
        let m1 = -a * p0 + (a - 0.5) * p1 + 0.5 * p2;
        let m2 = -0.5 * p1 + (0.5 - b) * p2 + b * p3;
        let td = times[k + 1] - times[k];
        out[k].1 = m1 / td;
        out[k + 1].0 = m2 / td;
    }
    out
}

/// A node's keys for glTF with its holds made exact: after each held key
/// that is more than a frame before the next, one more key at the frame
/// before the next, with the held value (no frame falls between it and the
/// next key, so what glTF does there is never seen).
struct KeysWithHoldEnds {
    frames: Vec<u32>,
    /// Per key of `frames`: the key of the node it stands for, and whether
    /// it is the added end of a hold.
    from: Vec<(usize, bool)>,
}

impl KeysWithHoldEnds {
    fn new(frames: &[u32], shapes: &[KeyShape]) -> KeysWithHoldEnds {
        let mut out = KeysWithHoldEnds {
            frames: Vec::with_capacity(frames.len()),
            from: Vec::with_capacity(frames.len()),
        };
        for (k, &f) in frames.iter().enumerate() {
            out.frames.push(f);
            out.from.push((k, false));
            if shapes[k].hold
                && let Some(&next) = frames.get(k + 1)
                && next > f + 1
            {
                out.frames.push(next - 1);
                out.from.push((k, true));
            }
        }
        out
    }

    /// Values per key of `frames` from the node's values per key.
    fn values<T: Clone>(&self, values: &[T]) -> Vec<T> {
        self.from.iter().map(|&(k, _)| values[k].clone()).collect()
    }

    /// CUBICSPLINE (in-tangent, value, out-tangent) per key from the node's
    /// values and tangents: flat across a hold, then a straight line to the
    /// next key in the frame before it.
    fn tangents(
        &self,
        values: &[Vec3],
        tangents: &[(Vec3, Vec3)],
        fps: f32,
    ) -> Vec<(Vec3, Vec3, Vec3)> {
        let mut out: Vec<(Vec3, Vec3, Vec3)> = self
            .from
            .iter()
            .map(|&(k, added)| match added {
                false => (tangents[k].0, values[k], tangents[k].1),
                true => (Vec3::ZERO, values[k], (values[k + 1] - values[k]) * fps),
            })
            .collect();
        for i in 0..out.len() {
            if self.from[i].1 {
                out[i - 1].2 = Vec3::ZERO;
                out[i + 1].0 = out[i].2;
            }
        }
        out
    }
}

/// Where morph target weights go in an export: per node, the glTF node
/// that draws its mesh; and for a clip other than the played one, the
/// played timeline, whose frame-0 weights the nodes hold (a clip's channel
/// that never leaves them is left out).
struct WeightTargets<'a> {
    draws_at: &'a [usize],
    own: Option<&'a Timeline>,
}

impl WeightTargets<'_> {
    /// Node `node`'s weights where no channel drives them, given the
    /// clip's own first ones.
    fn own<'a>(&'a self, node: usize, first: &'a [f32]) -> &'a [f32] {
        match self.own {
            Some(tl) => tl.keyframe(0).expect("frame 0").weights(node),
            None => first,
        }
    }
}

/// glTF's layout of a weights output: per key all the targets' values
/// (with CUBICSPLINE: all in-tangents, all values, all out-tangents).
fn weights_output(per_key: &[Vec<Vec<f32>>]) -> Vec<f32> {
    per_key.iter().flatten().flatten().copied().collect()
}

/// A node's weights as CUBICSPLINE (in-tangents, values, out-tangents per
/// key), our Catmull-Rom or Kochanek-Bartels curve exactly: the targets
/// three at a time through [`cubic_tangents`] and [`KeysWithHoldEnds::tangents`], whose
/// arithmetic is per component.
fn cubic_weights(
    values: &[Vec<f32>],
    gltf_keys: &KeysWithHoldEnds,
    frames: &[u32],
    times: &[f32],
    tl: &Timeline,
    shapes: &[KeyShape],
) -> Vec<Vec<Vec<f32>>> {
    let targets = values.first().map_or(0, Vec::len);
    let mut out = vec![vec![vec![0.0; targets]; 3]; gltf_keys.frames.len()];
    for start in (0..targets).step_by(3) {
        let lane = |v: &Vec<f32>| {
            Vec3::from_array([0, 1, 2].map(|k| v.get(start + k).copied().unwrap_or(0.0)))
        };
        let packed: Vec<Vec3> = values.iter().map(lane).collect();
        let tangents = cubic_tangents(&packed, frames, times, tl.tangents(), shapes);
        for (key, (a, v, o)) in gltf_keys
            .tangents(&packed, &tangents, tl.fps())
            .into_iter()
            .enumerate()
        {
            for k in 0..3.min(targets - start) {
                out[key][0][start + k] = a[k];
                out[key][1][start + k] = v[k];
                out[key][2][start + k] = o[k];
            }
        }
    }
    out
}

/// One baked channel's output: the glTF node and property it drives, the
/// values at every frame (`width` floats each), and whether they never
/// change from the node's own (then it is left out).
struct BakedOutput {
    node: usize,
    path: &'static str,
    values: Vec<f32>,
    width: usize,
    constant: bool,
}

/// Every node's channels sampled at every frame from 0 to the last
/// keyframe, as LINEAR keys (quaternions sign-matched frame to frame, so a
/// component lerp between two keys takes the short way); a channel that
/// never changes is left to the node's own value.
fn baked_animation(
    b: &mut Builder,
    tl: &Timeline,
    mode: Interpolation,
    base: Option<&[Transform]>,
    targets: &WeightTargets,
) -> Option<Animation> {
    let last = tl.last_frame();
    if last == 0 {
        return None;
    }
    let fps = tl.fps();
    let samples: Vec<Vec<crate::anim::Sample>> = (0..=last).map(|f| tl.sample(f, mode)).collect();
    let times: Vec<f32> = (0..=last).map(|f| f as f32 / fps).collect();
    let input = b.floats(&times, 1, None, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for node in 0..tl.scene().len() {
        let t: Vec<Vec3> = samples.iter().map(|s| s[node].translation).collect();
        let sc: Vec<Vec3> = samples.iter().map(|s| s[node].scale).collect();
        let mut q: Vec<Quat> = samples.iter().map(|s| s[node].rotation).collect();
        for i in 1..q.len() {
            if q[i].dot(q[i - 1]) < 0.0 {
                q[i] = -q[i];
            }
        }
        // Left out: a channel that never changes and is the node's own value.
        let own = base.map(|b| b[node]);
        let mut outputs = vec![
            BakedOutput {
                node,
                path: "translation",
                values: t.iter().flat_map(|v| v.to_array()).collect(),
                width: 3,
                constant: t.iter().all(|v| *v == t[0]) && own.is_none_or(|o| o.translation == t[0]),
            },
            BakedOutput {
                node,
                path: "rotation",
                values: q.iter().flat_map(|v| v.to_array()).collect(),
                width: 4,
                constant: q.iter().all(|v| *v == q[0]) && own.is_none(),
            },
            BakedOutput {
                node,
                path: "scale",
                values: sc.iter().flat_map(|v| v.to_array()).collect(),
                width: 3,
                constant: sc.iter().all(|v| *v == sc[0]) && own.is_none_or(|o| o.scale == sc[0]),
            },
        ];
        if tl.scene().morph_of(node).is_some() {
            let w: Vec<Vec<f32>> = (0..=last).map(|f| tl.node_weights(node, f, mode)).collect();
            let constant = w.iter().all(|v| v[..] == *targets.own(node, &w[0]));
            outputs.push(BakedOutput {
                node: targets.draws_at[node],
                path: "weights",
                values: weights_output(&[w]),
                width: 1,
                constant,
            });
        }
        for BakedOutput {
            node,
            path,
            values,
            width,
            constant,
        } in outputs
        {
            if constant {
                continue;
            }
            let output = b.floats(&values, width, None, false);
            samplers.push(Sampler {
                input,
                output,
                interpolation: "LINEAR",
            });
            channels.push(Channel {
                sampler: samplers.len() - 1,
                target: Target { node, path },
            });
        }
    }
    if channels.is_empty() {
        return None;
    }
    Some(Animation {
        name: "animation".into(),
        samplers,
        channels,
        extras: json!({ EXTRAS_KEY: { "interpolation": "linear", "baked": true } }),
    })
}

/// A clip that holds still: one STEP key of the first node's translation at
/// its frame 0 (glTF wants an animation to have a channel), so the clip and
/// its name survive export.
fn still_animation(b: &mut Builder, tl: &Timeline) -> Animation {
    let t = tl.rest()[0].translation;
    let input = b.floats(&[0.0], 1, None, true);
    let output = b.floats(&t.to_array(), 3, None, false);
    Animation {
        name: String::new(),
        samplers: vec![Sampler {
            input,
            output,
            interpolation: "STEP",
        }],
        channels: vec![Channel {
            sampler: 0,
            target: Target {
                node: 0,
                path: "translation",
            },
        }],
        extras: json!({}),
    }
}

fn animation(
    b: &mut Builder,
    tl: &Timeline,
    mode: Interpolation,
    rotations: &[Vec<Quat>],
    base: Option<&[Transform]>,
    targets: &WeightTargets,
) -> Option<Animation> {
    if tl.frames().len() < 2 {
        return None; // one keyframe: a still scene, all in the nodes
    }
    let fps = tl.fps();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    // Key times are shared by the channels of the nodes keyed at the same
    // frames (every node, where every keyframe holds every node).
    let mut inputs: HashMap<Vec<u32>, usize> = HashMap::new();
    let mut channel =
        |b: &mut Builder, node, path, output: Vec<f32>, width, interpolation, frames: &[u32]| {
            let input = *inputs.entry(frames.to_vec()).or_insert_with(|| {
                let times: Vec<f32> = frames.iter().map(|&f| f as f32 / fps).collect();
                b.floats(&times, 1, None, true)
            });
            let output = b.floats(&output, width, None, false);
            samplers.push(Sampler {
                input,
                output,
                interpolation,
            });
            channels.push(Channel {
                sampler: samplers.len() - 1,
                target: Target { node, path },
            });
        };
    for node in 0..tl.scene().len() {
        let frames = tl.node_frames(node);
        let times: Vec<f32> = frames.iter().map(|&f| f as f32 / fps).collect();
        let keys: Vec<Transform> = node_keys(tl, node).collect();
        let shapes: Vec<KeyShape> = frames
            .iter()
            .map(|&f| tl.keyframe(f).expect("its own key").shape(node))
            .collect();
        // A held key keeps its value up to the frame before the next key:
        // one more key there makes that exact at every frame.
        let gltf_keys = KeysWithHoldEnds::new(frames, &shapes);
        for (path, get) in [
            ("translation", (|t| t.translation) as fn(&Transform) -> Vec3),
            ("scale", |t| t.scale),
        ] {
            let values: Vec<Vec3> = keys.iter().map(get).collect();
            let own = base.map_or(values[0], |b| get(&b[node]));
            if values.iter().all(|v| *v == own) {
                continue; // constant: the node's own value says it
            }
            let (output, how) = match mode {
                Interpolation::Linear => (
                    gltf_keys
                        .values(&values)
                        .iter()
                        .flat_map(|v| v.to_array())
                        .collect(),
                    "LINEAR",
                ),
                Interpolation::Cubic => {
                    let tangents = cubic_tangents(&values, frames, &times, tl.tangents(), &shapes);
                    (
                        gltf_keys
                            .tangents(&values, &tangents, fps)
                            .iter()
                            .flat_map(|&(a, v, o)| [a, v, o])
                            .flat_map(|v| v.to_array())
                            .collect(),
                        "CUBICSPLINE",
                    )
                }
            };
            channel(b, node, path, output, 3, how, &gltf_keys.frames);
        }
        let track = &gltf_keys.values(&rotations[node]);
        let own = base.map_or(keys[0].rotation_deg, |b| b[node].rotation_deg);
        if keys.iter().any(|k| k.rotation_deg != own) {
            if mode == Interpolation::Cubic && tl.rotation_curve() == RotationCurve::Squad {
                // glTF has no squad: its LINEAR slerp through enough of our frames.
                let (frames, track) = dense_rotations(tl, node);
                let output = track.iter().flat_map(|q| q.to_array()).collect();
                channel(b, node, "rotation", output, 4, "LINEAR", &frames);
            } else {
                let output = track.iter().flat_map(|q| q.to_array()).collect();
                channel(b, node, "rotation", output, 4, "LINEAR", &gltf_keys.frames);
            }
        }
        if tl.scene().morph_of(node).is_some() {
            let values: Vec<Vec<f32>> = frames
                .iter()
                .map(|&f| tl.keyframe(f).expect("its own key").weights(node).to_vec())
                .collect();
            if values
                .iter()
                .any(|v| v[..] != *targets.own(node, &values[0]))
            {
                let (output, how) = match mode {
                    Interpolation::Linear => {
                        (weights_output(&[gltf_keys.values(&values)]), "LINEAR")
                    }
                    Interpolation::Cubic => (
                        weights_output(&cubic_weights(
                            &values, &gltf_keys, frames, &times, tl, &shapes,
                        )),
                        "CUBICSPLINE",
                    ),
                };
                let at = targets.draws_at[node];
                channel(b, at, "weights", output, 1, how, &gltf_keys.frames);
            }
        }
    }
    if channels.is_empty() {
        return None;
    }
    let how = match mode {
        Interpolation::Linear => "linear",
        Interpolation::Cubic => "cubic",
    };
    Some(Animation {
        name: "animation".into(),
        samplers,
        channels,
        extras: json!({ EXTRAS_KEY: {
            "interpolation": how,
            "tangents": tl.tangents(),
            "rotation": tl.rotation_curve(),
        } }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine;

    fn material(shader: Shader, params: &[(&str, &[f32])]) -> Material {
        let mut m = Material::new(shader);
        for (name, v) in params {
            m.set(name, v).unwrap();
        }
        m
    }

    /// A material's PBR factors as (base colour, emission, roughness).
    fn look(m: &Material) -> ([f32; 3], [f32; 3], f32) {
        let f = pbr_factors(m);
        (f.base_color, f.emissive, f.roughness)
    }

    fn near(a: [f32; 3], b: [f32; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6)
    }

    /// Each shader's base colour, emission and roughness, from parameters
    /// chosen so every term shows (values worked by hand).
    #[test]
    fn each_shader_looks_as_its_parameters_say() {
        let lambert = material(
            Shader::Lambert,
            &[("color", &[0.2, 0.4, 0.6]), ("shininess", &[30.0])],
        );
        let (base, glow, rough) = look(&lambert);
        // α = (2 / (30 + 2))^½, roughness = α^½ = (1/16)^¼.
        assert!(near(base, [0.2, 0.4, 0.6]) && glow == [0.0; 3]);
        assert!((rough - 0.5).abs() < 1e-6, "{rough}");

        for shader in [Shader::Fire, Shader::Flame] {
            let dim = material(
                shader,
                &[
                    ("color1", &[1.0, 0.5, 0.0]),
                    ("color2", &[0.0, 0.5, 1.0]),
                    ("intensity", &[0.5]),
                ],
            );
            let (base, glow, rough) = look(&dim);
            assert!(near(base, [0.5, 0.5, 0.5]), "{base:?}");
            assert!(near(glow, [0.25, 0.25, 0.25]), "{glow:?}");
            assert_eq!(rough, 1.0);
            let bright = material(shader, &[("intensity", &[3.0])]);
            let (base, glow, _) = look(&bright);
            assert!(near(glow, base), "emission at most the colour");
        }

        let clouds = material(
            Shader::Clouds,
            &[
                ("sky", &[0.0, 0.0, 1.0]),
                ("cloud", &[1.0, 1.0, 1.0]),
                ("coverage", &[0.25]),
            ],
        );
        assert_eq!(look(&clouds), ([0.25, 0.25, 1.0], [0.0; 3], 0.9));

        let marble = material(
            Shader::Marble,
            &[("base", &[0.0, 0.0, 0.0]), ("vein", &[1.0, 0.5, 0.0])],
        );
        let (base, glow, rough) = look(&marble);
        assert!(near(base, [0.2, 0.1, 0.0]) && glow == [0.0; 3] && rough == 0.3);

        let lava = material(
            Shader::Lava,
            &[
                ("hot", &[1.0, 0.5, 0.0]),
                ("crust", &[0.0, 0.0, 0.0]),
                ("crust_amount", &[0.25]),
                ("glow", &[1.0]),
            ],
        );
        let (base, glow, rough) = look(&lava);
        assert!(near(base, [0.75, 0.375, 0.0]), "{base:?}");
        // (1 − 0.25) · min(1 · 0.5, 1) of the molten colour.
        assert!(near(glow, [0.375, 0.1875, 0.0]), "{glow:?}");
        assert_eq!(rough, 0.8);
        let molten = material(Shader::Lava, &[("glow", &[4.0]), ("crust_amount", &[0.0])]);
        let (_, glow, _) = look(&molten);
        assert!(near(glow, molten.get("hot").unwrap().try_into().unwrap()));

        let plasma = material(
            Shader::Plasma,
            &[
                ("core", &[1.0, 1.0, 1.0]),
                ("color", &[0.0, 0.0, 1.0]),
                ("rim", &[1.0]),
            ],
        );
        let (base, glow, rough) = look(&plasma);
        assert!(near(base, [0.5, 0.5, 1.0]) && near(glow, [0.0, 0.0, 0.5]));
        assert_eq!(rough, 0.5);
        let strong = material(Shader::Plasma, &[("rim", &[3.0])]);
        let (_, glow, _) = look(&strong);
        assert!(near(glow, strong.get("color").unwrap().try_into().unwrap()));
    }

    /// Squad through two keys is a slerp: the export keeps only the keys;
    /// through three uneven ones it needs frames between, but not all.
    #[test]
    fn squad_is_written_with_the_fewest_frames_that_keep_it() {
        use crate::anim::scene::Scene;
        let mut scene = Scene::new();
        scene.add("spun", None, None).unwrap();
        let turned = |deg: [f32; 3]| Transform {
            rotation_deg: Vec3::from(deg),
            ..Transform::default()
        };
        let mut tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
        tl.set_length(80);
        tl.set_rotation_curve(RotationCurve::Squad);
        tl.key_nodes(40, &[(0, turned([0.0, 40.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert_eq!(frames, [0, 40]);
        assert_eq!(track.len(), 2);
        // Turning a little faster after frame 40.
        tl.key_nodes(80, &[(0, turned([0.0, 82.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert!(frames.len() > 3 && frames.len() < 81, "{frames:?}");
        assert!(frames.contains(&40) && frames.contains(&80));
        // What was kept plays within the tolerance at every frame.
        for (f, q) in frames.windows(2).zip(track.windows(2)) {
            for g in f[0]..=f[1] {
                let t = (g - f[0]) as f32 / (f[1] - f[0]) as f32;
                let ours = tl.sample_node(0, g, Interpolation::Cubic).rotation;
                assert!(angle_between(slerp(q[0], q[1], t), ours) <= SQUAD_TOLERANCE * 1.01);
            }
        }
        // The second segment evenly in a power of two of parts, and the
        // fewest: half as many would leave a frame beyond the tolerance.
        let parts = frames.iter().filter(|&&f| f > 40).count() as u32;
        assert!(parts.is_power_of_two() && parts > 1, "{frames:?}");
        let spread = |parts: u32| (0..=parts).map(move |j| 40 + j * 40 / parts);
        assert!(spread(parts).eq(frames.iter().copied().filter(|&f| f >= 40)));
        let half: Vec<u32> = spread(parts / 2).collect();
        let worst = half
            .windows(2)
            .flat_map(|w| {
                let (a, b) = (
                    tl.sample_node(0, w[0], Interpolation::Cubic).rotation,
                    tl.sample_node(0, w[1], Interpolation::Cubic).rotation,
                );
                let tl = &tl;
                (w[0]..=w[1]).map(move |g| {
                    let t = (g - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(
                        slerp(a, b, t),
                        tl.sample_node(0, g, Interpolation::Cubic).rotation,
                    )
                })
            })
            .fold(0.0f32, f32::max);
        assert!(worst > SQUAD_TOLERANCE, "{parts} parts: {worst}");
    }

    /// A baked rotation's quaternions each take the sign nearer the one
    /// before: a spin past half a turn, whose key is stored the other way
    /// round, never jumps to −q (where importers lerp components, that
    /// would swing the long way through the identity).
    #[test]
    fn baked_rotations_never_flip_sign() {
        let mut doc = Document::new_scene();
        doc.timeline.set_length(10);
        let spun = Transform {
            rotation_deg: Vec3::new(0.0, 350.0, 0.0),
            ..Transform::default()
        };
        doc.timeline.key_nodes(10, &[(0, spun)]).unwrap();
        let text = export_with(&doc, Interpolation::Linear, Curves::Baked).to_bytes(Format::Gltf);
        let json: Value = serde_json::from_slice(&text).unwrap();
        let uri = json["buffers"][0]["uri"].as_str().unwrap();
        let bin = base64::engine::general_purpose::STANDARD
            .decode(uri.split_once(",").unwrap().1)
            .unwrap();
        let anim = &json["animations"][0];
        let channel = anim["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["target"]["path"] == "rotation")
            .expect("a rotation channel");
        let sampler = &anim["samplers"][channel["sampler"].as_u64().unwrap() as usize];
        let acc = &json["accessors"][sampler["output"].as_u64().unwrap() as usize];
        let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
        let count = acc["count"].as_u64().unwrap() as usize;
        assert_eq!(count, 11, "a key every frame");
        let q: Vec<Quat> = (0..count)
            .map(|i| {
                let f = |k: usize| {
                    let at = start + (i * 4 + k) * 4;
                    f32::from_le_bytes(bin[at..at + 4].try_into().unwrap())
                };
                Quat::from_xyzw(f(0), f(1), f(2), f(3))
            })
            .collect();
        for w in q.windows(2) {
            assert!(w[0].dot(w[1]) > 0.9, "{} then {}", w[0], w[1]);
        }
        // Each is the rotation the timeline plays there.
        for (f, q) in q.iter().enumerate() {
            let ours = doc
                .timeline
                .sample_node(0, f as u32, Interpolation::Linear)
                .rotation;
            assert!(angle_between(*q, ours) < 1e-5, "frame {f}");
        }
    }

    #[test]
    fn mixes_and_scales_stay_in_the_unit_range() {
        assert_eq!(
            mix([0.0, 1.0, 0.5], [1.0, 0.0, 0.5], 0.25),
            [0.25, 0.75, 0.5]
        );
        assert_eq!(mix([0.0; 3], [1.0; 3], 2.0), [1.0; 3]);
        assert_eq!(mix([0.0; 3], [1.0; 3], -1.0), [0.0; 3]);
        assert_eq!(scale([0.5, 0.25, 1.0], 2.0), [1.0, 0.5, 1.0]);
        assert_eq!(scale([0.5; 3], -1.0), [0.0; 3]);
    }

    /// A material's glTF: its look's factors, its own shader and
    /// parameters in the extras, emission only where there is some.
    #[test]
    fn a_material_writes_its_look_and_its_own_parameters() {
        let lambert = material(Shader::Lambert, &[("color", &[0.2, 0.4, 0.6])]);
        let j = material_json(&lambert, false);
        assert_eq!(j["name"], "lambert");
        let f = &j["pbrMetallicRoughness"]["baseColorFactor"];
        assert_eq!(f.as_array().unwrap().len(), 4);
        assert!((f[1].as_f64().unwrap() - 0.4).abs() < 1e-6 && f[3] == 1.0);
        assert_eq!(j["pbrMetallicRoughness"]["metallicFactor"], 0.0);
        assert!(j.get("emissiveFactor").is_none() && j.get("doubleSided").is_none());
        assert_eq!(j["extras"][EXTRAS_KEY]["shader"], "lambert");
        let params = &j["extras"][EXTRAS_KEY]["params"];
        assert!((params["shininess"].as_f64().unwrap() - 32.0).abs() < 1e-6);
        assert!(params["color"].is_array());
        let fire = material(Shader::Fire, &[]);
        let j = material_json(&fire, true);
        assert!(j["emissiveFactor"].is_array() && j["doubleSided"] == true);
        assert_eq!(j["extras"][EXTRAS_KEY]["params"]["world_up"], false);
    }
}
