//! The mesh registry's data before it goes to the device: every shape at
//! each level of detail and the scene's own meshes, packed into one vertex
//! and one index list, the skinned and morphed meshes' influence records,
//! one surface record per vertex, and which images (and sets of them) the
//! meshes' textures need. Plain data, no Vulkan.

use std::sync::Arc;

use glam::Vec3;

use crate::common::geometry::{self, CustomMesh, Geometry, Texture, Vertex};
use crate::common::material::Shape;
use crate::render::lod::{LEVELS, LOD_SEGMENTS, area_scale};
use crate::render::ranges::{MeshRange, MorphRange, SkinRange};
use crate::render::texture::MAPS;

/// Bytes of one vertex's influence in the storage buffer: four joint
/// indices (uint) and four weights (float), as `Influence` in
/// glsl/instance.glsl.
pub const INFLUENCE_BYTES: usize = 32;

/// Floats of one vertex's surface record: the tangent (xyz, and the
/// bitangent's sign), the texture coordinates, the normal map's scale, one
/// unused, and the vertex colour (glsl/common.glsl's `Surface`, 48 bytes).
pub const SURFACE_FLOATS: usize = 12;

/// The surface of a vertex without any: no tangent, no coordinates, and a
/// colour whose alpha of -1 says there is none (exactly white in the
/// shaders, glsl/surface.glsl's `vertex_color`).
pub const PLAIN_SURFACE: [f32; SURFACE_FLOATS] =
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, -1.0];

/// The textures one mesh draws with, in set 2's binding order (base colour,
/// normal map, metal/rough, occlusion, emissive), each an index into
/// [`Packed::images`] (None: the white texel, or for the normal map the
/// flat one).
pub type TextureSet = [Option<usize>; MAPS];

/// Every mesh of one upload, as the registry's buffers hold it.
#[derive(Debug, Default)]
pub struct Packed {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    /// The influence records ([`INFLUENCE_BYTES`] each) of the skinned
    /// meshes' vertices and of the morph targets.
    pub influences: Vec<u8>,
    /// One per vertex of `vertices` (zeros for meshes without).
    pub surfaces: Vec<[f32; SURFACE_FLOATS]>,
    /// Each image once per use: a base colour or emission is sRGB (true),
    /// a normal, metal/rough or occlusion map linear.
    pub images: Vec<(Arc<Texture>, bool)>,
    /// Each set of images some mesh draws with, once.
    pub sets: Vec<TextureSet>,
    /// Each shape at each level of detail.
    pub builtin: [[MeshRange; LEVELS]; Shape::ALL.len()],
    /// The scene's meshes, in order.
    pub custom: Vec<MeshRange>,
}

impl Packed {
    /// The six shapes at every level, then `custom`.
    pub fn new(custom: &[Arc<CustomMesh>]) -> Packed {
        let mut p = Packed::default();
        p.builtin = Shape::ALL.map(|s| p.shape_levels(s));
        p.custom = custom.iter().map(|m| p.custom_mesh(m)).collect();
        if p.influences.is_empty() {
            p.influences = vec![0; INFLUENCE_BYTES];
        }
        p.surfaces.resize(p.vertices.len().max(1), PLAIN_SURFACE);
        p
    }

    /// Appends `g`'s vertices and indices; where they went.
    fn add(&mut self, g: &Geometry, two_sided: bool) -> MeshRange {
        let radius = g
            .vertices
            .iter()
            .map(|v| Vec3::from(v.position).length())
            .fold(0.0f32, f32::max);
        let r = MeshRange {
            first_index: self.indices.len() as u32,
            index_count: g.indices.len() as u32,
            vertex_offset: self.vertices.len() as i32,
            two_sided,
            // a hair over, against rounding in the shader's transform
            radius: radius * (1.0 + 1e-5),
            skin: None,
            morph: None,
            texture: None,
        };
        self.vertices.extend_from_slice(&g.vertices);
        self.indices.extend_from_slice(&g.indices);
        r
    }

    /// A shape at each level of detail: the curved ones coarser level by
    /// level (a sphere's scaled to keep its outline's area), the others the
    /// same at every level.
    fn shape_levels(&mut self, s: Shape) -> [MeshRange; LEVELS] {
        let full = self.add(geometry::shape(s), s == Shape::Plane);
        let mut levels = [full; LEVELS];
        if geometry::is_curved(s) {
            for (level, &segments) in levels.iter_mut().zip(&LOD_SEGMENTS).skip(1) {
                let mut g = geometry::generate_with(s, segments);
                let k = area_scale(s, segments);
                for v in &mut g.vertices {
                    v.position = (Vec3::from(v.position) * k).into();
                }
                *level = self.add(&g, false);
            }
        }
        // Culling tests every level against the sphere of level 0: the
        // largest of them.
        let radius = levels.iter().map(|l| l.radius).fold(0.0, f32::max);
        levels.map(|l| MeshRange { radius, ..l })
    }

