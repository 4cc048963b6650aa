//! Skins: a skinned primitive's joints and weights per vertex (folded to
//! the four strongest), and each skinned mesh bound to its glTF skin's
//! joints and inverse bind matrices once the whole hierarchy is known.

use glam::Mat4;
use gltf::accessor::Dimensions;

use super::builder::{PendingSkin, SceneBuilder};
use crate::common::geometry::{Influence, Skin};
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::Ints;

impl SceneBuilder<'_> {
    /// A skinned primitive's joints and weights per vertex: JOINTS_0 and
    /// WEIGHTS_0, and JOINTS_1/WEIGHTS_1 where there are more than four,
    /// folded to the four largest (renormalised). A vertex with no weight
    /// at all is an error.
    pub(super) fn influences(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<Influence>, GltfError> {
        let mut sets = Vec::new();
        for set in 0..2 {
            let (j, w) = (
                prim.get(&gltf::Semantic::Joints(set)),
                prim.get(&gltf::Semantic::Weights(set)),
            );
            let (j, w) = match (j, w) {
                (Some(j), Some(w)) => (j, w),
                (None, None) => break,
                _ => {
                    return Err(GltfError::invalid(
                        self.path,
                        at,
                        format!("has only one of JOINTS_{set} and WEIGHTS_{set}"),
                    ));
                }
            };
            let joints = self.reader.joints(&j, &format!("JOINTS_{set} of {at}"))?;
            let weights = self.reader.floats(
                &w,
                &format!("WEIGHTS_{set} of {at}"),
                Dimensions::Vec4,
                Ints::NORMALIZED,
            )?;
            for (name, n) in [("JOINTS", joints.len()), ("WEIGHTS", weights.len())] {
                if n / 4 != vertices {
                    return Err(GltfError::invalid(
                        self.path,
                        at,
                        format!("{name}_{set} has {} elements, POSITION {vertices}", n / 4),
                    ));
                }
            }
            sets.push((joints, weights));
        }
        if sets.is_empty() {
            return Err(GltfError::invalid(
                self.path,
                at,
                "is drawn by a skinned node but has no JOINTS_0 and WEIGHTS_0",
            ));
        }
        (0..vertices)
            .map(|v| {
                let pairs = sets
                    .iter()
                    .flat_map(|(j, w)| (0..4).map(move |k| (j[v * 4 + k] as u16, w[v * 4 + k])));
                Influence::strongest(pairs).ok_or_else(|| {
                    GltfError::invalid(
                        self.path,
                        at,
                        format!("vertex {v} has no positive joint weight"),
                    )
                })
            })
            .collect()
    }

    /// Gives each skinned mesh its skin, now that every joint has its name.
    pub(super) fn bind_skins(&mut self, gltf: &gltf::Gltf) -> Result<(), GltfError> {
        for PendingSkin {
            mesh,
            skin,
            influences,
        } in std::mem::take(&mut self.skinned)
        {
            let skin = gltf.skins().nth(skin).expect("a skin the file has");
            let at = format!("skins[{}]", skin.index());
            let joints = self.joint_names(&skin, &at)?;
            let inverse_bind = self.inverse_binds(&skin, &at, joints.len())?;
            // Weightless slots were dropped by `Influence::strongest` (their
            // joint is 0, which every skin has), so every joint here weighs.
            if let Some(bad) = influences
                .iter()
                .flat_map(|i| i.joints)
                .find(|&j| j as usize >= joints.len())
            {
                return Err(GltfError::invalid(
                    self.path,
                    &at,
                    format!(
                        "a vertex names joint {bad}, but the skin has {}",
                        joints.len()
                    ),
                ));
            }
            self.scene.set_skin(
                mesh,
                Skin {
                    joints,
                    inverse_bind,
                    influences,
                },
            );
        }
        Ok(())
    }

    /// The names of `skin`'s joints (at `at`), each a node of the scene:
    /// 1 to 65535 of them.
    fn joint_names(&self, skin: &gltf::Skin, at: &str) -> Result<Vec<String>, GltfError> {
        let mut joints = Vec::new();
        for j in skin.joints() {
            let Some(our_node) = self.from_gltf[j.index()] else {
                return Err(GltfError::invalid(
                    self.path,
                    at,
                    format!("joint nodes[{}] is not in the scene", j.index()),
                ));
            };
            joints.push(self.scene.nodes()[our_node].name.clone());
        }
        if joints.is_empty() || joints.len() > u16::MAX as usize {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!("has {} joints; 1 to {} are allowed", joints.len(), u16::MAX),
            ));
        }
        Ok(joints)
    }

    /// `skin`'s inverse bind matrices, one for each of its `joints` (the
    /// identity where the file gives none).
    fn inverse_binds(
        &self,
        skin: &gltf::Skin,
        at: &str,
        joints: usize,
    ) -> Result<Vec<Mat4>, GltfError> {
        let Some(a) = skin.inverse_bind_matrices() else {
            return Ok(vec![Mat4::IDENTITY; joints]);
        };
        let m = self.reader.floats(
            &a,
            &format!("inverseBindMatrices of {at}"),
            Dimensions::Mat4,
            Ints::NONE,
        )?;
        if m.len() / 16 < joints {
            return Err(GltfError::invalid(
                self.path,
                at,
                format!("{} inverse bind matrices for {joints} joints", m.len() / 16),
            ));
        }
        Ok(m.chunks(16)
            .take(joints)
            .map(Mat4::from_cols_slice)
            .collect())
    }
}
