//! The mesh registry: the six shapes' geometry (see [`crate::common::geometry`])
//! and the scene's own meshes, uploaded together to one device-local vertex
//! buffer and one index buffer. A draw names its mesh by [`ShapeRef`].

use std::sync::Arc;

use ash::vk;
use glam::Vec3;

use super::context::Context;
use super::error::{Context as _, Result};
use super::lod::{LEVELS, LOD_SEGMENTS, area_scale};
use super::memory::Buffer;
use super::ranges::{MeshLookup, MeshRange, MorphRange, SkinRange};
use super::texture::GpuTexture;
use crate::common::geometry::{self, CustomMesh, Geometry, Texture, Vertex};
use crate::common::material::{Shape, ShapeRef};

/// Bytes of one vertex's influence in the storage buffer: four joint
/// indices (uint) and four weights (float), as `Influence` in
/// glsl/instance.glsl.
pub const INFLUENCE_BYTES: usize = 32;

/// Every shape, and the scene's meshes, in device-local memory.
pub struct Meshes {
    pub vertices: Buffer,
    pub indices: Buffer,
    /// The skinned meshes' joints and weights per vertex, and the morph
    /// targets' offsets, read by the vertex shaders (one unused entry when
    /// no mesh is skinned or morphed).
    pub influences: Buffer,
    /// Per vertex of `vertices`, its surface record (glsl/common.glsl's
    /// `Surface`): texture coordinates, the tangent and the normal map's
    /// scale (zeros where a mesh has none), read by mesh.vert.
    pub uvs: Buffer,
    /// The meshes' textures, their white and flat texels, and the sets
    /// (set 2) draws bind.
    textures: Textures,
    /// Unique to this upload: a frame's descriptors point at its buffers.
    pub id: u64,
    builtin: [[MeshRange; LEVELS]; Shape::ALL.len()],
    custom: Vec<MeshRange>,
    /// Which meshes `custom` holds (compared by identity).
    uploaded: Vec<Arc<CustomMesh>>,
}

