//! Buffers and images: thin owning wrappers over a Vulkan handle and its
//! gpu-allocator allocation, each destroyed explicitly with `destroy`.

use std::cell::Cell;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::inflight::Finished;

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    allocation: Allocation,
}

impl Buffer {
    pub fn new(
        ctx: &Context,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
        name: &str,
    ) -> Result<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(4))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; destroyed in `destroy`.
        let raw = unsafe { ctx.device.create_buffer(&info, None) }
            .ctx(format!("creating buffer {name}"))?;
        ctx.namer.name(raw, name);
        // SAFETY: created just above; nothing uses it before it is returned.
        let raw = unsafe { Guard::new(ctx, raw) };
        // SAFETY: raw is a live buffer of this device.
        let requirements = unsafe { ctx.device.get_buffer_memory_requirements(*raw) };
        let allocation = ctx
            .alloc()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear: true,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .ctx(format!("allocating {size} bytes for buffer {name}"))?;
        // SAFETY: a fresh allocation, bound to nothing else; freed before the buffer if the
        // bind fails.
        let allocation = unsafe { Guard::new(ctx, allocation) };
        // SAFETY: fresh allocation sized for this buffer.
        if let Err(e) = unsafe {
            ctx.device
                .bind_buffer_memory(*raw, allocation.memory(), allocation.offset())
        } {
            return Err(e).ctx(format!("binding memory of buffer {name}"));
        }
        Ok(Buffer {
            raw: raw.keep(),
            size,
            allocation: allocation.keep(),
        })
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        &self.allocation.mapped_slice().expect("host-visible buffer")[..self.size as usize]
    }

    pub fn mapped_mut(&mut self) -> &mut [u8] {
        let size = self.size as usize;
        &mut self
            .allocation
            .mapped_slice_mut()
            .expect("host-visible buffer")[..size]
    }

    /// A host-visible buffer filled with `data`.
    pub fn with_data(
        ctx: &Context,
        data: &[u8],
        usage: vk::BufferUsageFlags,
        name: &str,
    ) -> Result<Buffer> {
        let mut b = Buffer::new(
            ctx,
            data.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
            name,
        )?;
        b.mapped_mut().copy_from_slice(data);
        Ok(b)
    }

    /// A device-local buffer filled with `data` through a staging copy.
    pub fn device_local(
        ctx: &Context,
        data: &[u8],
        usage: vk::BufferUsageFlags,
        name: &str,
    ) -> Result<Buffer> {
        let staging = Buffer::with_data(
            ctx,
            data,
            vk::BufferUsageFlags::TRANSFER_SRC,
            &format!("{name} (staging)"),
        )?;
        // SAFETY: never kept: it goes when this function returns, after `submit_once` (which
        // waits) finished the copy that reads it, or never ran it.
        let staging = unsafe { Guard::new(ctx, staging) };
        let dst = Buffer::new(
            ctx,
            data.len() as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
            name,
        )?;
        // SAFETY: only the copy below uses it before it is kept, and `submit_once` returns once
        // that copy finished or never ran.
        let dst = unsafe { Guard::new(ctx, dst) };
        ctx.submit_once(&format!("uploading {name}"), |cmd| {
            let region = [vk::BufferCopy::default().size(data.len() as u64)];
            // SAFETY: both buffers are alive and large enough.
            unsafe {
                ctx.device
                    .cmd_copy_buffer(cmd, staging.raw, dst.raw, &region)
            };
        })?;
        Ok(dst.keep())
    }

    /// Frees the buffer and its memory.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer refers to it
    /// (and none recorded with it is submitted afterwards).
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: the caller guarantees the GPU no longer uses the buffer.
        unsafe { ctx.device.destroy_buffer(self.raw, None) };
        let _ = ctx.alloc().free(self.allocation);
    }
}

pub struct Image {
    pub raw: vk::Image,
    /// All mip levels.
    pub view: vk::ImageView,
    /// One view per mip level, when there are several.
    pub mip_views: Vec<vk::ImageView>,
    pub format: vk::Format,
    pub extent: vk::Extent3D,
    pub samples: vk::SampleCountFlags,
    pub mips: u32,
    pub aspect: vk::ImageAspectFlags,
    /// How the last command recorded for it used it (every mip level): what
    /// the next use's barrier waits for and transitions from. Commands are
    /// submitted in the order they are recorded, so this is the image's
    /// state when the next recorded command runs.
    state: Cell<Use>,
    allocation: Allocation,
}

