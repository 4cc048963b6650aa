//! GLSL sources to SPIR-V, the same way at build time (build.rs includes
//! this file) and at run time (live shader editing): shaderc (glslang) for
//! Vulkan 1.3, includes from the shader folder, and each material shader's
//! parameters, which it declares itself in comments:
//!
//! ```glsl
//! // @param color1 color 1.0 0.85 0.25 "FireColor1: the hot core"
//! // @param speed scalar 0 4 0.6 "how fast the flames rise"
//! // @param world_up toggle off "flames rise toward the world's up"
//! // @param seed
//! ```
//!
//! Parameters get push-constant slots in the order declared (a colour three,
//! anything else one; `seed` always slot 12, where the renderer looks), and
//! the shader reads them through `#include "params"`, which defines
//! `P_<name>` for each. One declaration is all: the editor's widgets, the
//! file format's checks and the shader's accessors all come from it.
//!
//! Nothing here uses the rest of the crate: build.rs compiles it on its own.

use std::path::{Path, PathBuf};
use std::{fs, io};

// Debian's static glslang / SPIRV-Tools archives, which shaderc needs.
use glslang_link as _;

/// Why a shader could not be read or compiled; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// An `@param` line that does not declare a parameter.
    #[error("{file}:{line}: {problem}")]
    Param {
        file: String,
        line: usize,
        problem: ParamProblem,
    },
    #[error("{file}: not a shader")]
    NotAShader { file: String },
    #[error("{file}: {source}")]
    Read { file: String, source: io::Error },
    /// shaderc's own error; glslang's messages read "file:line: error: ...".
    #[error("{0}")]
    Compile(#[from] shaderc::Error),
}

/// What is wrong with an `@param` line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamProblem {
    #[error("`{0}` is not a number")]
    NotANumber(String),
    #[error("`{name}`: {value} is not within {min} .. {max}")]
    OutOfRange {
        name: String,
        value: f32,
        min: f32,
        max: f32,
    },
    #[error(
        "expected `@param NAME color R G B \"help\"`, `@param NAME scalar MIN MAX \
         DEFAULT \"help\"`, `@param NAME toggle on|off \"help\"` or `@param seed`"
    )]
    Malformed,
    #[error("`{0}` is not a name (letters, digits, _)")]
    NotAName(String),
    #[error("`{0}` is declared twice")]
    Twice(String),
    #[error("`{0}` does not fit: parameters have {SLOTS} slots")]
    DoesNotFit(String),
}

/// Slots the parameters may use (the last of the 16 is the editor's mark).
pub const SLOTS: usize = 15;
/// Where `seed` goes.
pub const SEED_SLOT: usize = 12;

/// What kind of value a parameter is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DeclKind {
    /// Linear RGB in [0, 1], three slots.
    Color,
    Scalar {
        min: f32,
        max: f32,
    },
    /// 0 or 1.
    Toggle,
}

/// One `@param` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    pub name: String,
    pub kind: DeclKind,
    pub offset: usize,
    pub default: [f32; 3],
    pub help: String,
}

