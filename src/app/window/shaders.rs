//! Live shader editing in the window: what the watcher compiled is swapped
//! into the renderer; a compile error (or a pipeline that will not build)
//! is shown, and the old pipeline keeps drawing.

use std::time::Instant;

use anyhow::Result;

use super::App;
use crate::app::editor::Command;

impl App {
    /// Live shader editing: swaps in what the watcher compiled. A compile
    /// error (or a pipeline that will not build) is shown and the old
    /// pipeline keeps drawing.
    pub(super) fn reload_shaders(&mut self) -> Result<()> {
        let (Some(watch), Some(gpu)) = (self.watch.as_mut(), self.gpu.as_mut()) else {
            return Ok(());
        };
        for reload in watch.poll(self.editor.shaders()) {
            let shader = reload.shader;
            match reload.result {
                Ok((spirv, decls)) => {
                    let start = Instant::now();
                    match gpu.replace_material(shader, &spirv) {
                        Ok(()) => {
                            let took = reload.compile + start.elapsed();
                            eprintln!("reloaded {} in {} ms", shader.file_name(), took.as_millis());
                            self.editor.apply(Command::ShaderReloaded {
                                shader,
                                decls,
                                took,
                            });
                        }
                        Err(e) => self.editor.apply(Command::ShaderFailed(format!(
                            "{}: the pipeline did not build: {e}",
                            shader.file_name()
                        ))),
                    }
                }
                Err(e) => {
                    eprintln!("shader not reloaded: {e}");
                    self.editor.apply(Command::ShaderFailed(e.to_string()));
                }
            }
        }
        Ok(())
    }
}
