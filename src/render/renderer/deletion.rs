//! The deletion queue (as kajiya's and wgpu's `life.rs`): what was replaced
//! while frames that may still use it were in flight waits here until they
//! have finished. Each frame recorded gets a serial; a slot's previous frame
//! is known finished by a [`Finished`] for it (its fence was waited on),
//! every frame by an [`Idle`].

use ash::vk;

use crate::render::context::Context;
use crate::render::inflight::{Finished, Idle};
use crate::render::mesh::Meshes;

/// What was replaced while frames that may still use it were in flight.
pub enum Garbage {
    Pipeline(vk::Pipeline),
    Meshes(Box<Meshes>),
}

/// A replaced object, and the frames (uniform slot, serial) it waits for.
struct Retired {
    garbage: Garbage,
    waits: Vec<(usize, u64)>,
}

/// The frames recorded and finished per slot, and what waits for them.
pub struct DeletionQueue {
    serial: u64,
    /// Per slot: the serial of the last frame recorded into it.
    recorded: Vec<u64>,
    /// Per slot: the serial of the last frame known finished.
    finished: Vec<u64>,
    retired: Vec<Retired>,
}

impl DeletionQueue {
    /// For `frames_in_flight` slots, nothing recorded yet.
    pub fn new(frames_in_flight: usize) -> DeletionQueue {
        DeletionQueue {
            serial: 0,
            recorded: vec![0; frames_in_flight],
            finished: vec![0; frames_in_flight],
            retired: Vec::new(),
        }
    }

    /// A frame is recorded into the slot `finished` names: that slot's
    /// last frame has finished, the new one gets the next serial, and what
    /// no frame in flight uses any more goes.
    pub fn begin_frame(&mut self, ctx: &Context, finished: &Finished) {
        let slot = finished.slot();
        self.finished[slot] = self.recorded[slot];
        self.serial += 1;
        self.recorded[slot] = self.serial;
        self.collect(ctx);
    }

    /// The device is idle: every frame has finished.
    pub fn device_idle(&mut self, ctx: &Context, _idle: &Idle) {
        self.finished.clone_from(&self.recorded);
        self.collect(ctx);
    }

    /// Queues `garbage` until the frames in flight now have finished (or
    /// destroys it at once when there are none).
    pub fn retire(&mut self, ctx: &Context, garbage: Garbage) {
        let waits: Vec<(usize, u64)> = (0..self.recorded.len())
            .filter(|&s| self.recorded[s] > self.finished[s])
            .map(|s| (s, self.recorded[s]))
            .collect();
        let r = Retired { garbage, waits };
        if r.waits.is_empty() {
            // SAFETY: no frame in flight was recorded with it (no waits).
            unsafe { dispose(ctx, r.garbage) };
        } else {
            self.retired.push(r);
        }
    }

    /// Destroys what no frame in flight can use any more.
    fn collect(&mut self, ctx: &Context) {
        let finished = &self.finished;
        let (done, waiting): (Vec<Retired>, Vec<Retired>) = std::mem::take(&mut self.retired)
            .into_iter()
            .partition(|r| r.waits.iter().all(|&(s, serial)| finished[s] >= serial));
        self.retired = waiting;
        for r in done {
            // SAFETY: every frame recorded with it has finished (the partition above).
            unsafe { dispose(ctx, r.garbage) };
        }
    }

    /// Destroys everything still waiting.
    ///
    /// # Safety
    /// The device is idle and nothing recorded with it is submitted afterwards.
    pub unsafe fn destroy(self, ctx: &Context) {
        for r in self.retired {
            // SAFETY: this function's own contract.
            unsafe { dispose(ctx, r.garbage) };
        }
    }
}

/// # Safety
/// No pending command buffer uses it.
unsafe fn dispose(ctx: &Context, garbage: Garbage) {
    // SAFETY: this function's own contract.
    unsafe {
        match garbage {
            Garbage::Pipeline(p) => ctx.device.destroy_pipeline(p, None),
            Garbage::Meshes(m) => m.destroy(ctx),
        }
    }
}
