//! Materials: pbr as the core glTF material it is (glTF 2.0 §5.19, §5.22:
//! its factors, alpha mode and cutoff, its maps, and the extensions
//! KHR_materials_emissive_strength and KHR_materials_unlit), each other
//! shader as the glTF material that looks most like it (base colour,
//! emission, roughness); every one with its own shader and parameters in
//! our extras; one glTF material per [`MaterialKey`].

use std::collections::{BTreeSet, HashMap};

use serde_json::{Value, json};

use crate::common::material::{Alpha, Material, Shader, ShaderRegistry};
use crate::formats::gltf::EXTRAS_KEY;

/// The glTF textures a material reads, by index (written before it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(super) struct TextureRefs {
    pub(super) base_color: Option<usize>,
    /// The normal map and its scale's bits.
    pub(super) normal_map: Option<(usize, u32)>,
    pub(super) metal_rough: Option<usize>,
    pub(super) occlusion: Option<usize>,
    pub(super) emissive: Option<usize>,
}

impl TextureRefs {
    /// Whether it reads any texture (and so texture coordinates).
    pub(super) fn any(&self) -> bool {
        *self != TextureRefs::default()
    }
}

/// A material's identity in the export: two of ours with the same key are
/// one glTF material.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct MaterialKey {
    shader: Shader,
    /// Its parameters' bits.
    params: [u32; 16],
    alpha: Alpha,
    /// Drawn from both sides.
    two_sided: bool,
    pub(super) textures: TextureRefs,
}

impl MaterialKey {
    /// The key of `material` drawn from both sides or not, with the
    /// textures `textures`.
    pub(super) fn new(material: &Material, two_sided: bool, textures: TextureRefs) -> MaterialKey {
        MaterialKey {
            shader: material.shader,
            params: material.params.map(f32::to_bits),
            alpha: material.alpha,
            two_sided,
            textures,
        }
    }
}

/// The glTF materials written so far, and the extensions they use.
#[derive(Default)]
pub(super) struct Materials {
    /// The glTF material of each key written so far.
    index_of: HashMap<MaterialKey, usize>,
    pub(super) json: Vec<Value>,
    /// The extensions the materials use (the root's `extensionsUsed`).
    pub(super) extensions: BTreeSet<&'static str>,
}

impl Materials {
    /// The glTF material of `material` as `key` draws it, written once.
    pub(super) fn material(&mut self, key: MaterialKey, material: &Material) -> usize {
        let next = self.json.len();
        let mat = *self.index_of.entry(key).or_insert(next);
        if mat == next {
            let mut m = if material.shader == Shader::Pbr {
                pbr_json(material, key.two_sided)
            } else {
                material_json(material, key.two_sided)
            };
            with_textures(&mut m, material, &key.textures);
            if let Some(used) = m.get("extensions").and_then(Value::as_object) {
                for name in [EMISSIVE_STRENGTH, UNLIT] {
                    if used.contains_key(name) {
                        self.extensions.insert(name);
                    }
                }
            }
            self.json.push(m);
        }
        mat
    }
}

const EMISSIVE_STRENGTH: &str = "KHR_materials_emissive_strength";
const UNLIT: &str = "KHR_materials_unlit";

/// A texture reference (textureInfo, §5.23), reading TEXCOORD_0.
fn info(index: usize) -> Value {
    json!({ "index": index })
}

/// Material `m`'s textures put in its glTF material `j`: the base colour
/// and the normal map (with its scale), and the pbr maps, occlusion with
/// its strength (the `occlusion` parameter).
fn with_textures(j: &mut Value, m: &Material, t: &TextureRefs) {
    if let Some(i) = t.base_color {
        j["pbrMetallicRoughness"]["baseColorTexture"] = info(i);
    }
    if let Some((i, scale)) = t.normal_map {
        j["normalTexture"] = json!({ "index": i, "scale": f32::from_bits(scale) });
    }
    if let Some(i) = t.metal_rough {
        j["pbrMetallicRoughness"]["metallicRoughnessTexture"] = info(i);
    }
    if let Some(i) = t.occlusion {
        let strength = m.get("occlusion").map_or(1.0, |v| v[0]);
        j["occlusionTexture"] = json!({ "index": i, "strength": strength });
    }
    if let Some(i) = t.emissive {
        j["emissiveTexture"] = info(i);
    }
}