impl Decl {
    pub fn len(&self) -> usize {
        match self.kind {
            DeclKind::Color => 3,
            _ => 1,
        }
    }

    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The `@param` declarations of a shader source, with their slots; errors
/// say which line is wrong (`file:line: message`).
pub fn declarations(source: &str, file: &str) -> Result<Vec<Decl>, ShaderError> {
    declarations_keeping(source, file, &[])
}

/// [`declarations`], where a parameter that `previous` has (same name and
/// kind) keeps its slot: for a shader edited while the program runs, so the
/// values meshes hold stay where the shader reads them.
pub fn declarations_keeping(
    source: &str,
    file: &str,
    previous: &[Decl],
) -> Result<Vec<Decl>, ShaderError> {
    let mut parsed: Vec<(Decl, usize)> = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let Some(rest) = line.trim_start().strip_prefix("// @param") else {
            continue;
        };
        let at = |problem: ParamProblem| ShaderError::Param {
            file: file.to_string(),
            line: i + 1,
            problem,
        };
        let (words, help) = match rest.split_once('"') {
            Some((w, h)) => (w, h.trim_end().trim_end_matches('"').to_string()),
            None => (rest, String::new()),
        };
        let words: Vec<&str> = words.split_whitespace().collect();
        let num = |s: &str| {
            s.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(ParamProblem::NotANumber(s.to_string())))
        };
        let (name, kind, default) = match words.as_slice() {
            ["seed"] => (
                "seed",
                DeclKind::Scalar {
                    min: 0.0,
                    max: 1000.0,
                },
                [0.0; 3],
            ),
            [name, "color", r, g, b] => (*name, DeclKind::Color, [num(r)?, num(g)?, num(b)?]),
            [name, "scalar", lo, hi, v] => {
                let (min, max, v) = (num(lo)?, num(hi)?, num(v)?);
                if !(min < max && (min..=max).contains(&v)) {
                    return Err(at(ParamProblem::OutOfRange {
                        name: name.to_string(),
                        value: v,
                        min,
                        max,
                    }));
                }
                (*name, DeclKind::Scalar { min, max }, [v, 0.0, 0.0])
            }
            [name, "toggle", on @ ("on" | "off")] => (
                *name,
                DeclKind::Toggle,
                [if *on == "on" { 1.0 } else { 0.0 }, 0.0, 0.0],
            ),
            _ => {
                return Err(at(ParamProblem::Malformed));
            }
        };
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(at(ParamProblem::NotAName(name.to_string())));
        }
        if parsed.iter().any(|(d, _)| d.name == name) {
            return Err(at(ParamProblem::Twice(name.to_string())));
        }
        let help = if name == "seed" && help.is_empty() {
            "where in the noise this object starts; 0: from the node's name".into()
        } else {
            help
        };
        parsed.push((
            Decl {
                name: name.to_string(),
                kind,
                offset: usize::MAX,
                default,
                help,
            },
            i + 1,
        ));
    }
    // Slots: the seed's; then those kept from before; then the first free run.
    let mut used = [false; SLOTS];
    used[SEED_SLOT] = true;
    for (d, _) in &mut parsed {
        let kept = previous
            .iter()
            .find(|p| p.name == d.name && p.kind == d.kind && p.offset + p.len() <= SLOTS);
        if d.name == "seed" {
            d.offset = SEED_SLOT;
        } else if let Some(p) = kept
            && (p.offset..p.offset + p.len()).all(|s| !used[s])
        {
            d.offset = p.offset;
            used[p.offset..p.offset + p.len()].fill(true);
        }
    }
    for (d, line) in &mut parsed {
        if d.offset != usize::MAX {
            continue;
        }
        let len = d.len();
        d.offset = (0..=SLOTS - len)
            .find(|&o| (o..o + len).all(|s| !used[s]))
            .ok_or_else(|| ShaderError::Param {
                file: file.to_string(),
                line: *line,
                problem: ParamProblem::DoesNotFit(d.name.clone()),
            })?;
        used[d.offset..d.offset + len].fill(true);
    }
    Ok(parsed.into_iter().map(|(d, _)| d).collect())
}

/// GLSL that defines `P_<name>` for each parameter, from the push constant.
pub fn header(decls: &[Decl]) -> String {
    let slot = |i: usize| format!("DRAW_PARAMS[{}].{}", i / 4, ["x", "y", "z", "w"][i % 4]);
    let mut out = String::from("// Generated from the @param lines of this shader.\n");
    for d in decls {
        let expr = match d.kind {
            DeclKind::Color => format!(
                "vec3({}, {}, {})",
                slot(d.offset),
                slot(d.offset + 1),
                slot(d.offset + 2)
            ),
            DeclKind::Scalar { .. } => slot(d.offset),
            DeclKind::Toggle => format!("({} > 0.5)", slot(d.offset)),
        };
        out.push_str(&format!("#define P_{} ({expr})\n", d.name));
    }
    out
}

/// What a compilation is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
    Compute,
}

impl Stage {
    /// From the file's extension: .vert, .frag, .comp (else not a shader).
    pub fn of(path: &Path) -> Option<Stage> {
        match path.extension()?.to_str()? {
            "vert" => Some(Stage::Vertex),
            "frag" => Some(Stage::Fragment),
            "comp" => Some(Stage::Compute),
            _ => None,
        }
    }
}

/// Compiles `file` (in `dir`, whose other files it may include) to SPIR-V.
/// `#include "params"` gives the file's own parameters. The error is
/// glslang's, which reads "file:line: error: ...".
pub fn compile(
    compiler: &shaderc::Compiler,
    dir: &Path,
    file: &Path,
    display: &str,
) -> Result<Vec<u8>, ShaderError> {
    compile_keeping(compiler, dir, file, display, &[]).map(|(spv, _)| spv)
}

