//! World matrices for drawing: the hierarchy flattened depth-first.

use std::sync::Arc;

use glam::{Affine3A, Mat4, Quat, Vec3, Vec3A};

use super::curve::Interpolation;
use super::overrides::Overrides;
use super::scene::{Mesh, Scene};
use super::timeline::Timeline;
use super::timeline::sampling::SquadCache;
use crate::common::geometry::{self, CustomMesh, Geometry};
use crate::common::material::ShapeRef;

const NO_PARENT: u32 = u32::MAX;

/// The matrix that maps [-1, 1]^3 onto the box from `lo` to `hi` (a flat
/// box keeps a hair of thickness, so the matrix stays invertible).
fn box_matrix(lo: Vec3, hi: Vec3) -> Mat4 {
    let half = ((hi - lo) * 0.5).max(Vec3::splat(1e-6));
    Mat4::from_translation((lo + hi) * 0.5) * Mat4::from_scale(half)
}

/// Per vertex of a mesh, a box that holds it at any weights of its morph
/// targets from 0 to 1 (the vertex itself for a mesh without targets):
/// what a skinned mesh's joint boxes are made of.
fn reach_points(mesh: &CustomMesh) -> Vec<(Vec3, Vec3)> {
    mesh.geometry
        .vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let p = Vec3::from(v.position);
            match &mesh.morph {
                None => (p, p),
                Some(m) => m.targets.iter().fold((p, p), |(lo, hi), t| {
                    let d = Vec3::from(t.positions[i]);
                    (lo + d.min(Vec3::ZERO), hi + d.max(Vec3::ZERO))
                }),
            }
        })
        .collect()
}

