//! An offscreen target with frames in flight: each slot has its own output
//! image, readback buffer, command buffer and fence; the scene targets (MSAA,
//! HDR, bloom) are shared, the frames running one after another. Rendering
//! frame n waits only for the frame that last used its slot, whose pixels
//! are then handed out, so readback overlaps rendering.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Destroy, Guard};
use super::inflight::Finished;
use super::memory::{Buffer, Image, ImageDesc, begin_commands, copy_to_host, image_barrier};
use super::output::Output;
use super::renderer::Renderer;
use super::targets::SceneTargets;
use crate::common::frame::{Fidelity, FrameParams};

/// sRGB, so the shaders write linear colour and the PNGs get sRGB bytes.
pub const OFFSCREEN_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

struct Slot {
    color: Image,
    readback: Buffer,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// The caller's tag (frame number) of the frame in flight here.
    pending: Option<u64>,
}

pub struct Offscreen {
    pub extent: vk::Extent2D,
    format: vk::Format,
    pool: vk::CommandPool,
    slots: Vec<Slot>,
    targets: Option<SceneTargets>,
    next: usize,
    /// The renderer's uniform slots this target uses start here, so that it
    /// can share a renderer with a window that uses the ones before.
    first_uniform: usize,
    /// Pixels turned from BGRA to RGBA, for BGRA formats.
    swizzled: Vec<u8>,
    /// How much of the picture its frames draw: full unless a test or a
    /// measurement asks for less (the window's captures are always full).
    pub fidelity: Fidelity,
}

/// What an offscreen target is made of.
#[derive(Clone, Copy, Debug)]
pub struct OffscreenDesc {
    pub extent: vk::Extent2D,
    pub frames_in_flight: usize,
    /// The renderer's output format; pixels always come out as RGBA.
    pub format: vk::Format,
    pub first_uniform: usize,
}

impl OffscreenDesc {
    pub fn new(width: u32, height: u32, frames_in_flight: usize) -> Self {
        OffscreenDesc {
            extent: vk::Extent2D { width, height },
            frames_in_flight,
            format: OFFSCREEN_FORMAT,
            first_uniform: 0,
        }
    }
}

impl Offscreen {
    pub fn new(ctx: &Context, renderer: &Renderer, desc: &OffscreenDesc) -> Result<Offscreen> {
        let extent = desc.extent;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info; destroyed in `destroy`.
        let pool = unsafe { ctx.device.create_command_pool(&info, None) }
            .ctx("creating the offscreen command pool")?;
        ctx.namer.name(pool, "offscreen command pool");
        // SAFETY: `Offscreen::destroy` waits for the device before it destroys anything.
        let mut target = unsafe {
            Guard::new(
                ctx,
                Offscreen {
                    fidelity: Fidelity::FULL,
                    extent,
                    format: desc.format,
                    pool,
                    slots: Vec::new(),
                    targets: None,
                    next: 0,
                    first_uniform: desc.first_uniform,
                    swizzled: Vec::new(),
                },
            )
        };
        target.targets = Some(renderer.targets(ctx, extent, "offscreen")?);
        for i in 0..desc.frames_in_flight {
            let slot = Self::slot(ctx, pool, extent, desc.format, i)?;
            target.slots.push(slot);
        }
        Ok(target.keep())
    }

    fn slot(
        ctx: &Context,
        pool: vk::CommandPool,
        extent: vk::Extent2D,
        format: vk::Format,
        i: usize,
    ) -> Result<Slot> {
        let color = Image::new(
            ctx,
            &ImageDesc::d2(
                &format!("offscreen colour {i}"),
                format,
                extent,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::ImageAspectFlags::COLOR,
            ),
        )?;
        // SAFETY: nothing refers to it before the slot is returned.
        let color = unsafe { Guard::new(ctx, color) };
        let bytes = extent.width as u64 * extent.height as u64 * 4;
        let readback = Buffer::new(
            ctx,
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
            &format!("readback {i}"),
        )?;
        // SAFETY: as for the colour image.
        let readback = unsafe { Guard::new(ctx, readback) };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: valid infos; freed with the pool.
        let cmd = unsafe { ctx.device.allocate_command_buffers(&alloc) }
            .ctx("allocating an offscreen command buffer")?[0];
        // Made signalled: the slot has no frame in flight.
        let signalled = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
        // SAFETY: the device is live; the fence is owned by the target and destroyed in
        // `destroy`.
        let fence = unsafe { ctx.device.create_fence(&signalled, None) }
            .ctx("creating an offscreen fence")?;
        ctx.namer.name(cmd, &format!("offscreen commands {i}"));
        ctx.namer.name(fence, &format!("offscreen fence {i}"));
        Ok(Slot {
            color: color.keep(),
            readback: readback.keep(),
            cmd,
            fence,
            pending: None,
        })
    }

    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// Waits for the frame in `slot`, if any, and hands its RGBA8 sRGB pixels
    /// (rows top to bottom, tightly packed) to `done` with its tag.
    fn collect(
        &mut self,
        ctx: &Context,
        slot: usize,
        done: &mut dyn FnMut(u64, &[u8]),
    ) -> Result<()> {
        let s = &mut self.slots[slot];
        if let Some(tag) = s.pending.take() {
            // The fence stays signalled: `submit` waits on it again (at once)
            // for the renderer's proof, and resets it.
            let _ = Finished::wait(ctx, s.fence, self.first_uniform + slot)?;
            let pixels = s.readback.mapped();
            if matches!(
                self.format,
                vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM
            ) {
                self.swizzled.clear();
                self.swizzled.extend_from_slice(pixels);
                for px in self.swizzled.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
                done(tag, &self.swizzled);
            } else {
                done(tag, pixels);
            }
        }
        Ok(())
    }

