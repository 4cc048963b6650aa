//! World matrices for drawing: the hierarchy flattened depth-first.
//!
//! Here: the [`Pose`] and what it holds per node and per mesh, made to
//! match a scene. Beside it: `hierarchy.rs` (world matrices from the
//! timeline, and the draws), `skinning.rs` (joint matrices), `morphs.rs`
//! (morph target weights and the deformation on the CPU) and `bounds.rs`
//! (the boxes that hold deformed meshes).

use std::sync::Arc;

use glam::{Affine3A, Mat4, Vec3};

use super::scene::{Mesh, Scene};
use super::timeline::sampling::SquadCache;
use crate::common::geometry::{self, CustomMesh, Geometry};
use crate::common::material::ShapeRef;

pub use rest::rest_world;
pub use skinning::blend;

mod bounds;
mod hierarchy;
mod morphs;
mod rest;
mod skinning;

const NO_PARENT: u32 = u32::MAX;

/// Every node of a scene with its world matrix (parent world × T·R·S), in
/// depth-first order: what the renderer draws. Reuse one `Pose` across frames;
/// updating it allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct Pose {
    world: Vec<Affine3A>,
    parents: Vec<u32>,
    /// One past the last node of each node's subtree.
    subtree_ends: Vec<usize>,
    meshes: Vec<Option<Mesh>>,
    /// The scene's own meshes (shared with it).
    custom: Vec<Arc<CustomMesh>>,
    revision: u64,
    squad: SquadCache,
    /// Per custom mesh: its skin's joints as nodes, if it has a skin.
    skins: Arc<Vec<Option<SkinJoints>>>,
    /// Every skinned mesh's joint matrices, one run per mesh (see
    /// [`Pose::joints`]); refreshed by every update.
    joint_matrices: Vec<Mat4>,
    /// Per custom mesh: where its run starts in `joint_matrices`, and the
    /// world box of its deformed vertices.
    skinned: Vec<Option<(u32, (Vec3, Vec3))>>,
    /// Per custom mesh with morph targets: the box of its undeformed
    /// vertices and of each target's offsets (normalised space).
    morph_boxes: Arc<Vec<Option<MorphBoxes>>>,
    /// Every morphed node's weights at this pose, one run per node.
    morph_weights: Vec<f32>,
    /// Per node that draws a mesh with morph targets: where its weights
    /// start in `morph_weights`; and for a mesh without a skin, where its
    /// model matrix is in `joint_matrices` and the model matrix of the
    /// box that holds its deformed vertices.
    morphed: Vec<Option<(u32, Option<Rigid>)>>,
}

/// A mesh with morph targets and no skin, as a pose places it: where its
/// model matrix is in the joint matrices, and the model matrix of the box
/// that holds its deformed vertices.
type Rigid = (u32, Mat4);

/// What culling needs of a mesh's morph targets: its undeformed box and
/// each target's offset box (see [`geometry::Morph::reach`]).
#[derive(Clone, Debug, Default)]
struct MorphBoxes {
    base: (Vec3, Vec3),
    offsets: Vec<(Vec3, Vec3)>,
}

/// A skin resolved against a scene: each joint's node (None where no node
/// has the joint's name), and the box of the vertices each joint moves.
#[derive(Clone, Debug, Default)]
struct SkinJoints {
    nodes: Vec<Option<usize>>,
    boxes: Vec<Option<(Vec3, Vec3)>>,
    /// Per joint, the widest of its vertices' boxes (each axis): how far
    /// weights of at most 1 in size can carry a vertex out of them
    /// (zero without morph targets).
    spreads: Vec<Vec3>,
}

impl Pose {
    /// A pose of `scene` with identity matrices.
    pub fn new(scene: &Scene) -> Self {
        let mut pose = Pose::default();
        pose.reset(scene);
        pose
    }

    fn reset(&mut self, scene: &Scene) {
        self.world = vec![Affine3A::IDENTITY; scene.len()];
        self.parents = scene
            .nodes()
            .iter()
            .map(|n| n.parent.map_or(NO_PARENT, |p| p as u32))
            .collect();
        self.meshes = scene.nodes().iter().map(|n| n.mesh).collect();
        self.custom = scene.meshes().to_vec();
        self.skins = Arc::new(
            self.custom
                .iter()
                .map(|m| SkinJoints::of(scene, m))
                .collect(),
        );
        self.morph_boxes = Arc::new(self.custom.iter().map(|m| MorphBoxes::of(m)).collect());
        self.morphed = vec![None; scene.len()];
        self.skinned = vec![None; self.custom.len()];
        self.subtree_ends = (0..scene.len()).map(|i| scene.subtree(i).end).collect();
        self.revision = scene.revision();
    }

    /// Matches the pose to the scene's nodes and meshes (a number compare when they match).
    fn sync(&mut self, scene: &Scene) {
        if self.revision != scene.revision() || self.world.len() != scene.len() {
            self.reset(scene);
        }
    }

    pub fn len(&self) -> usize {
        self.world.len()
    }

    pub fn is_empty(&self) -> bool {
        self.world.is_empty()
    }

    /// The mesh of a node, if it has one.
    pub fn mesh(&self, node: usize) -> Option<&Mesh> {
        self.meshes.get(node).and_then(Option::as_ref)
    }

    /// The triangles a mesh draws, in its model space [-1, 1]^3.
    pub fn geometry(&self, shape: ShapeRef) -> &Geometry {
        match shape {
            ShapeRef::Builtin(s) => geometry::shape(s),
            ShapeRef::Custom(c) => &self.custom[c as usize].geometry,
        }
    }

    /// The scene's own meshes this pose draws.
    pub fn custom_meshes(&self) -> &[Arc<CustomMesh>] {
        &self.custom
    }
}
