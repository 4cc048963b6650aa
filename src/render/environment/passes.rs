//! The environment's compute passes, made once: per pass a set layout (the
//! slots of [`crate::render::bindings`] it reads and writes), a pipeline
//! layout (that set and 128 bytes of push constants) and a pipeline; the
//! sky into the cube, the prefilter and the irradiance run again when the
//! sky changes, the lookup table once at start-up (see `lut.rs`). And a
//! descriptor set per dispatch naming the environment's images.

use ash::vk;

use super::{SH_LEVEL, SPECULAR_LEVELS};
use crate::render::bindings::{
    ENV_PREFILTER_SLOTS, ENV_SH_SLOTS, ENV_WRITE_SLOTS, Slot, environment,
};
use crate::render::context::Context;
use crate::render::error::{Context as _, Result};
use crate::render::guard::{Guard, destroy_by_own_method};
use crate::render::memory::{Buffer, Image};
use crate::render::pipeline::{compute_pipeline, descriptor_pool, set_layout};
use crate::render::shaders;

/// Bytes of push constants every environment pass may read.
pub const PUSH_BYTES: u32 = 128;

/// One compute pass: its set layout, pipeline layout and pipeline.
#[derive(Clone, Copy, Default)]
pub struct Pass {
    pub set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
}

impl Pass {
    /// The pass `name` of glsl `spirv`, reading and writing `slots`.
    fn new(ctx: &Context, name: &str, slots: &[Slot], spirv: &[u8]) -> Result<Pass> {
        // SAFETY: nothing records with it before it is returned.
        let mut p = unsafe { Guard::new(ctx, Pass::default()) };
        p.set_layout = set_layout(ctx, name, slots)?;
        p.layout = pipeline_layout(ctx, &[p.set_layout], name)?;
        p.pipeline = compute_pipeline(ctx, p.layout, spirv, name)?;
        Ok(p.keep())
    }

