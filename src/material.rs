//! What a mesh looks like: its primitive shape, its shader and that shader's
//! parameters.
//!
//! One table ([`Shader::params`]) describes every shader's parameters. The file
//! format validates against it, the editor builds its widgets from it, and the
//! renderer gets the packed values ([`Material::params`]) in its push constant,
//! where `glsl/common.glsl` names the same slots.

use serde::{Deserialize, Serialize};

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
}

/// How a parameter is edited and validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// Linear RGB in [0, 1], three slots.
    Color,
    /// One slot, within the range (the editor's slider range; files may not exceed it).
    Scalar { min: f32, max: f32 },
}

/// One named parameter of a shader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    pub name: &'static str,
    pub kind: ParamKind,
    /// First slot in [`Material::params`].
    pub offset: usize,
    /// Default value; a scalar uses only the first component.
    pub default: [f32; 3],
    pub help: &'static str,
}

impl ParamSpec {
    pub fn len(&self) -> usize {
        match self.kind {
            ParamKind::Color => 3,
            ParamKind::Scalar { .. } => 1,
        }
    }

    pub fn is_empty(&self) -> bool {
        false
    }
}

const fn color(name: &'static str, offset: usize, c: [f32; 3], help: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        kind: ParamKind::Color,
        offset,
        default: c,
        help,
    }
}

const fn scalar(
    name: &'static str,
    offset: usize,
    value: f32,
    min: f32,
    max: f32,
    help: &'static str,
) -> ParamSpec {
    ParamSpec {
        name,
        kind: ParamKind::Scalar { min, max },
        offset,
        default: [value, 0.0, 0.0],
        help,
    }
}

/// Number of parameter floats that travel in the push constant (four vec4s).
pub const PARAM_SLOTS: usize = 16;
/// Slots a material may use; the renderer fills the rest per draw (the
/// editor's mark in the last one).
pub const MATERIAL_SLOTS: usize = 14;

// Slot layout shared by every shader (see glsl/common.glsl):
//   0..3 colour A, 3 scalar, 4..7 colour B, 7 scalar, 8..16 scalars.
const LAMBERT: &[ParamSpec] = &[
    color("color", 0, [0.8, 0.8, 0.8], "diffuse colour"),
    scalar("shininess", 3, 32.0, 1.0, 256.0, "Blinn-Phong exponent"),
    scalar("specular", 7, 0.3, 0.0, 1.0, "specular strength"),
];

const FIRE: &[ParamSpec] = &[
    color("color1", 0, [1.0, 0.85, 0.25], "FireColor1: the hot core"),
    scalar("speed", 3, 0.6, 0.0, 4.0, "how fast the flames rise"),
    color(
        "color2",
        4,
        [0.75, 0.08, 0.0],
        "FireColor2: the cooler edge",
    ),
    scalar("scale", 7, 1.0, 0.1, 4.0, "noise frequency in model space"),
    scalar(
        "turbulence",
        8,
        0.6,
        0.0,
        2.0,
        "strength of the recursive distortion",
    ),
    scalar("crease", 9, 0.5, 0.0, 1.0, "where abs() folds the noise"),
    scalar("intensity", 10, 1.4, 0.1, 4.0, "brightness of the flame"),
];

const CLOUDS: &[ParamSpec] = &[
    color("sky", 0, [0.25, 0.5, 0.9], "colour between clouds"),
    scalar(
        "speed",
        3,
        0.08,
        0.0,
        1.0,
        "how fast the clouds drift and evolve",
    ),
    color("cloud", 4, [1.0, 1.0, 1.0], "cloud colour"),
    scalar("scale", 7, 1.0, 0.1, 4.0, "cloud size (noise frequency)"),
    scalar("coverage", 8, 0.5, 0.0, 1.0, "share of the sky under cloud"),
    scalar("softness", 9, 0.25, 0.01, 1.0, "width of the cloud edges"),
];

const MARBLE: &[ParamSpec] = &[
    color("base", 0, [0.93, 0.91, 0.86], "stone colour"),
    scalar("speed", 3, 0.15, 0.0, 2.0, "how fast the veins flow"),
    color("vein", 4, [0.12, 0.16, 0.25], "vein colour"),
    scalar("scale", 7, 1.0, 0.1, 4.0, "vein spacing"),
    scalar("turbulence", 8, 3.0, 0.0, 8.0, "how much the veins wander"),
    scalar("sharpness", 9, 4.0, 1.0, 16.0, "how thin the veins are"),
];

const LAVA: &[ParamSpec] = &[
    color("hot", 0, [1.0, 0.45, 0.05], "molten colour"),
    scalar("speed", 3, 0.2, 0.0, 2.0, "how fast the melt churns"),
    color("crust", 4, [0.08, 0.06, 0.06], "cooled crust colour"),
    scalar("scale", 7, 1.2, 0.1, 4.0, "size of the crust plates"),
    scalar(
        "crust_amount",
        8,
        0.55,
        0.0,
        1.0,
        "share of the surface under crust",
    ),
    scalar("glow", 9, 2.0, 0.0, 6.0, "brightness of the melt"),
];