    /// One of the scene's meshes: its geometry, surfaces, textures, skin
    /// and morph targets.
    fn custom_mesh(&mut self, m: &CustomMesh) -> MeshRange {
        let mut range = self.add(&m.geometry, m.two_sided);
        self.surfaces
            .resize(range.vertex_offset as usize, PLAIN_SURFACE);
        self.surfaces
            .extend((0..m.geometry.vertices.len()).map(|v| surface(m, v)));
        let set = self.texture_set(m);
        if set != [None; MAPS] {
            let at = self.sets.iter().position(|s| *s == set).unwrap_or_else(|| {
                self.sets.push(set);
                self.sets.len() - 1
            });
            range.texture = Some(at as u32);
        }
        if let Some(skin) = &m.skin {
            range.skin = Some(SkinRange {
                first: (self.influences.len() / INFLUENCE_BYTES) as u32,
                joints: skin.joints.len() as u32,
            });
            for i in &skin.influences {
                self.influences
                    .extend(i.joints.iter().flat_map(|&j| (j as u32).to_le_bytes()));
                self.influences
                    .extend(i.weights.iter().flat_map(|w| w.to_le_bytes()));
            }
        }
        if let Some(morph) = &m.morph {
            let n = m.geometry.vertices.len();
            range.morph = Some(MorphRange {
                first: (self.influences.len() / INFLUENCE_BYTES) as u32,
                targets: morph.targets.len() as u32,
                vertices: n as u32,
            });
            for t in &morph.targets {
                for v in 0..n {
                    let normal = t.normals.get(v).copied().unwrap_or([0.0; 3]);
                    for d in [t.positions[v], normal] {
                        self.influences
                            .extend(d.iter().chain(&[0.0]).flat_map(|f| f.to_le_bytes()));
                    }
                }
            }
        }
        range
    }

    /// The images `m` draws with, each added once per use.
    fn texture_set(&mut self, m: &CustomMesh) -> TextureSet {
        let maps = &m.maps;
        [
            m.texture.as_ref().map(|t| (t, true)),
            m.normal_map.as_ref().map(|n| (&n.texture, false)),
            maps.metal_rough.as_ref().map(|t| (t, false)),
            maps.occlusion.as_ref().map(|t| (t, false)),
            maps.emissive.as_ref().map(|t| (t, true)),
        ]
        .map(|map| map.map(|(t, srgb)| self.image(t, srgb)))
    }

    /// The index of `t` used as sRGB colour or not, added when new.
    fn image(&mut self, t: &Arc<Texture>, srgb: bool) -> usize {
        match self
            .images
            .iter()
            .position(|(u, s)| Arc::ptr_eq(u, t) && *s == srgb)
        {
            Some(i) => i,
            None => {
                self.images.push((t.clone(), srgb));
                self.images.len() - 1
            }
        }
    }

    /// The vertex buffer's bytes: each vertex's position and normal.
    pub fn vertex_bytes(&self) -> Vec<u8> {
        self.vertices
            .iter()
            .flat_map(|v| {
                v.position
                    .iter()
                    .chain(&v.normal)
                    .flat_map(|f| f.to_le_bytes())
            })
            .collect()
    }

    /// The index buffer's bytes.
    pub fn index_bytes(&self) -> Vec<u8> {
        self.indices.iter().flat_map(|i| i.to_le_bytes()).collect()
    }

    /// The surface buffer's bytes.
    pub fn surface_bytes(&self) -> Vec<u8> {
        self.surfaces
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect()
    }
}

/// Vertex `v` of `m` as the vertex shader reads its surface.
fn surface(m: &CustomMesh, v: usize) -> [f32; SURFACE_FLOATS] {
    let uv = m.uvs.get(v).copied().unwrap_or([0.0; 2]);
    let (t, scale) = match &m.normal_map {
        Some(n) => (m.tangents.get(v).copied().unwrap_or([0.0; 4]), n.scale),
        None => ([0.0; 4], 0.0),
    };
    let [r, g, b, a] = m.colors.get(v).copied().unwrap_or([1.0, 1.0, 1.0, -1.0]);
    [t[0], t[1], t[2], t[3], uv[0], uv[1], scale, 0.0, r, g, b, a]
}
