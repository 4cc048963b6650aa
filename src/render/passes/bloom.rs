//! Bloom (glsl/bloom.comp): the HDR picture's emission, blurred down a chain
//! of half-size levels and back up (compute), for the tone map to add.

use ash::vk;

use super::Recorder;
use crate::render::bindings;
use crate::render::pipeline::BLOOM_PUSH_SIZE;
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Records the chain into `targets.bloom`.
pub fn record(r: &Recorder, targets: &SceneTargets) {
    let d = &r.ctx.device;
    let cmd = r.cmd;
    targets.hdr.transition(
        r.ctx,
        cmd,
        (
            P::COMPUTE_SHADER | P::FRAGMENT_SHADER,
            A::SHADER_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
    );
    targets.bloom.discard();
    targets.bloom.transition(
        r.ctx,
        cmd,
        (
            P::COMPUTE_SHADER,
            A::SHADER_READ | A::SHADER_WRITE,
            L::GENERAL,
        ),
    );
    // SAFETY: recording; the pipeline is the renderer's.
    unsafe { d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, r.pipelines.bloom) };
    let steps = targets.bloom_steps();
    for (i, (&set, &(level, down))) in targets.bloom_sets.iter().zip(&steps).enumerate() {
        if i > 0 {
            // Each step reads what the one before wrote.
            let memory = [vk::MemoryBarrier2::default()
                .src_stage_mask(P::COMPUTE_SHADER)
                .src_access_mask(A::SHADER_WRITE)
                .dst_stage_mask(P::COMPUTE_SHADER)
                .dst_access_mask(A::SHADER_READ | A::SHADER_WRITE)];
            // SAFETY: recording outside any rendering.
            unsafe {
                d.cmd_pipeline_barrier2(
                    cmd,
                    &vk::DependencyInfo::default().memory_barriers(&memory),
                )
            };
        }
        let dst = targets.bloom.mip_extent(level);
        // The source: the HDR picture, or the level above (down) or below (up).
        let (src, mode) = if i == 0 {
            (targets.extent, 0i32)
        } else if down {
            (targets.bloom.mip_extent(level - 1), 1)
        } else {
            (targets.bloom.mip_extent(level + 1), 2)
        };
        let mut push = [0u8; BLOOM_PUSH_SIZE as usize];
        push[0..4].copy_from_slice(&(1.0 / src.width as f32).to_ne_bytes());
        push[4..8].copy_from_slice(&(1.0 / src.height as f32).to_ne_bytes());
        push[8..12].copy_from_slice(&mode.to_ne_bytes());
        push[12..16].copy_from_slice(&1.0f32.to_ne_bytes());
        // SAFETY: recording outside any rendering; the layout and sets are the renderer's and
        // the targets', and the dispatch covers the level's extent.
        unsafe {
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                r.layouts.bloom,
                bindings::bloom::SET,
                &[set],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                r.layouts.bloom,
                vk::ShaderStageFlags::COMPUTE,
                0,
                &push,
            );
            d.cmd_dispatch(cmd, dst.width.div_ceil(8), dst.height.div_ceil(8), 1);
        }
    }
    targets
        .bloom
        .assume((P::COMPUTE_SHADER, A::SHADER_WRITE, L::GENERAL));
    r.stamp("bloom");
}
