//! Morph targets at a pose: each morphed node's weights from the timeline,
//! the model matrix and box of a morphed mesh without a skin, and the
//! vertices deformed on the CPU as the vertex shader deforms them.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::bounds::box_matrix;
use super::skinning::blend;
use super::{MorphBoxes, Pose};
use crate::anim::curve::Interpolation;
use crate::anim::scene::Mesh;
use crate::anim::timeline::Timeline;
use crate::common::geometry::{self, CustomMesh};
use crate::common::material::ShapeRef;

impl MorphBoxes {
    /// What culling needs of `mesh`'s morph targets, if it has any.
    pub(super) fn of(mesh: &CustomMesh) -> Option<MorphBoxes> {
        mesh.morph.as_ref().map(|morph| MorphBoxes {
            base: mesh.geometry.vertices.iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), v| {
                    let p = Vec3::from(v.position);
                    (lo.min(p), hi.max(p))
                },
            ),
            offsets: morph.offset_boxes(),
        })
    }
}

impl Pose {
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

    /// The weights of every node with morph targets at `frame`; for each
    /// without a skin, its model matrix (after the joints) and its box.
    pub(super) fn pose_morphs(&mut self, timeline: &Timeline, frame: u32, mode: Interpolation) {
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
}

#[cfg(test)]
mod tests {
    //! Morph targets through the pose: it blends them as the vertex shader
    //! does, in a box that holds the deformed vertices.
    use super::*;
    use crate::anim::fixtures::{moved, timeline};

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
}
