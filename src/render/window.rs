//! Drawing into a window: the swapchain, frames in flight (each with a
//! fence, an acquire semaphore and a command buffer; the scene targets sized
//! to the swapchain are shared), the
//! scene, then the UI (egui, drawn by egui-ash-renderer) on top, and an
//! offscreen target for captures that shares the scene renderer.

use ash::vk;
use egui::epaint::ClippedPrimitive;
use egui::{TextureId, TexturesDelta};
use gpu_allocator::MemoryLocation;

use super::context::{Context, ContextOptions, WindowHandles};
use super::error::{Context as _, RenderError, Result};
use super::guard::Guard;
use super::inflight::Finished;
use super::memory::{Buffer, begin_commands, copy_to_host, image_barrier};
use super::offscreen::{Offscreen, OffscreenDesc};
use super::output::Output;
use super::renderer::Renderer;
use super::swapchain::{Swapchain, pick_format};
use super::targets::SceneTargets;
use crate::common::frame::{Fidelity, FrameParams, Settings};

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Frames the window keeps in flight.
pub const WINDOW_FRAMES: usize = 2;
/// Frames a capture keeps in flight, after the window's in the renderer's uniform slots.
pub const CAPTURE_FRAMES: usize = 2;

struct FrameSync {
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    acquired: vk::Semaphore,
    /// egui textures this frame stopped using: freed once its fence is signalled.
    frees: Vec<TextureId>,
}

/// The swapchain image a frame draws into, as acquired.
struct Acquired {
    image_index: u32,
    /// The swapchain is suboptimal: recreated after this frame.
    suboptimal: bool,
}

/// The UI of one frame, as egui hands it over.
pub struct UiFrame<'a> {
    pub primitives: &'a [ClippedPrimitive],
    pub textures: &'a TexturesDelta,
    pub pixels_per_point: f32,
}

/// What came of [`WindowRenderer::draw`].
#[derive(Debug, Default)]
pub struct Drawn {
    /// A frame reached the screen (false while minimised or being recreated).
    pub presented: bool,
    /// The swapchain image as presented, RGBA8 sRGB, when a screenshot was asked for.
    pub screenshot: Option<(u32, u32, Vec<u8>)>,
}

pub struct WindowRenderer {
    renderer: Option<Renderer>,
    egui: Option<egui_ash_renderer::Renderer<egui_ash_renderer::allocator::GpuAllocator>>,
    swapchain: Option<Swapchain>,
    /// The scene's targets at the swapchain's size.
    targets: Option<SceneTargets>,
    frames: Vec<FrameSync>,
    pool: vk::CommandPool,
    upload_pool: vk::CommandPool,
    format: vk::Format,
    vsync: bool,
    wanted: vk::Extent2D,
    recreate: bool,
    current: usize,
    capture: Option<Offscreen>,
    // Declared last: dropped after everything above is destroyed.
    pub ctx: Context,
}

impl WindowRenderer {
    pub fn new(
        options: &ContextOptions,
        window: WindowHandles,
        width: u32,
        height: u32,
        vsync: bool,
    ) -> Result<Self> {
        let ctx = Context::new(options, Some(window))?;
        let format = pick_format(&ctx)?;
        let mut w = WindowRenderer {
            renderer: None,
            egui: None,
            swapchain: None,
            targets: None,
            frames: Vec::new(),
            pool: vk::CommandPool::null(),
            upload_pool: vk::CommandPool::null(),
            format,
            vsync,
            wanted: vk::Extent2D { width, height },
            recreate: true,
            current: 0,
            capture: None,
            ctx,
        };
        w.build()?; // on failure Drop cleans up what exists
        Ok(w)
    }

