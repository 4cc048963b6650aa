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

#[cfg(test)]
mod tests {
    use super::*;

    /// The materials of a glTF made of `materials` (JSON).
    fn materials(materials: &str) -> gltf::Document {
        let text = format!(
            r#"{{ "asset": {{ "version": "2.0" }},
                 "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_unlit"],
                 "materials": {materials} }}"#
        );
        gltf::Gltf::from_slice(text.as_bytes()).unwrap().document
    }

    /// Every factor of the core material lands in its pbr parameter, each
    /// clamped to the parameter's own range (emission's strength goes to
    /// 100), and glTF's defaults where the file says nothing.
    #[test]
    fn the_core_material_is_pbr_with_every_factor_the_file_gives() {
        let doc = materials(
            r#"[{ "pbrMetallicRoughness": { "baseColorFactor": [0.1, 0.2, 0.3, 0.4],
                    "metallicFactor": 0.75, "roughnessFactor": 0.25 },
                  "emissiveFactor": [1.0, 0.5, 0.0], "alphaMode": "MASK", "alphaCutoff": 0.3,
                  "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 40 },
                                  "KHR_materials_unlit": {} } },
                { "alphaMode": "BLEND",
                  "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 400 } } },
                {}]"#,
        );
        let all: Vec<Material> = doc.materials().map(|m| pbr_of(&m)).collect();
        let get = |m: &Material, name: &str| m.get(name).unwrap().to_vec();
        let m = &all[0];
        assert_eq!(m.shader, Shader::Pbr);
        assert_eq!(get(m, "color"), [0.1, 0.2, 0.3]);
        assert_eq!(get(m, "alpha"), [0.4]);
        assert_eq!(
            (get(m, "metallic"), get(m, "roughness")),
            (vec![0.75], vec![0.25])
        );
        assert_eq!(get(m, "emissive"), [1.0, 0.5, 0.0]);
        assert_eq!(get(m, "emissive_strength"), [40.0]);
        assert_eq!(
            (get(m, "alpha_cutoff"), get(m, "unlit")),
            (vec![0.3], vec![1.0])
        );
        assert_eq!(m.alpha, Alpha::Mask);
        assert_eq!(
            get(&all[1], "emissive_strength"),
            [100.0],
            "clamped to its range"
        );
        assert_eq!(all[1].alpha, Alpha::Blend);
        let plain = &all[2];
        assert_eq!(
            (get(plain, "metallic"), get(plain, "roughness")),
            (vec![1.0], vec![1.0])
        );
        assert_eq!(get(plain, "emissive_strength"), [1.0]);
        assert_eq!(
            (get(plain, "alpha_cutoff"), get(plain, "unlit")),
            (vec![0.5], vec![0.0])
        );
        assert_eq!(plain.alpha, Alpha::Opaque);
    }
}
