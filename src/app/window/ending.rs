//! How a session ends: in order (the report, the capture flushed, the
//! GPU side destroyed before the window), or on a failure, with unsaved
//! changes kept in a recovery file; and the guard that tells a window
//! destroyed from outside from a bug.

use anyhow::anyhow;
use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::app::recovery;

impl App {
    /// Flushes a capture and destroys the GPU side before the window goes.
    pub(super) fn shut_down(&mut self) {
        if let Err(e) = self.write_report() {
            self.error.get_or_insert(e);
        }
        // Here an output that failed is an error of the run, for scripts.
        if let Err(e) = self.finish_capture().and_then(|r| Ok(r?)) {
            self.error.get_or_insert(e);
        }
        self.textures.clear();
        if let Some(g) = self.gpu.as_mut() {
            self.stats.pass_times = g.pass_times();
        }
        self.gpu = None; // waits for the device, destroys, reports leaks
        self.egui_state = None;
        self.window = None;
    }

    /// Ends the session on a failure: unsaved changes go to a recovery file,
    /// and the closing line says where. The first failure is the one told.
    pub(super) fn fail(&mut self, why: anyhow::Error, lost_window: bool) {
        if self.error.is_some() {
            return;
        }
        let mut line = format!("{why:#}");
        if self.editor.is_dirty() {
            let kept = recovery::keep(self.editor.doc(), self.editor.path(), self.editor.shaders());
            line = format!("{line}; {kept}");
        } else if lost_window {
            line.push_str("; nothing was unsaved");
        }
        recovery::closing(&line);
        self.error = Some(anyhow!(line));
    }

    /// Runs a step of the loop that asks X about the window; see
    /// [`recovery::guard`]: when the window is found gone, the session ends.
    pub(super) fn guarded(
        &mut self,
        el: &ActiveEventLoop,
        step: impl FnOnce(&mut App, &ActiveEventLoop),
    ) {
        if self.error.is_some() {
            return; // ending: the window may be gone
        }
        let window = self.window.clone();
        let still_there = recovery::guard(
            || step(self, el),
            move || window.is_some_and(|w| recovery::probe(&w)),
        );
        if !still_there {
            self.fail(anyhow!(recovery::WHY_WINDOW), true);
            el.exit();
        }
    }
}
