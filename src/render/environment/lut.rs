//! The split sum's lookup table (glsl/brdf_lut.comp), made once at
//! start-up: it depends on the BRDF alone, not on the sky.

use ash::vk;

use super::passes::Passes;
use super::{LUT_SAMPLES, LUT_SIZE, READ};
use crate::render::bindings::environment;
use crate::render::context::Context;
use crate::render::error::Result;
use crate::render::memory::Image;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Fills `lut` and waits for it; leaves it ready to sample.
pub fn generate(ctx: &Context, passes: &Passes, lut: &Image) -> Result<()> {
    let pass = passes.lut;
    let d = &ctx.device;
    ctx.submit_once("making the brdf lookup table", |cmd| {
        lut.discard();
        lut.transition(
            ctx,
            cmd,
            (P::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE, L::GENERAL),
        );
        let groups = LUT_SIZE.div_ceil(8);
        // SAFETY: recording; the pipeline, layout and set are live until the submit has waited.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pass.pipeline);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                pass.layout,
                environment::SET,
                &[passes.sets.lut],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                pass.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                &LUT_SAMPLES.to_ne_bytes(),
            );
            d.cmd_dispatch(cmd, groups, groups, 1);
        }
        lut.transition(ctx, cmd, READ);
    })
}
