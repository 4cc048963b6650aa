//! An image with the sampler the shaders read it through: what a mesh
//! texture ([`super::texture`]) and the noise volume ([`super::noise`]) are
//! on the device. Both are made the same way (the image, its contents, then
//! the sampler, the image destroyed should the sampler fail) and destroyed
//! together.

use ash::vk;

use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::memory::Image;

/// An image, ready to be sampled, and its sampler.
pub struct SampledImage {
    pub image: Image,
    pub sampler: vk::Sampler,
}

impl SampledImage {
    /// `image`, already filled, with a sampler made from `info`; `creating`
    /// is what an error says was being done ("creating the noise sampler").
    pub fn new(
        ctx: &Context,
        image: Guard<Image>,
        info: &vk::SamplerCreateInfo,
        creating: impl Into<String>,
    ) -> Result<SampledImage> {
        // SAFETY: valid create info; destroyed in `destroy`.
        let sampler = unsafe { ctx.device.create_sampler(info, None) }.ctx(creating)?;
        Ok(SampledImage {
            image: image.keep(),
            sampler,
        })
    }

    /// Destroys the sampler and the image.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer binds a set
    /// that names it.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract.
        unsafe {
            ctx.device.destroy_sampler(self.sampler, None);
            self.image.destroy(ctx);
        }
    }
}

destroy_by_own_method!(SampledImage);
