//! A mesh's morph targets on disk (version 6): offsets in the mesh's
//! normalised space, as `positions` are, and the weights of a node that
//! keys none.

use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use crate::common::geometry::{Morph, MorphTarget};

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MorphDataV6 {
    targets: Vec<TargetDataV6>,
    weights: Vec<f32>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetDataV6 {
    name: String,
    /// One per position.
    positions: Vec<[f32; 3]>,
    /// One per position, or none (the normals stay).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    normals: Vec<[f32; 3]>,
}

impl MorphDataV6 {
    pub(super) fn of(m: &Morph) -> MorphDataV6 {
        MorphDataV6 {
            targets: m
                .targets
                .iter()
                .map(|t| TargetDataV6 {
                    name: t.name.clone(),
                    positions: t.positions.clone(),
                    normals: t.normals.clone(),
                })
                .collect(),
            weights: m.weights.clone(),
        }
    }

    /// The morph, checked against a mesh of `vertices` vertices.
    pub(super) fn build(self, vertices: usize) -> Result<Morph, MeshFault> {
        if self.targets.is_empty() {
            return Err(MeshFault::NoMorphTargets);
        }
        if self.weights.len() != self.targets.len() {
            return Err(MeshFault::MorphWeightCount {
                weights: self.weights.len(),
                targets: self.targets.len(),
            });
        }
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err(MeshFault::MorphWeightNotFinite);
        }
        let mut targets = Vec::with_capacity(self.targets.len());
        for (k, t) in self.targets.into_iter().enumerate() {
            if t.positions.len() != vertices {
                return Err(MeshFault::TargetPositionCount {
                    index: k,
                    name: t.name,
                    positions: t.positions.len(),
                    vertices,
                });
            }
            if !t.normals.is_empty() && t.normals.len() != vertices {
                return Err(MeshFault::TargetNormalCount {
                    index: k,
                    name: t.name,
                    normals: t.normals.len(),
                    vertices,
                });
            }
            if t.positions
                .iter()
                .chain(&t.normals)
                .flatten()
                .any(|v| !v.is_finite())
            {
                return Err(MeshFault::TargetNotFinite {
                    index: k,
                    name: t.name,
                });
            }
            targets.push(MorphTarget {
                name: t.name,
                positions: t.positions,
                normals: t.normals,
            });
        }
        Ok(Morph {
            targets,
            weights: self.weights,
        })
    }
}