    fn build(&mut self) -> Result<()> {
        let ctx = &self.ctx;
        self.renderer = Some(Renderer::new(
            ctx,
            self.format,
            WINDOW_FRAMES + CAPTURE_FRAMES,
            Settings::default(),
        )?);
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create infos; all destroyed in Drop.
        // (This holds for every unsafe block of this function.)
        self.pool = unsafe { ctx.device.create_command_pool(&info, None) }
            .ctx("creating the window command pool")?;
        ctx.namer.name(self.pool, "window command pool");
        // SAFETY: the device is live; the pool is owned by `self` and destroyed in `destroy`.
        self.upload_pool = unsafe { ctx.device.create_command_pool(&info, None) }
            .ctx("creating the UI upload pool")?;
        ctx.namer.name(self.upload_pool, "UI upload pool");
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(WINDOW_FRAMES as u32);
        // SAFETY: `self.pool` was created just above on this device.
        let cmds = unsafe { ctx.device.allocate_command_buffers(&alloc) }
            .ctx("allocating window commands")?;
        for (i, cmd) in cmds.into_iter().enumerate() {
            ctx.namer.name(cmd, &format!("window commands {i}"));
            let signalled = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            // SAFETY: the device is live; the fence is owned by this frame and destroyed in
            // `destroy`.
            let fence = unsafe { ctx.device.create_fence(&signalled, None) }
                .ctx("creating a frame fence")?;
            ctx.namer.name(fence, &format!("window frame fence {i}"));
            // SAFETY: never submitted before it is kept.
            let fence = unsafe { Guard::new(ctx, fence) };
            // SAFETY: the device is live; the semaphore is owned by this frame and destroyed in
            // `destroy`.
            let acquired = match unsafe {
                ctx.device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            } {
                Ok(s) => s,
                Err(e) => return Err(e).ctx("creating a semaphore"),
            };
            ctx.namer.name(acquired, &format!("image acquired {i}"));
            self.frames.push(FrameSync {
                cmd,
                fence: fence.keep(),
                acquired,
                frees: Vec::new(),
            });
        }
        let egui = egui_ash_renderer::Renderer::with_gpu_allocator(
            ctx.allocator().clone(),
            ctx.device.clone(),
            egui_ash_renderer::RenderMode::DynamicRendering(egui_ash_renderer::DynamicRendering {
                color_attachment_format: self.format,
                depth_attachment_format: None,
                stencil_attachment_format: None,
            }),
            egui_ash_renderer::Options {
                in_flight_frames: WINDOW_FRAMES,
                enable_depth_test: false,
                enable_depth_write: false,
                srgb_framebuffer: true,
            },
        )
        .map_err(|e| RenderError::Other(format!("creating the UI renderer: {e}")))?;
        self.egui = Some(egui);
        Ok(())
    }

    pub fn device_name(&self) -> &str {
        &self.ctx.device_name
    }

