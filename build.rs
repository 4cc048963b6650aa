//! Compiles every shader in `glsl/` (`*.vert`, `*.frag`, `*.comp`) to SPIR-V
//! with shaderc (glslang) into OUT_DIR as `<name>.<stage>.spv`. `*.glsl` files
//! are includes. A glslang error fails the build with file:line.

use std::path::{Path, PathBuf};
use std::{env, fs};

// Debian's static glslang / SPIRV-Tools archives, linked into this script.
use glslang_link as _;

fn main() {
    let root = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").unwrap());
    let glsl = root.join("glsl");
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    println!("cargo:rerun-if-changed={}", glsl.display());

    let compiler = shaderc::Compiler::new().expect("shaderc compiler");
    let mut entries: Vec<_> = fs::read_dir(&glsl)
        .expect("glsl/ folder")
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    let mut failed = Vec::new();
    for path in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
        let kind = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => shaderc::ShaderKind::Vertex,
            Some("frag") => shaderc::ShaderKind::Fragment,
            Some("comp") => shaderc::ShaderKind::Compute,
            _ => continue,
        };
        let source = fs::read_to_string(path).unwrap();
        let name = path.file_name().unwrap().to_str().unwrap();
        let mut options = shaderc::CompileOptions::new().unwrap();
        options.set_target_env(
            shaderc::TargetEnv::Vulkan,
            shaderc::EnvVersion::Vulkan1_3 as u32,
        );
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_warnings_as_errors();
        let dir = glsl.clone();
        options.set_include_callback(move |requested, _ty, _from, _depth| {
            let file = dir.join(requested);
            let content =
                fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
            Ok(shaderc::ResolvedInclude {
                resolved_name: file.display().to_string(),
                content,
            })
        });
        let display = relative(&root, path);
        match compiler.compile_into_spirv(&source, kind, &display, "main", Some(&options)) {
            Ok(spv) => {
                fs::write(out.join(format!("{name}.spv")), spv.as_binary_u8()).unwrap();
            }
            // glslang's messages already read "file:line: error: ...".
            Err(e) => failed.push(e.to_string()),
        }
    }
    for include in entries
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "glsl"))
    {
        println!("cargo:rerun-if-changed={}", include.display());
    }
    if !failed.is_empty() {
        for f in &failed {
            eprintln!("{f}");
        }
        panic!(
            "{} shader(s) failed to compile:\n{}",
            failed.len(),
            failed.join("\n")
        );
    }
}

fn relative(root: &Path, path: &Path) -> String {
    path.strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string()
}
