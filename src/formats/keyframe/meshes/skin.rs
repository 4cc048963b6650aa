//! A mesh's skin on disk (version 3): joints by node name, an inverse bind
//! matrix per joint (column-major, 16 numbers), and per vertex four joints
//! (indices into `joints`) and their weights.

use glam::Mat4;
use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use crate::common::geometry::{Influence, Skin};

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SkinDataV3 {
    joints: Vec<String>,
    inverse_bind: Vec<[f32; 16]>,
    vertex_joints: Vec<[u16; 4]>,
    vertex_weights: Vec<[f32; 4]>,
}

impl SkinDataV3 {
    pub(super) fn of(s: &Skin) -> SkinDataV3 {
        SkinDataV3 {
            joints: s.joints.clone(),
            inverse_bind: s.inverse_bind.iter().map(Mat4::to_cols_array).collect(),
            vertex_joints: s.influences.iter().map(|i| i.joints).collect(),
            vertex_weights: s.influences.iter().map(|i| i.weights).collect(),
        }
    }

    /// The names of the nodes the skin needs.
    pub(super) fn joints(&self) -> &[String] {
        &self.joints
    }

    /// The skin, checked against a mesh of `vertices` vertices (that its
    /// joints are nodes is checked with the nodes).
    pub(super) fn build(self, vertices: usize) -> Result<Skin, MeshFault> {
        let n = self.joints.len();
        if n == 0 || n > u16::MAX as usize {
            return Err(MeshFault::JointCount(n));
        }
        if self.inverse_bind.len() != n {
            return Err(MeshFault::InverseBindCount {
                matrices: self.inverse_bind.len(),
                joints: n,
            });
        }
        let mut inverse_bind = Vec::with_capacity(n);
        for (k, m) in self.inverse_bind.iter().enumerate() {
            let m = Mat4::from_cols_array(m);
            if !m.is_finite() || m.determinant().abs() < 1e-12 {
                return Err(MeshFault::InverseBindNotInvertible(self.joints[k].clone()));
            }
            inverse_bind.push(m);
        }
        for (what, len) in [
            ("vertex_joints", self.vertex_joints.len()),
            ("vertex_weights", self.vertex_weights.len()),
        ] {
            if len != vertices {
                return Err(MeshFault::InfluenceCount {
                    what,
                    count: len,
                    positions: vertices,
                });
            }
        }
        let mut influences = Vec::with_capacity(vertices);
        for (v, (joints, weights)) in self
            .vertex_joints
            .iter()
            .zip(&self.vertex_weights)
            .enumerate()
        {
            if weights.iter().any(|w| !w.is_finite() || *w < 0.0)
                || weights.iter().sum::<f32>() <= 0.0
            {
                return Err(MeshFault::BadWeights {
                    vertex: v,
                    weights: *weights,
                });
            }
            if let Some(j) = joints
                .iter()
                .zip(weights)
                .find(|&(&j, &w)| w > 0.0 && j as usize >= n)
            {
                return Err(MeshFault::JointBeyond {
                    vertex: v,
                    joint: *j.0,
                    joints: n,
                });
            }
            influences.push(Influence {
                joints: *joints,
                weights: *weights,
            });
        }
        Ok(Skin {
            joints: self.joints,
            inverse_bind,
            influences,
        })
    }
}
