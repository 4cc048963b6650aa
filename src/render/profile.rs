//! GPU time per pass: a timestamp written after each pass
//! (`vkCmdWriteTimestamp2`), one query pool per frame in flight, read back
//! when the frame's slot comes round again (its fence was waited for) or
//! when the device is idle. What `render --profile` and `play --stats` print.
//!
//! On lavapipe a timestamp waits for the work recorded before it, so each
//! figure is that pass's own time on the CPU rasteriser.

use std::cell::{Cell, RefCell};

use ash::vk;

use super::context::Context;
use super::error::{Context as _, RenderError, Result};
use super::guard::Guard;
use super::inflight::Finished;

/// Timestamps one frame may write: the start and one per pass.
const STAMPS: u32 = 16;

/// Accumulated GPU milliseconds per pass, in the order passes ran.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PassTimes {
    /// (pass, total ms, frames measured)
    pub passes: Vec<(&'static str, f64, u32)>,
}

impl PassTimes {
    fn add(&mut self, name: &'static str, ms: f64) {
        match self.passes.iter_mut().find(|p| p.0 == name) {
            Some(p) => {
                p.1 += ms;
                p.2 += 1;
            }
            None => self.passes.push((name, ms, 1)),
        }
    }

    /// The mean GPU milliseconds of each pass over the frames it ran in.
    pub fn means(&self) -> Vec<(&'static str, f64)> {
        self.passes
            .iter()
            .map(|&(n, total, count)| (n, total / f64::from(count.max(1))))
            .collect()
    }

    /// Frames measured (the most any pass ran in).
    pub fn frames(&self) -> u32 {
        self.passes.iter().map(|p| p.2).max().unwrap_or(0)
    }

    /// One line per pass and a total: "shadow 4.10 ms (12 %)". The total
    /// is the mean frame's (each pass's time over every frame measured);
    /// a pass that ran in fewer frames (the environment, drawn when the
    /// sky changes) says in how many, its time the mean of those.
    pub fn report(&self) -> String {
        let frames = self.frames();
        let per_frame = |sum: f64| sum / f64::from(frames.max(1));
        let total: f64 = self.passes.iter().map(|p| per_frame(p.1)).sum();
        let mut s = format!("GPU time per frame, mean of {frames} frames: {total:.2} ms\n");
        for (&(name, sum, count), (_, ms)) in self.passes.iter().zip(self.means()) {
            let share = if total > 0.0 {
                per_frame(sum) / total * 100.0
            } else {
                0.0
            };
            s.push_str(&format!("  {name:<10} {ms:>8.2} ms  {share:>4.0} %"));
            if count < frames {
                s.push_str(&format!("  (in {count} of {frames} frames)"));
            }
            s.push('\n');
        }
        s
    }
}

/// Timestamps of the frames in flight.
pub struct Profiler {
    /// One pool per frame in flight.
    pools: Vec<vk::QueryPool>,
    /// Per pool: the passes whose stamps its frame wrote, after the start.
    names: RefCell<Vec<Vec<&'static str>>>,
    /// The pool the frame being recorded writes.
    current: Cell<usize>,
    period_ns: f64,
    mask: u64,
    times: RefCell<PassTimes>,
}

impl Profiler {
    pub fn new(ctx: &Context, frames_in_flight: usize) -> Result<Profiler> {
        // SAFETY: a plain query of the device's queue families.
        let families = unsafe {
            ctx.instance
                .get_physical_device_queue_family_properties(ctx.physical)
        };
        let bits = families
            .get(ctx.queue_family as usize)
            .map_or(0, |f| f.timestamp_valid_bits);
        if bits == 0 || ctx.limits.timestamp_period <= 0.0 {
            return Err(RenderError::Other(format!(
                "{} has no timestamps on its graphics queue: cannot profile passes",
                ctx.device_name
            )));
        }
        // SAFETY: never used before they are returned.
        let mut pools = unsafe { Guard::new(ctx, Vec::new()) };
        for i in 0..frames_in_flight {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(STAMPS);
            // SAFETY: valid create info; destroyed in `destroy`.
            match unsafe { ctx.device.create_query_pool(&info, None) } {
                Ok(pool) => {
                    ctx.namer.name(pool, &format!("pass timestamps {i}"));
                    pools.push(pool);
                }
                Err(e) => return Err(e).ctx("creating a timestamp query pool"),
            }
        }
        let pools = pools.keep();
        Ok(Profiler {
            names: RefCell::new(vec![Vec::new(); pools.len()]),
            pools,
            current: Cell::new(0),
            period_ns: f64::from(ctx.limits.timestamp_period),
            mask: if bits >= 64 {
                u64::MAX
            } else {
                (1u64 << bits) - 1
            },
            times: RefCell::new(PassTimes::default()),
        })
    }