/// What an image is made of.
pub struct ImageDesc<'a> {
    pub name: &'a str,
    pub kind: vk::ImageType,
    pub format: vk::Format,
    pub extent: vk::Extent3D,
    pub usage: vk::ImageUsageFlags,
    pub aspect: vk::ImageAspectFlags,
    pub samples: vk::SampleCountFlags,
    pub mips: u32,
}

impl<'a> ImageDesc<'a> {
    /// A 2D image, one sample, one mip level.
    pub fn d2(
        name: &'a str,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Self {
        ImageDesc {
            name,
            kind: vk::ImageType::TYPE_2D,
            format,
            extent: vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            },
            usage,
            aspect,
            samples: vk::SampleCountFlags::TYPE_1,
            mips: 1,
        }
    }

    pub fn samples(mut self, samples: vk::SampleCountFlags) -> Self {
        self.samples = samples;
        self
    }

    pub fn mips(mut self, mips: u32) -> Self {
        self.mips = mips.max(1);
        self
    }
}

/// How many layers an image has and how its views see them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layers {
    /// One layer: 2D or 3D views.
    One,
    /// Six square layers, the faces of a cube (+x, -x, +y, -y, +z, -z): the
    /// first view is a cube of every level, the level views 2D arrays of the
    /// six faces (what a compute shader writes a level through).
    Cube,
}

impl Image {
    pub fn new(ctx: &Context, d: &ImageDesc) -> Result<Image> {
        Self::with_layers(ctx, d, Layers::One)
    }

    /// A cube map of `d.extent.width` square faces (a 2D `d`; its height
    /// is the width), one sample. Its views: [`Image::view`] the cube with
    /// every level, [`Image::mip_views`] each level's six faces as a 2D
    /// array (also when it has one level).
    pub fn cube(ctx: &Context, d: &ImageDesc) -> Result<Image> {
        let square = ImageDesc {
            extent: vk::Extent3D {
                width: d.extent.width,
                height: d.extent.width,
                depth: 1,
            },
            kind: vk::ImageType::TYPE_2D,
            samples: vk::SampleCountFlags::TYPE_1,
            ..*d
        };
        Self::with_layers(ctx, &square, Layers::Cube)
    }

