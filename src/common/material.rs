//! What a mesh looks like: its primitive shape, its shader and that shader's
//! parameters.
//!
//! One table ([`Shader::params`]) describes every shader's parameters. The file
//! format validates against it, the editor builds its widgets from it, and the
//! renderer gets the packed values ([`Material::params`]) in its push constant,
//! where `glsl/common.glsl` names the same slots.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::common::shader_source::{Decl, DeclKind};

/// Primitive shapes. Every one fits inside [-1, 1]^3 in model space, which the
/// noise shaders rely on (fire fades from y = -1 to y = 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Cube,
    Sphere,
    Cylinder,
    Cone,
    Torus,
    Plane,
}

impl Shape {
    pub const ALL: [Shape; 6] = [
        Shape::Cube,
        Shape::Sphere,
        Shape::Cylinder,
        Shape::Cone,
        Shape::Torus,
        Shape::Plane,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Cube => "cube",
            Shape::Sphere => "sphere",
            Shape::Cylinder => "cylinder",
            Shape::Cone => "cone",
            Shape::Torus => "torus",
            Shape::Plane => "plane",
        }
    }
}

/// The triangles a mesh draws: one of the built-in shapes, or one of the
/// scene's own meshes (imported), by its index in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShapeRef {
    Builtin(Shape),
    Custom(u32),
}

impl From<Shape> for ShapeRef {
    fn from(s: Shape) -> ShapeRef {
        ShapeRef::Builtin(s)
    }
}

impl ShapeRef {
    pub fn builtin(self) -> Option<Shape> {
        match self {
            ShapeRef::Builtin(s) => Some(s),
            ShapeRef::Custom(_) => None,
        }
    }
}

/// The shaders in `glsl/`, one graphics pipeline each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shader {
    /// Blinn-Phong lit colour, for meshes without an effect.
    Lambert,
    /// Turbulent flame that fades out toward model-space y = -1.
    Fire,
    /// Slowly evolving clouds with diffuse lighting.
    Clouds,
    /// Flowing marble veins (the spec's "shader of your choice").
    Marble,
    /// Molten lava under a cooling, cracking crust (extra credit).
    Lava,
    /// An electric plasma shell with a rim glow (extra credit).
    Plasma,
    /// A volumetric flame: noise ray-marched inside the node's box, added
    /// on top of the scene (beyond the spec).
    Flame,
    /// glTF 2.0's metallic-roughness material (its Appendix B BRDF): what
    /// every imported glTF material is drawn with.
    Pbr,
}

/// How a material's alpha counts (glTF's `alphaMode`): not at all; as a
/// cut at the material's cutoff; or blended over what is behind. Only the
/// pbr shader has an alpha; the others are opaque whatever this says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Alpha {
    #[default]
    Opaque,
    Mask,
    Blend,
}

impl Alpha {
    pub const ALL: [Alpha; 3] = [Alpha::Opaque, Alpha::Mask, Alpha::Blend];

    /// glTF's name of it (`OPAQUE`, `MASK`, `BLEND`).
    pub fn gltf_name(self) -> &'static str {
        match self {
            Alpha::Opaque => "OPAQUE",
            Alpha::Mask => "MASK",
            Alpha::Blend => "BLEND",
        }
    }
}

/// Which pass draws a material: data of the material, so the renderer
/// asks instead of naming shaders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// The scene pass: depth-tested and written, multisampled, lit and
    /// shadowed; casts a shadow; coarsened by level of detail.
    Scene,
    /// After the scene, onto its resolved picture, added: a volume
    /// ray-marched inside its node's unit box (whatever the node's shape),
    /// drawn by the box's far faces and clipped by the scene's depth. Casts
    /// no shadow; always at full detail.
    Volume,
}

/// How a parameter is edited and validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// Linear RGB in [0, 1], three slots.
    Color,
    /// One slot, within the range (the editor's slider range; files may not exceed it).
    Scalar { min: f32, max: f32 },
    /// One slot, 0 (off) or 1 (on): a checkbox.
    Toggle,
}

/// One named parameter of a shader.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    pub name: Cow<'static, str>,
    pub kind: ParamKind,
    /// First slot in [`Material::params`].
    pub offset: usize,
    /// Default value; a scalar uses only the first component.
    pub default: [f32; 3],
    pub help: Cow<'static, str>,
}

impl ParamSpec {
    pub fn len(&self) -> usize {
        match self.kind {
            ParamKind::Color => 3,
            ParamKind::Scalar { .. } | ParamKind::Toggle => 1,
        }
    }

