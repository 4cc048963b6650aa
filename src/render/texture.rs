//! Mesh textures on the device: each image as RGBA8 (sRGB for a base
//! colour, linear for a normal map) with its mip chain (blitted down from
//! the image on upload) and its glTF sampler (wrap and filter); and the
//! descriptor sets (set 2: `base_color`, `normal_map` in glsl/lambert.frag)
//! a draw of a mesh binds, one per pair of them. Meshes without a base
//! colour bind a white texel, without a normal map a flat one, so lambert
//! draws them exactly as it did before textures.

use ash::vk;

use super::bindings;
use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::Guard;
use super::memory::{Buffer, Image, ImageDesc, Use};
use super::sampled::SampledImage;
use crate::common::geometry::{Filter, Texture, Wrap};

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// How many mip levels an image of this size has, down to 1x1.
pub fn mip_levels(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

const READ: Use = (
    P::FRAGMENT_SHADER,
    A::SHADER_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);

fn address(w: Wrap) -> vk::SamplerAddressMode {
    match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
    }
}

fn filter(f: Filter) -> vk::Filter {
    match f {
        Filter::Nearest => vk::Filter::NEAREST,
        Filter::Linear => vk::Filter::LINEAR,
    }
}

/// Uploads `t` (its pixels, then its mip chain; sRGB colour, or linear
/// data where not `srgb`) and makes its sampler (its glTF wrap and filter).
pub fn upload(ctx: &Context, t: &Texture, srgb: bool) -> Result<SampledImage> {
    let mips = if t.sampler.mipmaps {
        mip_levels(t.width, t.height)
    } else {
        1
    };
    let extent = vk::Extent2D {
        width: t.width,
        height: t.height,
    };
    let image = Image::new(
        ctx,
        &ImageDesc::d2(
            &format!("texture `{}`", t.name),
            if srgb {
                vk::Format::R8G8B8A8_SRGB
            } else {
                vk::Format::R8G8B8A8_UNORM
            },
            extent,
            vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )
        .mips(mips),
    )?;
    // SAFETY: the upload runs through `submit_once`, which waits (or it never runs); nothing
    // else has the image before it is returned.
    let image = unsafe { Guard::new(ctx, image) };
    fill_levels(ctx, &image, t)?;
    let s = t.sampler;
    let mipmap = match s.minify {
        Filter::Nearest => vk::SamplerMipmapMode::NEAREST,
        Filter::Linear => vk::SamplerMipmapMode::LINEAR,
    };
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(filter(s.magnify))
        .min_filter(filter(s.minify))
        .mipmap_mode(mipmap)
        .address_mode_u(address(s.wrap_u))
        .address_mode_v(address(s.wrap_v))
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .max_lod(mips as f32);
    SampledImage::new(
        ctx,
        image,
        &info,
        format!("creating the sampler of texture `{}`", t.name),
    )
}

/// The maps of a draw's set 2, in binding order ([`bindings::texture`]):
/// base colour, normal map, metal/rough, occlusion, emissive.
pub const MAPS: usize = bindings::TEXTURE_SLOTS.len();

/// A draw's set 2 from `pool` with `layout`: `maps` in binding order.
pub fn material_set(
    ctx: &Context,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    maps: &[&SampledImage; MAPS],
) -> Result<vk::DescriptorSet> {
    let layouts = [layout];
    let alloc = vk::DescriptorSetAllocateInfo::default()
        .descriptor_pool(pool)
        .set_layouts(&layouts);
    // SAFETY: the pool was sized for every set of the upload; the layout is live.
    let set =
        unsafe { ctx.device.allocate_descriptor_sets(&alloc) }.ctx("allocating a texture set")?[0];
    let info = |t: &SampledImage| {
        [vk::DescriptorImageInfo::default()
            .sampler(t.sampler)
            .image_view(t.image.view)
            .image_layout(L::SHADER_READ_ONLY_OPTIMAL)]
    };
    let infos = maps.map(info);
    let write: Vec<_> = bindings::TEXTURE_SLOTS
        .iter()
        .zip(&infos)
        .map(|(&(binding, ty, _), info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(binding)
                .descriptor_type(ty)
                .image_info(info)
        })
        .collect();
    // SAFETY: a fresh set no submission uses; the views and samplers are live.
    unsafe { ctx.device.update_descriptor_sets(&write, &[]) };
    Ok(set)
}

/// Copies the pixels into level 0, blits each level from the one above
/// (linear filtering, halving), and leaves every level ready to sample.
fn fill_levels(ctx: &Context, image: &Image, t: &Texture) -> Result<()> {
    let staging = Buffer::with_data(
        ctx,
        &t.rgba,
        vk::BufferUsageFlags::TRANSFER_SRC,
        &format!("texture `{}` (staging)", t.name),
    )?;
    let color = vk::ImageAspectFlags::COLOR;
    let level = |l: u32| {
        vk::ImageSubresourceRange::default()
            .aspect_mask(color)
            .base_mip_level(l)
            .level_count(1)
            .layer_count(1)
    };
    let barrier = |cmd: vk::CommandBuffer, l: u32, from: Use, to: Use| {
        let b = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(from.0)
            .src_access_mask(from.1)
            .old_layout(from.2)
            .dst_stage_mask(to.0)
            .dst_access_mask(to.1)
            .new_layout(to.2)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image.raw)
            .subresource_range(level(l))];
        // SAFETY: recording outside a rendering; the image is live.
        unsafe {
            ctx.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&b),
            )
        };
    };
    const NONE: Use = (P::NONE, A::NONE, L::UNDEFINED);
    const WRITE: Use = (P::ALL_TRANSFER, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL);
    const SOURCE: Use = (P::ALL_TRANSFER, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL);
    let mips = image.mips;
    let done = ctx.submit_once(&format!("uploading texture `{}`", t.name), |cmd| {
        barrier(cmd, 0, NONE, WRITE);
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(color)
                    .layer_count(1),
            )
            .image_extent(image.extent)];
        // SAFETY: recording; the staging buffer holds width × height × 4 bytes and level 0
        // is in TRANSFER_DST_OPTIMAL (the barrier above).
        unsafe {
            ctx.device.cmd_copy_buffer_to_image(
                cmd,
                staging.raw,
                image.raw,
                L::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
        for l in 1..mips {
            barrier(cmd, l - 1, WRITE, SOURCE);
            barrier(cmd, l, NONE, WRITE);
            let (from, to) = (image.mip_extent(l - 1), image.mip_extent(l));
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
            let layers = |m: u32| {
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(color)
                    .mip_level(m)
                    .layer_count(1)
            };
            let blit = [vk::ImageBlit::default()
                .src_subresource(layers(l - 1))
                .src_offsets(corner(from))
                .dst_subresource(layers(l))
                .dst_offsets(corner(to))];
            // SAFETY: recording; level l - 1 is a transfer source and level l a
            // destination (the barriers above), both within the image.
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
            barrier(cmd, l - 1, SOURCE, READ);
        }
        barrier(cmd, mips - 1, WRITE, READ);
    });
    image.assume(READ);
    // SAFETY: `submit_once` returned: the copy out of it finished or never ran.
    unsafe { staging.destroy(ctx) };
    done
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mip_chain_goes_down_to_one_texel() {
        assert_eq!(mip_levels(1, 1), 1);
        assert_eq!(mip_levels(2, 1), 2);
        assert_eq!(mip_levels(64, 64), 7);
        assert_eq!(mip_levels(65, 3), 7);
        assert_eq!(mip_levels(1024, 512), 11);
        assert_eq!(mip_levels(0, 0), 1);
    }
}