    fn with_layers(ctx: &Context, d: &ImageDesc, layers: Layers) -> Result<Image> {
        let (flags, count) = match layers {
            Layers::One => (vk::ImageCreateFlags::empty(), 1),
            Layers::Cube => (vk::ImageCreateFlags::CUBE_COMPATIBLE, 6),
        };
        let info = vk::ImageCreateInfo::default()
            .flags(flags)
            .image_type(d.kind)
            .format(d.format)
            .extent(d.extent)
            .mip_levels(d.mips.max(1))
            .array_layers(count)
            .samples(d.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(d.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let name = d.name;
        // SAFETY: valid create info; destroyed in `destroy`.
        let raw = unsafe { ctx.device.create_image(&info, None) }
            .ctx(format!("creating image {name}"))?;
        ctx.namer.name(raw, name);
        // SAFETY: created just above; nothing uses it before it is returned.
        let raw = unsafe { Guard::new(ctx, raw) };
        // SAFETY: `raw` was created just above on this device.
        let requirements = unsafe { ctx.device.get_image_memory_requirements(*raw) };
        let allocation = ctx
            .alloc()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location: MemoryLocation::GpuOnly,
                linear: false,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .ctx(format!("allocating image {name}"))?;
        // SAFETY: a fresh allocation; freed before the image if a later step fails.
        let allocation = unsafe { Guard::new(ctx, allocation) };
        // SAFETY: `allocation` was made for `raw`'s requirements and is bound once, at its own
        // offset.
        unsafe {
            ctx.device
                .bind_image_memory(*raw, allocation.memory(), allocation.offset())
        }
        .ctx(format!("binding memory of image {name}"))?;
        let mut views = Self::views(ctx, *raw, d, layers)?;
        let view = views.remove(0);
        ctx.namer.name(view, &format!("{name} view"));
        for (i, v) in views.iter().enumerate() {
            ctx.namer.name(*v, &format!("{name} mip {i} view"));
        }
        Ok(Image {
            raw: raw.keep(),
            view,
            mip_views: views,
            format: d.format,
            extent: d.extent,
            samples: d.samples,
            mips: d.mips.max(1),
            aspect: d.aspect,
            state: Cell::new(UNUSED),
            allocation: allocation.keep(),
        })
    }

    /// The views of `raw`, bound to memory: the first of every level, then
    /// (when there are several) one per level.
    fn views(
        ctx: &Context,
        raw: vk::Image,
        d: &ImageDesc,
        layers: Layers,
    ) -> Result<Vec<vk::ImageView>> {
        let (whole_type, level_type, count) = match layers {
            Layers::One if d.kind == vk::ImageType::TYPE_3D => {
                (vk::ImageViewType::TYPE_3D, vk::ImageViewType::TYPE_3D, 1)
            }
            Layers::One => (vk::ImageViewType::TYPE_2D, vk::ImageViewType::TYPE_2D, 1),
            Layers::Cube => (vk::ImageViewType::CUBE, vk::ImageViewType::TYPE_2D_ARRAY, 6),
        };
        let mips = d.mips.max(1);
        // SAFETY: the views are made just below and nothing uses them before they are returned.
        let mut views = unsafe { Guard::new(ctx, Vec::new()) };
        let levels = if mips > 1 || layers == Layers::Cube {
            0..mips + 1
        } else {
            0..1
        };
        for level in levels {
            // The first view has every level; then one per level.
            let (range, view_type) = if level == 0 {
                (subresource(d.aspect).level_count(mips), whole_type)
            } else {
                (subresource(d.aspect).base_mip_level(level - 1), level_type)
            };
            let view_info = vk::ImageViewCreateInfo::default()
                .image(raw)
                .view_type(view_type)
                .format(d.format)
                .subresource_range(range.layer_count(count));
            // SAFETY: `raw` is bound to memory and `range` lies within its mips and layers.
            match unsafe { ctx.device.create_image_view(&view_info, None) } {
                Ok(v) => views.push(v),
                Err(e) => return Err(e).ctx(format!("creating a view of image {}", d.name)),
            }
        }
        Ok(views.keep())
    }

    /// The extent of a mip level.
    pub fn mip_extent(&self, level: u32) -> vk::Extent2D {
        vk::Extent2D {
            width: (self.extent.width >> level).max(1),
            height: (self.extent.height >> level).max(1),
        }
    }

    /// Records the barrier that makes every level ready for `to`, after the
    /// image's last recorded use, and makes `to` its state. Nothing is
    /// recorded when both uses only read it in the same layout.
    pub fn transition(&self, ctx: &Context, cmd: vk::CommandBuffer, to: Use) {
        let from = self.state.get();
        self.state.set(to);
        if from.2 == to.2 && !writes(from.1) && !writes(to.1) {
            return;
        }
        image_barrier(ctx, cmd, self.raw, self.aspect, from, to);
    }

    /// Its contents are not needed any more: the next transition discards
    /// them (from UNDEFINED), still after the last use.
    pub fn discard(&self) {
        let (stage, access, _) = self.state.get();
        self.state.set((stage, access, vk::ImageLayout::UNDEFINED));
    }

    /// What the last recorded command did with it.
    pub fn state(&self) -> Use {
        self.state.get()
    }

    /// A command recorded outside [`Image::transition`] (a render pass's
    /// resolve, a caller's own barrier) left it in `now`.
    pub fn assume(&self, now: Use) {
        self.state.set(now);
    }

    /// Frees the image, its views and its memory.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer refers to it
    /// or to a descriptor set that holds one of its views (and none
    /// recorded with it is submitted afterwards).
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: the caller guarantees the GPU no longer uses the image.
        unsafe {
            for v in &self.mip_views {
                ctx.device.destroy_image_view(*v, None);
            }
            ctx.device.destroy_image_view(self.view, None);
            ctx.device.destroy_image(self.raw, None);
        }
        let _ = ctx.alloc().free(self.allocation);
    }
}

destroy_by_own_method!(Buffer, Image);

/// The first mip level of a single-layer image (the whole of a one-level image).
pub fn subresource(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}

/// Every mip level and layer of an image (a cube's six faces).
pub fn all_levels(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(vk::REMAINING_MIP_LEVELS)
        .layer_count(vk::REMAINING_ARRAY_LAYERS)
}

/// Where an image is used: stages, access and layout, before or after a barrier.
pub type Use = (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout);

/// A new image's state: nothing to wait for, nothing in it.
pub const UNUSED: Use = (
    vk::PipelineStageFlags2::NONE,
    vk::AccessFlags2::NONE,
    vk::ImageLayout::UNDEFINED,
);

/// Whether an access writes.
fn writes(access: vk::AccessFlags2) -> bool {
    use vk::AccessFlags2 as A;
    access.intersects(
        A::SHADER_WRITE
            | A::SHADER_STORAGE_WRITE
            | A::COLOR_ATTACHMENT_WRITE
            | A::DEPTH_STENCIL_ATTACHMENT_WRITE
            | A::TRANSFER_WRITE
            | A::HOST_WRITE
            | A::MEMORY_WRITE,
    )
}

/// One image memory barrier (synchronization2) over every mip level,
/// recorded on its own.
pub fn image_barrier(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    from: Use,
    to: Use,
) {
    range_barrier(ctx, cmd, image, all_levels(aspect), from, to);
}

/// One image memory barrier over some mip levels.
pub fn range_barrier(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    (src_stage, src_access, old): Use,
    (dst_stage, dst_access, new): Use,
) {
    let barrier = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src_stage)
        .src_access_mask(src_access)
        .dst_stage_mask(dst_stage)
        .dst_access_mask(dst_access)
        .old_layout(old)
        .new_layout(new)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)];
    let dep = vk::DependencyInfo::default().image_memory_barriers(&barrier);
    // SAFETY: recording into a command buffer in the recording state.
    unsafe { ctx.device.cmd_pipeline_barrier2(cmd, &dep) };
}

