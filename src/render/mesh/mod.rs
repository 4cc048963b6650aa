//! The mesh registry: the six shapes' geometry (see [`crate::common::geometry`])
//! and the scene's own meshes, uploaded together to one device-local vertex
//! buffer and one index buffer. A draw names its mesh by [`ShapeRef`].

pub mod pack;
pub mod textures;

use std::sync::Arc;

use ash::vk;

use super::context::Context;
use super::error::Result;
use super::guard::{Guard, destroy_by_own_method};
use super::lod::LEVELS;
use super::memory::Buffer;
use super::ranges::{MeshLookup, MeshRange};
use crate::common::geometry::CustomMesh;
use crate::common::material::{Shape, ShapeRef};
use pack::Packed;
use textures::Textures;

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
    /// Packs every shape and `custom` ([`Packed`]) and uploads them, with
    /// the meshes' textures and their sets (`texture_layout`).
    pub fn new(
        ctx: &Context,
        custom: &[Arc<CustomMesh>],
        texture_layout: vk::DescriptorSetLayout,
    ) -> Result<Meshes> {
        let packed = Packed::new(custom);
        let upload = |bytes: &[u8], usage, name| -> Result<Guard<Buffer>> {
            let buffer = Buffer::device_local(ctx, bytes, usage, name)?;
            // SAFETY: `device_local` waited for its upload; no command buffer refers to the
            // buffer before the meshes are returned.
            Ok(unsafe { Guard::new(ctx, buffer) })
        };
        use vk::BufferUsageFlags as U;
        let vertices = upload(&packed.vertex_bytes(), U::VERTEX_BUFFER, "mesh vertices")?;
        let indices = upload(&packed.index_bytes(), U::INDEX_BUFFER, "mesh indices")?;
        let influences = upload(&packed.influences, U::STORAGE_BUFFER, "mesh influences")?;
        let uvs = upload(
            &packed.surface_bytes(),
            U::STORAGE_BUFFER,
            "mesh texture coordinates",
        )?;
        let textures = Textures::new(ctx, &packed.images, &packed.sets, texture_layout)?;
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Ok(Meshes {
            vertices: vertices.keep(),
            indices: indices.keep(),
            influences: influences.keep(),
            uvs: uvs.keep(),
            textures,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            builtin: packed.builtin,
            custom: packed.custom,
            uploaded: custom.to_vec(),
        })
    }

    /// Where a mesh is, at full detail; None for a custom mesh that was not
    /// uploaded.
    pub fn range(&self, shape: ShapeRef) -> Option<MeshRange> {
        self.range_at(shape, 0)
    }

    /// Where a mesh is at a level of detail (0: full, as
    /// [`super::lod::LOD_SEGMENTS`];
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
        self.textures.set(range.texture)
    }

    /// How many textures the upload holds (each image once per use).
    pub fn texture_count(&self) -> usize {
        self.textures.count()
    }
}

impl MeshLookup for Meshes {
    fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange> {
        Meshes::range_at(self, shape, level)
    }
}

destroy_by_own_method!(Meshes);
