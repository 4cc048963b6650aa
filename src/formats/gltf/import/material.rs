//! glTF materials as ours: our shader and its parameters from our extras,
//! else the core material as it is, in pbr: its factors, alpha mode and
//! cutoff, KHR_materials_emissive_strength and KHR_materials_unlit.

use serde_json::Value;

use super::builder::SceneBuilder;
use super::extras::our_extras;
use crate::common::material::{
    Alpha, Material, ParamKind, ParamValueError, Shader, ShaderRegistry,
};

impl SceneBuilder<'_> {
    /// Material `m` as ours, made once per glTF material.
    pub(super) fn material(&mut self, m: &gltf::Material) -> Material {
        if let Some(done) = self.materials.get(&m.index()) {
            return *done;
        }
        let out = match our_extras(m.extras()).and_then(|v| material_from_extras(&v).ok()) {
            // Our shader and parameters; the alpha mode is the core one's.
            Some(mat) => Material {
                alpha: alpha_of(m),
                ..mat
            },
            None => pbr_of(m),
        };
        self.materials.insert(m.index(), out);
        out
    }
}

/// The core material in pbr: every factor as the file gives it (within
/// the parameters' ranges), its alpha mode and cutoff, and the two
/// extensions that are factors too.
fn pbr_of(m: &gltf::Material) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let mut mat = Material::new(Shader::Pbr);
    let mut set = |name: &str, value: &[f32]| {
        let (lo, hi) = match Shader::Pbr.param(name).map(|p| p.kind) {
            Some(ParamKind::Scalar { min, max }) => (min, max),
            _ => (0.0, 1.0),
        };
        let clamped: Vec<f32> = value.iter().map(|v| v.clamp(lo, hi)).collect();
        mat.set(name, &clamped).expect("pbr has the parameter");
    };
    let c = pbr.base_color_factor();
    set("color", &c[..3]);
    set("alpha", &c[3..]);
    set("metallic", &[pbr.metallic_factor()]);
    set("roughness", &[pbr.roughness_factor()]);
    set("emissive", &m.emissive_factor());
    let strength = m
        .extension_value("KHR_materials_emissive_strength")
        .and_then(|v| v.get("emissiveStrength"))
        .and_then(Value::as_f64)
        .map_or(1.0, |s| s as f32);
    set("emissive_strength", &[strength]);
    if let Some(o) = m.occlusion_texture() {
        set("occlusion", &[o.strength()]);
    }
    set("alpha_cutoff", &[m.alpha_cutoff().unwrap_or(0.5)]);
    let unlit = m.extension_value("KHR_materials_unlit").is_some();
    set("unlit", &[if unlit { 1.0 } else { 0.0 }]);
    mat.alpha = alpha_of(m);
    mat
}

/// glTF's alphaMode as ours.
fn alpha_of(m: &gltf::Material) -> Alpha {
    match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => Alpha::Opaque,
        gltf::material::AlphaMode::Mask => Alpha::Mask,
        gltf::material::AlphaMode::Blend => Alpha::Blend,
    }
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