/// The barrier that makes all of `buffer`, written at `stage` by `access`,
/// readable by the host once the submission's fence signals.
pub fn host_read(
    buffer: vk::Buffer,
    stage: vk::PipelineStageFlags2,
    access: vk::AccessFlags2,
) -> vk::BufferMemoryBarrier2<'static> {
    vk::BufferMemoryBarrier2::default()
        .src_stage_mask(stage)
        .src_access_mask(access)
        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
        .dst_access_mask(vk::AccessFlags2::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .size(vk::WHOLE_SIZE)
}

/// Records a copy of a whole single-layer colour image, which must be in
/// TRANSFER_SRC_OPTIMAL, into `buffer` (tightly packed rows), and the barrier
/// that makes it readable by the host once the submission's fence signals.
pub fn copy_to_host(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    extent: vk::Extent3D,
    buffer: &Buffer,
) {
    use vk::{AccessFlags2 as A, PipelineStageFlags2 as P};
    let region = [vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1),
        )
        .image_extent(extent)];
    let to_host = [host_read(buffer.raw, P::COPY, A::TRANSFER_WRITE)];
    // SAFETY: recording into a command buffer in the recording state; both objects outlive
    // the submission (destroying them while it is pending breaks `destroy`'s contract).
    unsafe {
        ctx.device.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw,
            &region,
        );
        ctx.device.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
        );
    }
}

/// Resets the command buffer of the frame `_finished` says has finished and
/// begins recording it for one submission.
pub fn begin_commands(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    what: &str,
    _finished: &Finished,
) -> Result<()> {
    // SAFETY: the buffer's previous submission finished (`_finished`).
    unsafe {
        ctx.device
            .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
            .ctx(format!("resetting commands for {what}"))?;
        ctx.device
            .begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .ctx(format!("recording {what}"))
    }
}

/// Makes a depth image, last written by the previous frame, ready to be
/// cleared and tested by this one (its old contents are discarded).
pub fn depth_for_new_frame(ctx: &Context, cmd: vk::CommandBuffer, depth: vk::Image) {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
    let tests = P::EARLY_FRAGMENT_TESTS | P::LATE_FRAGMENT_TESTS;
    image_barrier(
        ctx,
        cmd,
        depth,
        vk::ImageAspectFlags::DEPTH,
        (tests, A::DEPTH_STENCIL_ATTACHMENT_WRITE, L::UNDEFINED),
        (
            tests,
            A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
    );
}
