//! The noise volume (spec §3.1), generated on the device by `glsl/noise.comp`:
//! 128^3 RGBA8, tileable Perlin noise, each channel twice the frequency and
//! half the amplitude of the one before. On lavapipe the dispatch takes about
//! 60 ms (`cargo bench --bench render -- noise`), where a plain CPU loop took
//! about a second. Lattice wrapping uses masks, not `%`: CPU Vulkan has no
//! vector integer division, and with `%` the same dispatch took 260 ms.

use ash::vk;

use super::bindings::{self, NOISE_SLOTS};
use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Destroy, Guard};
use super::memory::{Image, ImageDesc, copy_to_host, image_barrier};
use super::pipeline::{descriptor_pool, set_layout, shader_module};
use super::sampled::SampledImage;
use super::shaders;

pub const NOISE_SIZE: u32 = 128;
/// Lattice cells across the volume for the red channel (then 8, 16, 32).
/// A power of two, so that noise.comp can wrap lattice coordinates with a mask.
pub const BASE_CELLS: u32 = 4;
const _: () = assert!(BASE_CELLS.is_power_of_two() && NOISE_SIZE.is_multiple_of(BASE_CELLS << 3));
pub const SEED: u32 = 0x1b873593;

/// The noise volume, generated on the device by glsl/noise.comp and ready to
/// sample with REPEAT.
pub fn volume(ctx: &Context) -> Result<SampledImage> {
    let image = Image::new(
        ctx,
        &ImageDesc {
            name: "noise volume",
            kind: vk::ImageType::TYPE_3D,
            format: vk::Format::R8G8B8A8_UNORM,
            extent: vk::Extent3D {
                width: NOISE_SIZE,
                height: NOISE_SIZE,
                depth: NOISE_SIZE,
            },
            usage: vk::ImageUsageFlags::STORAGE
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_SRC,
            aspect: vk::ImageAspectFlags::COLOR,
            samples: vk::SampleCountFlags::TYPE_1,
            // No mip levels: blitting them took 130 ms of start-up on
            // lavapipe; the shaders fade their finest octaves by
            // screen-space derivatives instead (noise_aa in shading.glsl).
            mips: 1,
        },
    )?;
    // SAFETY: the fill runs through `submit_once`, which waits for it (or it never runs);
    // nothing else has the image before it is returned.
    let image = unsafe { Guard::new(ctx, image) };
    generate(ctx, &image)?;
    let sampler_info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::LINEAR)
        .min_filter(vk::Filter::LINEAR)
        .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
        .address_mode_u(vk::SamplerAddressMode::REPEAT)
        .address_mode_v(vk::SamplerAddressMode::REPEAT)
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .max_lod(0.0);
    let volume = SampledImage::new(ctx, image, &sampler_info, "creating the noise sampler")?;
    ctx.namer.name(volume.sampler, "noise sampler");
    Ok(volume)
}

/// Runs noise.comp over the image and leaves it in SHADER_READ_ONLY_OPTIMAL.
fn generate(ctx: &Context, image: &Image) -> Result<()> {
    // SAFETY: never kept: it goes when this function returns, after `submit_once` waited for
    // the dispatch (or it never ran).
    let mut g = unsafe { Guard::new(ctx, Generator::default()) };
    g.set_layout = set_layout(ctx, "noise", &NOISE_SLOTS)?;
    g.layout = g.make_layout(ctx)?;
    g.module = shader_module(ctx, shaders::NOISE_COMP, "noise.comp")?;
    g.pipeline = g.make_pipeline(ctx)?;
    g.pool = descriptor_pool(ctx, "noise", &[&NOISE_SLOTS])?;
    let set = g.make_set(ctx, image)?;
    g.dispatch(ctx, image, set)
}

/// What noise.comp runs with, for one dispatch: destroyed together at its
/// end, whether or not it worked (null handles, not made yet, are skipped
/// by Vulkan).
#[derive(Default)]
struct Generator {
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
}