    /// The window changed size: the swapchain is rebuilt before the next frame.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.wanted = vk::Extent2D { width, height };
        self.recreate = true;
    }

    /// The swapchain's size, once there is one.
    pub fn extent(&self) -> Option<vk::Extent2D> {
        self.swapchain.as_ref().map(|s| s.extent)
    }

    fn rebuild(&mut self) -> Result<()> {
        let idle = self.ctx.idle()?;
        if let Some(r) = self.renderer.as_mut() {
            r.device_idle(&self.ctx, &idle);
        }
        let old = self.swapchain.take().map(|s| (s, &idle));
        self.swapchain = Swapchain::new(&self.ctx, self.format, self.wanted, self.vsync, old)?;
        if let Some(t) = self.targets.take() {
            // SAFETY: the device is idle (`idle` above) and no frame was recorded since.
            unsafe { t.destroy(&self.ctx) };
        }
        if let Some(s) = &self.swapchain {
            let r = self.renderer.as_ref().expect("built");
            self.targets = Some(r.targets(&self.ctx, s.extent, "window")?);
        }
        self.recreate = false;
        Ok(())
    }

    /// Draws one frame: the scene into `viewport` (pixels), the UI over the
    /// whole window, and presents it. Recreates the swapchain when it is out
    /// of date or the window was resized; does nothing while minimised.
    /// Draws `scene` into `viewport` of the next swapchain image at
    /// `fidelity`, then the UI over it.
    pub fn draw(
        &mut self,
        scene: &FrameParams,
        viewport: vk::Rect2D,
        fidelity: Fidelity,
        ui: &UiFrame,
        screenshot: bool,
    ) -> Result<Drawn> {
        if self.recreate || self.swapchain.is_none() {
            self.rebuild()?;
        }
        if self.swapchain.is_none() {
            return Ok(Drawn::default()); // minimised: nothing to draw into
        }
        let i = self.current;
        let Some((finished, acquired)) = self.acquire(i, ui)? else {
            return Ok(Drawn::default());
        };
        let image = acquired.image_index;
        self.record_scene(i, finished, image, scene, viewport, fidelity)?;
        self.record_ui(i, image, ui)?;
        let shot = self.record_present(i, image, screenshot)?;
        self.submit(i, image)?;
        let sc = self.swapchain.as_ref().expect("checked");
        let fresh = sc.present(&self.ctx, image)?;
        if !fresh || acquired.suboptimal {
            self.recreate = true;
        }
        let screenshot = match shot {
            Some(buf) => Some(self.read_screenshot(i, buf)?),
            None => None,
        };
        self.current = (i + 1) % self.frames.len();
        Ok(Drawn {
            presented: true,
            screenshot,
        })
    }

    /// Waits for frame `i`'s last use (what it proves finished, for the
    /// renderer), frees the UI textures that frame stopped using, acquires
    /// the next image, resets the frame's fence and uploads the UI's new
    /// textures. None when the swapchain is out of date: nothing was
    /// submitted, and the fence stays signalled.
    fn acquire(&mut self, i: usize, ui: &UiFrame) -> Result<Option<(Finished, Acquired)>> {
        // Frame i's last frame is done: reusing its objects is safe from here on.
        let finished = Finished::wait(&self.ctx, self.frames[i].fence, i)?;
        let egui = self.egui.as_mut().expect("built");
        for id in std::mem::take(&mut self.frames[i].frees) {
            egui.free_texture(id)
                .map_err(|e| RenderError::Other(format!("freeing a UI texture: {e}")))?;
        }
        let sc = self.swapchain.as_ref().expect("checked");
        let Some((image_index, suboptimal)) = sc.acquire(self.frames[i].acquired, &finished)?
        else {
            self.recreate = true; // fence stays signalled: nothing was submitted
            return Ok(None);
        };
        // Only now that a frame will be submitted: reset its fence.
        // SAFETY: the wait above returned, so the fence is signalled and no pending submission
        // uses it.
        unsafe { self.ctx.device.reset_fences(&[self.frames[i].fence]) }
            .ctx("resetting a frame fence")?;
        for (id, deltas) in &ui.textures.set {
            for delta in deltas {
                egui.set_texture(self.ctx.queue, self.upload_pool, *id, delta)
                    .map_err(|e| RenderError::Other(format!("uploading a UI texture: {e}")))?;
            }
        }
        self.frames[i]
            .frees
            .extend(ui.textures.free.iter().copied());
        Ok(Some((
            finished,
            Acquired {
                image_index,
                suboptimal,
            },
        )))
    }

    /// Begins frame `i`'s commands: the acquired image made a colour
    /// attachment (the transition chains onto the acquire semaphore's wait,
    /// at COLOR_ATTACHMENT_OUTPUT), then `scene` drawn into `viewport` of it.
    fn record_scene(
        &mut self,
        i: usize,
        finished: Finished,
        image_index: u32,
        scene: &FrameParams,
        viewport: vk::Rect2D,
        fidelity: Fidelity,
    ) -> Result<()> {
        let sc = self.swapchain.as_ref().expect("checked");
        let image = sc.images[image_index as usize];
        let extent = sc.extent;
        let cmd = self.frames[i].cmd;
        begin_commands(&self.ctx, cmd, "a window frame", &finished)?;
        image_barrier(
            &self.ctx,
            cmd,
            image,
            vk::ImageAspectFlags::COLOR,
            (P::COLOR_ATTACHMENT_OUTPUT, A::NONE, L::UNDEFINED),
            (
                P::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
        );
        let out = Output {
            view: sc.views[image_index as usize],
            extent,
            viewport: clamp_rect(viewport, extent),
            fidelity,
        };
        let targets = self.targets.as_ref().expect("made with the swapchain");
        let renderer = self.renderer.as_mut().expect("built");
        renderer.record(&self.ctx, cmd, finished, targets, &out, scene);
        Ok(())
    }

    /// The UI over everything, in a pass of its own (no depth).
    fn record_ui(&mut self, i: usize, image_index: u32, ui: &UiFrame) -> Result<()> {
        let d = &self.ctx.device;
        let sc = self.swapchain.as_ref().expect("checked");
        let extent = sc.extent;
        let cmd = self.frames[i].cmd;
        let attachment = [vk::RenderingAttachmentInfo::default()
            .image_view(sc.views[image_index as usize])
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::LOAD)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let pass = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(extent))
            .layer_count(1)
            .color_attachments(&attachment);
        // SAFETY: `cmd` is recording and every attachment view in `pass` outlives the frame's
        // submission.
        unsafe { d.cmd_begin_rendering(cmd, &pass) };
        let egui = self.egui.as_mut().expect("built");
        egui.cmd_draw(cmd, extent, ui.pixels_per_point, ui.primitives)
            .map_err(|e| RenderError::Other(format!("recording the UI: {e}")))?;
        // SAFETY: `cmd` is recording inside the rendering begun above.
        unsafe { d.cmd_end_rendering(cmd) };
        Ok(())
    }

    /// The image's way to presentation: through a copy into a host buffer,
    /// which it returns, when `screenshot` asks for one and the swapchain's
    /// images can be copied; else straight.
    fn record_present(
        &self,
        i: usize,
        image_index: u32,
        screenshot: bool,
    ) -> Result<Option<Buffer>> {
        let sc = self.swapchain.as_ref().expect("checked");
        let image = sc.images[image_index as usize];
        let extent = sc.extent;
        let cmd = self.frames[i].cmd;
        let color = vk::ImageAspectFlags::COLOR;
        let shot = if screenshot && sc.can_copy {
            Some(Buffer::new(
                &self.ctx,
                extent.width as u64 * extent.height as u64 * 4,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
                "screenshot",
            )?)
        } else {
            None
        };
        let attachment_done = (
            P::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            L::COLOR_ATTACHMENT_OPTIMAL,
        );
        let to_present = (P::NONE, A::NONE, L::PRESENT_SRC_KHR);
        if let Some(buf) = &shot {
            image_barrier(
                &self.ctx,
                cmd,
                image,
                color,
                attachment_done,
                (P::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
            );
            let whole = vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            };
            copy_to_host(&self.ctx, cmd, image, whole, buf);
            image_barrier(
                &self.ctx,
                cmd,
                image,
                color,
                (P::COPY, A::NONE, L::TRANSFER_SRC_OPTIMAL),
                to_present,
            );
        } else {
            image_barrier(&self.ctx, cmd, image, color, attachment_done, to_present);
        }
        Ok(shot)
    }

    /// Ends frame `i`'s commands and submits them: after the acquire, at
    /// COLOR_ATTACHMENT_OUTPUT; signalling the image's render-finished
    /// semaphore and the frame's fence.
    fn submit(&self, i: usize, image_index: u32) -> Result<()> {
        let d = &self.ctx.device;
        let f = &self.frames[i];
        let sc = self.swapchain.as_ref().expect("checked");
        let finished = sc.render_finished[image_index as usize];
        // SAFETY: `f.cmd` is recording; the semaphores and fence belong to this frame and its
        // image, and its previous use was waited for.
        unsafe {
            d.end_command_buffer(f.cmd)
                .ctx("recording a window frame")?;
            let waits = [f.acquired];
            let stages = [vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT];
            let cmds = [f.cmd];
            let signals = [finished];
            let submit = [vk::SubmitInfo::default()
                .wait_semaphores(&waits)
                .wait_dst_stage_mask(&stages)
                .command_buffers(&cmds)
                .signal_semaphores(&signals)];
            d.queue_submit(self.ctx.queue, &submit, f.fence)
                .ctx("submitting a window frame")?;
        }
        Ok(())
    }

    /// Waits for frame `i` and takes the screenshot out of `buf`: (width,
    /// height, RGBA8 sRGB pixels).
    fn read_screenshot(&self, i: usize, buf: Buffer) -> Result<(u32, u32, Vec<u8>)> {
        let d = &self.ctx.device;
        let extent = self.swapchain.as_ref().expect("checked").extent;
        // SAFETY: the fence belongs to this device and the frame was just submitted with it.
        let waited = unsafe { d.wait_for_fences(&[self.frames[i].fence], true, u64::MAX) }
            .ctx("waiting for a screenshot");
        let mut px = buf.mapped().to_vec();
        // SAFETY: the frame that copied into it finished (the wait above; a failed wait
        // means a lost device, which runs nothing any more).
        unsafe { buf.destroy(&self.ctx) };
        waited?;
        if self.format == vk::Format::B8G8R8A8_SRGB {
            px.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
        }
        Ok((extent.width, extent.height, px))
    }

    /// Turns on GPU timestamps per pass ([`Renderer::enable_profiling`]).
    pub fn enable_profiling(&mut self) -> Result<()> {
        let r = self.renderer.as_mut().expect("built");
        r.enable_profiling(&self.ctx)
    }

    /// How far the still picture being drawn band by band got (bands drawn,
    /// bands), while one is.
    pub fn refining(&self) -> Option<(u32, u32)> {
        self.renderer.as_ref()?.refining()
    }

    /// GPU time per pass of the frames finished so far (waits for the
    /// device), when profiling.
    pub fn pass_times(&mut self) -> Option<crate::render::profile::PassTimes> {
        let _ = self.ctx.wait_idle();
        self.renderer.as_ref()?.pass_times(&self.ctx)
    }

    /// Uploads the scene's own meshes (see [`Renderer::set_custom_meshes`]).
    pub fn set_custom_meshes(
        &mut self,
        custom: &[std::sync::Arc<crate::common::geometry::CustomMesh>],
    ) -> Result<()> {
        let r = self.renderer.as_mut().expect("built");
        r.set_custom_meshes(&self.ctx, custom)
    }

    /// Swaps a material shader's pipeline (see [`Renderer::replace_material`]).
    pub fn replace_material(
        &mut self,
        shader: crate::common::material::Shader,
        fragment: &[u8],
    ) -> Result<()> {
        let r = self.renderer.as_mut().expect("built");
        r.replace_material(&self.ctx, shader, fragment)
    }

    /// Starts a capture at `width` x `height`, replacing any earlier one.
    pub fn start_capture(&mut self, width: u32, height: u32) -> Result<()> {
        self.stop_capture();
        let desc = OffscreenDesc {
            extent: vk::Extent2D { width, height },
            frames_in_flight: CAPTURE_FRAMES,
            format: self.format,
            first_uniform: WINDOW_FRAMES,
        };
        let r = self.renderer.as_ref().expect("built");
        self.capture = Some(Offscreen::new(&self.ctx, r, &desc)?);
        Ok(())
    }

    pub fn capture_extent(&self) -> Option<vk::Extent2D> {
        self.capture.as_ref().map(|c| c.extent)
    }

    /// Renders a captured frame; finished ones come out through `done`
    /// (tag, RGBA8 sRGB pixels), in order.
    pub fn capture(
        &mut self,
        scene: &FrameParams,
        tag: u64,
        done: &mut dyn FnMut(u64, &[u8]),
    ) -> Result<()> {
        let (Some(target), Some(r)) = (self.capture.as_mut(), self.renderer.as_mut()) else {
            return Err(RenderError::Other("no capture started".into()));
        };
        target.render(&self.ctx, r, scene, tag, done)
    }

    /// Hands out every captured frame still in flight.
    pub fn flush_capture(&mut self, done: &mut dyn FnMut(u64, &[u8])) -> Result<()> {
        match self.capture.as_mut() {
            Some(t) => t.flush(&self.ctx, done),
            None => Ok(()),
        }
    }

    pub fn stop_capture(&mut self) {
        if let Some(t) = self.capture.take() {
            t.destroy(&self.ctx); // waits for the device
            if let (Some(r), Ok(idle)) = (self.renderer.as_mut(), self.ctx.idle()) {
                r.device_idle(&self.ctx, &idle);
            }
        }
    }
}

