//! Bounds of a pose: the box of every skinned mesh's deformed vertices
//! (from its joints' boxes), the world box of all meshes, and the boxes
//! they are made of.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::Pose;
use crate::common::geometry::CustomMesh;
use crate::common::material::ShapeRef;

/// The matrix that maps [-1, 1]^3 onto the box from `lo` to `hi` (a flat
/// box keeps a hair of thickness, so the matrix stays invertible).
pub(super) fn box_matrix(lo: Vec3, hi: Vec3) -> Mat4 {
    let half = ((hi - lo) * 0.5).max(Vec3::splat(1e-6));
    Mat4::from_translation((lo + hi) * 0.5) * Mat4::from_scale(half)
}

/// Per vertex of a mesh, a box that holds it at any weights of its morph
/// targets from 0 to 1 (the vertex itself for a mesh without targets):
/// what a skinned mesh's joint boxes are made of.
pub(super) fn reach_points(mesh: &CustomMesh) -> Vec<(Vec3, Vec3)> {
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

impl Pose {
    /// The world box of every skinned mesh's deformed vertices: its joints'
    /// boxes through their matrices. The boxes hold any weights from 0 to
    /// 1; where a node drawing the mesh has a weight outside them, each
    /// grows by its spread times the largest weight's size (a vertex moves
    /// at most that far from its box: |Σ wₜ dₜ| ≤ max|wₜ| · Σ|dₜ|).
    pub(super) fn bound_skins(&mut self) {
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
