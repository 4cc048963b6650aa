//! The playback window: a winit event loop driving the editor, the panel and
//! the window renderer. One frame: tick the editor, run the panel, apply its
//! commands, pose the scene, draw scene + panel, and write a capture frame
//! when playback asks for one.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, anyhow};
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

use super::editor::{Command, Editor};
use super::lost;
use super::ui::{PanelState, panel};
use crate::anim::Document;
use crate::anim::Interpolation;
use crate::capture::FrameWriter;
use crate::framer::{Framer, Marks};
use crate::render::window::{UiFrame, WindowRenderer};
use crate::render::{ContextOptions, RenderError, Reports, WindowHandles};

/// How the window starts, and what it does by itself (for tests and measurements).
#[derive(Clone, Debug, Default)]
pub struct PlayOptions {
    pub gpu: ContextOptions,
    pub width: u32,
    pub height: u32,
    /// Present without waiting for vertical sync (to measure frame rates).
    pub no_vsync: bool,
    pub autoplay: bool,
    pub cubic: bool,
    /// Quit after this many presented frames.
    pub exit_after: Option<u64>,
    /// Resize the window to these sizes, spread over the run.
    pub resizes: Vec<(u32, u32)>,
    /// Save the last presented frame, panel included, as a PNG.
    pub screenshot: Option<PathBuf>,
    /// Turn "Capture to file" on, into this folder.
    pub capture: Option<PathBuf>,
    /// Open this file through File > Open once the window is up.
    pub open: Option<PathBuf>,
    /// Save through File > Save As before quitting.
    pub save_as: Option<PathBuf>,
    /// Select this node in the scene tree.
    pub select: Option<String>,
    /// Do not draw the panel (to measure what it costs).
    pub no_panel: bool,
    /// Print frame-time statistics when the window closes.
    pub stats: bool,
    /// Write the editor's state as JSON here after the first frame and on exit.
    pub report: Option<PathBuf>,
}

/// What the window measured, for --stats.
#[derive(Debug, Default)]
pub struct Stats {
    pub frames: u64,
    pub wall: Duration,
    /// CPU time in egui: running the panel and tessellating it.
    pub ui_cpu: Duration,
}

struct App {
    opts: PlayOptions,
    editor: Editor,
    panel: PanelState,
    egui: egui::Context,
    egui_state: Option<egui_winit::State>,
    window: Option<Arc<Window>>,
    gpu: Option<WindowRenderer>,
    framer: Framer,
    writer: Option<FrameWriter>,
    last: Instant,
    minimized: bool,
    started: Option<Instant>,
    stats: Stats,
    reports: Option<Arc<Reports>>,
    error: Option<anyhow::Error>,
    next_resize: usize,
    /// egui texture changes not yet applied (a frame that never reached the
    /// GPU leaves them for the next).
    textures: egui::TexturesDelta,
    /// The 3D view's rectangle in points, for --report.
    viewport: Option<[f32; 4]>,
    last_report: Option<String>,
}

/// Opens the window and runs until it is closed. Returns the validation
/// reports (when validating) and the statistics.
pub fn run(
    doc: Document,
    path: Option<PathBuf>,
    opts: PlayOptions,
) -> Result<(Option<Arc<Reports>>, Stats)> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!(
            "cannot open a window ({e}); is there a display (DISPLAY or WAYLAND_DISPLAY)? \
             To render without one, use `inbetween render --out DIR`"
        )
    })?;
    let aspect = opts.width as f32 / opts.height.max(1) as f32;
    let framer = Framer::new();
    let mut app = App {
        editor: Editor::new(doc, path, aspect),
        panel: PanelState::default(),
        egui: egui::Context::default(),
        egui_state: None,
        window: None,
        gpu: None,
        framer,
        writer: None,
        last: Instant::now(),
        minimized: false,
        started: None,
        stats: Stats::default(),
        reports: None,
        error: None,
        next_resize: 0,
        textures: egui::TexturesDelta::default(),
        viewport: None,
        last_report: None,
        opts,
    };
    lost::on_x_connection_lost();
    if let Err(e) = event_loop.run_app(&mut app) {
        app.fail(anyhow!(e).context("running the window"), false);
    }
    app.shut_down();
    match app.error.take() {
        Some(e) => Err(e),
        None => Ok((app.reports.take(), std::mem::take(&mut app.stats))),
    }
}