fn clamp_rect(r: vk::Rect2D, extent: vk::Extent2D) -> vk::Rect2D {
    let x = r.offset.x.clamp(0, extent.width as i32 - 1);
    let y = r.offset.y.clamp(0, extent.height as i32 - 1);
    vk::Rect2D {
        offset: vk::Offset2D { x, y },
        extent: vk::Extent2D {
            width: r.extent.width.clamp(1, extent.width - x as u32),
            height: r.extent.height.clamp(1, extent.height - y as u32),
        },
    }
}

impl Drop for WindowRenderer {
    fn drop(&mut self) {
        let ctx = &self.ctx;
        let _ = ctx.wait_idle();
        // egui's renderer holds a clone of the allocator: it goes first.
        self.egui.take();
        if let Some(t) = self.capture.take() {
            t.destroy(ctx);
        }
        for f in self.frames.drain(..) {
            // SAFETY: the device is idle.
            unsafe {
                ctx.device.destroy_fence(f.fence, None);
                ctx.device.destroy_semaphore(f.acquired, None);
            }
        }
        // SAFETY: we waited for the device to be idle above, so no command buffer from these
        // pools is pending.
        unsafe {
            ctx.device.destroy_command_pool(self.pool, None);
            ctx.device.destroy_command_pool(self.upload_pool, None);
        }
        // SAFETY: the device is idle (above) and nothing more is recorded.
        unsafe {
            if let Some(s) = self.swapchain.take() {
                s.destroy(ctx);
            }
            if let Some(t) = self.targets.take() {
                t.destroy(ctx);
            }
            if let Some(r) = self.renderer.take() {
                r.destroy(ctx);
            }
        }
    }
}
