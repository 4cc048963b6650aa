//! World matrices for drawing: the hierarchy flattened depth-first.

use std::sync::Arc;

use glam::{Affine3A, Mat4, Quat, Vec3, Vec3A};

use super::curve::Interpolation;
use super::overrides::Overrides;
use super::scene::{Mesh, Scene};
use super::timeline::{SquadCache, Timeline};
use crate::geometry::{self, CustomMesh, Geometry};
use crate::material::ShapeRef;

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

    /// World matrix of a node.
    pub fn world(&self, node: usize) -> Mat4 {
        Mat4::from(self.world[node])
    }

    /// One past the last node of each node's subtree (nodes are depth-first).
    pub fn subtree_ends(&self) -> &[usize] {
        &self.subtree_ends
    }

    /// The mesh of a node, if it has one.
    pub fn mesh(&self, node: usize) -> Option<&Mesh> {
        self.meshes.get(node).and_then(Option::as_ref)
    }

    /// The nodes that have a mesh, in depth-first order: (node, model
    /// matrix, mesh). The model matrix is the node's world matrix, times the
    /// placement of a custom mesh (see [`CustomMesh`]).
    pub fn draws(&self) -> impl Iterator<Item = (usize, Mat4, &Mesh)> {
        self.meshes.iter().enumerate().filter_map(|(i, m)| {
            m.as_ref().map(|m| {
                let world = Mat4::from(self.world[i]);
                let model = match m.shape {
                    ShapeRef::Builtin(_) => world,
                    ShapeRef::Custom(c) => world * self.custom[c as usize].placement,
                };
                (i, model, m)
            })
        })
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

    #[inline(always)]
    fn set_local(&mut self, node: usize, translation: Vec3A, rotation: Quat, scale: Vec3A) {
        let local =
            Affine3A::from_scale_rotation_translation(scale.into(), rotation, translation.into());
        let parent = self.parents[node];
        self.world[node] = if parent == NO_PARENT {
            local
        } else {
            self.world[parent as usize] * local
        };
    }

    /// Poses the timeline's scene at `frame`.
    pub fn update(&mut self, timeline: &Timeline, frame: u32, mode: Interpolation) {
        self.update_with(timeline, frame, mode, &Overrides::NONE);
    }

    /// Poses the timeline's scene at `frame`, with the local transforms in
    /// `overrides` standing in for the interpolated ones of their nodes. The
    /// other nodes get exactly what [`Self::update`] gives them: the
    /// timeline's quaternions, never a round trip through Euler angles.
    pub fn update_with(
        &mut self,
        timeline: &Timeline,
        frame: u32,
        mode: Interpolation,
        overrides: &Overrides,
    ) {
        self.sync(timeline.scene());
        let mut edits = overrides.iter().peekable();
        let mut squad = std::mem::take(&mut self.squad);
        timeline.for_each_local(frame, mode, &mut squad, |n, t, r, s| match edits.peek() {
            Some(&(node, tr)) if node == n => {
                edits.next();
                self.set_local(n, tr.translation.into(), tr.rotation(), tr.scale.into());
            }
            _ => self.set_local(n, t, r, s),
        });
        self.squad = squad;
    }

    /// Axis-aligned world bounds of all meshes (each fills at most [-1, 1]^3 in
    /// model space), or None without meshes.
    pub fn mesh_bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut out: Option<(Vec3, Vec3)> = None;
        for (_, world, _) in self.draws() {
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                let p = world.transform_point3(corner);
                out = Some(match out {
                    Some((lo, hi)) => (lo.min(p), hi.max(p)),
                    None => (p, p),
                });
            }
        }
        out
    }
}