impl Meshes {
    pub fn new(
        ctx: &Context,
        custom: &[Arc<CustomMesh>],
        texture_layout: vk::DescriptorSetLayout,
    ) -> Result<Meshes> {
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut add = |g: &Geometry, two_sided: bool| {
            let radius = g
                .vertices
                .iter()
                .map(|v| Vec3::from(v.position).length())
                .fold(0.0f32, f32::max);
            let r = MeshRange {
                first_index: indices.len() as u32,
                index_count: g.indices.len() as u32,
                vertex_offset: vertices.len() as i32,
                two_sided,
                // a hair over, against rounding in the shader's transform
                radius: radius * (1.0 + 1e-5),
                skin: None,
                morph: None,
                texture: None,
            };
            vertices.extend_from_slice(&g.vertices);
            indices.extend_from_slice(&g.indices);
            r
        };
        let builtin = Shape::ALL.map(|s| {
            let full = add(geometry::shape(s), s == Shape::Plane);
            let mut levels = [full; LEVELS];
            if geometry::is_curved(s) {
                for (level, &segments) in levels.iter_mut().zip(&LOD_SEGMENTS).skip(1) {
                    let mut g = geometry::generate_with(s, segments);
                    let k = area_scale(s, segments);
                    for v in &mut g.vertices {
                        v.position = (Vec3::from(v.position) * k).into();
                    }
                    *level = add(&g, false);
                }
            }
            // Culling tests every level against the sphere of level 0: the
            // largest of them.
            let radius = levels.iter().map(|l| l.radius).fold(0.0, f32::max);
            levels.map(|l| MeshRange { radius, ..l })
        });
        let mut influences: Vec<u8> = Vec::new();
        let mut surfaces: Vec<[f32; SURFACE_FLOATS]> = Vec::new();
        // Each image once per use (a base colour is sRGB, a normal map
        // linear), and each pair of them once.
        let mut images: Vec<(Arc<Texture>, bool)> = Vec::new();
        let mut pairs: Vec<(Option<usize>, Option<usize>)> = Vec::new();
        let mut image = |t: &Arc<Texture>, srgb: bool| match images
            .iter()
            .position(|(u, s)| Arc::ptr_eq(u, t) && *s == srgb)
        {
            Some(i) => i,
            None => {
                images.push((t.clone(), srgb));
                images.len() - 1
            }
        };
        let ranges: Vec<MeshRange> = custom
            .iter()
            .map(|m| {
                let mut range = add(&m.geometry, m.two_sided);
                surfaces.resize(range.vertex_offset as usize, [0.0; SURFACE_FLOATS]);
                surfaces.extend((0..m.geometry.vertices.len()).map(|v| surface(m, v)));
                let pair = (
                    m.texture.as_ref().map(|t| image(t, true)),
                    m.normal_map.as_ref().map(|n| image(&n.texture, false)),
                );
                if pair != (None, None) {
                    let at = pairs.iter().position(|p| *p == pair).unwrap_or_else(|| {
                        pairs.push(pair);
                        pairs.len() - 1
                    });
                    range.texture = Some(at as u32);
                }
                if let Some(skin) = &m.skin {
                    range.skin = Some(SkinRange {
                        first: (influences.len() / INFLUENCE_BYTES) as u32,
                        joints: skin.joints.len() as u32,
                    });
                    for i in &skin.influences {
                        influences.extend(i.joints.iter().flat_map(|&j| (j as u32).to_le_bytes()));
                        influences.extend(i.weights.iter().flat_map(|w| w.to_le_bytes()));
                    }
                }
                if let Some(morph) = &m.morph {
                    let n = m.geometry.vertices.len();
                    range.morph = Some(MorphRange {
                        first: (influences.len() / INFLUENCE_BYTES) as u32,
                        targets: morph.targets.len() as u32,
                        vertices: n as u32,
                    });
                    for t in &morph.targets {
                        for v in 0..n {
                            let normal = t.normals.get(v).copied().unwrap_or([0.0; 3]);
                            for d in [t.positions[v], normal] {
                                influences
                                    .extend(d.iter().chain(&[0.0]).flat_map(|f| f.to_le_bytes()));
                            }
                        }
                    }
                }
                range
            })
            .collect();
        if influences.is_empty() {
            influences = vec![0; INFLUENCE_BYTES];
        }
        surfaces.resize(vertices.len().max(1), [0.0; SURFACE_FLOATS]);
        let uv_bytes: Vec<u8> = surfaces
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let vertex_bytes: Vec<u8> = vertices
            .iter()
            .flat_map(|v| {
                v.position
                    .iter()
                    .chain(&v.normal)
                    .flat_map(|f| f.to_le_bytes())
            })
            .collect();
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vertices = Buffer::device_local(
            ctx,
            &vertex_bytes,
            vk::BufferUsageFlags::VERTEX_BUFFER,
            "mesh vertices",
        )?;
        let indices = match Buffer::device_local(
            ctx,
            &index_bytes,
            vk::BufferUsageFlags::INDEX_BUFFER,
            "mesh indices",
        ) {
            Ok(b) => b,
            Err(e) => {
                // SAFETY: made just above; no command buffer refers to it yet.
                unsafe { vertices.destroy(ctx) };
                return Err(e);
            }
        };
        let influences = match Buffer::device_local(
            ctx,
            &influences,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            "mesh influences",
        ) {
            Ok(b) => b,
            Err(e) => {
                // SAFETY: made just above; no command buffer refers to them yet.
                unsafe {
                    vertices.destroy(ctx);
                    indices.destroy(ctx);
                }
                return Err(e);
            }
        };
        let buffers = [vertices, indices, influences];
        let uploaded = Buffer::device_local(
            ctx,
            &uv_bytes,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            "mesh texture coordinates",
        )
        .and_then(
            |uvs| match Textures::new(ctx, &images, &pairs, texture_layout) {
                Ok(t) => Ok((uvs, t)),
                Err(e) => {
                    // SAFETY: made just above; no command buffer refers to it yet.
                    unsafe { uvs.destroy(ctx) };
                    Err(e)
                }
            },
        );
        let (uvs, textures) = match uploaded {
            Ok(u) => u,
            Err(e) => {
                for b in buffers {
                    // SAFETY: made just above; no command buffer refers to them yet.
                    unsafe { b.destroy(ctx) };
                }
                return Err(e);
            }
        };
        let [vertices, indices, influences] = buffers;
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Ok(Meshes {
            vertices,
            indices,
            influences,
            uvs,
            textures,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            builtin,
            custom: ranges,
            uploaded: custom.to_vec(),
        })
    }

    /// Where a mesh is, at full detail; None for a custom mesh that was not
    /// uploaded.
    pub fn range(&self, shape: ShapeRef) -> Option<MeshRange> {
        self.range_at(shape, 0)
    }

    /// Where a mesh is at a level of detail (0: full, as [`LOD_SEGMENTS`];
    /// past the last, the last). Custom meshes have one level.
    pub fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange> {
        match shape {
            ShapeRef::Builtin(s) => Some(self.builtin[s as usize][level.min(LEVELS - 1)]),
            ShapeRef::Custom(c) => self.custom.get(c as usize).copied(),
        }
    }

    /// These are the custom meshes uploaded (the same objects, in order).
    pub fn holds(&self, custom: &[Arc<CustomMesh>]) -> bool {
        self.uploaded.len() == custom.len()
            && self
                .uploaded
                .iter()
                .zip(custom)
                .all(|(a, b)| Arc::ptr_eq(a, b))
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending or later-submitted command buffer draws from these buffers.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract: the GPU no longer uses them.
        unsafe {
            self.vertices.destroy(ctx);
            self.indices.destroy(ctx);
            self.influences.destroy(ctx);
            self.uvs.destroy(ctx);
            self.textures.destroy(ctx);
        }
    }