    pub fn is_empty(&self) -> bool {
        false
    }
}

/// Number of parameter floats that travel in the push constant (four vec4s).
pub const PARAM_SLOTS: usize = 16;
/// Slots a material may use; the renderer fills the last one per draw (the
/// editor's mark).
pub const MATERIAL_SLOTS: usize = crate::common::shader_source::SLOTS;
/// Where every noise shader keeps its `seed`.
pub const SEED_SLOT: usize = crate::common::shader_source::SEED_SLOT;

// The parameter tables, generated by build.rs from the `@param` lines of
// glsl/*.frag (src/common/shader_source.rs): one declaration per parameter, shared
// by the shader, the file format and the panel.
include!(concat!(env!("OUT_DIR"), "/params.rs"));

/// Every shader's parameter table: what the file format validates against,
/// what the panel builds its widgets from, where a material's values sit.
///
/// [`ShaderRegistry::builtin`] holds the tables built from `glsl/` (the
/// command line, the file format by default and every [`Shader::params`]
/// use it). The window owns one of its own, which starts as the built-in
/// one and takes the tables of shaders edited while it runs
/// ([`ShaderRegistry::set_params`]); it opens, saves and edits with that
/// one, so a parameter added live is kept (and a build from the edited
/// shader reads the file back with its own built-in tables).
#[derive(Clone, Debug, PartialEq)]
pub struct ShaderRegistry {
    tables: [Cow<'static, [ParamSpec]>; Shader::ALL.len()],
}

static BUILTIN: ShaderRegistry = ShaderRegistry {
    tables: [
        Cow::Borrowed(LAMBERT_PARAMS),
        Cow::Borrowed(FIRE_PARAMS),
        Cow::Borrowed(CLOUDS_PARAMS),
        Cow::Borrowed(MARBLE_PARAMS),
        Cow::Borrowed(LAVA_PARAMS),
        Cow::Borrowed(PLASMA_PARAMS),
        Cow::Borrowed(FLAME_PARAMS),
        Cow::Borrowed(PBR_PARAMS),
    ],
};

impl Default for ShaderRegistry {
    fn default() -> Self {
        BUILTIN.clone()
    }
}

impl ShaderRegistry {
    /// The tables built from `glsl/` into the program.
    pub fn builtin() -> &'static ShaderRegistry {
        &BUILTIN
    }

    /// A shader's parameters, in the order declared.
    pub fn params(&self, shader: Shader) -> &[ParamSpec] {
        &self.tables[shader as usize]
    }

    pub fn param(&self, shader: Shader, name: &str) -> Option<&ParamSpec> {
        self.params(shader).iter().find(|p| p.name == name)
    }

    /// Puts a new table in use for `shader`: it was edited while the
    /// program runs.
    pub fn set_params(&mut self, shader: Shader, decls: &[Decl]) {
        let table: Vec<ParamSpec> = decls
            .iter()
            .map(|d| ParamSpec {
                name: Cow::Owned(d.name.clone()),
                kind: match d.kind {
                    DeclKind::Color => ParamKind::Color,
                    DeclKind::Scalar { min, max } => ParamKind::Scalar { min, max },
                    DeclKind::Toggle => ParamKind::Toggle,
                },
                offset: d.offset,
                default: d.default,
                help: Cow::Owned(d.help.clone()),
            })
            .collect();
        self.tables[shader as usize] = Cow::Owned(table);
    }

    /// A shader's parameters as declarations (to keep their slots when the
    /// shader is edited again).
    pub fn declarations(&self, shader: Shader) -> Vec<Decl> {
        self.params(shader)
            .iter()
            .map(|p| Decl {
                name: p.name.to_string(),
                kind: match p.kind {
                    ParamKind::Color => DeclKind::Color,
                    ParamKind::Scalar { min, max } => DeclKind::Scalar { min, max },
                    ParamKind::Toggle => DeclKind::Toggle,
                },
                offset: p.offset,
                default: p.default,
                help: p.help.to_string(),
            })
            .collect()
    }

    /// All of a shader's parameters at their defaults.
    pub fn default_params(&self, shader: Shader) -> [f32; PARAM_SLOTS] {
        let mut out = [0.0; PARAM_SLOTS];
        for p in self.params(shader) {
            out[p.offset..p.offset + p.len()].copy_from_slice(&p.default[..p.len()]);
        }
        out
    }
}

