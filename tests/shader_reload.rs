//! Live shader editing, headless, under validation: a broken shader is
//! reported with file:line and the old pipeline keeps drawing; a changed one
//! replaces it and the picture changes; parameters declared in the new
//! source are in use, in an owned registry (the built-in tables stay as
//! they are).

mod support;

use std::path::Path;

use glam::Vec3;
use inbetween::common::material::{Material, Shader, ShaderRegistry};
use inbetween::common::shader_source;
use support::*;

const N: u32 = 96;

/// A copy of glsl/ to edit.
fn shader_folder() -> std::path::PathBuf {
    let dir = scratch("shader_reload", "glsl");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
    }
    dir
}

#[test]
fn edited_shaders_swap_in_and_broken_ones_leave_the_old_one_drawing() {
    let dir = shader_folder();
    let file = dir.join("lambert.frag");
    let original = std::fs::read_to_string(&file).unwrap();
    let compiler = shaderc::Compiler::new().unwrap();
    let mut tables = ShaderRegistry::default();
    let compile = |tables: &ShaderRegistry| {
        shader_source::compile_keeping(
            &compiler,
            &dir,
            &file,
            "glsl/lambert.frag",
            &tables.declarations(Shader::Lambert),
        )
    };
    let mut gpu = gpu(N, N);
    let light = Vec3::new(2.0, 3.0, 5.0);
    let before = still(&mut gpu, &[sphere(Shader::Lambert)], light, 0.0);

    // Broken: glslang's message names the file and line; nothing changes.
    let broken = original.replace("emit(", "emit(undefined_thing + ");
    std::fs::write(&file, &broken).unwrap();
    let line = broken
        .lines()
        .position(|l| l.contains("undefined_thing"))
        .unwrap()
        + 1;
    let e = compile(&tables).unwrap_err().to_string();
    assert!(
        e.contains(&format!("glsl/lambert.frag:{line}")),
        "names file and line {line}: {e}"
    );
    assert_eq!(
        still(&mut gpu, &[sphere(Shader::Lambert)], light, 0.0),
        before
    );

    // Changed and valid: a red tint, and a parameter declared for it.
    let changed = original
        .replace(
            "#include \"params\"",
            "// @param tint color 1 0 0 \"a tint, added while running\"\n#include \"params\"",
        )
        .replace("emit(", "emit(P_tint * 0.6 + ");
    assert!(changed.contains("@param tint") && changed.contains("P_tint * 0.6"));
    std::fs::write(&file, &changed).unwrap();
    let (spirv, decls) = compile(&tables).expect("compiles");
    gpu.replace_material(Shader::Lambert, &spirv).unwrap();
    let kept: Vec<(String, usize)> = tables
        .declarations(Shader::Lambert)
        .into_iter()
        .map(|d| (d.name, d.offset))
        .collect();
    tables.set_params(Shader::Lambert, &decls);
    // The parameters it had keep their slots; the new one is in the table,
    // and only in this registry: the built-in one is as it was.
    for (name, offset) in kept {
        assert_eq!(tables.param(Shader::Lambert, &name).unwrap().offset, offset);
    }
    let tint = tables
        .param(Shader::Lambert, "tint")
        .expect("the new parameter");
    assert_eq!(tint.default, [1.0, 0.0, 0.0]);
    assert!(Shader::Lambert.param("tint").is_none());
    assert_eq!(ShaderRegistry::builtin(), &ShaderRegistry::default());
    assert_ne!(&tables, ShaderRegistry::builtin());
    let mut m = Material::new_in(&tables, Shader::Lambert);
    m.set_in(&tables, "tint", &[1.0, 0.0, 0.0]).unwrap();
    assert!(
        Material::new(Shader::Lambert)
            .set("tint", &[1.0, 0.0, 0.0])
            .is_err()
    );
    let red = Draw {
        material: m,
        ..sphere(Shader::Lambert)
    };
    let after = still(&mut gpu, &[red], light, 0.0);
    let redder = |img: &[u8]| {
        img.chunks(4)
            .map(|p| p[0] as f32 - p[1] as f32)
            .sum::<f32>()
    };
    assert!(
        redder(&after) > redder(&before) + 1000.0,
        "the new shader draws: {} vs {}",
        redder(&after),
        redder(&before)
    );
    // Several frames in flight more, so the old pipeline leaves the
    // deletion queue before the renderer goes; no validation messages.
    for _ in 0..3 {
        still(&mut gpu, &[red], light, 0.0);
    }
    assert_clean(gpu);
}

use inbetween::render::Draw;