    /// The set a draw of `range` binds for its textures (set 2).
    pub fn texture_set(&self, range: &MeshRange) -> vk::DescriptorSet {
        range
            .texture
            .and_then(|t| self.textures.sets.get(t as usize))
            .copied()
            .unwrap_or(self.textures.plain)
    }

    /// How many textures the upload holds (each image once per use).
    pub fn texture_count(&self) -> usize {
        self.textures.all.len()
    }
}

/// Floats of one vertex's surface record: the tangent (xyz, and the
/// bitangent's sign), the texture coordinates, the normal map's scale and
/// one unused (glsl/common.glsl's `Surface`, 32 bytes).
const SURFACE_FLOATS: usize = 8;

/// Vertex `v` of `m` as the vertex shader reads its surface.
fn surface(m: &CustomMesh, v: usize) -> [f32; SURFACE_FLOATS] {
    let uv = m.uvs.get(v).copied().unwrap_or([0.0; 2]);
    let (t, scale) = match &m.normal_map {
        Some(n) => (m.tangents.get(v).copied().unwrap_or([0.0; 4]), n.scale),
        None => ([0.0; 4], 0.0),
    };
    [t[0], t[1], t[2], t[3], uv[0], uv[1], scale, 0.0]
}

/// The textures of one upload: each image once per use, the white texel
/// (no base colour) and the flat one (no normal map), a set per pair of
/// them that some mesh draws with, the set of neither, and their pool.
struct Textures {
    all: Vec<GpuTexture>,
    white: GpuTexture,
    flat: GpuTexture,
    sets: Vec<vk::DescriptorSet>,
    plain: vk::DescriptorSet,
    pool: vk::DescriptorPool,
}

impl Textures {
    fn new(
        ctx: &Context,
        images: &[(Arc<Texture>, bool)],
        pairs: &[(Option<usize>, Option<usize>)],
        layout: vk::DescriptorSetLayout,
    ) -> Result<Textures> {
        let sets = pairs.len() as u32 + 1;
        let sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
            .descriptor_count(2 * sets)];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(sets)
            .pool_sizes(&sizes);
        // SAFETY: valid create info; destroyed with the meshes.
        let pool = unsafe { ctx.device.create_descriptor_pool(&info, None) }
            .ctx("creating the texture descriptor pool")?;
        let texel = |name: &str, rgba: [u8; 4]| {
            Texture::new(
                name,
                1,
                1,
                rgba.to_vec(),
                crate::common::geometry::Sampler {
                    mipmaps: false,
                    ..Default::default()
                },
            )
            .expect("a 1x1 texture")
        };
        let mut all: Vec<GpuTexture> = Vec::new();
        let mut made = || -> Result<()> {
            // A flat normal: (0, 0, 1) as 128, 128, 255.
            all.push(GpuTexture::new(ctx, &texel("white", [255; 4]), true)?);
            all.push(GpuTexture::new(
                ctx,
                &texel("flat", [128, 128, 255, 255]),
                false,
            )?);
            for (t, srgb) in images {
                all.push(GpuTexture::new(ctx, t, *srgb)?);
            }
            Ok(())
        };
        let done = made().and_then(|()| {
            let set = |p: &(Option<usize>, Option<usize>)| {
                let base = &all[p.0.map_or(0, |i| i + 2)];
                let normal = &all[p.1.map_or(1, |i| i + 2)];
                super::texture::material_set(ctx, pool, layout, base, normal)
            };
            let plain = set(&(None, None))?;
            let sets = pairs.iter().map(set).collect::<Result<Vec<_>>>()?;
            Ok((plain, sets))
        });
        match done {
            Ok((plain, sets)) => {
                let mut all = all.into_iter();
                let (white, flat) = (all.next().expect("white"), all.next().expect("flat"));
                Ok(Textures {
                    all: all.collect(),
                    white,
                    flat,
                    sets,
                    plain,
                    pool,
                })
            }
            Err(e) => {
                // SAFETY: made just above (their uploads waited); nothing uses them yet.
                unsafe {
                    for t in all {
                        t.destroy(ctx);
                    }
                    ctx.device.destroy_descriptor_pool(pool, None);
                }
                Err(e)
            }
        }
    }

    /// # Safety
    /// The GPU no longer uses them: no pending command buffer binds a set.
    unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract (the sets go with their pool).
        unsafe {
            for t in self.all {
                t.destroy(ctx);
            }
            self.white.destroy(ctx);
            self.flat.destroy(ctx);
            ctx.device.destroy_descriptor_pool(self.pool, None);
        }
    }
}

impl MeshLookup for Meshes {
    fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange> {
        Meshes::range_at(self, shape, level)
    }
}