    /// Renders a frame tagged `tag` into the next slot and submits it. Before
    /// that, the frame that last used the slot is finished and handed to `done`.
    pub fn render(
        &mut self,
        ctx: &Context,
        renderer: &mut Renderer,
        frame: &FrameParams,
        tag: u64,
        done: &mut dyn FnMut(u64, &[u8]),
    ) -> Result<()> {
        self.make_room(ctx, done)?;
        self.submit(ctx, renderer, frame, tag)
    }

    /// Finishes the frame in the next slot, if any, handing it to `done`.
    pub fn make_room(&mut self, ctx: &Context, done: &mut dyn FnMut(u64, &[u8])) -> Result<()> {
        self.collect(ctx, self.next, done)
    }

    /// Records and submits a frame into the next slot, which must be free
    /// ([`Self::make_room`]): the CPU side of a frame, without any waiting.
    pub fn submit(
        &mut self,
        ctx: &Context,
        renderer: &mut Renderer,
        frame: &FrameParams,
        tag: u64,
    ) -> Result<()> {
        let i = self.next;
        assert!(self.slots[i].pending.is_none(), "submit without make_room");
        self.next = (self.next + 1) % self.slots.len();
        let slot_index = self.first_uniform + i;
        assert!(
            slot_index < renderer.frames_in_flight(),
            "renderer has too few uniform slots"
        );
        let s = &self.slots[i];
        let d = &ctx.device;
        let cmd = s.cmd;
        // Signalled: the slot's last frame was collected (or there was none).
        let finished = Finished::wait(ctx, s.fence, slot_index)?;
        begin_commands(ctx, cmd, "an offscreen frame", &finished)?;
        let color = vk::ImageAspectFlags::COLOR;
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        // The last use of the colour image was the copy out: a write-after-read.
        image_barrier(
            ctx,
            cmd,
            s.color.raw,
            color,
            (P::COPY, A::NONE, L::UNDEFINED),
            (
                P::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
        );
        let targets = self.targets.as_ref().expect("made in new");
        let out = Output {
            fidelity: self.fidelity,
            ..Output::full(s.color.view, self.extent)
        };
        renderer.record(ctx, cmd, finished, targets, &out, frame);
        image_barrier(
            ctx,
            cmd,
            s.color.raw,
            color,
            (
                P::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
            (P::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
        );
        copy_to_host(ctx, cmd, s.color.raw, s.color.extent, &s.readback);
        // SAFETY: recording; the slot's fence was waited on above (signalled,
        // no submission pending on it), so it may be reset and submitted with.
        unsafe {
            d.end_command_buffer(cmd).ctx("recording a frame")?;
            // Reset only now that a frame will be submitted with it: a failure
            // before this leaves it signalled, and the slot free.
            d.reset_fences(&[s.fence]).ctx("resetting a frame fence")?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            d.queue_submit(ctx.queue, &submit, s.fence)
                .ctx("submitting a frame")?;
        }
        self.slots[i].pending = Some(tag);
        Ok(())
    }

    /// Finishes every frame in flight, oldest first, handing each to `done`.
    pub fn flush(&mut self, ctx: &Context, done: &mut dyn FnMut(u64, &[u8])) -> Result<()> {
        for k in 0..self.slots.len() {
            let i = (self.next + k) % self.slots.len();
            self.collect(ctx, i, done)?;
        }
        Ok(())
    }

    /// Waits for the device, then destroys what it owns: the caller owes
    /// nothing.
    pub fn destroy(self, ctx: &Context) {
        // Wait so that nothing in flight uses what we destroy.
        let _ = ctx.wait_idle();
        for s in self.slots {
            // SAFETY: the device is idle (above): no submission waits on the fence or uses the
            // image and buffer.
            unsafe {
                ctx.device.destroy_fence(s.fence, None);
                s.color.destroy(ctx);
                s.readback.destroy(ctx);
            }
        }
        if let Some(t) = self.targets {
            // SAFETY: the device is idle (above).
            unsafe { t.destroy(ctx) };
        }
        // SAFETY: we waited for the device to be idle above, so no command buffer from the pool is
        // pending.
        unsafe { ctx.device.destroy_command_pool(self.pool, None) };
    }
}

impl Destroy for Offscreen {
    unsafe fn destroy(self, ctx: &Context) {
        Offscreen::destroy(self, ctx);
    }
}