/// A vertex's skinning matrix: its joints' matrices mixed by its weights.
pub fn blend(joints: &[Mat4], inf: &crate::common::geometry::Influence) -> Mat4 {
    let mut m = Mat4::ZERO;
    for (&j, &w) in inf.joints.iter().zip(&inf.weights) {
        if w != 0.0
            && let Some(jm) = joints.get(j as usize)
        {
            m += *jm * w;
        }
    }
    m
}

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
                .map(|m| {
                    m.skin.as_ref().map(|skin| {
                        let reach = reach_points(m);
                        let widths: Vec<(Vec3, Vec3)> = reach
                            .iter()
                            .map(|&(lo, hi)| (Vec3::ZERO, hi - lo))
                            .collect();
                        SkinJoints {
                            nodes: skin.joints.iter().map(|j| scene.index_of(j)).collect(),
                            boxes: skin.joint_boxes(&reach),
                            spreads: skin
                                .joint_boxes(&widths)
                                .into_iter()
                                .map(|b| b.map_or(Vec3::ZERO, |b| b.1))
                                .collect(),
                        }
                    })
                })
                .collect(),
        );
        self.morph_boxes = Arc::new(
            self.custom
                .iter()
                .map(|m| {
                    m.morph.as_ref().map(|morph| MorphBoxes {
                        base: m.geometry.vertices.iter().fold(
                            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                            |(lo, hi), v| {
                                let p = Vec3::from(v.position);
                                (lo.min(p), hi.max(p))
                            },
                        ),
                        offsets: morph.offset_boxes(),
                    })
                })
                .collect(),
        );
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
    ///
    /// A skinned mesh is placed by its joints, not its node (glTF's rule):
    /// its "model matrix" maps [-1, 1]^3 onto the world box that holds its
    /// deformed vertices, which is all culling, framing and picking ask of
    /// it; [`Pose::skin_of`] says where its joint matrices are.
    pub fn draws(&self) -> impl Iterator<Item = (usize, Mat4, &Mesh)> {
        self.meshes.iter().enumerate().filter_map(|(i, m)| {
            m.as_ref().map(|m| {
                let world = Mat4::from(self.world[i]);
                let model = match m.shape {
                    ShapeRef::Builtin(_) => world,
                    ShapeRef::Custom(c) => match self.skinned.get(c as usize) {
                        Some(Some((_, (lo, hi)))) => box_matrix(*lo, *hi),
                        _ => match self.morphed.get(i) {
                            Some(Some((_, Some((_, boxed))))) => *boxed,
                            _ => world * self.custom[c as usize].placement,
                        },
                    },
                };
                (i, model, m)
            })
        })
    }

    /// Every skinned mesh's joint matrices at this pose, one run per mesh:
    /// jointᵢ's world × its inverse bind matrix × the mesh's placement,
    /// which take the mesh's normalised vertices to the world.
    pub fn joints(&self) -> &[Mat4] {
        &self.joint_matrices
    }

    /// Where a node's joint matrices start in [`Pose::joints`], if the
    /// node draws a skinned mesh (the run is as long as the skin's joints).
    pub fn skin_of(&self, node: usize) -> Option<u32> {
        match self.mesh(node)?.shape {
            ShapeRef::Custom(c) => self.skinned.get(c as usize)?.map(|(first, _)| first),
            ShapeRef::Builtin(_) => None,
        }
    }

    /// Where a deformed draw's matrices start in [`Pose::joints`]: a
    /// skinned mesh's joints ([`Pose::skin_of`]), or for a mesh with morph
    /// targets and no skin a run of one, its model matrix (the vertex
    /// shader reads every deformed draw's placement there). None for a
    /// node whose mesh is neither.
    pub fn deform_of(&self, node: usize) -> Option<u32> {
        self.skin_of(node).or_else(|| {
            self.morphed
                .get(node)?
                .and_then(|(_, rigid)| rigid.map(|r| r.0))
        })
    }

    /// Every morphed node's morph target weights at this pose, one run per
    /// node (see [`Pose::morph_of`]).
    pub fn morph_weights(&self) -> &[f32] {
        &self.morph_weights
    }

    /// Where a node's weights start in [`Pose::morph_weights`], if the node
    /// draws a mesh with morph targets (the run is one per target).
    pub fn morph_of(&self, node: usize) -> Option<u32> {
        self.morphed.get(node)?.map(|(first, _)| first)
    }

    /// The weights of node `node`'s morph targets at this pose (empty for
    /// a node without).
    pub fn weights_of(&self, node: usize) -> &[f32] {
        let Some(first) = self.morph_of(node) else {
            return &[];
        };
        let Some(ShapeRef::Custom(c)) = self.mesh(node).map(|m| m.shape) else {
            return &[];
        };
        let n = self.custom[c as usize].targets();
        &self.morph_weights[first as usize..first as usize + n]
    }

    /// The world positions of the vertices of a node's skinned or morphed
    /// mesh at this pose (in the mesh's vertex order), morphed then skinned
    /// on the CPU as the vertex shader does it (glsl/instance.glsl); None
    /// for a node whose mesh is neither.
    pub fn deformed(&self, node: usize) -> Option<Vec<Vec3>> {
        Some(self.deformed_with_normals(node)?.0)
    }

    /// [`Pose::deformed`] and the deformed normals (world space, unit).
    pub fn deformed_with_normals(&self, node: usize) -> Option<(Vec<Vec3>, Vec<Vec3>)> {
        let first = self.deform_of(node)? as usize;
        let ShapeRef::Custom(c) = self.mesh(node)?.shape else {
            return None;
        };
        let mesh = &self.custom[c as usize];
        let weights = self.weights_of(node);
        let vertex = |i: usize, v: &geometry::Vertex| match &mesh.morph {
            Some(m) => m.apply(i, v, weights),
            None => (Vec3::from(v.position), Vec3::from(v.normal)),
        };
        let place = |m: Mat4, (p, n): (Vec3, Vec3)| {
            let normal = Mat4::from_mat3(glam::Mat3::from_mat4(m).inverse().transpose());
            (
                m.transform_point3(p),
                normal.transform_vector3(n).normalize_or_zero(),
            )
        };
        let out: Vec<(Vec3, Vec3)> = match &mesh.skin {
            Some(skin) => {
                let joints = &self.joint_matrices[first..first + skin.joints.len()];
                mesh.geometry
                    .vertices
                    .iter()
                    .zip(&skin.influences)
                    .enumerate()
                    .map(|(i, (v, inf))| place(blend(joints, inf), vertex(i, v)))
                    .collect()
            }
            None => {
                let m = self.joint_matrices[first];
                mesh.geometry
                    .vertices
                    .iter()
                    .enumerate()
                    .map(|(i, v)| place(m, vertex(i, v)))
                    .collect()
            }
        };
        Some(out.into_iter().unzip())
    }

    /// The node of the joint that moves triangle `tri` of a node's skinned
    /// mesh most (the largest sum of its three vertices' weights); None for
    /// a node without a skinned mesh, or a joint no node answers to.
    pub fn strongest_joint(&self, node: usize, tri: usize) -> Option<usize> {
        let ShapeRef::Custom(c) = self.mesh(node)?.shape else {
            return None;
        };
        let mesh = &self.custom[c as usize];
        let skin = mesh.skin.as_ref()?;
        let joints = self.skins.get(c as usize)?.as_ref()?;
        let mut weight = vec![0f32; skin.joints.len()];
        for k in 0..3 {
            let v = *mesh.geometry.indices.get(tri * 3 + k)? as usize;
            let inf = skin.influences.get(v)?;
            for (&j, &w) in inf.joints.iter().zip(&inf.weights) {
                if let Some(sum) = weight.get_mut(j as usize) {
                    *sum += w;
                }
            }
        }
        let (strongest, _) = weight
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        joints.nodes[strongest]
    }

    /// The joint matrices of every skinned mesh, from the world matrices
    /// just computed. A joint no node answers to stays where the skin was
    /// bound.
    fn pose_skins(&mut self) {
        self.joint_matrices.clear();
        let skins = Arc::clone(&self.skins);
        for (c, joints) in skins.iter().enumerate() {
            let Some(joints) = joints else {
                continue;
            };
            let mesh = &self.custom[c];
            let skin = mesh.skin.as_ref().expect("resolved from this mesh's skin");
            let first = self.joint_matrices.len() as u32;
            for (k, node) in joints.nodes.iter().enumerate() {
                let world = node.map_or_else(
                    || skin.inverse_bind[k].inverse(),
                    |n| Mat4::from(self.world[n]),
                );
                self.joint_matrices
                    .push(world * skin.inverse_bind[k] * mesh.placement);
            }
            self.skinned[c] = Some((first, (Vec3::ZERO, Vec3::ZERO)));
        }
    }

    /// The world box of every skinned mesh's deformed vertices: its joints'
    /// boxes through their matrices. The boxes hold any weights from 0 to
    /// 1; where a node drawing the mesh has a weight outside them, each
    /// grows by its spread times the largest weight's size (a vertex moves
    /// at most that far from its box: |Σ wₜ dₜ| ≤ max|wₜ| · Σ|dₜ|).
    fn bound_skins(&mut self) {
        let skins = Arc::clone(&self.skins);
        for (c, joints) in skins.iter().enumerate() {
            let (Some(joints), Some((first, _))) = (joints, self.skinned[c]) else {
                continue;
            };
            // Only a mesh with targets looks at the nodes (per frame).
            let beyond = match self.custom[c].morph {
                None => 0.0,
                Some(_) => (0..self.meshes.len())
                    .filter(|&n| {
                        self.meshes[n].map(|m| m.shape) == Some(ShapeRef::Custom(c as u32))
                    })
                    .flat_map(|n| self.weights_of(n))
                    .filter(|w| !(0.0..=1.0).contains(*w))
                    .fold(0.0f32, |m, w| m.max(w.abs())),
            };
            let mut bounds: Option<(Vec3, Vec3)> = None;
            for (k, b) in joints.boxes.iter().enumerate() {
                let m = self.joint_matrices[first as usize + k];
                if let Some((lo, hi)) = *b {
                    let grow = joints.spreads[k] * beyond;
                    let (lo, hi) = (lo - grow, hi + grow);
                    for i in 0..8 {
                        let corner = Vec3::select(
                            glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0),
                            hi,
                            lo,
                        );
                        let p = m.transform_point3(corner);
                        bounds = Some(match bounds {
                            Some((a, b)) => (a.min(p), b.max(p)),
                            None => (p, p),
                        });
                    }
                }
            }
            let bounds = bounds.unwrap_or((Vec3::ZERO, Vec3::ZERO));
            self.skinned[c] = Some((first, bounds));
        }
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
        self.pose_skins();
        self.pose_morphs(timeline, frame, mode);
        self.bound_skins();
    }

    /// The weights of every node with morph targets at `frame`; for each
    /// without a skin, its model matrix (after the joints) and its box.
    fn pose_morphs(&mut self, timeline: &Timeline, frame: u32, mode: Interpolation) {
        self.morph_weights.clear();
        if !timeline.has_morphs() {
            return;
        }
        let boxes = Arc::clone(&self.morph_boxes);
        for n in 0..self.meshes.len() {
            let Some(Mesh {
                shape: ShapeRef::Custom(c),
                ..
            }) = self.meshes[n]
            else {
                continue;
            };
            let Some(Some(b)) = boxes.get(c as usize) else {
                continue;
            };
            let first = self.morph_weights.len();
            timeline.node_weights_into(n, frame, mode, &mut self.morph_weights);
            let mesh = &self.custom[c as usize];
            let rigid = mesh.skin.is_none().then(|| {
                let model = Mat4::from(self.world[n]) * mesh.placement;
                let (lo, hi) =
                    geometry::Morph::reach(b.base, &b.offsets, &self.morph_weights[first..]);
                self.joint_matrices.push(model);
                (
                    self.joint_matrices.len() as u32 - 1,
                    model * box_matrix(lo, hi),
                )
            });
            self.morphed[n] = Some((first as u32, rigid));
        }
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

#[cfg(test)]
mod tests {
    //! Morph targets through the core: the timeline keys weights with a
    //! node's keys, the pose blends them as the vertex shader does.
    use super::*;
    use crate::anim::curve::KeyShape;
    use crate::anim::scene::{Source, Transform, TreeEdit};
    use crate::anim::timeline::{Keyframe, TimelineError};
    use crate::common::geometry::{Morph, MorphTarget, Vertex};
    use crate::common::material::{Material, Shader, Shape};

    /// A triangle (in its own units: x from 0 to 4) with two targets: the
    /// first lifts every vertex by 2 in z, the second moves vertex 2 by 4
    /// in x and tilts its normal; its own weights 0.25, 0.
    fn triangle() -> CustomMesh {
        let v = |p: [f32; 3]| Vertex {
            position: p,
            normal: [0.0, 0.0, 1.0],
        };
        let g = Geometry {
            vertices: vec![v([0.0, 0.0, 0.0]), v([4.0, 0.0, 0.0]), v([0.0, 4.0, 0.0])],
            indices: vec![0, 1, 2],
        };
        CustomMesh::normalized("tri", g, true).morphed(Morph {
            targets: vec![
                MorphTarget {
                    name: "lift".into(),
                    positions: vec![[0.0, 0.0, 2.0]; 3],
                    normals: Vec::new(),
                },
                MorphTarget {
                    name: "pull".into(),
                    positions: vec![[0.0; 3], [0.0; 3], [4.0, 0.0, 0.0]],
                    normals: vec![[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
                },
            ],
            weights: vec![0.25, 0.0],
        })
    }

    /// `sheet` draws the triangle (at x = 10), `cube` a built-in shape.
    fn timeline() -> Timeline {
        let mut scene = Scene::new();
        let c = scene.add_mesh(triangle());
        let mesh = |shape| Mesh {
            shape,
            material: Material::new(Shader::Lambert),
        };
        scene
            .add("sheet", None, Some(mesh(ShapeRef::Custom(c))))
            .unwrap();
        scene
            .add("cube", None, Some(mesh(Shape::Cube.into())))
            .unwrap();
        let at = Transform {
            translation: Vec3::new(10.0, 0.0, 0.0),
            ..Transform::default()
        };
        Timeline::new(scene, vec![at, Transform::default()]).unwrap()
    }

    /// The world box node `node` is drawn in (its draw's model matrix
    /// applied to [-1, 1]^3; axis-aligned here).
    fn draw_box(pose: &Pose, node: usize) -> (Vec3, Vec3) {
        let (_, model, _) = pose.draws().find(|d| d.0 == node).unwrap();
        let (a, b) = (
            model.transform_point3(Vec3::splat(-1.0)),
            model.transform_point3(Vec3::ONE),
        );
        (a.min(b), a.max(b))
    }

    fn moved(x: f32) -> Transform {
        Transform {
            translation: Vec3::new(x, 0.0, 0.0),
            ..Transform::default()
        }
    }

    #[test]
    fn frame_zero_takes_the_meshs_weights_and_other_nodes_have_none() {
        let tl = timeline();
        assert!(tl.has_morphs());
        assert_eq!(tl.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
        assert!(tl.keyframe(0).unwrap().weights(1).is_empty());
        assert!(tl.node_weights(1, 3, Interpolation::Linear).is_empty());
        assert_eq!(tl.node_weights(0, 3, Interpolation::Cubic), [0.25, 0.0]);
    }

    #[test]
    fn weights_follow_the_same_curve_as_translation() {
        // The weights keyed equal to translation x at every key: they must
        // sample equal at every frame, in both modes, with tangents,
        // shapes and holds.
        let mut tl = timeline();
        let keys = [(0, 0.25), (8, 1.0), (13, -0.5), (30, 2.0), (31, 0.0)];
        for &(f, x) in &keys {
            if f > 0 {
                tl.key_nodes(f, &[(0, moved(x))]).unwrap();
            } else {
                tl.key_nodes(0, &[(0, moved(x))]).unwrap();
            }
            tl.key_weights(f, 0, &[x, 2.0 * x]).unwrap();
        }
        tl.set_key_shape(
            8,
            0,
            KeyShape {
                tension: 0.5,
                continuity: -0.3,
                bias: 0.2,
                hold: false,
            },
        )
        .unwrap();
        tl.set_key_shape(
            30,
            0,
            KeyShape {
                hold: true,
                ..KeyShape::DEFAULT
            },
        )
        .unwrap();
        for tangents in [
            crate::anim::Tangents::Uniform,
            crate::anim::Tangents::TimeAware,
        ] {
            tl.set_tangents(tangents);
            for mode in [Interpolation::Linear, Interpolation::Cubic] {
                for f in 0..36 {
                    let x = tl.sample_node(0, f, mode).translation.x;
                    let w = tl.node_weights(0, f, mode);
                    assert_eq!(w[0], x, "frame {f} {mode:?} {tangents:?}");
                    assert_eq!(w[1], tl.node_weights(0, f, mode)[1]);
                    assert!(
                        (w[1] - 2.0 * x).abs() <= 1e-5 * x.abs().max(1.0),
                        "frame {f}"
                    );
                }
            }
        }
        // Between 0 and 8, linearly: 0.25 + (1 - 0.25) * 3/8 at frame 3.
        tl.set_tangents(crate::anim::Tangents::Uniform);
        let w = tl.node_weights(0, 3, Interpolation::Linear);
        assert!((w[0] - (0.25 + 0.75 * 3.0 / 8.0)).abs() < 1e-6, "{w:?}");
    }

    #[test]
    fn keying_weights_checks_the_node_the_count_and_the_numbers() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0)), (1, moved(0.0))])
            .unwrap();
        assert_eq!(
            tl.key_weights(10, 1, &[1.0]),
            Err(TimelineError::WrongWeightCount {
                node: 1,
                got: 1,
                want: 0
            })
        );
        assert_eq!(
            tl.key_weights(10, 0, &[1.0]),
            Err(TimelineError::WrongWeightCount {
                node: 0,
                got: 1,
                want: 2
            })
        );
        assert_eq!(
            tl.key_weights(10, 0, &[f32::NAN, 0.0]),
            Err(TimelineError::WeightNotFinite { node: 0, frame: 10 })
        );
        assert_eq!(
            tl.key_weights(5, 0, &[1.0, 0.0]),
            Err(TimelineError::NoNodeKey { node: 0, frame: 5 })
        );
        // A node with no targets takes an empty set of weights.
        assert_eq!(tl.key_weights(10, 1, &[]), Ok(()));
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        // Keyframes differ by their weights alone.
        let mut other = tl.clone();
        other.key_weights(10, 0, &[1.0, 0.25]).unwrap();
        assert_ne!(other, tl);
        assert!(
            tl.keyframe(10).unwrap().heap_bytes() > Keyframe::new(vec![moved(0.0); 2]).heap_bytes()
        );
    }

    #[test]
    fn new_keys_take_the_weights_their_mode_plays_there() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 1.0]).unwrap();
        tl.key_nodes(20, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(20, 0, &[0.0, 1.0]).unwrap();
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            let mut t = tl.clone();
            let want = t.node_weights(0, 4, mode);
            t.key_nodes_in(4, &[(0, moved(10.0))], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
            let mut t = tl.clone();
            t.set_keyframe_in(4, vec![moved(10.0); 2], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
            // Keying again where it has a key keeps its weights.
            t.key_nodes_in(4, &[(0, moved(3.0))], mode).unwrap();
            t.set_keyframe_in(4, vec![moved(3.0); 2], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
        }
        assert_ne!(
            tl.node_weights(0, 4, Interpolation::Linear),
            tl.node_weights(0, 4, Interpolation::Cubic)
        );
        // Moving a key takes its weights along.
        tl.move_node_keys(0, &[(10, 12)]).unwrap();
        assert_eq!(tl.keyframe(12).unwrap().weights(0), &[1.0, 1.0]);
    }

    #[test]
    fn a_new_mesh_or_tree_keeps_the_weights_that_still_fit() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        // The cube goes, a new node comes: the sheet keeps its weights.
        let mut edit = TreeEdit::of(tl.scene());
        edit.nodes.remove(1);
        edit.nodes.push(crate::anim::scene::EditNode {
            name: "new".into(),
            parent: None,
            mesh: tl.scene().nodes()[0].mesh,
            source: Source::New(Transform::default()),
            id: None,
        });
        tl.edit_hierarchy(&edit, |_, _, t| t).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        // The new node draws the triangle too: the mesh's own weights.
        assert_eq!(tl.keyframe(0).unwrap().weights(1), &[0.25, 0.0]);
        // A node that stops drawing the mesh has no weights any more.
        tl.set_mesh(0, None);
        assert!(tl.keyframe(10).unwrap().weights(0).is_empty());
        assert!(tl.has_morphs(), "the new node still draws it");
        tl.set_mesh(1, None);
        assert!(!tl.has_morphs());
        assert!(tl.node_weights(1, 10, Interpolation::Linear).is_empty());
    }

    #[test]
    fn the_pose_blends_the_targets_at_its_weights() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 10, Interpolation::Linear);
        assert_eq!(pose.weights_of(0), &[1.0, 0.5]);
        assert!(pose.weights_of(1).is_empty());
        assert_eq!(pose.morph_of(0), Some(0));
        assert_eq!(pose.morph_of(1), None);
        assert_eq!(pose.morph_weights(), &[1.0, 0.5]);
        // No skin: the model matrix is its one joint matrix.
        let first = pose.deform_of(0).unwrap() as usize;
        assert_eq!(pose.skin_of(0), None);
        assert_eq!(pose.deform_of(1), None);
        let mesh = &tl.scene().meshes()[0];
        assert_eq!(pose.joints()[first], pose.world(0) * mesh.placement);
        // Vertices: lifted by 2, vertex 2 pulled by 2 (weight 0.5 of 4).
        let (points, normals) = pose.deformed_with_normals(0).unwrap();
        let want = [
            Vec3::new(10.0, 0.0, 2.0),
            Vec3::new(14.0, 0.0, 2.0),
            Vec3::new(12.0, 4.0, 2.0),
        ];
        for (p, w) in points.iter().zip(want) {
            assert!((*p - w).abs().max_element() < 1e-5, "{p} vs {w}");
        }
        assert_eq!(normals[0], Vec3::Z);
        let tilted = Vec3::new(0.5, 0.0, 1.0).normalize();
        assert!((normals[2] - tilted).length() < 1e-6, "{}", normals[2]);
        assert_eq!(pose.deformed(0).unwrap(), points);
        assert!(pose.deformed(1).is_none());
        // The box it is drawn with holds every deformed vertex, snugly.
        let (_, model, _) = pose.draws().find(|d| d.0 == 0).unwrap();
        let inv = model.inverse();
        for p in &points {
            let q = inv.transform_point3(*p);
            assert!(q.abs().max_element() <= 1.0 + 1e-4, "{q}");
        }
        // The box: the undeformed one (x 10 to 14) plus each target's
        // offsets at its weight (z up to 2, x up to 0.5 of 4 more).
        let (lo, hi) = draw_box(&pose, 0);
        assert!(
            (lo - Vec3::new(10.0, 0.0, 0.0)).abs().max_element() < 1e-4,
            "{lo}"
        );
        assert!(
            (hi - Vec3::new(16.0, 4.0, 2.0)).abs().max_element() < 1e-4,
            "{hi}"
        );
        // At frame 0, the mesh's own 0.25 lift and no pull.
        pose.update(&tl, 0, Interpolation::Linear);
        let p = pose.deformed(0).unwrap();
        assert!(
            (p[2] - Vec3::new(10.0, 4.0, 0.5)).length() < 1e-5,
            "{}",
            p[2]
        );
        let (lo, hi) = draw_box(&pose, 0);
        assert!(
            (lo - Vec3::new(10.0, 0.0, 0.0)).abs().max_element() < 1e-4,
            "{lo}"
        );
        assert!(
            (hi - Vec3::new(14.0, 4.0, 0.5)).abs().max_element() < 1e-4,
            "{hi}"
        );
    }

    #[test]
    fn negative_weights_turn_the_box_the_other_way() {
        let mut tl = timeline();
        tl.key_weights(0, 0, &[-1.0, 0.0]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 0, Interpolation::Linear);
        let (lo, hi) = draw_box(&pose, 0);
        assert!((lo.z + 2.0).abs() < 1e-4 && hi.z.abs() < 1e-3, "{lo} {hi}");
    }

    #[test]
    fn a_skinned_mesh_with_targets_is_morphed_then_skinned() {
        // The triangle bound wholly to one joint, which moves it by 5 in y.
        let mut mesh = triangle();
        // A third target that sinks vertex 1 (offsets below zero too).
        let morph = mesh.morph.as_mut().unwrap();
        morph.targets.push(MorphTarget {
            name: "sink".into(),
            positions: vec![[0.0; 3], [0.0, 0.0, -1.5], [0.0; 3]],
            normals: Vec::new(),
        });
        morph.weights.push(0.0);
        mesh.skin = Some(crate::common::geometry::Skin {
            joints: vec!["bone".into()],
            inverse_bind: vec![Mat4::IDENTITY],
            influences: vec![
                crate::common::geometry::Influence {
                    joints: [0; 4],
                    weights: [1.0, 0.0, 0.0, 0.0],
                };
                3
            ],
        });
        let mut scene = Scene::new();
        let c = scene.add_mesh(mesh);
        scene.add("bone", None, None).unwrap();
        scene
            .add(
                "skin",
                None,
                Some(Mesh {
                    shape: ShapeRef::Custom(c),
                    material: Material::new(Shader::Lambert),
                }),
            )
            .unwrap();
        let bone = Transform {
            translation: Vec3::new(0.0, 5.0, 0.0),
            ..Transform::default()
        };
        let mut tl = Timeline::new(scene, vec![bone, Transform::default()]).unwrap();
        tl.key_weights(0, 1, &[1.0, 1.0, 1.0]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 0, Interpolation::Linear);
        assert_eq!(pose.skin_of(1), pose.deform_of(1));
        let p = pose.deformed(1).unwrap();
        assert!(
            (p[2] - Vec3::new(4.0, 9.0, 2.0)).length() < 1e-5,
            "{}",
            p[2]
        );
        // Its box (from joint boxes that allow every weight from 0 to 1)
        // holds the morphed vertices.
        let (lo, hi) = pose.mesh_bounds().unwrap();
        for q in &p {
            assert!(
                q.cmpge(lo - 1e-4).all() && q.cmple(hi + 1e-4).all(),
                "{q} {lo} {hi}"
            );
        }
        assert!(
            (hi.z - 2.0).abs() < 1e-4 && (hi.x - 4.0).abs() < 1e-4,
            "{hi}"
        );
        // Weights past 1 and below 0 (glTF allows any): the box grows to
        // hold the vertices they carry further.
        for weights in [[2.5, -1.5, 3.0], [-2.0, 0.0, -0.5], [0.5, 1.25, 0.0]] {
            tl.key_weights(0, 1, &weights).unwrap();
            pose.update(&tl, 0, Interpolation::Linear);
            let p = pose.deformed(1).unwrap();
            let (lo, hi) = pose.mesh_bounds().unwrap();
            for q in &p {
                assert!(
                    q.cmpge(lo - 1e-4).all() && q.cmple(hi + 1e-4).all(),
                    "{weights:?}: {q} outside {lo} {hi}"
                );
            }
        }
    }

    #[test]
    fn clips_keep_their_weights_through_switches_and_renames() {
        use crate::anim::document::{Clip, Clips, Document};
        let mut walk = timeline();
        walk.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        walk.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        let mut idle = timeline();
        idle.key_weights(0, 0, &[0.0, 1.0]).unwrap();
        idle.key_nodes(6, &[(0, moved(2.0))]).unwrap();
        idle.key_weights(6, 0, &[0.75, 0.0]).unwrap();
        let idle_clip = Clip::of("idle", &idle);
        assert_eq!(
            idle_clip.weights,
            [
                (0, "sheet".to_string(), vec![0.0, 1.0]),
                (6, "sheet".to_string(), vec![0.75, 0.0])
            ]
        );
        let mut doc = Document {
            timeline: walk.clone(),
            camera: None,
            light: None,
            sky: None,
            clips: Clips {
                active: 0,
                all: vec![Clip::of("walk", &walk), idle_clip],
            },
        };
        doc.clips.all[0].weights.clear();
        doc.play_clip("idle").unwrap();
        assert_eq!(doc.timeline.keyframe(0).unwrap().weights(0), &[0.0, 1.0]);
        assert_eq!(doc.timeline.keyframe(6).unwrap().weights(0), &[0.75, 0.0]);
        assert!(
            doc.clips.all[1].weights.is_empty(),
            "the played clip's slot is empty"
        );
        assert_eq!(
            doc.clips.all[0].weights.len(),
            2,
            "walk's went back to its clip"
        );
        doc.rename_node(0, "cloth").unwrap();
        assert!(doc.clips.all[0].weights.iter().all(|w| w.1 == "cloth"));
        doc.play_clip("walk").unwrap();
        assert_eq!(doc.timeline.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        assert_eq!(doc.timeline.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
    }

    #[test]
    fn keyframes_answer_for_the_nodes_they_hold_and_count_their_weights() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(1, moved(2.0))]).unwrap();
        let key = tl.keyframe(10).unwrap();
        assert!(!key.holds(0));
        assert!(key.weights(0).is_empty(), "not held: no weights");
        assert_eq!(tl.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
        // The weights' bytes: two boxes and two floats more than a scene
        // of the same nodes without targets.
        let mut plain = Scene::new();
        plain.add("sheet", None, None).unwrap();
        plain.add("cube", None, None).unwrap();
        let plain = Timeline::new(plain, vec![moved(0.0); 2]).unwrap();
        let with = tl.keyframe(0).unwrap().heap_bytes();
        let without = plain.keyframe(0).unwrap().heap_bytes();
        assert_eq!(
            with - without,
            2 * std::mem::size_of::<Box<[f32]>>() + 2 * 4
        );
        // A scene without targets takes no weights, and has no morphs.
        let mut plain = plain;
        assert_eq!(plain.key_weights(0, 0, &[]), Ok(()));
        assert!(!plain.has_morphs());
        // Every node with targets: it has morphs.
        let mut scene = Scene::new();
        let c = scene.add_mesh(triangle());
        let mesh = Mesh {
            shape: ShapeRef::Custom(c),
            material: Material::new(Shader::Lambert),
        };
        scene.add("only", None, Some(mesh)).unwrap();
        assert!(Timeline::new(scene, vec![moved(0.0)]).unwrap().has_morphs());
    }

    #[test]
    fn a_mesh_edit_that_leaves_the_targets_alone_copies_no_keyframe() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        let before = tl.clone();
        tl.set_mesh(
            1,
            Some(Mesh {
                shape: Shape::Sphere.into(),
                material: Material::new(Shader::Lambert),
            }),
        );
        for (a, b) in tl.shared_keys().iter().zip(before.shared_keys()) {
            assert!(Arc::ptr_eq(a, b), "the undo history shares them");
        }
    }

    #[test]
    fn a_custom_mesh_without_targets_or_skin_is_placed_by_its_node() {
        let mut scene = Scene::new();
        let mut mesh = triangle();
        mesh.morph = None;
        let c = scene.add_mesh(mesh);
        scene
            .add(
                "plain",
                None,
                Some(Mesh {
                    shape: ShapeRef::Custom(c),
                    material: Material::new(Shader::Lambert),
                }),
            )
            .unwrap();
        let tl = Timeline::new(scene, vec![moved(3.0)]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 0, Interpolation::Linear);
        let (_, model, _) = pose.draws().next().unwrap();
        assert_eq!(model, pose.world(0) * tl.scene().meshes()[0].placement);
        assert_eq!(pose.deform_of(0), None);
        assert!(pose.deformed(0).is_none());
    }

    #[test]
    fn a_key_not_held_cannot_be_moved_and_a_new_key_beside_one_samples_its_weights() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(1, moved(2.0))]).unwrap();
        assert_eq!(
            tl.move_node_keys(0, &[(10, 12)]),
            Err(TimelineError::NoNodeKey { node: 0, frame: 10 })
        );
        // The sheet keyed at 10, where the cube already is: its weights
        // there are its curve's (frame 0's, its only key).
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[0.25, 0.0]);
    }

    #[test]
    fn the_framer_hands_the_renderer_weights_and_model_matrices() {
        use crate::view::framer::{self, Framer};
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 10, Interpolation::Linear);
        let (mut draws, mut joints) = (vec![], vec![Mat4::IDENTITY]);
        framer::draws(&pose, &mut draws, &mut joints);
        assert_eq!(draws.len(), 2);
        let sheet = draws.iter().find(|d| d.morph.is_some()).unwrap();
        // framer::draws starts afresh: the pose's matrices first.
        let m = sheet.skin.unwrap() as usize;
        assert_eq!(
            joints[m],
            pose.joints()[pose.deform_of(0).unwrap() as usize]
        );
        let w = joints[sheet.morph.unwrap() as usize].to_cols_array();
        assert_eq!(&w[..3], &[1.0, 0.5, 0.0]);
        // With marks and ghosts: the ghosts' joints and weights after the
        // pose's, each ghost pointing at its own.
        let mut f = Framer::new();
        f.pose(
            &tl,
            10,
            Interpolation::Linear,
            &crate::anim::Overrides::NONE,
        );
        f.onion_skin(&tl, Interpolation::Linear, Some(0), &[5, 0]);
        let doc = crate::anim::Document::from(tl.clone());
        let stage = crate::view::stage::Stage::for_document(&doc);
        let camera = stage.still_camera(1.0);
        let p = f.params(&camera, 1.0, &stage, 0.0, true);
        let ghosts: Vec<_> = p
            .draws
            .iter()
            .filter(|d| d.mark == crate::common::frame::Mark::Ghost && d.morph.is_some())
            .collect();
        assert_eq!(ghosts.len(), 2);
        // Each ghost points at its own run (the second's after the first's).
        let ghost = *ghosts
            .iter()
            .find(|g| p.joints[g.morph.unwrap() as usize].to_cols_array()[0] == 0.25)
            .unwrap();
        let other = *ghosts.iter().find(|g| g.morph != ghost.morph).unwrap();
        assert_eq!(
            &p.joints[other.morph.unwrap() as usize].to_cols_array()[..2],
            &tl.node_weights(0, 5, Interpolation::Linear)[..]
        );
        let mut at_5 = Pose::new(tl.scene());
        at_5.update(&tl, 5, Interpolation::Linear);
        assert_eq!(
            p.joints[other.skin.unwrap() as usize],
            at_5.world(0) * tl.scene().meshes()[0].placement
        );
        let live = p
            .draws
            .iter()
            .find(|d| d.mark != crate::common::frame::Mark::Ghost && d.morph.is_some())
            .unwrap();
        assert_ne!(ghost.morph, live.morph);
        let at =
            |d: &crate::common::frame::Draw| p.joints[d.morph.unwrap() as usize].to_cols_array();
        assert_eq!(&at(live)[..2], &[1.0, 0.5]);
        assert_eq!(&at(ghost)[..2], &[0.25, 0.0], "frame 0's");
        assert_ne!(ghost.skin, live.skin);
        let mut at_0 = Pose::new(tl.scene());
        at_0.update(&tl, 0, Interpolation::Linear);
        assert_eq!(
            p.joints[ghost.skin.unwrap() as usize],
            at_0.world(0) * tl.scene().meshes()[0].placement
        );
    }
}
