//! Context, renderer and offscreen target together, torn down in the right
//! order even when something fails halfway: what `inbetween render` and the
//! tests use.

use std::sync::Arc;

use ash::vk;

use super::context::{Context, ContextOptions};
use super::debug::Reports;
use super::error::Result;
use super::offscreen::{OFFSCREEN_FORMAT, Offscreen, OffscreenDesc};
use super::renderer::Renderer;
use crate::common::frame::{FrameParams, Settings};

pub struct Headless {
    renderer: Option<Renderer>,
    target: Option<Offscreen>,
    // Declared last: dropped after the Drop impl destroyed what it owns.
    pub ctx: Context,
}

impl Headless {
    /// With every feature on ([`Settings::default`]).
    pub fn new(
        options: &ContextOptions,
        width: u32,
        height: u32,
        frames_in_flight: usize,
    ) -> Result<Headless> {
        Self::with_settings(
            options,
            width,
            height,
            frames_in_flight,
            Settings::default(),
        )
    }

    pub fn with_settings(
        options: &ContextOptions,
        width: u32,
        height: u32,
        frames_in_flight: usize,
        settings: Settings,
    ) -> Result<Headless> {
        let ctx = Context::new(options, None)?;
        let mut h = Headless {
            renderer: None,
            target: None,
            ctx,
        };
        let renderer = Renderer::new(&h.ctx, OFFSCREEN_FORMAT, frames_in_flight, settings)?;
        let desc = OffscreenDesc::new(width, height, frames_in_flight);
        h.target = Some(Offscreen::new(&h.ctx, &renderer, &desc)?);
        h.renderer = Some(renderer);
        Ok(h)
    }

    pub fn reports(&self) -> Arc<Reports> {
        self.ctx.reports()
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.target.as_ref().expect("built in new").extent
    }

    pub fn renderer(&self) -> &Renderer {
        self.renderer.as_ref().expect("built in new")
    }

    /// Uploads the scene's own meshes (see [`Renderer::set_custom_meshes`]).
    pub fn set_custom_meshes(
        &mut self,
        custom: &[Arc<crate::common::geometry::CustomMesh>],
    ) -> Result<()> {
        let r = self.renderer.as_mut().expect("built in new");
        r.set_custom_meshes(&self.ctx, custom)
    }

    /// How much of the picture the next frames draw ([`Fidelity::FULL`]
    /// unless changed here): what the window's viewport lowers, for tests
    /// and measurements.
    pub fn set_fidelity(&mut self, fidelity: crate::common::frame::Fidelity) {
        self.target.as_mut().expect("built in new").fidelity = fidelity;
    }

    /// Turns on GPU timestamps per pass ([`Renderer::enable_profiling`]).
    pub fn enable_profiling(&mut self) -> Result<()> {
        let r = self.renderer.as_mut().expect("built in new");
        r.enable_profiling(&self.ctx)
    }

    /// The pass times of every finished frame, when profiling.
    pub fn pass_times(&self) -> Option<super::profile::PassTimes> {
        self.renderer().pass_times(&self.ctx)
    }

    /// Forgets the pass times of the frames finished so far.
    pub fn reset_pass_times(&self) {
        let _ = self.pass_times();
        self.renderer().reset_pass_times();
    }

    /// Swaps a material shader's pipeline (see [`Renderer::replace_material`]).
    pub fn replace_material(
        &mut self,
        shader: crate::common::material::Shader,
        fragment: &[u8],
    ) -> Result<()> {
        let r = self.renderer.as_mut().expect("built in new");
        r.replace_material(&self.ctx, shader, fragment)
    }

    /// Renders and submits one frame tagged `tag`; finished earlier frames
    /// come out through `done` (tag, RGBA8 sRGB pixels).
    pub fn render(
        &mut self,
        frame: &FrameParams,
        tag: u64,
        done: &mut dyn FnMut(u64, &[u8]),
    ) -> Result<()> {
        let (Some(r), Some(t)) = (self.renderer.as_mut(), self.target.as_mut()) else {
            unreachable!("built in new")
        };
        t.render(&self.ctx, r, frame, tag, done)
    }

    /// [`Offscreen::make_room`] then [`Offscreen::submit`], for measuring the
    /// CPU cost of a frame apart from waiting for the GPU.
    pub fn make_room(&mut self, done: &mut dyn FnMut(u64, &[u8])) -> Result<()> {
        self.target
            .as_mut()
            .expect("built in new")
            .make_room(&self.ctx, done)
    }

    pub fn submit(&mut self, frame: &FrameParams, tag: u64) -> Result<()> {
        let (Some(r), Some(t)) = (self.renderer.as_mut(), self.target.as_mut()) else {
            unreachable!("built in new")
        };
        t.submit(&self.ctx, r, frame, tag)
    }

    /// Finishes all frames in flight, in order.
    pub fn flush(&mut self, done: &mut dyn FnMut(u64, &[u8])) -> Result<()> {
        self.target
            .as_mut()
            .expect("built in new")
            .flush(&self.ctx, done)
    }

    /// Renders one frame and returns its pixels (for tests and stills).
    pub fn still(&mut self, frame: &FrameParams) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        let mut keep = |_: u64, px: &[u8]| out = px.to_vec();
        self.flush(&mut keep)?;
        self.render(frame, 0, &mut keep)?;
        self.flush(&mut keep)?;
        Ok(out)
    }
}

impl Drop for Headless {
    fn drop(&mut self) {
        let _ = self.ctx.wait_idle();
        if let Some(t) = self.target.take() {
            t.destroy(&self.ctx);
        }
        if let Some(r) = self.renderer.take() {
            // SAFETY: the device is idle (above) and the renderer records nothing more.
            unsafe { r.destroy(&self.ctx) };
        }
    }
}
