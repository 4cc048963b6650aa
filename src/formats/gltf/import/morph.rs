//! Morph targets: a primitive's POSITION and NORMAL offsets per target,
//! their names (`targetNames` in the mesh's extras), and the weights they
//! hold where no animation drives them (the node's, else the mesh's).

use glam::Vec4;
use gltf::accessor::Dimensions;
use serde_json::Value;

use super::builder::SceneBuilder;
use crate::common::geometry::MorphTarget;
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::Ints;
use crate::formats::gltf::curve::Channel;

impl SceneBuilder<'_> {
    /// The morph target weights our node `our_node` (drawing glTF node
    /// `node`'s mesh) has where no animation drives them: the node's own
    /// (glTF's node.weights), else its mesh's.
    pub(super) fn fixed_weights(
        &mut self,
        node: &gltf::Node,
        our_node: usize,
    ) -> Result<(), GltfError> {
        let Some(morph) = self.scene.morph_of(our_node) else {
            return Ok(());
        };
        let weights = match node.weights() {
            Some(w) if w.len() != morph.targets.len() => {
                return Err(GltfError::invalid(
                    self.path,
                    format!("nodes[{}].weights", node.index()),
                    format!(
                        "has {} weights, but its mesh has {} morph targets",
                        w.len(),
                        morph.targets.len()
                    ),
                ));
            }
            Some(w) => w.to_vec(),
            None => morph.weights.clone(),
        };
        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
            return Err(GltfError::invalid(
                self.path,
                format!("nodes[{}].weights[{i}]", node.index()),
                "is not a finite number",
            ));
        }
        self.curves[our_node].weights = weights
            .into_iter()
            .map(|w| Channel::Fixed(Vec4::new(w, 0.0, 0.0, 0.0)))
            .collect();
        Ok(())
    }

    /// A primitive's morph targets: per target its POSITION offsets and
    /// NORMAL offsets (empty where the target has none), one per vertex.
    pub(super) fn morph_targets(
        &self,
        prim: &gltf::Primitive,
        at: &str,
        vertices: usize,
    ) -> Result<Vec<MorphTarget>, GltfError> {
        let mut out = Vec::new();
        for (t, target) in prim.morph_targets().enumerate() {
            let read =
                |a: Option<gltf::Accessor>, what: &str| -> Result<Vec<[f32; 3]>, GltfError> {
                    let Some(a) = a else {
                        return Ok(Vec::new());
                    };
                    let role = format!("targets[{t}].{what} of {at}");
                    let ints = match what {
                        "POSITION" => self.allowed_ints(Ints::NONE, Ints::SIGNED),
                        _ => self.allowed_ints(Ints::NONE, Ints::SIGNED_NORMALIZED),
                    };
                    let v = self.reader.floats(&a, &role, Dimensions::Vec3, ints)?;
                    if v.len() / 3 != vertices {
                        return Err(GltfError::invalid(
                            self.path,
                            at,
                            format!(
                                "targets[{t}].{what} has {} elements, POSITION {vertices}",
                                v.len() / 3
                            ),
                        ));
                    }
                    Ok(v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
                };
            let mut positions = read(target.positions(), "POSITION")?;
            if positions.is_empty() {
                positions = vec![[0.0; 3]; vertices];
            }
            out.push(MorphTarget {
                name: format!("target{t}"),
                positions,
                normals: read(target.normals(), "NORMAL")?,
            });
        }
        Ok(out)
    }

    /// The weights `targets` morph targets of glTF mesh `mesh` hold by
    /// default: the mesh's `weights`, else zero.
    pub(super) fn default_weights(
        &self,
        mesh: &gltf::Mesh,
        targets: usize,
    ) -> Result<Vec<f32>, GltfError> {
        let weights = match mesh.weights() {
            Some(w) if w.len() != targets => {
                return Err(GltfError::invalid(
                    self.path,
                    format!("meshes[{}].weights", mesh.index()),
                    format!("has {} weights for {targets} morph targets", w.len()),
                ));
            }
            Some(w) => w.to_vec(),
            None => vec![0.0; targets],
        };
        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
            return Err(GltfError::invalid(
                self.path,
                format!("meshes[{}].weights[{i}]", mesh.index()),
                "is not a finite number",
            ));
        }
        Ok(weights)
    }
}

/// The names of a mesh's morph targets where the file gives them: the
/// `targetNames` of the mesh's extras (Blender's exporter and three.js
/// both use it), else none.
pub(super) fn extras_target_names(mesh: &gltf::Mesh) -> Vec<String> {
    mesh.extras()
        .as_ref()
        .and_then(|raw| serde_json::from_str::<Value>(raw.get()).ok())
        .and_then(|v| v.get("targetNames").cloned())
        .and_then(|v| serde_json::from_value::<Vec<String>>(v).ok())
        .unwrap_or_default()
}
