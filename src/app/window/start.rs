//! Opening the window and doing what the options script: the file to
//! open, capture, the node to select, the graph editor, playing, the
//! shader folder to watch; and the scripted resizes (--resize) spread over
//! the run.

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context as _, Result, anyhow};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::App;
use crate::anim::Interpolation;
use crate::app::editor::Command;
use crate::app::watch::ShaderWatch;
use crate::render::WindowHandles;
use crate::render::window::WindowRenderer;
use crate::sink::Target;

impl App {
    pub(super) fn start(&mut self, el: &ActiveEventLoop) -> Result<()> {
        let attrs = Window::default_attributes()
            .with_title("inbetween")
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.opts.width,
                self.opts.height,
            ));
        let window = Arc::new(el.create_window(attrs).context("creating the window")?);
        let handles = WindowHandles {
            display: window
                .display_handle()
                .context("window display handle")?
                .as_raw(),
            window: window.window_handle().context("window handle")?.as_raw(),
        };
        let size = window.inner_size();
        let gpu = WindowRenderer::new(
            &self.opts.gpu,
            handles,
            size.width,
            size.height,
            !self.opts.no_vsync,
        )?;
        let mut gpu = gpu;
        if self.opts.stats {
            gpu.enable_profiling()?;
        }
        self.reports = Some(gpu.ctx.reports());
        self.egui_state = Some(egui_winit::State::new(
            self.egui.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.ctx.limits.max_image_dimension2_d as usize),
        ));
        self.gpu = Some(gpu);
        if self.opts.cubic {
            self.editor
                .apply(Command::SetInterpolation(Interpolation::Cubic));
        }
        if let Some(path) = self.opts.open.clone() {
            self.editor.apply(Command::Open(path.clone()));
            // A script must not go on with another document than it asked
            // for (an imported file's document saves beside it).
            let saves_to = if crate::formats::open::is_importable(&path) {
                crate::formats::open::keyframe_path(&path)
            } else {
                path.clone()
            };
            if self.editor.path() != Some(saves_to.as_path()) {
                let why = self.editor.prompts().message.as_ref();
                return Err(anyhow!("--open: {}", why.map_or("", |m| m.text.as_str())));
            }
        }
        // After --open, which disarms capture as File > Open does.
        if let Some(path) = &self.opts.capture {
            self.editor
                .apply(Command::SetCaptureTo(Target::guess(path)));
            self.editor.apply(Command::SetCapture(true));
        }
        if let Some(name) = &self.opts.select {
            let node = self.editor.doc().timeline.scene().index_of(name);
            if node.is_none() {
                return Err(anyhow!("--select: there is no node `{name}`"));
            }
            self.editor.apply(Command::Select(node));
        }
        if self.opts.graph && !self.editor.view().graph {
            self.editor.apply(Command::ToggleGraph);
        }
        if self.opts.autoplay {
            self.editor.apply(Command::TogglePlay);
        }
        if let Some(dir) = &self.opts.watch_shaders {
            let watch = ShaderWatch::new(dir).map_err(|e| anyhow!("--watch-shaders: {e}"))?;
            eprintln!("watching {} for edited shaders", watch.dir().display());
            self.watch = Some(watch);
        }
        window.request_redraw();
        self.window = Some(window);
        self.last = Instant::now();
        Ok(())
    }

    /// --resize: spread the sizes over the run.
    pub(super) fn scripted_resize(&mut self, window: &Window) {
        let (Some(total), Some(&(w, h))) = (
            self.opts.exit_after,
            self.opts.resizes.get(self.next_resize),
        ) else {
            return;
        };
        let at = total * (self.next_resize as u64 + 1) / (self.opts.resizes.len() as u64 + 1);
        if self.stats.frames >= at {
            let _ = window.request_inner_size(winit::dpi::PhysicalSize::new(w, h));
            self.next_resize += 1;
        }
    }
}
