//! Tells rustc to link the static glslang and SPIRV-Tools archives into every
//! crate that depends on this one (in practice: inbetween's build script).
use std::{env, path::PathBuf};

const ARCHIVES: &[&str] = &[
    "glslang",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let dir = match env::var_os("SHADERC_LIB_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => {
            // Debian's multiarch folder, the same one shaderc-sys searches.
            let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
            let arch = if arch == "x86" {
                "i386".to_string()
            } else {
                arch
            };
            PathBuf::from(format!("/usr/lib/{arch}-linux-gnu"))
        }
    };
    let missing: Vec<_> = ARCHIVES
        .iter()
        .filter(|name| !dir.join(format!("lib{name}.a")).exists())
        .collect();
    if !missing.is_empty() {
        panic!(
            "static archives {missing:?} not found in {}: install the Debian packages \
             libshaderc-dev glslang-dev spirv-tools, or set SHADERC_LIB_DIR to the folder \
             that holds libshaderc_combined.a and the glslang/SPIRV-Tools archives",
            dir.display()
        );
    }
    println!("cargo:rustc-link-search=native={}", dir.display());
    for name in ARCHIVES {
        println!("cargo:rustc-link-lib=static={name}");
    }
}
