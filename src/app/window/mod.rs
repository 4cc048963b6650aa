//! The playback window: a winit event loop driving the editor, the panel and
//! the window renderer. One frame: tick the editor, run the panel, apply its
//! commands, pose the scene, draw scene + panel, and write a capture frame
//! when playback asks for one.
//!
//! Here the options, the state and the event loop; beside them `start.rs`
//! (opening the window, the scripted options), `frame.rs` (one frame),
//! `capture.rs`, `shaders.rs` (live shader editing), `report.rs`
//! (--report) over `layout.rs` (what the panel laid out), and `ending.rs`
//! (shutting down, failing, the lost-window guard).

mod capture;
mod ending;
mod frame;
mod layout;
mod report;
mod shaders;
mod start;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

use super::adaptive::{Governor, Picture, Policy};
use super::editor::{Command, Editor};
use super::recovery;
use super::ui::PanelState;
use super::watch::ShaderWatch;
use crate::anim::Document;
use crate::render::window::WindowRenderer;
use crate::render::{ContextOptions, RenderError, Reports};
use crate::sink::FrameSink;
use crate::view::framer::Framer;
use layout::PanelLayout;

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
    viewport: Option<egui::Rect>,
    /// What the panel last laid out, for --report.
    layout: Option<PanelLayout>,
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
        layout: None,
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
