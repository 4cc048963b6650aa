//! Skinning: a skin's joints resolved to nodes, the joint matrices of every
//! skinned mesh at a pose, and a vertex's blend of them.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::bounds::reach_points;
use super::{Pose, SkinJoints};
use crate::anim::scene::Scene;
use crate::common::geometry::CustomMesh;
use crate::common::material::ShapeRef;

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

impl SkinJoints {
    /// `mesh`'s skin resolved against `scene`, if the mesh has one: each
    /// joint's node, and the boxes of the vertices each joint moves.
    pub(super) fn of(scene: &Scene, mesh: &CustomMesh) -> Option<SkinJoints> {
        mesh.skin.as_ref().map(|skin| {
            let reach = reach_points(mesh);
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
    }
}

impl Pose {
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
    pub(super) fn pose_skins(&mut self) {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::curve::Interpolation;
    use crate::anim::fixtures::triangle;
    use crate::anim::scene::{Mesh, Transform};
    use crate::anim::timeline::Timeline;
    use crate::common::geometry::MorphTarget;
    use crate::common::material::{Material, Shader};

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
}
