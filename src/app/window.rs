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

use super::adaptive::{Governor, Picture, Policy};
use super::editor::{Command, Editor};
use super::recovery;
use super::ui::{Drawn as PanelDrawn, PanelState, panel};
use super::watch::ShaderWatch;
use crate::anim::Document;
use crate::anim::Interpolation;
use crate::common::frame::FrameParams;
use crate::render::window::{UiFrame, WindowRenderer};
use crate::render::{ContextOptions, RenderError, Reports, WindowHandles};
use crate::sink::{FrameSink, SinkError, Spec, Target};
use crate::view::framer::{Framer, Marks};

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
    /// Turn "Capture to file" on: PNG frames into this folder, or a video
    /// when it ends in .mp4, .webm or .gif.
    pub capture: Option<PathBuf>,
    /// Open this file through File > Open once the window is up.
    pub open: Option<PathBuf>,
    /// Save through File > Save As before quitting.
    pub save_as: Option<PathBuf>,
    /// Select this node in the scene tree.
    pub select: Option<String>,
    /// Open the graph editor (View > Graph editor).
    pub graph: bool,
    /// Do not draw the panel (to measure what it costs).
    pub no_panel: bool,
    /// Print frame-time statistics when the window closes.
    pub stats: bool,
    /// Write the editor's state as JSON here after the first frame and on exit.
    pub report: Option<PathBuf>,
    /// Recompile material shaders edited in this folder while running.
    pub watch_shaders: Option<PathBuf>,
    /// View > Quality and the frame rate Adaptive holds, to start with.
    pub policy: Policy,
}

