//! Live shader editing: watches a folder of GLSL (`play --watch-shaders`)
//! and, when a material shader or an include is saved, compiles what changed
//! with shaderc exactly as the build does (src/common/shader_source.rs), keeping
//! the slots of the parameters the shader already had. The window swaps the
//! pipelines in; on a compile error the old pipeline keeps drawing.
//!
//! Polls modification times a few times a second: a folder of a dozen
//! files costs microseconds, and there is no platform watcher to depend on.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use crate::common::material::{Shader, ShaderRegistry};
use crate::common::shader_source::{self, Decl, ShaderError};

/// Why a folder cannot be watched.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("{}: not a shader folder (it has no shading.glsl)", .0.display())]
    NotAShaderFolder(PathBuf),
    #[error("cannot start the shader compiler (shaderc): {0}")]
    Compiler(shaderc::Error),
}

/// A material shader compiled anew.
pub struct Reload {
    pub shader: Shader,
    /// Its SPIR-V and parameters, or why not (glslang's errors read
    /// "file:line: error: ...").
    pub result: Result<(Vec<u8>, Vec<Decl>), ShaderError>,
    /// From noticing the save to having the SPIR-V.
    pub compile: Duration,
}

pub struct ShaderWatch {
    dir: PathBuf,
    compiler: shaderc::Compiler,
    seen: HashMap<PathBuf, SystemTime>,
    last: Instant,
}

const EVERY: Duration = Duration::from_millis(250);

impl ShaderWatch {
    pub fn new(dir: &Path) -> Result<ShaderWatch, WatchError> {
        if !dir.join("shading.glsl").is_file() {
            return Err(WatchError::NotAShaderFolder(dir.to_path_buf()));
        }
        let compiler = shaderc::Compiler::new().map_err(WatchError::Compiler)?;
        let mut w = ShaderWatch {
            dir: dir.to_path_buf(),
            compiler,
            seen: HashMap::new(),
            last: Instant::now(),
        };
        w.changed(); // what is there now is what the program was built with
        Ok(w)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Files whose modification time changed since the last look.
    fn changed(&mut self) -> Vec<PathBuf> {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for e in entries.flatten() {
            let path = e.path();
            let Some(modified) = e.metadata().ok().and_then(|m| m.modified().ok()) else {
                continue;
            };
            if self.seen.insert(path.clone(), modified) != Some(modified) {
                out.push(path);
            }
        }
        out
    }

    /// The material shaders to compile after these files changed: the one
    /// a `.frag` is, or all of them for an include.
    fn affected(files: &[PathBuf]) -> Vec<Shader> {
        let mut out = Vec::new();
        for f in files {
            let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if name.ends_with(".glsl") {
                return Shader::ALL.to_vec();
            }
            if let Some(s) = Shader::ALL.into_iter().find(|s| s.file_name() == name)
                && !out.contains(&s)
            {
                out.push(s);
            }
        }
        out
    }

    /// Looks for saved shaders (at most every 250 ms) and compiles them.
    pub fn poll(&mut self, tables: &ShaderRegistry) -> Vec<Reload> {
        if self.last.elapsed() < EVERY {
            return Vec::new();
        }
        self.last = Instant::now();
        let files = self.changed();
        Self::affected(&files)
            .into_iter()
            .map(|shader| self.compile(shader, tables))
            .collect()
    }

    /// Compiles one material shader from the folder now, keeping the slots
    /// of the parameters it has in `tables`.
    pub fn compile(&self, shader: Shader, tables: &ShaderRegistry) -> Reload {
        let start = Instant::now();
        let file = self.dir.join(shader.file_name());
        let display = file.display().to_string();
        let result = shader_source::compile_keeping(
            &self.compiler,
            &self.dir,
            &file,
            &display,
            &tables.declarations(shader),
        );
        Reload {
            shader,
            result,
            compile: start.elapsed(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_include_affects_every_shader_and_a_frag_its_own() {
        let files = |names: &[&str]| -> Vec<PathBuf> { names.iter().map(PathBuf::from).collect() };
        assert_eq!(
            ShaderWatch::affected(&files(&["fire.frag", "notes.txt", "fire.frag"])),
            [Shader::Fire]
        );
        assert_eq!(
            ShaderWatch::affected(&files(&["lava.frag", "shading.glsl"])).len(),
            Shader::ALL.len()
        );
        assert!(ShaderWatch::affected(&files(&["sky.frag"])).is_empty());
    }
}
