//! Cleanup while a construction can still fail: a [`Guard`] holds what was
//! just made and, dropped before [`Guard::keep`] (an early return, a `?`),
//! destroys it. The render objects keep their explicit `destroy(self, ctx)`
//! (ARCHITECTURE.md: only the context implements `Drop`); [`Destroy`] names
//! that method for the guard, which only calls it. A construction guards
//! each part as it is made and keeps them all once the whole exists.

use std::ops::{Deref, DerefMut};

use ash::vk;
use gpu_allocator::vulkan::Allocation;

use super::context::Context;

/// What a [`Guard`] can destroy: a render object (or a raw handle) with an
/// explicit `destroy`.
pub trait Destroy {
    /// Destroys it with `ctx`.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer refers to it,
    /// and none recorded with it is submitted afterwards.
    unsafe fn destroy(self, ctx: &Context);
}

/// Holds `T` while the construction it is part of may still fail; dropped
/// before [`Guard::keep`], it destroys `T`.
pub struct Guard<'a, T: Destroy> {
    ctx: &'a Context,
    held: Option<T>,
}

impl<'a, T: Destroy> Guard<'a, T> {
    /// Guards `value`, which is destroyed if the guard drops before
    /// [`Guard::keep`].
    ///
    /// # Safety
    /// Should the guard drop before `keep`, the GPU does not use `value`
    /// then ([`Destroy::destroy`]'s contract): until `keep`, whatever is
    /// submitted with it is waited for before the guard can drop.
    pub unsafe fn new(ctx: &'a Context, value: T) -> Self {
        Guard {
            ctx,
            held: Some(value),
        }
    }

    /// The construction succeeded: the value is the caller's to keep (and
    /// to destroy, in time).
    pub fn keep(mut self) -> T {
        self.held
            .take()
            .expect("a guard holds its value until kept")
    }
}

impl<T: Destroy> Deref for Guard<'_, T> {
    type Target = T;

    fn deref(&self) -> &T {
        self.held
            .as_ref()
            .expect("a guard holds its value until kept")
    }
}

impl<T: Destroy> DerefMut for Guard<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        self.held
            .as_mut()
            .expect("a guard holds its value until kept")
    }
}

impl<T: Destroy> Drop for Guard<'_, T> {
    fn drop(&mut self) {
        if let Some(value) = self.held.take() {
            // SAFETY: the promise made to `Guard::new`: the GPU does not use it now.
            unsafe { value.destroy(self.ctx) };
        }
    }
}

/// Each in order.
impl<T: Destroy> Destroy for Vec<T> {
    unsafe fn destroy(self, ctx: &Context) {
        for value in self {
            // SAFETY: this function's own contract, for each of them.
            unsafe { value.destroy(ctx) };
        }
    }
}

/// Implements [`Destroy`] for render objects by their own
/// `unsafe fn destroy(self, ctx: &Context)`, whose contract it shares.
macro_rules! destroy_by_own_method {
    ($($ty:ty),+ $(,)?) => {$(
        impl $crate::render::guard::Destroy for $ty {
            unsafe fn destroy(self, ctx: &$crate::render::context::Context) {
                // SAFETY: the caller's promise, which is that method's contract.
                unsafe { <$ty>::destroy(self, ctx) }
            }
        }
    )+};
}
pub(crate) use destroy_by_own_method;

/// Implements [`Destroy`] for raw handles by the device's `destroy_*`.
macro_rules! destroy_handle {
    ($($ty:ty => $method:ident),+ $(,)?) => {$(
        impl Destroy for $ty {
            unsafe fn destroy(self, ctx: &Context) {
                // SAFETY: the caller's promise: the GPU no longer uses it.
                unsafe { ctx.device.$method(self, None) }
            }
        }
    )+};
}

destroy_handle!(
    vk::Buffer => destroy_buffer,
    vk::Image => destroy_image,
    vk::ImageView => destroy_image_view,
    vk::Fence => destroy_fence,
    vk::QueryPool => destroy_query_pool,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::ShaderModule => destroy_shader_module,
    vk::Pipeline => destroy_pipeline,
    vk::Sampler => destroy_sampler,
);

/// Memory goes back to the allocator (a failure to free is ignored, as
/// everywhere the renderer frees).
impl Destroy for Allocation {
    unsafe fn destroy(self, ctx: &Context) {
        let _ = ctx.alloc().free(self);
    }
}