    /// Starts the frame recorded with `finished`'s slot: what that slot's
    /// previous frame wrote is added up (it has finished), and its pool is
    /// reset and stamped with the frame's start.
    pub fn begin(&self, ctx: &Context, cmd: vk::CommandBuffer, finished: &Finished) {
        let slot = finished.slot();
        self.read(ctx, slot);
        self.current.set(slot);
        let pool = self.pools[slot];
        // SAFETY: recording outside a rendering; the pool is ours and its last frame finished.
        unsafe {
            ctx.device.cmd_reset_query_pool(cmd, pool, 0, STAMPS);
            ctx.device
                .cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, pool, 0);
        }
    }

    /// The end of the pass `name`, recorded after its work.
    pub fn stamp(&self, ctx: &Context, cmd: vk::CommandBuffer, name: &'static str) {
        let slot = self.current.get();
        let mut names = self.names.borrow_mut();
        let query = names[slot].len() as u32 + 1;
        if query >= STAMPS {
            return;
        }
        // SAFETY: recording; the query lies within the pool, reset in `begin`.
        unsafe {
            ctx.device.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pools[slot],
                query,
            )
        };
        names[slot].push(name);
    }

    /// Adds up what `slot`'s last frame wrote, if it has finished.
    fn read(&self, ctx: &Context, slot: usize) {
        let mut names = self.names.borrow_mut();
        let n = names[slot].len();
        if n == 0 {
            return;
        }
        let mut stamps = vec![0u64; n + 1];
        // SAFETY: the queries were reset and written by a submitted frame; without WAIT the call
        // returns NOT_READY rather than block when one is not there yet.
        let got = unsafe {
            ctx.device.get_query_pool_results(
                self.pools[slot],
                0,
                &mut stamps,
                vk::QueryResultFlags::TYPE_64,
            )
        };
        if got.is_err() {
            return; // not finished (or lost): leave it out
        }
        let mut times = self.times.borrow_mut();
        for (i, name) in names[slot].iter().enumerate() {
            let ticks = stamps[i + 1].wrapping_sub(stamps[i]) & self.mask;
            times.add(name, ticks as f64 * self.period_ns / 1e6);
        }
        names[slot].clear();
    }

    /// Adds up every finished frame (call after waiting for the device).
    pub fn read_all(&self, ctx: &Context) {
        for slot in 0..self.pools.len() {
            self.read(ctx, slot);
        }
    }

    /// What was measured so far.
    pub fn times(&self) -> PassTimes {
        self.times.borrow().clone()
    }

    /// Starts measuring afresh.
    pub fn reset(&self) {
        *self.times.borrow_mut() = PassTimes::default();
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no frame that writes these query pools is pending.
    pub unsafe fn destroy(self, ctx: &Context) {
        for p in self.pools {
            // SAFETY: this function's own contract: no frame uses the pools.
            unsafe { ctx.device.destroy_query_pool(p, None) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_add_up_per_pass_in_order_and_report_means() {
        let mut t = PassTimes::default();
        t.add("shadow", 2.0);
        t.add("scene", 12.0);
        t.add("shadow", 4.0);
        assert_eq!(t.means(), vec![("shadow", 3.0), ("scene", 12.0)]);
        assert_eq!(t.frames(), 2);
        let r = t.report();
        // The mean frame: shadow's 6 ms and scene's 12 over two frames.
        assert!(r.contains("mean of 2 frames: 9.00 ms"), "{r}");
        let lines: Vec<&str> = r.lines().collect();
        assert!(
            lines[1].contains("shadow") && lines[1].contains("3.00 ms"),
            "{r}"
        );
        assert!(
            lines[1].contains("33 %") && !lines[1].contains(" of "),
            "{r}"
        );
        assert!(
            lines[2].contains("12.00 ms") && lines[2].contains("67 %"),
            "{r}"
        );
        assert!(lines[2].ends_with("(in 1 of 2 frames)"), "{r}");
        assert_eq!(PassTimes::default().frames(), 0);
        // Passes that took no time: no share, not a division by nothing.
        let mut idle = PassTimes::default();
        idle.add("shadow", 0.0);
        let r = idle.report();
        assert!(
            r.contains("0.00 ms") && r.contains(" 0 %") && !r.contains("NaN"),
            "{r}"
        );
    }
}
