//! Recording the environment for a sky, into a frame's command buffer
//! before its passes: the sky into the radiance cube's level 0
//! (glsl/env_sky.comp), its chain of 2x2 means blitted down, each specular
//! level prefiltered from it (glsl/env_prefilter.comp), and its irradiance
//! projected on spherical harmonics (glsl/env_sh.comp). The barriers wait
//! for the frames still reading the last sky's environment (the same queue
//! runs them first).

use ash::vk;

use super::look::{CubeLook, push_bytes};
use super::passes::Pass;
use super::{CUBE_SIZE, Environment, PREFILTER_SAMPLES, RADIANCE_LEVELS, READ, SPECULAR_LEVELS};
use crate::render::bindings::environment;
use crate::render::context::Context;
use crate::render::memory::{Use, range_barrier};
use crate::render::profile::Profiler;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// An image written by a compute shader.
const STORE: Use = (P::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE, L::GENERAL);
/// The radiance cube, read by the prefilter and the projection.
const COMPUTE_READ: Use = (
    P::COMPUTE_SHADER,
    A::SHADER_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);
const BLIT_SOURCE: Use = (P::BLIT, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL);
const BLIT_DESTINATION: Use = (P::BLIT, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL);

impl Environment {
    /// Records the environment of `look` into `cmd`, unless it holds that
    /// one already; says whether it did. Its end is the profile's
    /// "environment" pass.
    pub fn update(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        look: &CubeLook,
        profiler: Option<&Profiler>,
    ) -> bool {
        if self.holds.as_ref() == Some(look) {
            return false;
        }
        self.record_sky(ctx, cmd, look);
        self.record_chain(ctx, cmd);
        self.record_prefilter(ctx, cmd);
        self.record_irradiance(ctx, cmd);
        if let Some(p) = profiler {
            p.stamp(ctx, cmd, "environment");
        }
        self.holds = Some(*look);
        self.renders += 1;
        true
    }

    /// Binds a pass's pipeline and set, pushes its constants, dispatches.
    fn dispatch(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        (pass, set): (Pass, vk::DescriptorSet),
        push: &[u8],
        groups: [u32; 3],
    ) {
        let d = &ctx.device;
        let layout = pass.layout;
        // SAFETY: recording outside a rendering; the pipeline, layout and set are the
        // environment's, which outlive every frame that records them; the push constants fit
        // the layout's range.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pass.pipeline);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                layout,
                environment::SET,
                &[set],
                &[],
            );
            if !push.is_empty() {
                d.cmd_push_constants(cmd, layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
            d.cmd_dispatch(cmd, groups[0], groups[1], groups[2]);
        }
    }

    /// The sky into the radiance cube's level 0 (the other levels' old
    /// contents go too).
    fn record_sky(&self, ctx: &Context, cmd: vk::CommandBuffer, look: &CubeLook) {
        self.radiance.discard();
        self.radiance.transition(ctx, cmd, STORE);
        let groups = CUBE_SIZE.div_ceil(8);
        self.dispatch(
            ctx,
            cmd,
            (self.passes.sky, self.passes.sets.sky),
            &push_bytes(&look.push(CUBE_SIZE)),
            [groups, groups, 6],
        );
    }

    /// Each level of the radiance cube, all six faces, blitted (linear,
    /// halving: the mean of each 2x2) from the one above; leaves the cube
    /// ready for the compute passes to read.
    fn record_chain(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        let image = &self.radiance;
        let level = |l: u32| {
            vk::ImageSubresourceRange::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .base_mip_level(l)
                .level_count(1)
                .layer_count(6)
        };
        let barrier = |l: u32, from: Use, to: Use| {
            range_barrier(ctx, cmd, image.raw, level(l), from, to);
        };
        let faces = |m: u32| {
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .mip_level(m)
                .layer_count(6)
        };
        let corner = |e: vk::Extent2D| {
            [
                vk::Offset3D::default(),
                vk::Offset3D {
                    x: e.width as i32,
                    y: e.height as i32,
                    z: 1,
                },
            ]
        };
        barrier(0, STORE, BLIT_SOURCE);
        for l in 1..RADIANCE_LEVELS {
            // The level was only made GENERAL (with the sky's write): nothing in it to keep.
            barrier(l, STORE, BLIT_DESTINATION);
            let blit = [vk::ImageBlit::default()
                .src_subresource(faces(l - 1))
                .src_offsets(corner(image.mip_extent(l - 1)))
                .dst_subresource(faces(l))
                .dst_offsets(corner(image.mip_extent(l)))];
            // SAFETY: recording outside a rendering; level l - 1 is a transfer source and
            // level l a destination (the barriers above), both within the image.
            unsafe {
                ctx.device.cmd_blit_image(
                    cmd,
                    image.raw,
                    L::TRANSFER_SRC_OPTIMAL,
                    image.raw,
                    L::TRANSFER_DST_OPTIMAL,
                    &blit,
                    vk::Filter::LINEAR,
                )
            };
            barrier(l - 1, BLIT_SOURCE, COMPUTE_READ);
            if l + 1 < RADIANCE_LEVELS {
                barrier(l, BLIT_DESTINATION, BLIT_SOURCE);
            } else {
                barrier(l, BLIT_DESTINATION, COMPUTE_READ);
            }
        }
        image.assume(COMPUTE_READ);
    }

    /// Every specular level from the radiance cube; leaves them ready for
    /// the shaders.
    fn record_prefilter(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        self.specular.discard();
        self.specular.transition(ctx, cmd, STORE);
        for m in 0..SPECULAR_LEVELS {
            let size = CUBE_SIZE >> m;
            let roughness = m as f32 / (SPECULAR_LEVELS - 1) as f32;
            let mut push = roughness.to_ne_bytes().to_vec();
            push.extend(PREFILTER_SAMPLES.to_ne_bytes());
            push.extend(push_bytes(&[CUBE_SIZE as f32, RADIANCE_LEVELS as f32]));
            let groups = size.div_ceil(8);
            self.dispatch(
                ctx,
                cmd,
                (
                    self.passes.prefilter,
                    self.passes.sets.prefilter[m as usize],
                ),
                &push,
                [groups, groups, 6],
            );
        }
        self.specular.transition(ctx, cmd, READ);
    }

    /// The irradiance coefficients from the radiance cube, once the frames
    /// before have read the last ones.
    fn record_irradiance(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        let readers = READ.0;
        self.buffer_barrier(
            ctx,
            cmd,
            (readers, A::SHADER_READ),
            (P::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE),
        );
        self.dispatch(
            ctx,
            cmd,
            (self.passes.sh, self.passes.sets.sh),
            &[],
            [1, 1, 1],
        );
        self.buffer_barrier(
            ctx,
            cmd,
            (P::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE),
            (readers, A::SHADER_READ),
        );
    }

    /// A barrier on the irradiance buffer.
    pub(super) fn buffer_barrier(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        (src_stage, src_access): (vk::PipelineStageFlags2, vk::AccessFlags2),
        (dst_stage, dst_access): (vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barrier = [vk::BufferMemoryBarrier2::default()
            .src_stage_mask(src_stage)
            .src_access_mask(src_access)
            .dst_stage_mask(dst_stage)
            .dst_access_mask(dst_access)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(self.irradiance.raw)
            .size(vk::WHOLE_SIZE)];
        // SAFETY: recording outside a rendering; the buffer is the environment's.
        unsafe {
            ctx.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().buffer_memory_barriers(&barrier),
            )
        };
    }
}
