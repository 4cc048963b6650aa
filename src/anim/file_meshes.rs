//! The keyframe file's own meshes (version 2): each embedded in the file as
//! its normalised vertices and triangles with the placement back to its
//! own coordinates, so a file is still one self-contained thing to move,
//! mail and save atomically.
//!
//! ```json
//! "meshes": [
//!   { "name": "teapot", "placement": { "translation": [0, 0.8, 0], "scale": [1.5, 1.5, 1.5] },
//!     "positions": [[-1, -0.5, 0.2], ...], "normals": [[0, 1, 0], ...],
//!     "triangles": [[0, 1, 2], ...] }
//! ]
//! ```
//!
//! A node draws one with `"mesh": { "custom": 0, "shader": ... }` (its index
//! in `meshes`) where a built-in shape has `"shape": "cube"`. Positions lie
//! in [-1, 1]^3 (the shaders' model space); drawn at world × placement, the
//! mesh is where its own coordinates put it.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::geometry::{CustomMesh, Geometry, Influence, Skin, Vertex};

/// Positions may overshoot [-1, 1] by this much (rounding in other tools).
const SLACK: f32 = 1e-3;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlacementV2 {
    translation: [f32; 3],
    scale: [f32; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MeshDataV2 {
    name: String,
    placement: PlacementV2,
    #[serde(default, skip_serializing_if = "is_false")]
    two_sided: bool,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    /// Version 3: the skeleton that deforms the mesh.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    skin: Option<SkinDataV3>,
}

/// A skin on disk (version 3): joints by node name, an inverse bind matrix
/// per joint (column-major, 16 numbers), and per vertex four joints (indices
/// into `joints`) and their weights.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SkinDataV3 {
    joints: Vec<String>,
    inverse_bind: Vec<[f32; 16]>,
    vertex_joints: Vec<[u16; 4]>,
    vertex_weights: Vec<[f32; 4]>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl MeshDataV2 {
    pub(super) fn name(&self) -> &str {
        &self.name
    }

    /// The on-disk form. The placement is a translation and a scale (what
    /// [`CustomMesh::normalized`] makes).
    pub(super) fn of(m: &CustomMesh) -> MeshDataV2 {
        let p = m.placement;
        MeshDataV2 {
            name: m.name.clone(),
            placement: PlacementV2 {
                translation: p.w_axis.truncate().to_array(),
                scale: [p.x_axis.x, p.y_axis.y, p.z_axis.z],
            },
            two_sided: m.two_sided,
            positions: m.geometry.vertices.iter().map(|v| v.position).collect(),
            normals: m.geometry.vertices.iter().map(|v| v.normal).collect(),
            triangles: m
                .geometry
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
            skin: m.skin.as_ref().map(|s| SkinDataV3 {
                joints: s.joints.clone(),
                inverse_bind: s.inverse_bind.iter().map(Mat4::to_cols_array).collect(),
                vertex_joints: s.influences.iter().map(|i| i.joints).collect(),
                vertex_weights: s.influences.iter().map(|i| i.weights).collect(),
            }),
        }
    }

    pub(super) fn has_skin(&self) -> bool {
        self.skin.is_some()
    }

    /// The names of the nodes the mesh's skin needs.
    pub(super) fn joints(&self) -> &[String] {
        self.skin.as_ref().map_or(&[], |s| &s.joints)
    }

    /// The mesh, checked: `at` names it in errors (`mesh 0 "teapot"`).
    pub(super) fn build(self, at: &str) -> Result<CustomMesh, String> {
        let t = Vec3::from(self.placement.translation);
        let s = Vec3::from(self.placement.scale);
        if !t.is_finite() || !s.is_finite() || s.min_element() <= 0.0 {
            return Err(format!(
                "{at}: placement must be finite with a positive scale"
            ));
        }
        if self.normals.len() != self.positions.len() {
            return Err(format!(
                "{at}: {} normals for {} positions",
                self.normals.len(),
                self.positions.len()
            ));
        }
        for (i, p) in self.positions.iter().enumerate() {
            let p = Vec3::from(*p);
            if !p.is_finite() || p.abs().max_element() > 1.0 + SLACK {
                return Err(format!(
                    "{at}: position {i} {p} is outside the model space [-1, 1]^3"
                ));
            }
        }
        if let Some(i) = self
            .normals
            .iter()
            .position(|n| !Vec3::from(*n).is_finite())
        {
            return Err(format!("{at}: normal {i} is not finite"));
        }
        let count = self.positions.len() as u32;
        if let Some(t) = self
            .triangles
            .iter()
            .find(|t| t.iter().any(|&v| v >= count))
        {
            return Err(format!(
                "{at}: triangle {t:?} names a vertex beyond the {count} positions"
            ));
        }
        let skin = match self.skin {
            Some(skin) => Some(skin.build(at, self.positions.len())?),
            None => None,
        };
        Ok(CustomMesh {
            name: self.name,
            geometry: Geometry {
                vertices: self
                    .positions
                    .iter()
                    .zip(&self.normals)
                    .map(|(&position, &normal)| Vertex { position, normal })
                    .collect(),
                indices: self.triangles.into_iter().flatten().collect(),
            },
            placement: Mat4::from_translation(t) * Mat4::from_scale(s),
            two_sided: self.two_sided,
            skin,
        })
    }
}

impl SkinDataV3 {
    /// The skin, checked against a mesh of `vertices` vertices (that its
    /// joints are nodes is checked with the nodes).
    fn build(self, at: &str, vertices: usize) -> Result<Skin, String> {
        let n = self.joints.len();
        if n == 0 || n > u16::MAX as usize {
            return Err(format!(
                "{at}: a skin has 1 to {} joints, not {n}",
                u16::MAX
            ));
        }
        if self.inverse_bind.len() != n {
            return Err(format!(
                "{at}: {} inverse bind matrices for {n} joints",
                self.inverse_bind.len()
            ));
        }
        let mut inverse_bind = Vec::with_capacity(n);
        for (k, m) in self.inverse_bind.iter().enumerate() {
            let m = Mat4::from_cols_array(m);
            if !m.is_finite() || m.determinant().abs() < 1e-12 {
                return Err(format!(
                    "{at}: the inverse bind matrix of joint `{}` is not finite and invertible",
                    self.joints[k]
                ));
            }
            inverse_bind.push(m);
        }
        for (what, len) in [
            ("vertex_joints", self.vertex_joints.len()),
            ("vertex_weights", self.vertex_weights.len()),
        ] {
            if len != vertices {
                return Err(format!("{at}: {len} {what} for {vertices} positions"));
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
                return Err(format!(
                    "{at}: vertex {v}'s weights {weights:?} must be at least 0 and not all 0"
                ));
            }
            if let Some(j) = joints
                .iter()
                .zip(weights)
                .find(|&(&j, &w)| w > 0.0 && j as usize >= n)
            {
                return Err(format!(
                    "{at}: vertex {v} names joint {}, but the skin has {n}",
                    j.0
                ));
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