/// What the window measured, for --stats.
#[derive(Debug, Default)]
pub struct Stats {
    pub frames: u64,
    pub wall: Duration,
    /// CPU time in egui: running the panel and tessellating it.
    pub ui_cpu: Duration,
    /// Frames drawn lowered (smaller, fewer features) while the view moved.
    pub lowered: u64,
    /// Frames that showed a still picture part-drawn (bands still to come).
    pub part_drawn: u64,
    /// The longest time from one presented frame to the next.
    pub slowest: Duration,
    /// GPU time per pass, with --stats.
    pub pass_times: Option<crate::render::profile::PassTimes>,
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
    sink: Option<Box<dyn FrameSink>>,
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
    /// The timeline panel's content (min x, min y, max x, max y) and the
    /// window's size (width, height), in points, as the panel last laid out.
    timeline: Option<[f32; 6]>,
    /// The graph editor's plot (min x, min y, max x, max y) and view (first
    /// frame, frames per point, top value, values per point), for --report.
    graph: Option<[f32; 8]>,
    watch: Option<ShaderWatch>,
    last_report: Option<String>,
    /// Chooses each frame's fidelity (View > Quality).
    governor: Governor,
    /// The last frame's picture, to tell whether this one moved.
    picture: Picture,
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
    let mut editor = Editor::new(doc, path, aspect);
    editor.apply(Command::SetQuality(opts.policy.quality));
    editor.apply(Command::SetTargetFps(opts.policy.target_fps));
    let mut app = App {
        editor,
        panel: PanelState::default(),
        egui: egui::Context::default(),
        egui_state: None,
        window: None,
        gpu: None,
        framer,
        sink: None,
        last: Instant::now(),
        minimized: false,
        started: None,
        stats: Stats::default(),
        reports: None,
        error: None,
        next_resize: 0,
        textures: egui::TexturesDelta::default(),
        viewport: None,
        timeline: None,
        graph: None,
        watch: None,
        last_report: None,
        governor: Governor::new(),
        picture: Picture::default(),
        opts,
    };
    recovery::on_x_connection_lost();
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
            // A script must not go on with another document than it asked for.
            if self.editor.path() != Some(path.as_path()) {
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

    /// Flushes a capture and destroys the GPU side before the window goes.
    fn shut_down(&mut self) {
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

    /// Writes the frames still in flight and closes the capture's output.
    /// The outer error is the GPU's; the inner one the output's, which the
    /// session survives.
    fn finish_capture(&mut self) -> Result<Result<(), SinkError>> {
        let Some(mut sink) = self.sink.take() else {
            return Ok(Ok(()));
        };
        if let Some(gpu) = self.gpu.as_mut() {
            let (w, h) = gpu.capture_extent().map_or((0, 0), |e| (e.width, e.height));
            let mut failed = None;
            gpu.flush_capture(&mut |tag, px| {
                if failed.is_none() {
                    failed = sink.write(tag as u32, w, h, px).err();
                }
            })?;
            gpu.stop_capture();
            if let Some(e) = failed {
                return Ok(Err(e)); // dropping the sink removes its output
            }
        }
        Ok(sink.finish().map(|written| eprintln!("captured {written}")))
    }

    /// The capture's output failed (no ffmpeg, a full disk): capturing
    /// stops and the panel says why; the session goes on.
    fn capture_failed(&mut self, e: SinkError) {
        eprintln!("inbetween: {e}");
        self.editor.apply(Command::CaptureFailed(e.to_string()));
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
        // Kept until a frame uploads them (also when this one quits instead).
        self.textures.append(full.textures_delta);
        let scene_rect = output.as_ref().map(|o| o.scene_rect);
        self.timeline = output.as_ref().map(|o| {
            let (r, s) = (o.timeline_rect, o.screen_rect);
            [r.min.x, r.min.y, r.max.x, r.max.y, s.width(), s.height()]
        });
        self.graph = output.as_ref().and_then(|o| o.graph).map(|(r, v)| {
            [
                r.min.x,
                r.min.y,
                r.max.x,
                r.max.y,
                v.start,
                v.frames_per_point,
                v.top,
                v.values_per_point,
            ]
        });
        for c in output.map(|o| o.commands).unwrap_or_default() {
            self.editor.apply(c);
        }
        // What a broken X connection keeps: unsaved changes not given up on quitting.
        let e = &self.editor;
        let keep = e.is_dirty() && !e.prompts().quit;
        recovery::remember(
            e.history().current().doc_id(),
            keep,
            e.doc(),
            e.path(),
            e.shaders(),
        );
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
        self.reload_shaders()?;
        let gpu = self.gpu.as_mut().expect("started");
        let ed = &self.editor;
        gpu.set_custom_meshes(ed.doc().timeline.scene().meshes())?;
        // The editor's pose of this frame, which the handles and picking share.
        self.framer.set_pose(&ed.pose(), &ed.doc().timeline);
        self.framer.mark(Marks {
            hover: ed.hovered(),
            selected: ed.selected(),
        });
        let skin = ed.selected().filter(|_| ed.view().onion_skin);
        let around = ed.neighbouring_keys();
        self.framer
            .onion_skin(&ed.doc().timeline, ed.mode(), skin, &around);
        let (camera, stage) = (ed.view_camera(), ed.view().stage);
        let time = ed.shader_time();
        let last_frame = self
            .opts
            .exit_after
            .is_some_and(|n| self.stats.frames + 1 >= n);
        let want_shot = last_frame && self.opts.screenshot.is_some();
        let ui = UiFrame {
            primitives: &primitives,
            textures: &self.textures,
            pixels_per_point: ppp,
        };
        let scene = self.framer.params(&camera, aspect, &stage, time, true);
        let o = viewport.offset;
        let rect = [
            i64::from(o.x),
            i64::from(o.y),
            i64::from(viewport.extent.width),
            i64::from(viewport.extent.height),
        ];
        let changed = self.picture.update(&scene, rect);
        let mut choice = self.governor.next(ed.view().policy, changed, dt);
        if want_shot {
            // The screenshot is of the whole picture, not of bands so far.
            choice.fidelity = choice.fidelity.whole();
        }
        // A still view shows the frame's own shader time, as `render` does,
        // so its full picture is drawn once and kept.
        let scene = if choice.still {
            FrameParams {
                time: ed.frame_time(),
                ..scene
            }
        } else {
            scene
        };
        self.panel.drawn = PanelDrawn {
            lowered: (!choice.fidelity.is_full()).then(|| {
                choice
                    .fidelity
                    .scene_size(viewport.extent.width, viewport.extent.height)
            }),
            fps: self.governor.fps(),
            // Bands the last frame drew; the note goes once they are all.
            refining: gpu.refining(),
        };
        let drawn = gpu.draw(&scene, viewport, choice.fidelity, &ui, want_shot)?;
        let part_drawn = gpu.refining().is_some();
        if drawn.presented {
            self.textures.clear(); // uploaded
        }

        if let (Some(frame), Some(sink)) = (capture_frame, self.sink.as_mut()) {
            let extent = gpu.capture_extent().expect("capture started with the sink");
            let aspect = extent.width as f32 / extent.height as f32;
            let camera = self.editor.camera_for(aspect);
            // The picture without the editor's marks, as `render` has it.
            let params = self.framer.params(&camera, aspect, &stage, time, false);
            let mut failed = None;
            gpu.capture(&params, frame as u64, &mut |tag, px| {
                if failed.is_none() {
                    failed = sink
                        .write(tag as u32, extent.width, extent.height, px)
                        .err();
                }
            })?;
            if let Some(e) = failed {
                self.sink = None; // removes what it wrote
                gpu.stop_capture();
                self.capture_failed(e);
            }
        }

        if drawn.presented {
            if self.stats.frames > 0 {
                // From the last frame's start to this one's: the last frame.
                self.stats.slowest = self.stats.slowest.max(Duration::from_secs_f64(dt));
            }
            self.stats.frames += 1;
            self.stats.lowered += u64::from(!choice.fidelity.is_full());
            self.stats.part_drawn += u64::from(part_drawn);
            let started = *self.started.get_or_insert(now);
            self.stats.wall = now - started;
            self.scripted_resize(&window);
            self.write_report()?;
        }
        if let (Some((w, h, px)), Some(path)) = (drawn.screenshot, &self.opts.screenshot) {
            crate::sink::write_png(path, w, h, &px).context("writing the screenshot")?;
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

    /// Starts or finishes the capture target and sink as the editor starts
    /// or stops capturing.
    fn sync_capture(&mut self, extent: vk::Extent2D) -> Result<()> {
        if self.editor.capture().capturing && self.sink.is_none() {
            let gpu = self.gpu.as_mut().expect("started");
            let spec = Spec {
                width: extent.width,
                height: extent.height,
                fps: self.editor.doc().timeline.fps(),
            };
            match self.editor.capture().target.open(spec) {
                Ok(sink) => {
                    gpu.start_capture(extent.width, extent.height)?;
                    self.sink = Some(sink);
                }
                Err(e) => self.capture_failed(e),
            }
        } else if !self.editor.capture().capturing
            && self.sink.is_some()
            && let Err(e) = self.finish_capture()?
        {
            self.capture_failed(e);
        }
        Ok(())
    }

    /// Live shader editing: swaps in what the watcher compiled. A compile
    /// error (or a pipeline that will not build) is shown and the old
    /// pipeline keeps drawing.
    fn reload_shaders(&mut self) -> Result<()> {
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

    /// --report: what a script driving the window needs to know; rewritten
    /// when it changes, and over the first ten frames while the layout settles.
    fn write_report(&mut self) -> Result<()> {
        let Some(path) = &self.opts.report else {
            return Ok(());
        };
        let e = &self.editor;
        let camera = e.view_camera();
        let selected = e.selected();
        let report = serde_json::json!({
            "viewport": self.viewport,
            "timeline": self.timeline.map(|t| [t[0], t[1], t[2], t[3]]),
            // From the last layout: asking X for the size would fail once the
            // window is destroyed from outside (winit panics then).
            "window_points": self.timeline.map(|t| [t[4], t[5]]),
            "graph": self.graph.map(|g| serde_json::json!({ "plot": [g[0], g[1], g[2], g[3]],
                "start": g[4], "frames_per_point": g[5], "top": g[6], "values_per_point": g[7] })),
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
            "unsaved": e.has_unsaved_work(),
            "undo": e.history().undo_label(),
            "redo": e.history().redo_label(),
            "message": e.prompts().message.as_ref().map(|m| m.text.clone()),
            "shader_error": e.prompts().shader_error.clone(),
            "presented": self.stats.frames.min(10),
            // A still picture being drawn band by band: [bands drawn, bands].
            "refining": self.gpu.as_ref().and_then(|g| g.refining()).map(|(d, n)| [d, n]),
        });
        let text = serde_json::to_string_pretty(&report).expect("JSON");
        if self.last_report.as_ref() == Some(&text) {
            return Ok(());
        }
        self.last_report = Some(text.clone());
        crate::common::atomic_file::write_atomically(path, |f| {
            std::io::Write::write_all(f, text.as_bytes())
        })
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

impl App {
    /// Ends the session on a failure: unsaved changes go to a recovery file,
    /// and the closing line says where. The first failure is the one told.
    fn fail(&mut self, why: anyhow::Error, lost_window: bool) {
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
    fn guarded(&mut self, el: &ActiveEventLoop, step: impl FnOnce(&mut App, &ActiveEventLoop)) {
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
                    if surface_lost && self.window.as_deref().is_some_and(recovery::window_gone) {
                        self.fail(anyhow!(recovery::WHY_WINDOW), true);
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
                self.fail(anyhow!(recovery::WHY_WINDOW), true);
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