const PLASMA: &[ParamSpec] = &[
    color("color", 0, [0.35, 0.6, 1.0], "arc colour"),
    scalar("speed", 3, 1.0, 0.0, 4.0, "how fast the arcs crawl"),
    color("core", 4, [0.05, 0.0, 0.15], "colour between arcs"),
    scalar("scale", 7, 1.5, 0.1, 4.0, "arc density"),
    scalar("thickness", 8, 0.06, 0.005, 0.3, "arc width"),
    scalar("rim", 9, 1.5, 0.0, 4.0, "strength of the rim glow"),
];

impl Shader {
    pub const ALL: [Shader; 6] = [
        Shader::Lambert,
        Shader::Fire,
        Shader::Clouds,
        Shader::Marble,
        Shader::Lava,
        Shader::Plasma,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Shader::Lambert => "lambert",
            Shader::Fire => "fire",
            Shader::Clouds => "clouds",
            Shader::Marble => "marble",
            Shader::Lava => "lava",
            Shader::Plasma => "plasma",
        }
    }

    /// The shader's parameters, in slot order.
    pub fn params(self) -> &'static [ParamSpec] {
        match self {
            Shader::Lambert => LAMBERT,
            Shader::Fire => FIRE,
            Shader::Clouds => CLOUDS,
            Shader::Marble => MARBLE,
            Shader::Lava => LAVA,
            Shader::Plasma => PLASMA,
        }
    }

    pub fn param(self, name: &str) -> Option<&'static ParamSpec> {
        self.params().iter().find(|p| p.name == name)
    }

    /// All parameters at their defaults.
    pub fn default_params(self) -> [f32; PARAM_SLOTS] {
        let mut out = [0.0; PARAM_SLOTS];
        for p in self.params() {
            out[p.offset..p.offset + p.len()].copy_from_slice(&p.default[..p.len()]);
        }
        out
    }
}

/// Why [`Material::set`] refused a value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("shader `{}` has no parameter `{name}` (it has: {})", .shader.name(), known(*.shader))]
    Unknown { shader: Shader, name: String },
    #[error("parameter `{name}` is {}", match .kind {
        ParamKind::Color => "a colour: give [r, g, b]",
        ParamKind::Scalar { .. } => "a single number",
    })]
    WrongLength { name: &'static str, kind: ParamKind },
    #[error("parameter `{name}` = {value} is outside [{lo}, {hi}]")]
    OutOfRange {
        name: &'static str,
        value: f32,
        lo: f32,
        hi: f32,
    },
}

/// The names of a shader's parameters, for messages.
fn known(shader: Shader) -> String {
    let names: Vec<_> = shader.params().iter().map(|p| p.name).collect();
    names.join(", ")
}

/// A shader with its packed parameter values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub shader: Shader,
    pub params: [f32; PARAM_SLOTS],
}

impl Material {
    pub fn new(shader: Shader) -> Self {
        Material {
            shader,
            params: shader.default_params(),
        }
    }

    /// The value of a named parameter (3 floats for a colour, 1 for a scalar).
    pub fn get(&self, name: &str) -> Option<&[f32]> {
        let p = self.shader.param(name)?;
        Some(&self.params[p.offset..p.offset + p.len()])
    }

    /// Sets a named parameter; the value's length must match its kind and it
    /// must lie in range. The error says which rule it broke.
    pub fn set(&mut self, name: &str, value: &[f32]) -> Result<(), ParamError> {
        let shader = self.shader;
        let p = shader.param(name).ok_or_else(|| ParamError::Unknown {
            shader,
            name: name.to_string(),
        })?;
        if value.len() != p.len() {
            return Err(ParamError::WrongLength {
                name: p.name,
                kind: p.kind,
            });
        }
        let (lo, hi) = match p.kind {
            ParamKind::Color => (0.0, 1.0),
            ParamKind::Scalar { min, max } => (min, max),
        };
        if let Some(&value) = value.iter().find(|v| !(lo..=hi).contains(*v)) {
            return Err(ParamError::OutOfRange {
                name: p.name,
                value,
                lo,
                hi,
            });
        }
        self.params[p.offset..p.offset + p.len()].copy_from_slice(value);
        Ok(())
    }

    /// Switches shader, keeping the values of parameters both shaders share by
    /// name and kind, and defaults for the rest.
    pub fn with_shader(&self, shader: Shader) -> Material {
        let mut out = Material::new(shader);
        for p in shader.params() {
            if let Some(old) = self.shader.param(p.name).filter(|o| o.kind == p.kind) {
                out.params[p.offset..p.offset + p.len()]
                    .copy_from_slice(&self.params[old.offset..old.offset + old.len()]);
            }
        }
        out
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
        assert_eq!(
            e,
            ParamError::Unknown {
                shader: Shader::Fire,
                name: "sped".into()
            }
        );
        assert_eq!(
            e.to_string(),
            "shader `fire` has no parameter `sped` (it has: color1, speed, color2, scale, \
             turbulence, crease, intensity)"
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

    #[test]
    fn switching_shader_keeps_shared_parameters() {
        let mut m = Material::new(Shader::Fire);
        m.set("scale", &[2.5]).unwrap();
        let c = m.with_shader(Shader::Clouds);
        assert_eq!(c.get("scale"), Some(&[2.5][..]));
        assert_eq!(c.get("coverage"), Some(&[0.5][..]));
    }
}
