//! Making a renderer and unmaking it: the MSAA sample count, the layouts,
//! meshes, noise volume and shadow map, then the pipelines, the samplers,
//! the cleared shadow map and the frame slots; each part guarded
//! ([`crate::render::guard`]) until the whole exists. `destroy` undoes it
//! all once the device is idle.

use ash::vk;

use super::Renderer;
use super::deletion::DeletionQueue;
use super::shadow::shadow_map;
use super::slots::{FrameSlot, SharedImages, frame_pool};
use crate::common::frame::Settings;
use crate::render::context::Context;
use crate::render::drawlist::FrameDraws;
use crate::render::environment::Environment;
use crate::render::error::{Context as _, Result};
use crate::render::guard::{Guard, destroy_by_own_method};
use crate::render::mesh::Meshes;
use crate::render::noise;
use crate::render::passes::Pipelines;
use crate::render::pipeline::Layouts;
use crate::render::targets::{DEPTH_FORMAT, HDR_FORMAT};

impl Renderer {
    /// A renderer for `output_format` images, with `frames_in_flight` sets
    /// of per-frame uniforms. Builds meshes, the noise volume, the shadow map
    /// and the pipelines.
    pub fn new(
        ctx: &Context,
        output_format: vk::Format,
        frames_in_flight: usize,
        settings: Settings,
    ) -> Result<Renderer> {
        let mut settings = settings;
        settings.bloom &= settings.hdr;
        let scene_format = if settings.hdr {
            HDR_FORMAT
        } else {
            output_format
        };
        let samples = pick_samples(ctx, settings.samples, scene_format);
        settings.samples = samples.as_raw();
        // Build in steps; on failure the guards destroy what exists. Nothing is
        // recorded with any of it before the renderer is returned, and what is
        // uploaded on the way is waited for.
        // SAFETY: (for each guard below) as just said.
        let layouts = unsafe { Guard::new(ctx, Layouts::new(ctx)?) };
        // SAFETY: as above.
        let meshes = unsafe { Guard::new(ctx, Meshes::new(ctx, &[], layouts.texture)?) };
        // SAFETY: as above.
        let noise = unsafe { Guard::new(ctx, noise::volume(ctx)?) };
        // SAFETY: as above.
        let shadow_map = unsafe { Guard::new(ctx, shadow_map(ctx, settings.shadows)?) };
        // SAFETY: as above (the lookup table's fill is waited for).
        let environment = unsafe { Guard::new(ctx, Environment::new(ctx)?) };
        // SAFETY: as above; `destroy` skips what is not made yet (null handles, no slots).
        let mut r = unsafe {
            Guard::new(
                ctx,
                Renderer {
                    meshes: meshes.keep(),
                    noise: noise.keep(),
                    layouts: layouts.keep(),
                    pipelines: Pipelines {
                        materials: Vec::new(),
                        masked: vk::Pipeline::null(),
                        blended: vk::Pipeline::null(),
                        sky: vk::Pipeline::null(),
                        shadow: vk::Pipeline::null(),
                        shadow_masked: vk::Pipeline::null(),
                        tonemap: vk::Pipeline::null(),
                        upscale: vk::Pipeline::null(),
                        volume_upsample: vk::Pipeline::null(),
                        bloom: vk::Pipeline::null(),
                    },
                    shadow_map: shadow_map.keep(),
                    environment: environment.keep(),
                    samplers: Samplers::default(),
                    pool: vk::DescriptorPool::null(),
                    slots: Vec::new(),
                    settings,
                    samples,
                    output_format,
                    deletion: DeletionQueue::new(frames_in_flight),
                    draws: FrameDraws::default(),
                    profiler: None,
                    last_picture: None,
                    progress: None,
                    lowered_kept: None,
                    shadow_holds: None,
                },
            )
        };
        r.build_pipelines(ctx)?;
        r.samplers = Samplers::new(ctx)?;
        r.clear_shadow_map(ctx)?;
        r.pool = frame_pool(ctx, frames_in_flight)?;
        r.make_frame_slots(ctx, frames_in_flight)?;
        Ok(r.keep())
    }