    /// # Safety
    /// No pending command buffer uses it.
    unsafe fn destroy(self, ctx: &Context) {
        let d = &ctx.device;
        // SAFETY: this function's own contract (null handles are skipped by Vulkan).
        unsafe {
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

destroy_by_own_method!(Pass);

/// The environment's passes and their sets.
#[derive(Default)]
pub struct Passes {
    /// glsl/env_sky.comp: the sky into the radiance cube's level 0.
    pub sky: Pass,
    /// glsl/env_prefilter.comp: one specular level.
    pub prefilter: Pass,
    /// glsl/env_sh.comp: the irradiance coefficients.
    pub sh: Pass,
    /// glsl/brdf_lut.comp: the lookup table.
    pub lut: Pass,
    pool: vk::DescriptorPool,
    pub sets: Sets,
}

/// One descriptor set per dispatch.
#[derive(Default)]
pub struct Sets {
    /// Writes the radiance cube's level 0.
    pub sky: vk::DescriptorSet,
    /// Per specular level: reads the radiance cube, writes that level.
    pub prefilter: Vec<vk::DescriptorSet>,
    /// Reads the radiance cube's level [`SH_LEVEL`], writes the irradiance.
    pub sh: vk::DescriptorSet,
    /// Writes the lookup table.
    pub lut: vk::DescriptorSet,
}

/// What the sets name.
pub struct Named<'a> {
    pub radiance: &'a Image,
    pub specular: &'a Image,
    pub lut: &'a Image,
    pub irradiance: &'a Buffer,
    /// Trilinear, clamped: what the passes sample the cube through.
    pub sampler: vk::Sampler,
}

impl Passes {
    /// The passes, and their sets pointed at `named`.
    pub fn new(ctx: &Context, named: &Named) -> Result<Passes> {
        // SAFETY: nothing records with them before they are returned.
        let mut p = unsafe { Guard::new(ctx, Passes::default()) };
        p.sky = Pass::new(
            ctx,
            "environment sky",
            &ENV_WRITE_SLOTS,
            shaders::ENV_SKY_COMP,
        )?;
        p.prefilter = Pass::new(
            ctx,
            "environment prefilter",
            &ENV_PREFILTER_SLOTS,
            shaders::ENV_PREFILTER_COMP,
        )?;
        p.sh = Pass::new(
            ctx,
            "environment irradiance",
            &ENV_SH_SLOTS,
            shaders::ENV_SH_COMP,
        )?;
        p.lut = Pass::new(ctx, "brdf lookup", &ENV_WRITE_SLOTS, shaders::BRDF_LUT_COMP)?;
        p.pool = pool(ctx)?;
        p.sets = p.allocate(ctx)?;
        // SAFETY: the sets were just allocated; no submission uses them.
        unsafe { p.describe(ctx, named) };
        Ok(p.keep())
    }

    /// Every set the passes use, from the pool.
    fn allocate(&self, ctx: &Context) -> Result<Sets> {
        let mut layouts = vec![self.sky.set_layout, self.sh.set_layout, self.lut.set_layout];
        layouts.extend([self.prefilter.set_layout; SPECULAR_LEVELS as usize]);
        // SAFETY: the pool was sized for these sets and the layouts are live.
        let sets = unsafe {
            ctx.device.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(self.pool)
                    .set_layouts(&layouts),
            )
        }
        .ctx("allocating the environment's descriptor sets")?;
        for (i, s) in sets.iter().enumerate() {
            ctx.namer.name(*s, &format!("environment set {i}"));
        }
        Ok(Sets {
            sky: sets[0],
            sh: sets[1],
            lut: sets[2],
            prefilter: sets[3..].to_vec(),
        })
    }

    /// Points the sets at the images and the buffer.
    ///
    /// # Safety
    /// No submission that uses the sets may be pending.
    unsafe fn describe(&self, ctx: &Context, n: &Named) {
        let storage = |view| {
            [vk::DescriptorImageInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::GENERAL)]
        };
        let sampled = |view| {
            [vk::DescriptorImageInfo::default()
                .sampler(n.sampler)
                .image_view(view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
        };
        let sky_dst = storage(n.radiance.mip_views[0]);
        let lut_dst = storage(n.lut.view);
        let cube = sampled(n.radiance.view);
        let sh_src = sampled(n.radiance.mip_views[SH_LEVEL as usize]);
        let sh_dst = [vk::DescriptorBufferInfo::default()
            .buffer(n.irradiance.raw)
            .range(vk::WHOLE_SIZE)];
        let levels: Vec<_> = (0..SPECULAR_LEVELS as usize)
            .map(|m| storage(n.specular.mip_views[m]))
            .collect();
        use vk::DescriptorType as T;
        let write = |set, binding, ty| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(binding)
                .descriptor_type(ty)
        };
        let mut writes = vec![
            write(self.sets.sky, environment::DESTINATION, T::STORAGE_IMAGE).image_info(&sky_dst),
            write(self.sets.lut, environment::DESTINATION, T::STORAGE_IMAGE).image_info(&lut_dst),
            write(self.sets.sh, environment::SOURCE, T::COMBINED_IMAGE_SAMPLER).image_info(&sh_src),
            write(self.sets.sh, environment::IRRADIANCE, T::STORAGE_BUFFER).buffer_info(&sh_dst),
        ];
        for (set, level) in self.sets.prefilter.iter().zip(&levels) {
            writes.push(
                write(*set, environment::SOURCE, T::COMBINED_IMAGE_SAMPLER).image_info(&cube),
            );
            writes.push(write(*set, environment::DESTINATION, T::STORAGE_IMAGE).image_info(level));
        }
        // SAFETY: the caller's promise; the views, sampler and buffer outlive the sets (the
        // environment destroys them together).
        unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
    }

    /// Destroys what it owns (the sets go with the pool).
    ///
    /// # Safety
    /// No pending command buffer uses them.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract (null handles are skipped by Vulkan).
        unsafe {
            for p in [self.sky, self.prefilter, self.sh, self.lut] {
                p.destroy(ctx);
            }
            ctx.device.destroy_descriptor_pool(self.pool, None);
        }
    }
}

destroy_by_own_method!(Passes);

/// A compute pipeline layout of `sets` and [`PUSH_BYTES`] of push constants.
pub fn pipeline_layout(
    ctx: &Context,
    sets: &[vk::DescriptorSetLayout],
    name: &str,
) -> Result<vk::PipelineLayout> {
    let ranges = [vk::PushConstantRange::default()
        .stage_flags(vk::ShaderStageFlags::COMPUTE)
        .size(PUSH_BYTES)];
    // SAFETY: the set layout is live; the caller destroys the layout.
    let layout = unsafe {
        ctx.device.create_pipeline_layout(
            &vk::PipelineLayoutCreateInfo::default()
                .set_layouts(sets)
                .push_constant_ranges(&ranges),
            None,
        )
    }
    .ctx(format!("creating the {name} pipeline layout"))?;
    ctx.namer.name(layout, &format!("{name} pipeline layout"));
    Ok(layout)
}

/// A pool for the passes' sets: the sky's, the irradiance's, the lookup
/// table's and one prefilter set per specular level.
fn pool(ctx: &Context) -> Result<vk::DescriptorPool> {
    let mut sets: Vec<&[Slot]> = vec![&ENV_WRITE_SLOTS, &ENV_SH_SLOTS, &ENV_WRITE_SLOTS];
    sets.extend([&ENV_PREFILTER_SLOTS[..]; SPECULAR_LEVELS as usize]);
    descriptor_pool(ctx, "environment", &sets)
}