impl Shader {
    pub const ALL: [Shader; 8] = [
        Shader::Lambert,
        Shader::Fire,
        Shader::Clouds,
        Shader::Marble,
        Shader::Lava,
        Shader::Plasma,
        Shader::Flame,
        Shader::Pbr,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Shader::Lambert => "lambert",
            Shader::Fire => "fire",
            Shader::Clouds => "clouds",
            Shader::Marble => "marble",
            Shader::Lava => "lava",
            Shader::Plasma => "plasma",
            Shader::Flame => "flame",
            Shader::Pbr => "pbr",
        }
    }

    /// The pass that draws it (see [`Pass`]).
    pub fn pass(self) -> Pass {
        match self {
            Shader::Flame => Pass::Volume,
            _ => Pass::Scene,
        }
    }

    /// How far, in pixels, a coarser level of detail may move its outline.
    /// Lambert's shading follows the surface's normals, so half a pixel
    /// ([`crate::render::lod::LOD_MAX_ERROR_PX`]); the noise shaders'
    /// patterns live on model-space positions, which move onto the chords
    /// of a coarser mesh and shift the pattern, so they keep their detail
    /// far longer (0.03 px: below 7 px across).
    pub fn lod_error_px(self) -> f32 {
        if self.lit_by_normals() { 0.5 } else { 0.03 }
    }

    /// Lambert and pbr: shading that follows the surface's normals and its
    /// textures, with no pattern of its own on model-space positions.
    fn lit_by_normals(self) -> bool {
        matches!(self, Shader::Lambert | Shader::Pbr)
    }

    /// Whether nodes of it that share a mesh may be drawn as one instanced
    /// draw: its fragment shader reads its parameters from the vertex
    /// shader's outputs (which read the instance's), not from the push
    /// constants. Lambert's and pbr's do; the noise shaders read `pc`
    /// directly.
    pub fn instanced(self) -> bool {
        self.lit_by_normals()
    }

    /// Whether the shader reads the material's [`Alpha`] (only pbr does).
    pub fn has_alpha(self) -> bool {
        self == Shader::Pbr
    }

    /// The shader's built-in parameters, in the order declared.
    pub fn params(self) -> &'static [ParamSpec] {
        BUILTIN.params(self)
    }

    /// The file of its fragment shader in glsl/.
    pub fn file_name(self) -> String {
        format!("{}.frag", self.name())
    }

    pub fn param(self, name: &str) -> Option<&'static ParamSpec> {
        BUILTIN.param(self, name)
    }

    /// All built-in parameters at their defaults.
    pub fn default_params(self) -> [f32; PARAM_SLOTS] {
        BUILTIN.default_params(self)
    }
}

/// Why [`Material::set`] refused a value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("shader `{}` has no parameter `{name}` (it has: {known})", .shader.name())]
    Unknown {
        shader: Shader,
        name: Box<str>,
        /// The names it has, for the message.
        known: Box<str>,
    },
    #[error("parameter `{name}` is {}", match .kind {
        ParamKind::Color => "a colour: give [r, g, b]",
        ParamKind::Scalar { .. } => "a single number",
        ParamKind::Toggle => "on or off: 1 or 0",
    })]
    WrongLength { name: Box<str>, kind: ParamKind },
    #[error("parameter `{name}` = {value} is neither 0 (off) nor 1 (on)")]
    NotToggle { name: Box<str>, value: f32 },
    #[error("parameter `{name}` = {value} is outside [{lo}, {hi}]")]
    OutOfRange {
        name: Box<str>,
        value: f32,
        lo: f32,
        hi: f32,
    },
}

/// A shader with its packed parameter values, and how its alpha counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub shader: Shader,
    pub params: [f32; PARAM_SLOTS],
    /// Read only where [`Shader::has_alpha`]; kept through a change of shader.
    pub alpha: Alpha,
}

impl Material {
    /// A material of the shader with its built-in defaults.
    pub fn new(shader: Shader) -> Self {
        Self::new_in(&BUILTIN, shader)
    }

    /// A material of the shader with its defaults in `tables`.
    pub fn new_in(tables: &ShaderRegistry, shader: Shader) -> Self {
        Material {
            shader,
            params: tables.default_params(shader),
            alpha: Alpha::Opaque,
        }
    }

    /// The value of a named built-in parameter (3 floats for a colour, 1
    /// for a scalar).
    pub fn get(&self, name: &str) -> Option<&[f32]> {
        self.get_in(&BUILTIN, name)
    }