    /// One frame slot per frame in flight, each with its set 0.
    fn make_frame_slots(&mut self, ctx: &Context, frames_in_flight: usize) -> Result<()> {
        let shared = SharedImages {
            noise: &self.noise,
            shadow_map: &self.shadow_map,
            shadow_sampler: self.samplers.shadow,
            environment: &self.environment,
        };
        for i in 0..frames_in_flight {
            let pool = (self.pool, self.layouts.frame);
            let slot = FrameSlot::new(ctx, i, pool, &shared, &self.meshes)?;
            self.slots.push(slot);
        }
        Ok(())
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: the device is idle: no command buffer this renderer recorded is pending, and none is submitted afterwards.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract: the device is idle and nothing more is
        // recorded, so nothing below is in use.
        unsafe {
            if let Some(p) = self.profiler {
                p.destroy(ctx);
            }
            self.deletion.destroy(ctx);
            for p in self.pipelines.all() {
                ctx.device.destroy_pipeline(p, None);
            }
            ctx.device.destroy_descriptor_pool(self.pool, None);
            self.samplers.destroy(ctx);
            for s in self.slots {
                s.destroy(ctx);
            }
            self.shadow_map.destroy(ctx);
            self.environment.destroy(ctx);
            self.layouts.destroy(ctx);
            self.noise.destroy(ctx);
            self.meshes.destroy(ctx);
        }
    }
}

destroy_by_own_method!(Renderer);

/// The samplers the renderer's sets name: linear and nearest (clamped, one
/// level) for the targets, and the shadow map's comparison sampler.
#[derive(Default)]
pub struct Samplers {
    pub linear: vk::Sampler,
    pub nearest: vk::Sampler,
    pub shadow: vk::Sampler,
}

impl Samplers {
    fn new(ctx: &Context) -> Result<Samplers> {
        let sampler = |info: &vk::SamplerCreateInfo, name: &str| -> Result<vk::Sampler> {
            // SAFETY: valid create info; destroyed in `destroy`.
            let s = unsafe { ctx.device.create_sampler(info, None) }
                .ctx(format!("creating the {name}"))?;
            ctx.namer.name(s, name);
            Ok(s)
        };
        let clamp = vk::SamplerAddressMode::CLAMP_TO_EDGE;
        let base = vk::SamplerCreateInfo::default()
            .address_mode_u(clamp)
            .address_mode_v(clamp)
            .address_mode_w(clamp)
            .max_lod(0.0);
        // SAFETY: no set names them before they are returned.
        let mut s = unsafe { Guard::new(ctx, Samplers::default()) };
        s.linear = sampler(
            &base
                .mag_filter(vk::Filter::LINEAR)
                .min_filter(vk::Filter::LINEAR),
            "linear sampler",
        )?;
        s.nearest = sampler(&base, "nearest sampler")?;
        s.shadow = sampler(
            &base
                .mag_filter(vk::Filter::LINEAR)
                .min_filter(vk::Filter::LINEAR)
                .compare_enable(true)
                .compare_op(vk::CompareOp::LESS_OR_EQUAL)
                .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_BORDER)
                .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_BORDER)
                .border_color(vk::BorderColor::FLOAT_OPAQUE_WHITE),
            "shadow sampler",
        )?;
        Ok(s.keep())
    }

    /// # Safety
    /// No pending command buffer binds a set that names them.
    unsafe fn destroy(self, ctx: &Context) {
        for s in [self.shadow, self.linear, self.nearest] {
            // SAFETY: this function's own contract (null handles are skipped).
            unsafe { ctx.device.destroy_sampler(s, None) };
        }
    }
}

destroy_by_own_method!(Samplers);

/// The highest sample count at or below `wanted` that the device renders
/// both formats with.
fn pick_samples(ctx: &Context, wanted: u32, color: vk::Format) -> vk::SampleCountFlags {
    let supported = |format: vk::Format, usage: vk::ImageUsageFlags| {
        // SAFETY: a plain query.
        unsafe {
            ctx.instance.get_physical_device_image_format_properties(
                ctx.physical,
                format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                usage,
                vk::ImageCreateFlags::empty(),
            )
        }
        .map_or(vk::SampleCountFlags::TYPE_1, |p| p.sample_counts)
    };
    let counts = ctx.limits.framebuffer_color_sample_counts
        & ctx.limits.framebuffer_depth_sample_counts
        & supported(color, vk::ImageUsageFlags::COLOR_ATTACHMENT)
        & supported(DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT);
    [16u32, 8, 4, 2]
        .into_iter()
        .filter(|&n| n <= wanted)
        .map(vk::SampleCountFlags::from_raw)
        .find(|&s| counts.contains(s))
        .unwrap_or(vk::SampleCountFlags::TYPE_1)
}
