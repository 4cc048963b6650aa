//! "This frame has finished": the one place that knows. Waiting on the fence
//! a renderer slot's last frame was submitted with yields a [`Finished`] for
//! that slot, and a device gone idle yields an [`Idle`]; the renderer takes
//! them to reuse the slot (uniforms, instances, timestamps) and to destroy
//! what those frames were the last to use (its deletion queue). Nothing
//! else marks a frame finished, so no caller owes the renderer a promise.

use ash::vk;

use super::context::Context;
use super::error::{Context as _, Result};

/// The GPU has finished the frame last submitted with renderer slot `slot`.
#[must_use = "Renderer::record takes it"]
#[derive(Debug)]
pub struct Finished {
    slot: usize,
}

impl Finished {
    /// Waits on `fence`, the fence the frame last recorded into renderer
    /// slot `slot` was submitted with (or, for a slot not used yet, a fence
    /// made signalled).
    pub fn wait(ctx: &Context, fence: vk::Fence, slot: usize) -> Result<Finished> {
        // SAFETY: a fence of this device; waiting has no other requirement.
        unsafe { ctx.device.wait_for_fences(&[fence], true, u64::MAX) }
            .ctx("waiting for a frame")?;
        Ok(Finished { slot })
    }

    pub fn slot(&self) -> usize {
        self.slot
    }
}

/// The device is idle: every frame submitted has finished.
#[derive(Debug)]
pub struct Idle(());

impl Context {
    /// Waits until the device is idle.
    pub fn idle(&self) -> Result<Idle> {
        self.wait_idle().map(|()| Idle(()))
    }
}
