//! Where each mesh lies in the mesh registry's shared buffers: plain data,
//! no Vulkan. The registry ([`super::mesh`]) fills the ranges; the draw list
//! ([`super::drawlist`]) reads them through [`MeshLookup`] (a table stands in
//! for the registry in its tests).

use crate::common::material::ShapeRef;

/// Where one mesh lies in the shared buffers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshRange {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    /// Drawn from both sides (planes, open meshes).
    pub two_sided: bool,
    /// The radius of a sphere about the model-space origin that holds every
    /// vertex: what culling and level of detail test.
    pub radius: f32,
    /// A skinned mesh: where its vertices' joints and weights are.
    pub skin: Option<SkinRange>,
    /// A mesh with morph targets: where their offsets are.
    pub morph: Option<MorphRange>,
    /// Its textures (base colour, normal map): an index into the upload's
    /// texture sets (None: the white and the flat texel).
    pub texture: Option<u32>,
}

/// Where a skinned mesh's influences lie in the registry's influence
/// buffer (`Meshes::influences`), and how many joint matrices its draws
/// read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SkinRange {
    /// The influence of the mesh's first vertex.
    pub first: u32,
    pub joints: u32,
}

/// Where a mesh's morph target offsets lie in the influence buffer: one
/// record per vertex per target (target by target), the position offset
/// in the record's first four words (as float bits) and the normal offset
/// in its last four, read by glsl/instance.glsl's `morphed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MorphRange {
    /// The record of the first target's first vertex.
    pub first: u32,
    pub targets: u32,
    /// Records per target: the mesh's vertices.
    pub vertices: u32,
}

/// Where the mesh ranges come from (the mesh registry; a table in tests).
pub trait MeshLookup {
    /// A mesh at a level of detail (0: full; past the last, the last); None
    /// for a mesh that is not there.
    fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange>;
}