/// [`compile`], keeping the slots of `previous` parameters (see
/// [`declarations_keeping`]); also returns the parameters.
pub fn compile_keeping(
    compiler: &shaderc::Compiler,
    dir: &Path,
    file: &Path,
    display: &str,
    previous: &[Decl],
) -> Result<(Vec<u8>, Vec<Decl>), ShaderError> {
    let stage = Stage::of(file).ok_or_else(|| ShaderError::NotAShader {
        file: display.to_string(),
    })?;
    let source = fs::read_to_string(file).map_err(|source| ShaderError::Read {
        file: display.to_string(),
        source,
    })?;
    let decls = declarations_keeping(&source, display, previous)?;
    let params = header(&decls);
    let kind = match stage {
        Stage::Vertex => shaderc::ShaderKind::Vertex,
        Stage::Fragment => shaderc::ShaderKind::Fragment,
        Stage::Compute => shaderc::ShaderKind::Compute,
    };
    let mut options = shaderc::CompileOptions::new()?;
    options.set_target_env(
        shaderc::TargetEnv::Vulkan,
        shaderc::EnvVersion::Vulkan1_3 as u32,
    );
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    options.set_warnings_as_errors();
    let dir: PathBuf = dir.to_path_buf();
    options.set_include_callback(move |requested, _ty, _from, _depth| {
        if requested == "params" {
            return Ok(shaderc::ResolvedInclude {
                resolved_name: "params".into(),
                content: params.clone(),
            });
        }
        let path = dir.join(requested);
        let content = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(shaderc::ResolvedInclude {
            resolved_name: path.display().to_string(),
            content,
        })
    });
    compiler
        .compile_into_spirv(&source, kind, display, "main", Some(&options))
        .map(|spv| (spv.as_binary_u8().to_vec(), decls))
        .map_err(ShaderError::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declarations_take_slots_in_order_and_seed_takes_twelve() {
        let src = r#"
// @param color1 color 1 0.5 0.25 "the hot core"
// @param speed scalar 0 4 0.6 "how fast"
// @param up toggle on "world up"
// @param seed
"#;
        let d = declarations(src, "fire.frag").unwrap();
        let slots: Vec<(&str, usize)> = d.iter().map(|d| (d.name.as_str(), d.offset)).collect();
        assert_eq!(
            slots,
            [("color1", 0), ("speed", 3), ("up", 4), ("seed", 12)]
        );
        assert_eq!(d[0].default, [1.0, 0.5, 0.25]);
        assert_eq!(d[1].kind, DeclKind::Scalar { min: 0.0, max: 4.0 });
        assert_eq!(d[2].default[0], 1.0);
        assert_eq!(d[1].help, "how fast");
        let h = header(&d);
        assert!(
            h.contains(
                "#define P_color1 (vec3(DRAW_PARAMS[0].x, DRAW_PARAMS[0].y, DRAW_PARAMS[0].z))"
            ),
            "{h}"
        );
        assert!(h.contains("#define P_speed (DRAW_PARAMS[0].w)"), "{h}");
        assert!(h.contains("#define P_up ((DRAW_PARAMS[1].x > 0.5))"), "{h}");
        assert!(h.contains("#define P_seed (DRAW_PARAMS[3].x)"), "{h}");
    }

    #[test]
    fn bad_declarations_name_the_line() {
        for (src, want) in [
            (
                "// @param speed scalar 0 4 9 \"x\"",
                "fire.frag:1: `speed`: 9 is not within 0 .. 4",
            ),
            ("\n// @param x colour 1 1 1", "fire.frag:2: expected"),
            (
                "// @param a toggle on\n// @param a toggle off",
                "fire.frag:2: `a` is declared twice",
            ),
            ("// @param a-b toggle on", "not a name"),
            ("// @param a scalar 0 1 zero", "`zero` is not a number"),
        ] {
            let e = declarations(src, "fire.frag").unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        let many: String = (0..15)
            .map(|i| format!("// @param p{i} scalar 0 1 0\n"))
            .collect();
        let e = declarations(&many, "big.frag").unwrap_err().to_string();
        assert!(e.contains("does not fit"), "{e}");
    }

    #[test]
    fn an_edited_shader_keeps_the_slots_of_the_parameters_it_had() {
        let before = declarations(
            "// @param a color 1 1 1\n// @param b scalar 0 1 0\n// @param c scalar 0 1 0",
            "x.frag",
        )
        .unwrap();
        // `new` inserted first, `b` removed: `a` and `c` stay where they were.
        let after = declarations_keeping(
            "// @param new scalar 0 1 0.5\n// @param a color 1 1 1\n// @param c scalar 0 1 0",
            "x.frag",
            &before,
        )
        .unwrap();
        let slot = |ds: &[Decl], n: &str| ds.iter().find(|d| d.name == n).unwrap().offset;
        assert_eq!(slot(&after, "a"), slot(&before, "a"));
        assert_eq!(slot(&after, "c"), slot(&before, "c"));
        assert_eq!(
            slot(&after, "new"),
            slot(&before, "b"),
            "the first free slot"
        );
    }
}
