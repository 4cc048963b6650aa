//! The window's swapchain: images, their views, and one render-finished
//! semaphore per image (a present may still wait on it until that image is
//! acquired again, so it cannot belong to a frame in flight).

use ash::vk;

use super::context::Context;
use super::error::{Context as _, RenderError, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::inflight::{Finished, Idle};

pub struct Swapchain {
    loader: ash::khr::swapchain::Device,
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub views: Vec<vk::ImageView>,
    pub render_finished: Vec<vk::Semaphore>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// The images can be copied from (for screenshots).
    pub can_copy: bool,
}

/// sRGB formats the renderer can draw into, in order of preference.
const FORMATS: [vk::Format; 2] = [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB];

/// The colour format the window's swapchain will use.
pub fn pick_format(ctx: &Context) -> Result<vk::Format> {
    let (loader, surface) = ctx
        .surface
        .as_ref()
        .ok_or_else(|| RenderError::Other("no window surface".into()))?;
    // SAFETY: plain query on a live surface.
    let formats = unsafe { loader.get_physical_device_surface_formats(ctx.physical, *surface) }
        .ctx("querying surface formats")?;
    FORMATS
        .into_iter()
        .find(|f| {
            formats
                .iter()
                .any(|s| s.format == *f && s.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
        })
        .ok_or_else(|| {
            RenderError::Other(format!(
                "the window offers no sRGB 8-bit format (it offers {formats:?})"
            ))
        })
}

/// FIFO with `vsync` (always supported); else the first of MAILBOX and
/// IMMEDIATE the surface offers, or FIFO.
fn present_mode(ctx: &Context, vsync: bool) -> Result<vk::PresentModeKHR> {
    let (surface_loader, surface) = ctx
        .surface
        .as_ref()
        .ok_or_else(|| RenderError::Other("no window surface".into()))?;
    // SAFETY: `surface` was created from this instance and `ctx.physical` supports presenting
    // to it.
    let modes =
        unsafe { surface_loader.get_physical_device_surface_present_modes(ctx.physical, *surface) }
            .ctx("querying present modes")?;
    Ok(if vsync {
        vk::PresentModeKHR::FIFO // always supported
    } else {
        [vk::PresentModeKHR::MAILBOX, vk::PresentModeKHR::IMMEDIATE]
            .into_iter()
            .find(|m| modes.contains(m))
            .unwrap_or(vk::PresentModeKHR::FIFO)
    })
}

impl Swapchain {
    /// A swapchain for the window at about `wanted` pixels, replacing `old`
    /// (destroyed here: the [`Idle`] says the GPU is done with it).
    /// Returns None while the window has no area (minimised).
    pub fn new(
        ctx: &Context,
        format: vk::Format,
        wanted: vk::Extent2D,
        vsync: bool,
        old: Option<(Swapchain, &Idle)>,
    ) -> Result<Option<Swapchain>> {
        let old = old.map(|(s, _idle)| s);
        let (surface_loader, surface) = ctx
            .surface
            .as_ref()
            .ok_or_else(|| RenderError::Other("no window surface".into()))?;
        // SAFETY: queries and creation on live objects of this context.
        // (This holds for every unsafe block of this function.)
        let caps = unsafe {
            surface_loader.get_physical_device_surface_capabilities(ctx.physical, *surface)
        }
        .ctx("querying the window surface")?;
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: wanted
                    .width
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: wanted
                    .height
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let loader = ash::khr::swapchain::Device::new(&ctx.instance, &ctx.device);
        if extent.width == 0 || extent.height == 0 {
            if let Some(old) = old {
                // SAFETY: the device was idle when `old` came in, and nothing used it since.
                unsafe { old.destroy(ctx) };
            }
            return Ok(None);
        }
        // One more than the minimum, within the maximum; 0 means no maximum (lavapipe).
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let present_mode = present_mode(ctx, vsync)?;
        let can_copy = caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let mut usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if can_copy {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let composite = if caps
            .supported_composite_alpha
            .contains(vk::CompositeAlphaFlagsKHR::OPAQUE)
        {
            vk::CompositeAlphaFlagsKHR::OPAQUE
        } else {
            vk::CompositeAlphaFlagsKHR::INHERIT
        };
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(*surface)
            .min_image_count(count)
            .image_format(format)
            .image_color_space(vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |o| o.raw));
        // SAFETY: `info` names a live surface and (if any) the old swapchain, which is retired
        // only after this call.
        let created = unsafe { loader.create_swapchain(&info, None) }.ctx("creating the swapchain");
        if let Some(old) = old {
            // SAFETY: as above: idle, and retired by the creation just made.
            unsafe { old.destroy(ctx) };
        }
        let raw = created?;
        ctx.namer.name(raw, "swapchain");
        // SAFETY: none of its images is acquired before it is returned.
        let mut s = unsafe {
            Guard::new(
                ctx,
                Swapchain {
                    loader,
                    raw,
                    images: Vec::new(),
                    views: Vec::new(),
                    render_finished: Vec::new(),
                    format,
                    extent,
                    can_copy,
                },
            )
        };
        s.fill(ctx)?;
        Ok(Some(s.keep()))
    }

    /// Its images' views and render-finished semaphores.
    fn fill(&mut self, ctx: &Context) -> Result<()> {
        // SAFETY: queries and creation on live objects.
        self.images = unsafe { self.loader.get_swapchain_images(self.raw) }
            .ctx("getting swapchain images")?;
        for (i, &image) in self.images.iter().enumerate() {
            ctx.namer.name(image, &format!("swapchain image {i}"));
            let info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(self.format)
                .subresource_range(super::memory::subresource(vk::ImageAspectFlags::COLOR));
            // SAFETY: the image belongs to the swapchain just created; the view is owned by `self`
            // and destroyed before it.
            let view = unsafe { ctx.device.create_image_view(&info, None) }
                .ctx("creating a swapchain view")?;
            ctx.namer.name(view, &format!("swapchain view {i}"));
            self.views.push(view);
            // SAFETY: the device is live; the semaphore is owned by `self` and destroyed in
            // `destroy`.
            let sem = unsafe {
                ctx.device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .ctx("creating a semaphore")?;
            ctx.namer.name(sem, &format!("render finished {i}"));
            self.render_finished.push(sem);
        }
        Ok(())
    }

    /// Acquires the next image, signalling `ready`, the semaphore of the
    /// frame `_finished` says has finished (so its last wait is over).
    /// Ok(None) means the swapchain is out of date and must be recreated;
    /// the bool is "suboptimal".
    pub fn acquire(
        &self,
        ready: vk::Semaphore,
        _finished: &Finished,
    ) -> Result<Option<(u32, bool)>> {
        // SAFETY: ready is unsignalled: the submit that last waited on it finished
        // (`_finished`).
        match unsafe {
            self.loader
                .acquire_next_image(self.raw, u64::MAX, ready, vk::Fence::null())
        } {
            Ok((index, suboptimal)) => Ok(Some((index, suboptimal))),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
            Err(e) => Err(e).ctx("acquiring a swapchain image"),
        }
    }

    /// Presents image `index` once its render-finished semaphore is signalled.
    /// Returns false when the swapchain should be recreated.
    pub fn present(&self, ctx: &Context, index: u32) -> Result<bool> {
        let waits = [self.render_finished[index as usize]];
        let swapchains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and its rendering submitted.
        match unsafe { self.loader.queue_present(ctx.queue, &info) } {
            Ok(false) => Ok(true),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false), // suboptimal or out of date
            Err(e) => Err(e).ctx("presenting"),
        }
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending submission waits on its semaphores or presents its images (the device is idle).
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract: nothing uses these now.
        unsafe {
            for &s in &self.render_finished {
                ctx.device.destroy_semaphore(s, None);
            }
            for &v in &self.views {
                ctx.device.destroy_image_view(v, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}

destroy_by_own_method!(Swapchain);