impl Generator {
    /// The set layout and a 12-byte push constant (size, cells, seed).
    fn make_layout(&self, ctx: &Context) -> Result<vk::PipelineLayout> {
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .size(12)];
        let sets = [self.set_layout];
        // SAFETY: the device is live and `set_layout` was created above; the layout is destroyed
        // with the generator.
        let layout = unsafe {
            ctx.device.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&sets)
                    .push_constant_ranges(&ranges),
                None,
            )
        }
        .ctx("creating the noise pipeline layout")?;
        ctx.namer.name(layout, "noise pipeline layout");
        Ok(layout)
    }

    fn make_pipeline(&self, ctx: &Context) -> Result<vk::Pipeline> {
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(self.module)
            .name(c"main");
        let info = [vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(self.layout)];
        // SAFETY: `stage` names the module created above and `layout` is live; both outlive the
        // call.
        let pipeline = unsafe {
            ctx.device
                .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
        }
        .map_err(|(_, e)| e)
        .ctx("creating the noise pipeline")?[0];
        ctx.namer.name(pipeline, "noise pipeline");
        Ok(pipeline)
    }

    /// The set that names `image` as the volume written.
    fn make_set(&self, ctx: &Context, image: &Image) -> Result<vk::DescriptorSet> {
        let sets = [self.set_layout];
        // SAFETY: the pool holds one storage-image descriptor and `set_layout` is live.
        let set = unsafe {
            ctx.device.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(self.pool)
                    .set_layouts(&sets),
            )
        }
        .ctx("allocating the noise descriptor set")?[0];
        ctx.namer.name(set, "noise descriptor set");
        let image_info = [vk::DescriptorImageInfo::default()
            .image_view(image.view)
            .image_layout(vk::ImageLayout::GENERAL)];
        let write = [vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(bindings::noise::VOLUME)
            .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
            .image_info(&image_info)];
        // SAFETY: the set is fresh and unused; the view it names is owned by the returned volume.
        unsafe { ctx.device.update_descriptor_sets(&write, &[]) };
        Ok(set)
    }

    /// Fills `image` and waits for it.
    fn dispatch(&self, ctx: &Context, image: &Image, set: vk::DescriptorSet) -> Result<()> {
        let d = &ctx.device;
        let params: Vec<u8> = [NOISE_SIZE, BASE_CELLS, SEED]
            .iter()
            .flat_map(|v| v.to_ne_bytes())
            .collect();
        ctx.submit_once("generating the noise volume", |cmd| {
            let color = vk::ImageAspectFlags::COLOR;
            image_barrier(
                ctx,
                cmd,
                image.raw,
                color,
                (
                    vk::PipelineStageFlags2::NONE,
                    vk::AccessFlags2::NONE,
                    vk::ImageLayout::UNDEFINED,
                ),
                (
                    vk::PipelineStageFlags2::COMPUTE_SHADER,
                    vk::AccessFlags2::SHADER_STORAGE_WRITE,
                    vk::ImageLayout::GENERAL,
                ),
            );
            // SAFETY: `cmd` is recording; the pipeline, layout and set are live until the submit
            // below has waited.
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::COMPUTE,
                    self.layout,
                    bindings::noise::SET,
                    &[set],
                    &[],
                );
                d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, &params);
                d.cmd_dispatch(cmd, NOISE_SIZE.div_ceil(64), NOISE_SIZE, NOISE_SIZE);
            }
            // SHADER_READ rather than SHADER_SAMPLED_READ: Debian's 1.3.239
            // layer reports the latter with SHADER_READ_ONLY_OPTIMAL wrongly.
            image_barrier(
                ctx,
                cmd,
                image.raw,
                color,
                (
                    vk::PipelineStageFlags2::COMPUTE_SHADER,
                    vk::AccessFlags2::SHADER_STORAGE_WRITE,
                    vk::ImageLayout::GENERAL,
                ),
                (
                    vk::PipelineStageFlags2::FRAGMENT_SHADER,
                    vk::AccessFlags2::SHADER_READ,
                    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                ),
            );
        })
    }
}

impl Destroy for Generator {
    unsafe fn destroy(self, ctx: &Context) {
        let d = &ctx.device;
        // SAFETY: the caller's promise: the dispatch finished (or never ran).
        unsafe {
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_shader_module(self.module, None);
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Copies the noise volume back to the host (RGBA8, x fastest, then y, then z):
/// for tests and for looking at it.
pub fn read_back(ctx: &Context, image: &Image) -> Result<Vec<u8>> {
    use super::memory::Buffer;
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
    let bytes = (NOISE_SIZE as u64).pow(3) * 4;
    let buffer = Buffer::new(
        ctx,
        bytes,
        vk::BufferUsageFlags::TRANSFER_DST,
        gpu_allocator::MemoryLocation::GpuToCpu,
        "noise readback",
    )?;
    let color = vk::ImageAspectFlags::COLOR;
    let readers = P::FRAGMENT_SHADER | P::COMPUTE_SHADER;
    let copied = ctx.submit_once("reading back the noise volume", |cmd| {
        image_barrier(
            ctx,
            cmd,
            image.raw,
            color,
            (readers, A::NONE, L::SHADER_READ_ONLY_OPTIMAL),
            (P::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
        );
        copy_to_host(ctx, cmd, image.raw, image.extent, &buffer);
        image_barrier(
            ctx,
            cmd,
            image.raw,
            color,
            (P::COPY, A::NONE, L::TRANSFER_SRC_OPTIMAL),
            (
                P::FRAGMENT_SHADER,
                A::SHADER_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
    });
    let out = copied.map(|_| buffer.mapped().to_vec());
    // SAFETY: `submit_once` returned: the copy into it finished or never ran.
    unsafe { buffer.destroy(ctx) };
    out
}
