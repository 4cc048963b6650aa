//! One frame of the window: run the panel and apply its commands, keep
//! what a lost display would need, tick the editor, place the 3D view,
//! pose the scene, choose the picture's fidelity (View > Quality), draw
//! scene and panel, capture, and count what was presented.

use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, anyhow};
use ash::vk;
use egui::Rect;
use egui::epaint::ClippedPrimitive;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::App;
use super::layout::PanelLayout;
use crate::app::adaptive::{Choice, Governor, Picture, Policy};
use crate::app::recovery;
use crate::app::ui::{Drawn as PanelDrawn, panel};
use crate::common::frame::FrameParams;
use crate::render::window::UiFrame;
use crate::view::framer::Marks;

/// What the panel's frame leaves for the renderer.
struct PanelFrame {
    primitives: Vec<ClippedPrimitive>,
    pixels_per_point: f32,
    /// Where the 3D view is, in points (None: no panel, the whole window).
    scene_rect: Option<Rect>,
}

impl App {
    pub(super) fn redraw(&mut self, el: &ActiveEventLoop) -> Result<()> {
        let (Some(window), Some(_)) = (self.window.clone(), self.egui_state.as_ref()) else {
            return Ok(());
        };
        if self.minimized {
            return Ok(());
        }
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f64();
        self.last = now;

        let ui = self.run_panel(&window);
        self.remember_unsaved();
        if self.editor.prompts().quit {
            el.exit();
            return Ok(());
        }
        // After the commands, so the frame handed out for capture is the one drawn.
        let capture_frame = self.editor.tick(dt);

        let (viewport, aspect) = scene_area(ui.scene_rect, ui.pixels_per_point, &window);
        self.editor.set_aspect(aspect);
        self.viewport = ui.scene_rect;
        // Capture what the view shows, at its size.
        self.sync_capture(viewport.extent)?;
        self.reload_shaders()?;
        self.pose_scene()?;
        let (stage, time) = (self.editor.view().stage, self.editor.shader_time());
        let last_frame = self
            .opts
            .exit_after
            .is_some_and(|n| self.stats.frames + 1 >= n);
        let want_shot = last_frame && self.opts.screenshot.is_some();
        let camera = self.editor.view_camera();
        let scene = self.framer.params(&camera, aspect, &stage, time, true);
        let policy = self.editor.view().policy;
        let (picture, governor) = (&mut self.picture, &mut self.governor);
        let choice = choose(picture, governor, policy, &scene, viewport, dt, want_shot);
        // A still view shows the frame's own shader time, as `render` does,
        // so its full picture is drawn once and kept.
        let scene = if choice.still {
            FrameParams {
                time: self.editor.frame_time(),
                ..scene
            }
        } else {
            scene
        };
        let gpu = self.gpu.as_mut().expect("started");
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
        let frame_ui = UiFrame {
            primitives: &ui.primitives,
            textures: &self.textures,
            pixels_per_point: ui.pixels_per_point,
        };
        let drawn = gpu.draw(&scene, viewport, choice.fidelity, &frame_ui, want_shot)?;
        let part_drawn = gpu.refining().is_some();
        if drawn.presented {
            self.textures.clear(); // uploaded
        }
        if let Some(frame) = capture_frame {
            self.capture_frame(frame, &stage, time)?;
        }
        if drawn.presented {
            self.count_presented(now, dt, &choice, part_drawn);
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

    /// The panel: draws the editor, its commands are applied; tessellated
    /// for the renderer, its texture changes kept until a frame uploads
    /// them (also when this one quits instead).
    fn run_panel(&mut self, window: &Window) -> PanelFrame {
        let state = self.egui_state.as_mut().expect("started");
        let ui_start = Instant::now();
        let raw = state.take_egui_input(window);
        let mut output = None;
        let (editor, panel_state, no_panel) = (&self.editor, &mut self.panel, self.opts.no_panel);
        let full = self.egui.run_ui(raw, |ui| {
            if !no_panel {
                output = Some(panel(ui, editor, panel_state));
            }
        });
        state.handle_platform_output(window, full.platform_output);
        let ppp = full.pixels_per_point;
        let primitives = self.egui.tessellate(full.shapes, ppp);
        self.stats.ui_cpu += ui_start.elapsed();
        self.textures.append(full.textures_delta);
        let scene_rect = output.as_ref().map(|o| o.scene_rect);
        self.layout = output.as_ref().map(PanelLayout::of);
        for c in output.map(|o| o.commands).unwrap_or_default() {
            self.editor.apply(c);
        }
        PanelFrame {
            primitives,
            pixels_per_point: ppp,
            scene_rect,
        }
    }

    /// What a broken X connection keeps: unsaved changes not given up on quitting.
    fn remember_unsaved(&self) {
        let e = &self.editor;
        let keep = e.is_dirty() && !e.prompts().quit;
        recovery::remember(
            e.history().current().doc_id(),
            keep,
            e.doc(),
            e.path(),
            e.shaders(),
        );
    }

    /// The editor's pose of this frame, which the handles and picking
    /// share, with its marks (hover, selection) and onion skin.
    fn pose_scene(&mut self) -> Result<()> {
        let gpu = self.gpu.as_mut().expect("started");
        let ed = &self.editor;
        gpu.set_custom_meshes(ed.doc().timeline.scene().meshes())?;
        self.framer.set_pose(&ed.pose(), &ed.doc().timeline);
        self.framer.mark(Marks {
            hover: ed.hovered(),
            selected: ed.selected(),
        });
        let skin = ed.selected().filter(|_| ed.view().onion_skin);
        let around = ed.neighbouring_keys();
        self.framer
            .onion_skin(&ed.doc().timeline, ed.mode(), skin, &around);
        Ok(())
    }

    /// --stats: a presented frame, the time since the last one, whether it
    /// was lowered or part-drawn.
    fn count_presented(&mut self, now: Instant, dt: f64, choice: &Choice, part_drawn: bool) {
        if self.stats.frames > 0 {
            // From the last frame's start to this one's: the last frame.
            self.stats.slowest = self.stats.slowest.max(Duration::from_secs_f64(dt));
        }
        self.stats.frames += 1;
        self.stats.lowered += u64::from(!choice.fidelity.is_full());
        self.stats.part_drawn += u64::from(part_drawn);
        let started = *self.started.get_or_insert(now);
        self.stats.wall = now - started;
    }
}

/// How fully to draw the scene `scene` in `viewport`: lowered while the
/// picture moves (View > Quality's `policy`), whole for a screenshot.
fn choose(
    picture: &mut Picture,
    governor: &mut Governor,
    policy: Policy,
    scene: &FrameParams,
    viewport: vk::Rect2D,
    dt: f64,
    want_shot: bool,
) -> Choice {
    let o = viewport.offset;
    let rect = [
        i64::from(o.x),
        i64::from(o.y),
        i64::from(viewport.extent.width),
        i64::from(viewport.extent.height),
    ];
    let changed = picture.update(scene, rect);
    let mut choice = governor.next(policy, changed, dt);
    if want_shot {
        // The screenshot is of the whole picture, not of bands so far.
        choice.fidelity = choice.fidelity.whole();
    }
    choice
}

/// Where the 3D view is on the swapchain, in pixels (the panel's scene
/// rectangle, or the whole window without a panel), and its aspect.
fn scene_area(scene_rect: Option<Rect>, ppp: f32, window: &Window) -> (vk::Rect2D, f32) {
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
    (viewport, vw.max(1.0) / vh.max(1.0))
}