/// The pbr shader as the core glTF material: baseColorFactor (colour and
/// alpha), metallicFactor, roughnessFactor, emissiveFactor (where not
/// black) with KHR_materials_emissive_strength (where not 1), alphaMode
/// (where not OPAQUE) and alphaCutoff (for MASK, the only mode it means
/// anything in), doubleSided, KHR_materials_unlit; and its parameters in
/// our extras. A parameter the shader lacks (its table can be edited while
/// the program runs) is glTF's default.
fn pbr_json(m: &Material, two_sided: bool) -> Value {
    let get = |name: &str, default: &[f32]| -> Vec<f32> {
        m.get(name)
            .filter(|v| v.len() == default.len())
            .map_or_else(|| default.to_vec(), <[f32]>::to_vec)
    };
    let color = get("color", &[1.0; 3]);
    let alpha = get("alpha", &[1.0])[0];
    let mut out = json!({
        "name": m.shader.name(),
        "pbrMetallicRoughness": {
            "baseColorFactor": [color[0], color[1], color[2], alpha],
            "metallicFactor": get("metallic", &[1.0])[0],
            "roughnessFactor": get("roughness", &[1.0])[0],
        },
        "extras": our_extras(m),
    });
    let emissive = get("emissive", &[0.0; 3]);
    if emissive != [0.0; 3] {
        out["emissiveFactor"] = json!(emissive);
    }
    let strength = get("emissive_strength", &[1.0])[0];
    if strength != 1.0 {
        out["extensions"][EMISSIVE_STRENGTH] = json!({ "emissiveStrength": strength });
    }
    if get("unlit", &[0.0])[0] != 0.0 {
        out["extensions"][UNLIT] = json!({});
    }
    if m.alpha != Alpha::Opaque {
        out["alphaMode"] = json!(m.alpha.gltf_name());
    }
    if m.alpha == Alpha::Mask {
        out["alphaCutoff"] = json!(get("alpha_cutoff", &[0.5])[0]);
    }
    if two_sided {
        out["doubleSided"] = json!(true);
    }
    out
}

/// Our shader and its parameters, under our key.
fn our_extras(m: &Material) -> Value {
    json!({ EXTRAS_KEY: { "shader": m.shader.name(), "params": m.params_json_in(ShaderRegistry::builtin()) } })
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * t).clamp(0.0, 1.0))
}

fn scale(c: [f32; 3], s: f32) -> [f32; 3] {
    c.map(|v| (v * s).clamp(0.0, 1.0))
}

/// What a PBR viewer can show of one of our materials: glTF's
/// metallic-roughness factors (metallic is always 0).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PbrFactors {
    base_color: [f32; 3],
    emissive: [f32; 3],
    roughness: f32,
}

/// The PBR factors that look most like a material's shader. A parameter
/// the shader lacks (its table can be edited while the program runs)
/// counts as mid grey, or 1.
fn pbr_factors(m: &Material) -> PbrFactors {
    let c = |name: &str| -> [f32; 3] {
        match m.get(name) {
            Some(&[r, g, b]) => [r, g, b],
            _ => [0.5; 3],
        }
    };
    let s = |name: &str| m.get(name).map_or(1.0, |v| v[0]);
    const BLACK: [f32; 3] = [0.0; 3];
    let (base_color, emissive, roughness) = match m.shader {
        // Blinn-Phong exponent to a GGX roughness: α² ≈ 2 / (n + 2).
        Shader::Lambert => (
            c("color"),
            BLACK,
            (2.0 / (s("shininess") + 2.0)).sqrt().sqrt(),
        ),
        Shader::Fire | Shader::Flame => {
            let flame = mix(c("color2"), c("color1"), 0.5);
            (flame, scale(flame, s("intensity").min(1.0)), 1.0)
        }
        Shader::Clouds => (mix(c("sky"), c("cloud"), s("coverage")), BLACK, 0.9),
        Shader::Marble => (mix(c("base"), c("vein"), 0.2), BLACK, 0.3),
        Shader::Lava => (
            mix(c("hot"), c("crust"), s("crust_amount")),
            scale(
                c("hot"),
                (1.0 - s("crust_amount")) * (s("glow") * 0.5).min(1.0),
            ),
            0.8,
        ),
        Shader::Plasma => (
            mix(c("core"), c("color"), 0.5),
            scale(c("color"), (s("rim") * 0.5).min(1.0)),
            0.5,
        ),
        // Written as itself (pbr_json); its look, for completeness.
        Shader::Pbr => (c("color"), c("emissive"), s("roughness")),
    };
    PbrFactors {
        base_color,
        emissive,
        roughness,
    }
}