impl App {
    fn start(&mut self, el: &ActiveEventLoop) -> Result<()> {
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
            // A script must not go on with another document than it asked for.
            if self.editor.path() != Some(path.as_path()) {
                let why = self.editor.prompts().message.as_ref();
                return Err(anyhow!("--open: {}", why.map_or("", |m| m.text.as_str())));
            }
        }
        // After --open, which disarms capture as File > Open does.
        if let Some(dir) = self.opts.capture.clone() {
            self.editor.apply(Command::SetCaptureDir(dir));
            self.editor.apply(Command::SetCapture(true));
        }
        if let Some(name) = &self.opts.select {
            let node = self.editor.doc().timeline.scene().index_of(name);
            if node.is_none() {
                return Err(anyhow!("--select: there is no node `{name}`"));
            }
            self.editor.apply(Command::Select(node));
        }
        if self.opts.autoplay {
            self.editor.apply(Command::TogglePlay);
        }
        window.request_redraw();
        self.window = Some(window);
        self.last = Instant::now();
        Ok(())
    }

    /// Flushes a capture and destroys the GPU side before the window goes.
    fn shut_down(&mut self) {
        if let Err(e) = self.write_report() {
            self.error.get_or_insert(e);
        }
        if let Err(e) = self.finish_capture() {
            self.error.get_or_insert(e);
        }
        self.textures.clear();
        self.gpu = None; // waits for the device, destroys, reports leaks
        self.egui_state = None;
        self.window = None;
    }

    fn finish_capture(&mut self) -> Result<()> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        if let Some(gpu) = self.gpu.as_mut() {
            let (w, h) = gpu.capture_extent().map_or((0, 0), |e| (e.width, e.height));
            let mut failed = None;
            gpu.flush_capture(&mut |tag, px| {
                if failed.is_none() {
                    failed = writer.write(tag as u32, w, h, px).err();
                }
            })?;
            gpu.stop_capture();
            if let Some(e) = failed {
                return Err(anyhow!(e));
            }
        }
        let n = writer.finish().map_err(|e| anyhow!(e))?;
        eprintln!(
            "captured {n} frames into {}",
            self.editor.capture().dir.display()
        );
        Ok(())
    }

    fn redraw(&mut self, el: &ActiveEventLoop) -> Result<()> {
        let (Some(window), Some(state)) = (self.window.clone(), self.egui_state.as_mut()) else {
            return Ok(());
        };
        if self.minimized {
            return Ok(());
        }
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f64();
        self.last = now;

        // The panel: draws the editor, returns commands.
        let ui_start = Instant::now();
        let raw = state.take_egui_input(&window);
        let mut output = None;
        let (editor, panel_state, no_panel) = (&self.editor, &mut self.panel, self.opts.no_panel);
        let full = self.egui.run_ui(raw, |ui| {
            if !no_panel {
                output = Some(panel(ui, editor, panel_state));
            }
        });
        state.handle_platform_output(&window, full.platform_output);
        let ppp = full.pixels_per_point;
        let primitives = self.egui.tessellate(full.shapes, ppp);
        self.stats.ui_cpu += ui_start.elapsed();
        let scene_rect = output.as_ref().map(|o| o.scene_rect);
        for c in output.map(|o| o.commands).unwrap_or_default() {
            self.editor.apply(c);
        }
        // What a broken X connection keeps: unsaved changes not given up on quitting.
        let e = &self.editor;
        let keep = e.is_dirty() && !e.prompts().quit;
        lost::remember(e.history().current().doc_id(), keep, e.doc(), e.path());
        if self.editor.prompts().quit {
            el.exit();
            return Ok(());
        }
        // After the commands, so the frame handed out for capture is the one drawn.
        let capture_frame = self.editor.tick(dt);

        let size = window.inner_size();
        let (vx, vy, vw, vh) = match scene_rect {
            Some(r) => (
                r.min.x * ppp,
                r.min.y * ppp,
                r.width() * ppp,
                r.height() * ppp,
            ),
            None => (0.0, 0.0, size.width as f32, size.height as f32),
        };
        let viewport = vk::Rect2D {
            offset: vk::Offset2D {
                x: vx.round() as i32,
                y: vy.round() as i32,
            },
            extent: vk::Extent2D {
                width: vw.round().max(1.0) as u32,
                height: vh.round().max(1.0) as u32,
            },
        };
        let aspect = vw.max(1.0) / vh.max(1.0);
        self.editor.set_aspect(aspect);
        self.viewport = scene_rect.map(|r| [r.min.x, r.min.y, r.width(), r.height()]);
        // Capture what the view shows, at its size.
        self.sync_capture(viewport.extent)?;
        let gpu = self.gpu.as_mut().expect("started");
        let ed = &self.editor;
        gpu.set_custom_meshes(ed.doc().timeline.scene().meshes())?;
        self.framer
            .pose(&ed.doc().timeline, ed.frame(), ed.mode(), ed.overrides());
        self.framer.mark(Marks {
            hover: ed.selection().hover,
            selected: ed.selection().node,
        });
        let skin = ed.selection().node.filter(|_| ed.view().onion_skin);
        let around = ed.neighbouring_keys();
        self.framer
            .onion_skin(&ed.doc().timeline, ed.mode(), skin, &around);
        let (camera, light) = (ed.view_camera(), ed.view().stage.light);
        let time = ed.shader_time();
        let last_frame = self
            .opts
            .exit_after
            .is_some_and(|n| self.stats.frames + 1 >= n);
        let want_shot = last_frame && self.opts.screenshot.is_some();
        self.textures.append(full.textures_delta);
        let ui = UiFrame {
            primitives: &primitives,
            textures: &self.textures,
            pixels_per_point: ppp,
        };
        let scene = self.framer.params(&camera, aspect, light, time, true);
        let drawn = gpu.draw(&scene, viewport, &ui, want_shot)?;
        if drawn.presented {
            self.textures.clear(); // uploaded
        }

        if let (Some(frame), Some(writer)) = (capture_frame, self.writer.as_ref()) {
            let extent = gpu
                .capture_extent()
                .expect("capture started with the writer");
            let aspect = extent.width as f32 / extent.height as f32;
            let camera = self.editor.camera_for(aspect);
            // The picture without the editor's marks, as `render` has it.
            let params = self.framer.params(&camera, aspect, light, time, false);
            let mut failed = None;
            gpu.capture(&params, frame as u64, &mut |tag, px| {
                if failed.is_none() {
                    failed = writer
                        .write(tag as u32, extent.width, extent.height, px)
                        .err();
                }
            })?;
            if let Some(e) = failed {
                self.editor.apply(Command::Stop);
                return Err(anyhow!(e));
            }
        }

        if drawn.presented {
            self.stats.frames += 1;
            let started = *self.started.get_or_insert(now);
            self.stats.wall = now - started;
            self.scripted_resize(&window);
            self.write_report()?;
        }
        if let (Some((w, h, px)), Some(path)) = (drawn.screenshot, &self.opts.screenshot) {
            save_png(path, w, h, &px)?;
        }
        if last_frame && drawn.presented {
            if let Some(path) = self.opts.save_as.clone() {
                self.editor
                    .save_to(&path)
                    .map_err(|e| anyhow!("--save-as: not saved: {e}"))?;
            }
            el.exit();
        }
        Ok(())
    }

    /// Starts or finishes the capture target and writer as the editor starts
    /// or stops capturing.
    fn sync_capture(&mut self, extent: vk::Extent2D) -> Result<()> {
        if self.editor.capture().capturing && self.writer.is_none() {
            let gpu = self.gpu.as_mut().expect("started");
            let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
            match FrameWriter::new(&self.editor.capture().dir, threads) {
                Ok(w) => {
                    gpu.start_capture(extent.width, extent.height)?;
                    self.writer = Some(w);
                }
                Err(e) => {
                    self.editor.apply(Command::Stop);
                    eprintln!("inbetween: {e}");
                }
            }
        } else if !self.editor.capture().capturing && self.writer.is_some() {
            self.finish_capture()?;
        }
        Ok(())
    }

    /// --report: what a script driving the window needs to know; rewritten
    /// when it changes, and over the first ten frames while the layout settles.
    fn write_report(&mut self) -> Result<()> {
        let Some(path) = &self.opts.report else {
            return Ok(());
        };
        let e = &self.editor;
        let camera = e.view_camera();
        let selected = e.selection().node;
        let report = serde_json::json!({
            "viewport": self.viewport,
            "pixels_per_point": self.window.as_ref().map(|w| w.scale_factor()),
            "camera": { "eye": camera.eye.to_array(), "target": camera.target.to_array(),
                        "fov_deg": camera.fov_y_deg },
            "frame": e.frame(),
            "selected": selected.map(|n| e.node_name(n)),
            "transform": selected.map(|n| {
                let t = e.transform(n);
                serde_json::json!({ "translation": t.translation.to_array(),
                    "rotation_deg": t.rotation_deg.to_array(), "scale": t.scale.to_array(),
                    "unkeyed": e.is_unkeyed(n) })
            }),
            "dirty": e.is_dirty(),
            "undo": e.history().undo_label(),
            "redo": e.history().redo_label(),
            "message": e.prompts().message.as_ref().map(|m| m.text.clone()),
            "presented": self.stats.frames.min(10),
        });
        let text = serde_json::to_string_pretty(&report).expect("JSON");
        if self.last_report.as_ref() == Some(&text) {
            return Ok(());
        }
        self.last_report = Some(text.clone());
        crate::fsx::write_atomically(path, |f| std::io::Write::write_all(f, text.as_bytes()))
            .with_context(|| format!("writing the report {}", path.display()))
    }

    /// --resize: spread the sizes over the run.
    fn scripted_resize(&mut self, window: &Window) {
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

fn save_png(path: &std::path::Path, w: u32, h: u32, rgba: &[u8]) -> Result<()> {
    crate::fsx::write_atomically(path, |f| {
        image::codecs::png::PngEncoder::new(std::io::BufWriter::new(f))
            .write_image(rgba, w, h, image::ExtendedColorType::Rgba8)
            .map_err(std::io::Error::other)
    })
    .with_context(|| format!("writing the screenshot {}", path.display()))
}

use image::ImageEncoder as _;

impl App {
    /// Ends the session on a failure: unsaved changes go to a recovery file,
    /// and the closing line says where. The first failure is the one told.
    fn fail(&mut self, why: anyhow::Error, lost_window: bool) {
        if self.error.is_some() {
            return;
        }
        let mut line = format!("{why:#}");
        if self.editor.is_dirty() {
            let kept = lost::keep(self.editor.doc(), self.editor.path());
            line = format!("{line}; {kept}");
        } else if lost_window {
            line.push_str("; nothing was unsaved");
        }
        lost::closing(&line);
        self.error = Some(anyhow!(line));
    }

    /// Runs a step of the loop that asks X about the window; see
    /// [`lost::guard`]: when the window is found gone, the session ends.
    fn guarded(&mut self, el: &ActiveEventLoop, step: impl FnOnce(&mut App, &ActiveEventLoop)) {
        if self.error.is_some() {
            return; // ending: the window may be gone
        }
        let window = self.window.clone();
        let still_there = lost::guard(
            || step(self, el),
            move || window.is_some_and(|w| lost::probe(&w)),
        );
        if !still_there {
            self.fail(anyhow!(lost::WHY_WINDOW), true);
            el.exit();
        }
    }

    fn handle(&mut self, el: &ActiveEventLoop, event: WindowEvent) {
        if let (Some(window), Some(state)) = (&self.window, self.egui_state.as_mut()) {
            let response = state.on_window_event(window, &event);
            if response.repaint {
                window.request_redraw();
            }
        }
        match event {
            WindowEvent::CloseRequested => {
                self.editor.apply(Command::Quit);
                if self.editor.prompts().quit {
                    el.exit();
                }
            }
            WindowEvent::Resized(size) => {
                self.minimized = size.width == 0 || size.height == 0;
                if let Some(gpu) = self.gpu.as_mut() {
                    gpu.resize(size.width, size.height);
                }
                if let (false, Some(w)) = (self.minimized, &self.window) {
                    w.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(el) {
                    // The surface may be lost because the window is: say which.
                    let surface_lost =
                        matches!(e.downcast_ref(), Some(RenderError::SurfaceLost { .. }));
                    if surface_lost && self.window.as_deref().is_some_and(lost::window_gone) {
                        self.fail(anyhow!(lost::WHY_WINDOW), true);
                    } else {
                        self.fail(e, false);
                    }
                    el.exit();
                }
            }
            _ => {}
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.window.is_none() {
            self.guarded(el, |app, el| {
                if let Err(e) = app.start(el) {
                    app.fail(e, false);
                    el.exit();
                }
            });
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let WindowEvent::Destroyed = event {
            // We never destroy the window while the loop runs: someone else did.
            if !self.editor.prompts().quit {
                self.fail(anyhow!(lost::WHY_WINDOW), true);
            }
            el.exit();
            return;
        }
        self.guarded(el, |app, el| app.handle(el, event));
    }

    fn about_to_wait(&mut self, _el: &ActiveEventLoop) {
        if self.error.is_some() {
            return;
        }
        // Shaders animate all the time: draw continuously, except while
        // minimised, when the loop sleeps until an event comes.
        if let (false, Some(w)) = (self.minimized, &self.window) {
            w.request_redraw();
        }
    }
}
