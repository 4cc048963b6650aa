//! The hierarchy posed: each node's local transform from the timeline (or
//! an override) times its parent's world matrix, and the draws that place
//! each mesh.

use glam::{Affine3A, Mat4, Quat, Vec3A};

use super::bounds::box_matrix;
use super::{NO_PARENT, Pose};
use crate::anim::curve::Interpolation;
use crate::anim::overrides::Overrides;
use crate::anim::scene::Mesh;
use crate::anim::timeline::Timeline;
use crate::common::material::ShapeRef;

impl Pose {
    /// World matrix of a node.
    pub fn world(&self, node: usize) -> Mat4 {
        Mat4::from(self.world[node])
    }

    /// One past the last node of each node's subtree (nodes are depth-first).
    pub fn subtree_ends(&self) -> &[usize] {
        &self.subtree_ends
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::fixtures::{moved, triangle};
    use crate::anim::scene::Scene;
    use crate::common::material::{Material, Shader};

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
}