fn material_json(m: &Material, two_sided: bool) -> Value {
    let PbrFactors {
        base_color: base,
        emissive,
        roughness,
    } = pbr_factors(m);
    let mut out = json!({
        "name": m.shader.name(),
        "pbrMetallicRoughness": {
            "baseColorFactor": [base[0], base[1], base[2], 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": roughness.clamp(0.0, 1.0),
        },
        "extras": our_extras(m),
    });
    if emissive != [0.0; 3] {
        out["emissiveFactor"] = json!(emissive);
    }
    if two_sided {
        out["doubleSided"] = json!(true);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn material(shader: Shader, params: &[(&str, &[f32])]) -> Material {
        let mut m = Material::new(shader);
        for (name, v) in params {
            m.set(name, v).unwrap();
        }
        m
    }

    /// A material's PBR factors as (base colour, emission, roughness).
    fn look(m: &Material) -> ([f32; 3], [f32; 3], f32) {
        let f = pbr_factors(m);
        (f.base_color, f.emissive, f.roughness)
    }

    fn near(a: [f32; 3], b: [f32; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6)
    }

    /// Each shader's base colour, emission and roughness, from parameters
    /// chosen so every term shows (values worked by hand).
    #[test]
    fn each_shader_looks_as_its_parameters_say() {
        let lambert = material(
            Shader::Lambert,
            &[("color", &[0.2, 0.4, 0.6]), ("shininess", &[30.0])],
        );
        let (base, glow, rough) = look(&lambert);
        // α = (2 / (30 + 2))^½, roughness = α^½ = (1/16)^¼.
        assert!(near(base, [0.2, 0.4, 0.6]) && glow == [0.0; 3]);
        assert!((rough - 0.5).abs() < 1e-6, "{rough}");

        for shader in [Shader::Fire, Shader::Flame] {
            let dim = material(
                shader,
                &[
                    ("color1", &[1.0, 0.5, 0.0]),
                    ("color2", &[0.0, 0.5, 1.0]),
                    ("intensity", &[0.5]),
                ],
            );
            let (base, glow, rough) = look(&dim);
            assert!(near(base, [0.5, 0.5, 0.5]), "{base:?}");
            assert!(near(glow, [0.25, 0.25, 0.25]), "{glow:?}");
            assert_eq!(rough, 1.0);
            let bright = material(shader, &[("intensity", &[3.0])]);
            let (base, glow, _) = look(&bright);
            assert!(near(glow, base), "emission at most the colour");
        }

        let clouds = material(
            Shader::Clouds,
            &[
                ("sky", &[0.0, 0.0, 1.0]),
                ("cloud", &[1.0, 1.0, 1.0]),
                ("coverage", &[0.25]),
            ],
        );
        assert_eq!(look(&clouds), ([0.25, 0.25, 1.0], [0.0; 3], 0.9));

        let marble = material(
            Shader::Marble,
            &[("base", &[0.0, 0.0, 0.0]), ("vein", &[1.0, 0.5, 0.0])],
        );
        let (base, glow, rough) = look(&marble);
        assert!(near(base, [0.2, 0.1, 0.0]) && glow == [0.0; 3] && rough == 0.3);

        let lava = material(
            Shader::Lava,
            &[
                ("hot", &[1.0, 0.5, 0.0]),
                ("crust", &[0.0, 0.0, 0.0]),
                ("crust_amount", &[0.25]),
                ("glow", &[1.0]),
            ],
        );
        let (base, glow, rough) = look(&lava);
        assert!(near(base, [0.75, 0.375, 0.0]), "{base:?}");
        // (1 − 0.25) · min(1 · 0.5, 1) of the molten colour.
        assert!(near(glow, [0.375, 0.1875, 0.0]), "{glow:?}");
        assert_eq!(rough, 0.8);
        let molten = material(Shader::Lava, &[("glow", &[4.0]), ("crust_amount", &[0.0])]);
        let (_, glow, _) = look(&molten);
        assert!(near(glow, molten.get("hot").unwrap().try_into().unwrap()));

        let plasma = material(
            Shader::Plasma,
            &[
                ("core", &[1.0, 1.0, 1.0]),
                ("color", &[0.0, 0.0, 1.0]),
                ("rim", &[1.0]),
            ],
        );
        let (base, glow, rough) = look(&plasma);
        assert!(near(base, [0.5, 0.5, 1.0]) && near(glow, [0.0, 0.0, 0.5]));
        assert_eq!(rough, 0.5);
        let strong = material(Shader::Plasma, &[("rim", &[3.0])]);
        let (_, glow, _) = look(&strong);
        assert!(near(glow, strong.get("color").unwrap().try_into().unwrap()));
    }

    #[test]
    fn mixes_and_scales_stay_in_the_unit_range() {
        assert_eq!(
            mix([0.0, 1.0, 0.5], [1.0, 0.0, 0.5], 0.25),
            [0.25, 0.75, 0.5]
        );
        assert_eq!(mix([0.0; 3], [1.0; 3], 2.0), [1.0; 3]);
        assert_eq!(mix([0.0; 3], [1.0; 3], -1.0), [0.0; 3]);
        assert_eq!(scale([0.5, 0.25, 1.0], 2.0), [1.0, 0.5, 1.0]);
        assert_eq!(scale([0.5; 3], -1.0), [0.0; 3]);
    }

    /// A material's glTF: its look's factors, its own shader and
    /// parameters in the extras, emission only where there is some.
    #[test]
    fn a_material_writes_its_look_and_its_own_parameters() {
        let lambert = material(Shader::Lambert, &[("color", &[0.2, 0.4, 0.6])]);
        let j = material_json(&lambert, false);
        assert_eq!(j["name"], "lambert");
        let f = &j["pbrMetallicRoughness"]["baseColorFactor"];
        assert_eq!(f.as_array().unwrap().len(), 4);
        assert!((f[1].as_f64().unwrap() - 0.4).abs() < 1e-6 && f[3] == 1.0);
        assert_eq!(j["pbrMetallicRoughness"]["metallicFactor"], 0.0);
        assert!(j.get("emissiveFactor").is_none() && j.get("doubleSided").is_none());
        assert_eq!(j["extras"][EXTRAS_KEY]["shader"], "lambert");
        let params = &j["extras"][EXTRAS_KEY]["params"];
        assert!((params["shininess"].as_f64().unwrap() - 32.0).abs() < 1e-6);
        assert!(params["color"].is_array());
        let fire = material(Shader::Fire, &[]);
        let j = material_json(&fire, true);
        assert!(j["emissiveFactor"].is_array() && j["doubleSided"] == true);
        assert_eq!(j["extras"][EXTRAS_KEY]["params"]["world_up"], false);
    }

    /// pbr as the core glTF material: emission's strength and unlit only
    /// where they say something (and then in `extensionsUsed`), textures by
    /// index, one glTF material per key however often it is asked for.
    #[test]
    fn pbr_writes_its_extensions_and_textures_only_where_they_say_something() {
        let glowing = material(
            Shader::Pbr,
            &[
                ("emissive", &[1.0, 0.5, 0.0]),
                ("emissive_strength", &[4.0]),
            ],
        );
        let refs = TextureRefs {
            base_color: Some(3),
            emissive: Some(5),
            ..TextureRefs::default()
        };
        let mut all = Materials::default();
        let key = MaterialKey::new(&glowing, false, refs);
        assert_eq!(all.material(key, &glowing), 0);
        assert_eq!(all.material(key, &glowing), 0, "written once");
        let j = &all.json[0];
        assert_eq!(j["emissiveFactor"], json!([1.0, 0.5, 0.0]));
        assert_eq!(j["extensions"][EMISSIVE_STRENGTH]["emissiveStrength"], 4.0);
        assert_eq!(
            j["pbrMetallicRoughness"]["baseColorTexture"],
            json!({ "index": 3 })
        );
        assert_eq!(j["emissiveTexture"], json!({ "index": 5 }));
        assert_eq!(all.extensions, BTreeSet::from([EMISSIVE_STRENGTH]));

        let dull = material(Shader::Pbr, &[("emissive", &[1.0, 0.5, 0.0])]);
        let at = all.material(
            MaterialKey::new(&dull, false, TextureRefs::default()),
            &dull,
        );
        assert_eq!(at, 1);
        assert!(all.json[1].get("extensions").is_none(), "{}", all.json[1]);
        assert!(all.json[1].get("emissiveTexture").is_none());
        assert!(
            all.json[1].get("alphaMode").is_none(),
            "OPAQUE is glTF's default"
        );
        assert!(refs.any() && !TextureRefs::default().any());
    }

    /// alphaMode where it is not OPAQUE; alphaCutoff only with MASK, the
    /// one mode it means anything in.
    #[test]
    fn pbr_writes_its_alpha_mode_and_the_cutoff_only_for_mask() {
        let written = |alpha: Alpha| {
            let mut m = material(Shader::Pbr, &[("alpha_cutoff", &[0.25])]);
            m.alpha = alpha;
            pbr_json(&m, false)
        };
        let mask = written(Alpha::Mask);
        assert_eq!(
            (&mask["alphaMode"], &mask["alphaCutoff"]),
            (&json!("MASK"), &json!(0.25))
        );
        let blend = written(Alpha::Blend);
        assert_eq!(blend["alphaMode"], "BLEND");
        assert!(blend.get("alphaCutoff").is_none());
        let opaque = written(Alpha::Opaque);
        assert!(opaque.get("alphaMode").is_none() && opaque.get("alphaCutoff").is_none());
    }
}
