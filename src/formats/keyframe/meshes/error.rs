//! What can be wrong with one of the file's own meshes: the fault, and the
//! mesh it is in (its index and name). The messages reach the user through
//! [`Problem::Mesh`](crate::formats::keyframe::Problem::Mesh), after the
//! file's name.

use glam::Vec3;

/// A mesh of the file that does not hold together.
#[derive(Debug, thiserror::Error)]
#[error("{mesh}: {fault}")]
pub struct MeshError {
    /// How the file's messages name the mesh: "mesh 0 `teapot`".
    pub mesh: String,
    pub fault: MeshFault,
}

/// One thing wrong with a mesh, its texture, skin, morph targets or normal map.
#[derive(Debug, thiserror::Error)]
pub enum MeshFault {
    #[error("placement must be finite with a positive scale")]
    BadPlacement,
    #[error("{normals} normals for {positions} positions")]
    NormalCount { normals: usize, positions: usize },
    #[error("position {index} {position} is outside the model space [-1, 1]^3")]
    PositionOutside { index: usize, position: Vec3 },
    #[error("normal {0} is not finite")]
    NormalNotFinite(usize),
    #[error("triangle {triangle:?} names a vertex beyond the {positions} positions")]
    TriangleBeyond { triangle: [u32; 3], positions: u32 },
    #[error("{uvs} uvs for {positions} positions")]
    UvCount { uvs: usize, positions: usize },
    #[error("uv {0} is not finite")]
    UvNotFinite(usize),
    #[error("a normal map needs uvs, one per position")]
    NormalMapWithoutUvs,
    #[error("a normal map needs tangents, one per position ({tangents} for {positions})")]
    NormalMapTangentCount { tangents: usize, positions: usize },
    #[error("the normal map's scale is not finite")]
    NormalMapScaleNotFinite,
    #[error("tangents without a normal map")]
    TangentsWithoutNormalMap,
    #[error("tangent {0} is not a unit vector with a sign of 1 or -1")]
    BadTangent(usize),
    #[error("texture `{texture}` is not base64: {source}")]
    NotBase64 {
        texture: String,
        source: base64::DecodeError,
    },
    #[error("texture `{texture}` is not a PNG image: {source}")]
    NotPng {
        texture: String,
        source: image::ImageError,
    },
    #[error("texture `{texture}` is not a JPEG image: {source}")]
    NotJpeg {
        texture: String,
        source: image::ImageError,
    },
    #[error("texture `{0}` has no image (a \"png\" or, in version 7, a \"jpeg\" or an \"image\")")]
    TextureNoImage(String),
    #[error(
        "texture `{0}` has more than one of \"png\", \"jpeg\" and \"image\" (one image a texture)"
    )]
    TextureTwoImages(String),
    #[error("texture `{texture}` names image {index}, but the file has {images} images")]
    NoSuchImage {
        texture: String,
        index: usize,
        images: usize,
    },
    #[error("texture `{texture}` is {width}x{height}: 1 to 16384 a side")]
    TextureSize {
        texture: String,
        width: u32,
        height: u32,
    },
    #[error("{colors} colors for {positions} positions")]
    ColorCount { colors: usize, positions: usize },
    #[error("color {index} {color:?} is not four numbers from 0 to 1")]
    ColorOutside { index: usize, color: [f32; 4] },
    /// `map` names it: "metal_rough_map".
    #[error("a {map} needs uvs, one per position")]
    MapWithoutUvs { map: &'static str },
    #[error("a skin has 1 to {max} joints, not {0}", max = u16::MAX)]
    JointCount(usize),
    #[error("{matrices} inverse bind matrices for {joints} joints")]
    InverseBindCount { matrices: usize, joints: usize },
    #[error("the inverse bind matrix of joint `{0}` is not finite and invertible")]
    InverseBindNotInvertible(String),
    /// `what` names the list: "vertex_joints", "vertex_weights".
    #[error("{count} {what} for {positions} positions")]
    InfluenceCount {
        what: &'static str,
        count: usize,
        positions: usize,
    },
    #[error("vertex {vertex}'s weights {weights:?} must be at least 0 and not all 0")]
    BadWeights { vertex: usize, weights: [f32; 4] },
    #[error("vertex {vertex} names joint {joint}, but the skin has {joints}")]
    JointBeyond {
        vertex: usize,
        joint: u16,
        joints: usize,
    },
    #[error("its skin's joint `{0}` is not a node")]
    JointNotANode(String),
    #[error("morph has no targets")]
    NoMorphTargets,
    #[error("morph has {weights} weights for {targets} targets")]
    MorphWeightCount { weights: usize, targets: usize },
    #[error("a morph weight is not finite")]
    MorphWeightNotFinite,
    #[error("morph target {index} `{name}` has {positions} positions for {vertices} vertices")]
    TargetPositionCount {
        index: usize,
        name: String,
        positions: usize,
        vertices: usize,
    },
    #[error(
        "morph target {index} `{name}` has {normals} normals for {vertices} vertices (give one \
         per vertex, or none)"
    )]
    TargetNormalCount {
        index: usize,
        name: String,
        normals: usize,
        vertices: usize,
    },
    #[error("morph target {index} `{name}`: an offset is not finite")]
    TargetNotFinite { index: usize, name: String },
}