    /// The value of a named parameter of `tables`.
    pub fn get_in(&self, tables: &ShaderRegistry, name: &str) -> Option<&[f32]> {
        let p = tables.param(self.shader, name)?;
        Some(&self.params[p.offset..p.offset + p.len()])
    }

    /// Sets a named built-in parameter (see [`Material::set_in`]).
    pub fn set(&mut self, name: &str, value: &[f32]) -> Result<(), ParamError> {
        self.set_in(&BUILTIN, name, value)
    }

    /// Sets a named parameter of `tables`; the value's length must match
    /// its kind and it must lie in range. The error says which rule it broke.
    pub fn set_in(
        &mut self,
        tables: &ShaderRegistry,
        name: &str,
        value: &[f32],
    ) -> Result<(), ParamError> {
        let shader = self.shader;
        let p = tables.param(shader, name).ok_or_else(|| {
            let names: Vec<_> = tables.params(shader).iter().map(|p| &*p.name).collect();
            ParamError::Unknown {
                shader,
                name: name.into(),
                known: names.join(", ").into(),
            }
        })?;
        if value.len() != p.len() {
            return Err(ParamError::WrongLength {
                name: p.name.as_ref().into(),
                kind: p.kind,
            });
        }
        if p.kind == ParamKind::Toggle && value[0] != 0.0 && value[0] != 1.0 {
            return Err(ParamError::NotToggle {
                name: p.name.as_ref().into(),
                value: value[0],
            });
        }
        let (lo, hi) = match p.kind {
            ParamKind::Color | ParamKind::Toggle => (0.0, 1.0),
            ParamKind::Scalar { min, max } => (min, max),
        };
        if let Some(&value) = value.iter().find(|v| !(lo..=hi).contains(*v)) {
            return Err(ParamError::OutOfRange {
                name: p.name.as_ref().into(),
                value,
                lo,
                hi,
            });
        }
        self.params[p.offset..p.offset + p.len()].copy_from_slice(value);
        Ok(())
    }

    /// Switches shader, keeping the values of built-in parameters both
    /// shaders share by name and kind, and defaults for the rest.
    pub fn with_shader(&self, shader: Shader) -> Material {
        self.with_shader_in(&BUILTIN, shader)
    }

    /// [`Material::with_shader`] with the parameters of `tables`.
    pub fn with_shader_in(&self, tables: &ShaderRegistry, shader: Shader) -> Material {
        let mut out = Material {
            alpha: self.alpha,
            ..Material::new_in(tables, shader)
        };
        for p in tables.params(shader) {
            if let Some(old) = tables
                .param(self.shader, &p.name)
                .filter(|o| o.kind == p.kind)
            {
                out.params[p.offset..p.offset + p.len()]
                    .copy_from_slice(&self.params[old.offset..old.offset + old.len()]);
            }
        }
        out
    }
}

/// A parameter value in a file that does not set: not numbers, or against
/// a rule of the shader.
#[derive(Debug, thiserror::Error)]
pub enum ParamValueError {
    #[error("parameter `{param}` must hold numbers")]
    NotNumbers { param: String },
    #[error("parameter `{param}` must be a number or [r, g, b], not {found}")]
    NotNumber { param: String, found: String },
    #[error(transparent)]
    Param(#[from] ParamError),
}

/// A material's parameters as the files write them (the keyframe file's
/// `params`, our glTF extras): by name, a colour as `[r, g, b]`, a scalar as
/// a number, a toggle as `true` or `false`. The one place both formats
/// write and read them.
impl Material {
    /// The parameters of `tables` by name, in the order declared.
    pub fn params_json_in(&self, tables: &ShaderRegistry) -> serde_json::Map<String, Value> {
        tables
            .params(self.shader)
            .iter()
            .map(|p| {
                let v = self.get_in(tables, &p.name).expect("own parameter");
                let value = match p.kind {
                    ParamKind::Color => serde_json::json!(v),
                    ParamKind::Scalar { .. } => serde_json::json!(v[0]),
                    ParamKind::Toggle => serde_json::json!(v[0] != 0.0),
                };
                (p.name.to_string(), value)
            })
            .collect()
    }

