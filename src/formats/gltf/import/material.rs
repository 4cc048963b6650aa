//! glTF materials as ours: our shader and its parameters from our extras,
//! else the core material's look in lambert (base colour, and roughness as
//! shininess); and the one warning for the maps that are not read.

use serde_json::Value;

use super::builder::{SceneBuilder, Warnings};
use super::extras::our_extras;
use crate::common::material::{Material, ParamValueError, Shader, ShaderRegistry};

impl SceneBuilder<'_> {
    /// Material `m` as ours, made once per glTF material.
    pub(super) fn material(&mut self, m: &gltf::Material) -> Material {
        if let Some(done) = self.materials.get(&m.index()) {
            return *done;
        }
        let out = match our_extras(m.extras()).and_then(|v| material_from_extras(&v).ok()) {
            Some(mat) => mat,
            None => lambert_of(m),
        };
        self.materials.insert(m.index(), out);
        out
    }
}

/// The core material's look in lambert: its base colour, and its roughness
/// as shininess.
fn lambert_of(m: &gltf::Material) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let c = pbr.base_color_factor();
    let mut mat = Material::new(Shader::Lambert);
    let color = [c[0], c[1], c[2]].map(|v| v.clamp(0.0, 1.0));
    let _ = mat.set("color", &color);
    // GGX roughness to a Blinn-Phong exponent: n = 2/α² − 2, α = r².
    let r = pbr.roughness_factor().clamp(0.05, 1.0);
    let shininess = (2.0 / (r * r * r * r) - 2.0).clamp(1.0, 256.0);
    let _ = mat.set("shininess", &[shininess]);
    mat
}

/// Why our extras on a material do not make a material: then the material
/// is the glTF one's look in lambert.
#[derive(Debug, thiserror::Error)]
pub(super) enum ExtrasError {
    #[error("shader: {0}")]
    Shader(serde_json::Error),
    #[error(transparent)]
    Param(#[from] ParamValueError),
}

/// A material from our extras: `{ "shader": "fire", "params": { ... } }`,
/// with the built-in shaders' parameters.
pub(super) fn material_from_extras(v: &Value) -> Result<Material, ExtrasError> {
    let shader: Shader = serde_json::from_value(v.get("shader").cloned().unwrap_or_default())
        .map_err(ExtrasError::Shader)?;
    let mut m = Material::new(shader);
    if let Some(params) = v.get("params").and_then(Value::as_object) {
        let params = params.iter().map(|(k, v)| (k.as_str(), v));
        m.set_params_json_in(ShaderRegistry::builtin(), params)?;
    }
    Ok(m)
}

/// One warning for the materials with maps that are not imported:
/// emissive, occlusion and metal/roughness.
pub(super) fn warn_of_maps_not_read(gltf: &gltf::Gltf, warnings: &mut Warnings) {
    let maps = gltf
        .materials()
        .filter(|m| {
            m.emissive_texture().is_some()
                || m.occlusion_texture().is_some()
                || m.pbr_metallic_roughness()
                    .metallic_roughness_texture()
                    .is_some()
        })
        .count();
    if maps > 0 {
        warnings.add(format!(
            "{maps} materials have emissive, occlusion or metal/roughness maps, which \
             are not imported (base-colour textures and normal maps are)"
        ));
    }
}