    /// Sets each named parameter of `tables` from its JSON value (a
    /// number, `true`/`false`, or an array of numbers); stops at the first
    /// that does not set.
    pub fn set_params_json_in<'a>(
        &mut self,
        tables: &ShaderRegistry,
        params: impl IntoIterator<Item = (&'a str, &'a Value)>,
    ) -> Result<(), ParamValueError> {
        for (param, value) in params {
            let numbers: Vec<f32> = match value {
                Value::Number(n) => vec![n.as_f64().unwrap_or(f64::NAN) as f32],
                Value::Bool(on) => vec![if *on { 1.0 } else { 0.0 }],
                Value::Array(items) => items
                    .iter()
                    .map(|v| v.as_f64().map(|f| f as f32))
                    .collect::<Option<_>>()
                    .ok_or_else(|| ParamValueError::NotNumbers {
                        param: param.to_string(),
                    })?,
                found => {
                    return Err(ParamValueError::NotNumber {
                        param: param.to_string(),
                        found: found.to_string(),
                    });
                }
            };
            self.set_in(tables, param, &numbers)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_slots_do_not_overlap_and_fit() {
        for s in Shader::ALL {
            let mut used = [false; MATERIAL_SLOTS];
            for p in s.params() {
                for slot in &mut used[p.offset..p.offset + p.len()] {
                    assert!(!*slot, "{} overlaps in {}", p.name, s.name());
                    *slot = true;
                }
                if let ParamKind::Scalar { min, max } = p.kind {
                    assert!(
                        (min..=max).contains(&p.default[0]),
                        "{}.{}",
                        s.name(),
                        p.name
                    );
                }
            }
        }
    }

    #[test]
    fn set_checks_name_length_and_range() {
        let mut m = Material::new(Shader::Fire);
        assert!(m.set("speed", &[1.5]).is_ok());
        assert_eq!(m.get("speed"), Some(&[1.5][..]));
        let e = m.set("sped", &[1.0]).unwrap_err();
        assert!(matches!(
            &e,
            ParamError::Unknown { shader: Shader::Fire, name, .. } if &**name == "sped"
        ));
        assert_eq!(
            e.to_string(),
            "shader `fire` has no parameter `sped` (it has: color1, speed, color2, scale, \
             turbulence, crease, intensity, world_up, seed)"
        );
        assert_eq!(
            m.set("color1", &[1.0]).unwrap_err().to_string(),
            "parameter `color1` is a colour: give [r, g, b]"
        );
        assert_eq!(
            m.set("speed", &[1.0, 2.0]).unwrap_err().to_string(),
            "parameter `speed` is a single number"
        );
        assert_eq!(
            m.set("speed", &[99.0]).unwrap_err().to_string(),
            "parameter `speed` = 99 is outside [0, 4]"
        );
        assert_eq!(
            m.set("color1", &[0.5, -0.1, 0.5]).unwrap_err().to_string(),
            "parameter `color1` = -0.1 is outside [0, 1]"
        );
        // The ends of a range are inside it; a refused value changes nothing.
        m.set("speed", &[4.0]).unwrap();
        m.set("speed", &[0.0]).unwrap();
        assert_eq!(m.get("speed"), Some(&[0.0][..]));
    }

    /// Lambert's declarations with one more scalar, `glow`, after the last
    /// slot used: what a live edit of lambert.frag gives.
    fn edited() -> (ShaderRegistry, usize) {
        let mut tables = ShaderRegistry::default();
        let mut decls = tables.declarations(Shader::Lambert);
        let used = decls.iter().map(|d| d.offset + d.len()).max().unwrap();
        decls.push(Decl {
            name: "glow".into(),
            kind: DeclKind::Scalar { min: 0.0, max: 2.0 },
            offset: used,
            default: [0.25, 0.0, 0.0],
            help: "added while running".into(),
        });
        tables.set_params(Shader::Lambert, &decls);
        (tables, used)
    }

    #[test]
    fn a_registry_takes_an_edited_table_and_the_built_in_one_stays() {
        assert_eq!(ShaderRegistry::default(), *ShaderRegistry::builtin());
        for s in Shader::ALL {
            assert_eq!(ShaderRegistry::builtin().params(s), s.params());
            assert!(!s.params().is_empty(), "{}", s.name());
            assert_eq!(
                ShaderRegistry::builtin().default_params(s),
                s.default_params()
            );
            // Declarations round-trip through a table unchanged.
            let mut again = ShaderRegistry::default();
            again.set_params(s, &ShaderRegistry::builtin().declarations(s));
            assert_eq!(again.params(s), s.params());
        }
        let (tables, at) = edited();
        assert_ne!(tables, *ShaderRegistry::builtin());
        let glow = tables.param(Shader::Lambert, "glow").unwrap();
        assert_eq!((glow.offset, glow.default[0]), (at, 0.25));
        assert_eq!(&*glow.help, "added while running");
        assert!(Shader::Lambert.param("glow").is_none());
        assert!(tables.param(Shader::Lambert, "nope").is_none());
        // The parameters it had are where they were; other shaders unchanged.
        let color = tables.param(Shader::Lambert, "color").unwrap();
        assert_eq!(color, Shader::Lambert.param("color").unwrap());
        assert_eq!(tables.params(Shader::Fire), Shader::Fire.params());
        let defaults = tables.default_params(Shader::Lambert);
        assert_eq!(defaults[at], 0.25);
        assert_eq!(defaults[..3], [0.8, 0.8, 0.8]);
        assert_eq!(defaults[at + 1..], [0.0; PARAM_SLOTS][at + 1..]);
        let kinds: Vec<DeclKind> = tables
            .declarations(Shader::Lambert)
            .iter()
            .map(|d| d.kind)
            .collect();
        assert_eq!(kinds.last(), Some(&DeclKind::Scalar { min: 0.0, max: 2.0 }));
    }

    #[test]
    fn a_toggle_takes_0_or_1_only() {
        let (tables, _) = edited();
        let shader = Shader::ALL
            .into_iter()
            .find(|s| s.params().iter().any(|p| p.kind == ParamKind::Toggle))
            .expect("a shader with a toggle");
        let toggle = shader
            .params()
            .iter()
            .find(|p| p.kind == ParamKind::Toggle)
            .unwrap();
        let mut m = Material::new_in(&tables, shader);
        for ok in [0.0, 1.0] {
            m.set_in(&tables, &toggle.name, &[ok]).unwrap();
            assert_eq!(m.get_in(&tables, &toggle.name), Some(&[ok][..]));
        }
        for bad in [0.5, 2.0, -1.0] {
            let e = m.set_in(&tables, &toggle.name, &[bad]).unwrap_err();
            assert!(matches!(e, ParamError::NotToggle { .. }), "{bad}: {e}");
        }
        assert_eq!(m.get_in(&tables, &toggle.name), Some(&[1.0][..]));
    }

    #[test]
    fn materials_read_and_write_through_the_tables_given() {
        let (tables, at) = edited();
        let mut m = Material::new_in(&tables, Shader::Lambert);
        assert_eq!(m.params[at], 0.25);
        assert_eq!(m.get_in(&tables, "glow"), Some(&[0.25][..]));
        assert_eq!(m.get("glow"), None, "not a built-in parameter");
        assert_eq!(m.get_in(&tables, "color"), Some(&[0.8, 0.8, 0.8][..]));
        m.set_in(&tables, "glow", &[1.5]).unwrap();
        assert_eq!(m.params[at], 1.5);
        assert_eq!(m.get_in(&tables, "glow"), Some(&[1.5][..]));
        let e = m.set("glow", &[1.0]).unwrap_err();
        assert!(e.to_string().contains("has no parameter `glow`"), "{e}");
        assert!(!e.to_string().contains("glow,"), "the built-in names: {e}");
        let e = m.set_in(&tables, "glw", &[1.0]).unwrap_err();
        assert!(e.to_string().ends_with("specular, glow)"), "{e}");
        assert!(m.set_in(&tables, "glow", &[2.5]).is_err(), "out of range");
        assert_eq!(m.params[at], 1.5, "a refused value changes nothing");
        // Switching shader and back keeps what both share, by these tables.
        let fire = m.with_shader_in(&tables, Shader::Fire);
        assert_eq!(fire.shader, Shader::Fire);
        let back = fire.with_shader_in(&tables, Shader::Lambert);
        assert_eq!(
            back.get_in(&tables, "glow"),
            Some(&[0.25][..]),
            "fire has none"
        );
        let mut shiny = m;
        shiny.set_in(&tables, "shininess", &[100.0]).unwrap();
        let same = shiny.with_shader_in(&tables, Shader::Lambert);
        assert_eq!(same.params, shiny.params);
        assert_eq!(Material::new(Shader::Lambert).params[at], 0.0);
    }

    #[test]
    fn switching_shader_keeps_shared_parameters() {
        let mut m = Material::new(Shader::Fire);
        m.set("scale", &[2.5]).unwrap();
        let c = m.with_shader(Shader::Clouds);
        assert_eq!(c.get("scale"), Some(&[2.5][..]));
        assert_eq!(c.get("coverage"), Some(&[0.5][..]));
    }
}
