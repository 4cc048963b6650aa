//! The images a frame is drawn through on its way to its output, for one
//! size: the multisampled colour and depth of the scene pass, the resolved
//! HDR picture and depth, the volumes' smaller picture, the bloom chain and
//! the lowered picture; with set 1 describing them
//! to the passes after the scene pass, and the bloom passes' sets.
//!
//! One `SceneTargets` serves every frame in flight of a target (they run one
//! after another on the queue): each frame starts by discarding what the
//! last one left, behind a barrier on all earlier work.

use ash::vk;

use super::bindings::{BLOOM_SLOTS, Slot, TARGET_SLOTS, bloom, target};
use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::memory::{Image, ImageDesc, Use};
use super::output::Output;
use super::pipeline::{Layouts, descriptor_pool};
use super::volume_scale::{MIN_VOLUME_DIVISOR, volume_extent};

/// The scene pass's colour format when rendering HDR.
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Levels of the bloom chain, the first at a quarter of the picture's size
/// (each level half the one before: at 1280x720, 320x180 down to 40x22).
pub const BLOOM_LEVELS: u32 = 4;

pub struct SceneTargets {
    /// Tells these targets from any others made before or after (handles
    /// of destroyed images may come back).
    pub id: u64,
    pub extent: vk::Extent2D,
    pub samples: vk::SampleCountFlags,
    /// The scene pass draws here when multisampled (HDR format, or the
    /// output's when not HDR).
    pub msaa_color: Option<Image>,
    /// The scene pass's depth, at `samples`; sampled directly at 1 sample.
    pub depth: Image,
    /// Depth resolved to one sample, when multisampled.
    pub depth_resolved: Option<Image>,
    /// The HDR picture, when HDR (or a 1x1 stand-in, so set 1 is complete).
    pub hdr: Image,
    pub has_hdr: bool,
    /// The bloom chain (or a 1x1 stand-in).
    pub bloom: Image,
    pub has_bloom: bool,
    /// A lowered frame's picture, tone-mapped at the scene's size, which
    /// the upscale pass scales into the output (or a 1x1 stand-in without
    /// HDR). Between frames it stays in SHADER_READ_ONLY, as set 1 names it.
    pub lowered: Image,
    /// The volumes (the flame), drawn at half the targets' size or less
    /// before their upsample adds them to the HDR picture (a 1x1 stand-in
    /// without HDR, where they are drawn straight into the output). Between
    /// frames in SHADER_READ_ONLY, as set 1 names it.
    pub volume: Image,
    pool: vk::DescriptorPool,
    /// Set 1: scene depth, HDR picture, bloom.
    pub set: vk::DescriptorSet,
    /// One per bloom pass: the chain down from the HDR picture, then up.
    pub bloom_sets: Vec<vk::DescriptorSet>,
}

/// What the targets are made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetDesc {
    pub extent: vk::Extent2D,
    pub samples: vk::SampleCountFlags,
    pub hdr: bool,
    pub bloom: bool,
    /// The scene pass's colour format when not HDR (the output's).
    pub output_format: vk::Format,
}

impl SceneTargets {
    /// The targets `d` describes, named after `name` ("window",
    /// "offscreen"), with their sets; the images read before any pass
    /// writes them cleared.
    pub fn new(
        ctx: &Context,
        layouts: &Layouts,
        samplers: (vk::Sampler, vk::Sampler),
        d: &TargetDesc,
        name: &str,
    ) -> Result<SceneTargets> {
        let multi = d.samples != vk::SampleCountFlags::TYPE_1;
        let names = [
            "msaa colour",
            "depth",
            "resolved depth",
            "hdr",
            "bloom",
            "lowered",
            "volume",
        ]
        .map(|what| format!("{name} {what}"));
        // SAFETY: nothing refers to them before the targets are returned.
        let mut made = unsafe { Guard::new(ctx, Vec::new()) };
        for desc in &image_descs(d, &names) {
            made.push(Image::new(ctx, desc)?);
        }
        let mut images = made.keep().into_iter();
        let mut next = || images.next().expect("one image per description");
        let msaa = multi.then(&mut next);
        let depth = next();
        let resolved = multi.then(&mut next);
        let (hdr, bloom, lowered, volume) = (next(), next(), next(), next());
        static MADE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        // SAFETY: the clear runs through `submit_once`, which waits (or it never runs); nothing
        // else uses them before they are returned.
        let mut t = unsafe {
            Guard::new(
                ctx,
                SceneTargets {
                    id: MADE.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
                    extent: d.extent,
                    samples: d.samples,
                    msaa_color: msaa,
                    depth,
                    depth_resolved: resolved,
                    hdr,
                    has_hdr: d.hdr,
                    bloom,
                    has_bloom: d.bloom,
                    lowered,
                    volume,
                    pool: vk::DescriptorPool::null(),
                    set: vk::DescriptorSet::null(),
                    bloom_sets: Vec::new(),
                },
            )
        };
        t.describe(ctx, layouts, samplers, name)?;
        t.clear_unwritten(ctx)?;
        Ok(t.keep())
    }

    /// Where the scene pass's single-sample colour goes: the HDR picture, or
    /// the output itself.
    pub fn resolved_view(&self, out: &Output) -> vk::ImageView {
        if self.has_hdr {
            self.hdr.view
        } else {
            out.view
        }
    }

    /// The depth the passes after the scene pass sample: one sample.
    pub fn sampled_depth(&self) -> &Image {
        self.depth_resolved.as_ref().unwrap_or(&self.depth)
    }

    /// The bloom passes, in order: (source view, destination level).
    fn bloom_passes(&self) -> Vec<(vk::ImageView, u32)> {
        let levels = self.bloom.mips;
        let mut passes = vec![(self.hdr.view, 0)];
        for l in 1..levels {
            passes.push((self.bloom.mip_views[l as usize - 1], l));
        }
        for l in (0..levels - 1).rev() {
            passes.push((self.bloom.mip_views[l as usize + 1], l));
        }
        passes
    }

    /// The descriptor pool, set 1 and the bloom passes' sets, written.
    fn describe(
        &mut self,
        ctx: &Context,
        layouts: &Layouts,
        (linear, nearest): (vk::Sampler, vk::Sampler),
        name: &str,
    ) -> Result<()> {
        let passes = if self.has_bloom {
            self.bloom_passes()
        } else {
            Vec::new()
        };
        let mut sets: Vec<&[Slot]> = vec![&TARGET_SLOTS];
        sets.extend(std::iter::repeat_n(&BLOOM_SLOTS[..], passes.len()));
        self.pool = descriptor_pool(ctx, name, &sets)?;
        let d = &ctx.device;
        // SAFETY: valid infos; the pool is destroyed in `destroy`.
        // (This holds for every unsafe block of this function.)
        let mut layouts_list = vec![layouts.target];
        layouts_list.extend(std::iter::repeat_n(layouts.bloom_set, passes.len()));
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.pool)
            .set_layouts(&layouts_list);
        // SAFETY: the pool was sized for these sets and the layouts are live.
        let mut all = unsafe { d.allocate_descriptor_sets(&alloc) }
            .ctx(format!("allocating the {name} descriptor sets"))?;
        self.set = all.remove(0);
        ctx.namer.name(self.set, &format!("{name} set"));
        self.bloom_sets = all;
        // SAFETY: the sets were just allocated and are not in use by any submission.
        unsafe {
            self.write_set(ctx, (linear, nearest));
            self.write_bloom_sets(ctx, linear, passes);
        }
        Ok(())
    }

    /// Points set 1 at the scene's depth, the HDR picture, the bloom
    /// chain's top, the lowered picture and the volumes' picture.
    ///
    /// # Safety
    /// No submission uses the set.
    unsafe fn write_set(&self, ctx: &Context, (linear, nearest): (vk::Sampler, vk::Sampler)) {
        let bloom_layout = if self.has_bloom {
            vk::ImageLayout::GENERAL
        } else {
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
        };
        let top = if self.has_bloom {
            self.bloom.mip_views[0]
        } else {
            self.bloom.view
        };
        let images = [
            (
                target::SCENE_DEPTH,
                [vk::DescriptorImageInfo::default()
                    .sampler(nearest)
                    .image_view(self.sampled_depth().view)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)],
            ),
            (
                target::HDR,
                [vk::DescriptorImageInfo::default()
                    .sampler(nearest)
                    .image_view(self.hdr.view)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)],
            ),
            (
                target::BLOOM,
                [vk::DescriptorImageInfo::default()
                    .sampler(linear)
                    .image_view(top)
                    .image_layout(bloom_layout)],
            ),
            (
                target::LOWERED,
                [vk::DescriptorImageInfo::default()
                    .sampler(linear)
                    .image_view(self.lowered.view)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)],
            ),
            (
                target::VOLUME,
                [vk::DescriptorImageInfo::default()
                    .sampler(nearest)
                    .image_view(self.volume.view)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)],
            ),
        ];
        let writes: Vec<_> = images
            .iter()
            .map(|(binding, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(*binding)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(info)
            })
            .collect();
        // SAFETY: the caller's promise; the views the set names are owned by these targets.
        unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
    }

    /// Points each bloom pass's set at its source (`passes`) and its
    /// destination level.
    ///
    /// # Safety
    /// No submission uses the sets.
    unsafe fn write_bloom_sets(
        &self,
        ctx: &Context,
        linear: vk::Sampler,
        passes: Vec<(vk::ImageView, u32)>,
    ) {
        for (set, (src, level)) in self.bloom_sets.iter().zip(passes) {
            // The HDR picture is read in SHADER_READ_ONLY; the chain stays GENERAL.
            let src_layout = if src == self.hdr.view {
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
            } else {
                vk::ImageLayout::GENERAL
            };
            let src_info = [vk::DescriptorImageInfo::default()
                .sampler(linear)
                .image_view(src)
                .image_layout(src_layout)];
            let dst_info = [vk::DescriptorImageInfo::default()
                .image_view(self.bloom.mip_views[level as usize])
                .image_layout(vk::ImageLayout::GENERAL)];
            let writes = [
                vk::WriteDescriptorSet::default()
                    .dst_set(*set)
                    .dst_binding(bloom::SOURCE)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&src_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(*set)
                    .dst_binding(bloom::DESTINATION)
                    .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
                    .image_info(&dst_info),
            ];
            // SAFETY: the caller's promise: fresh sets, not yet used by any submission; the
            // images are owned by these targets.
            unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
        }
    }

    /// Images set 1 may be read from before any pass wrote them start
    /// black in the layout set 1 names: the 1x1 stand-ins for a missing HDR
    /// picture or bloom chain (SHADER_READ_ONLY), and the bloom chain itself
    /// (GENERAL), which the tone map reads, at strength 0, in frames that
    /// do not draw it.
    fn clear_unwritten(&self, ctx: &Context) -> Result<()> {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let read = |layout| (P::FRAGMENT_SHADER, A::SHADER_READ, layout);
        let images: Vec<(&Image, Use)> = [
            (!self.has_hdr).then_some((&self.hdr, read(L::SHADER_READ_ONLY_OPTIMAL))),
            Some((&self.lowered, read(L::SHADER_READ_ONLY_OPTIMAL))),
            Some((&self.volume, read(L::SHADER_READ_ONLY_OPTIMAL))),
            Some((
                &self.bloom,
                read(if self.has_bloom {
                    L::GENERAL
                } else {
                    L::SHADER_READ_ONLY_OPTIMAL
                }),
            )),
        ]
        .into_iter()
        .flatten()
        .collect();
        ctx.submit_once("clearing images read before they are drawn", |cmd| {
            for (image, then) in &images {
                image.transition(
                    ctx,
                    cmd,
                    (P::CLEAR, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
                );
                let range = [super::memory::all_levels(image.aspect)];
                // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
                unsafe {
                    ctx.device.cmd_clear_color_image(
                        cmd,
                        image.raw,
                        L::TRANSFER_DST_OPTIMAL,
                        &vk::ClearColorValue::default(),
                        &range,
                    )
                };
                image.transition(ctx, cmd, *then);
            }
        })
    }

    /// The bloom passes' destination levels and whether each goes down.
    pub fn bloom_steps(&self) -> Vec<(u32, bool)> {
        let levels = self.bloom.mips;
        let down = (0..levels).map(|l| (l, true));
        let up = (0..levels - 1).rev().map(|l| (l, false));
        down.chain(up).collect()
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer reads or writes these images or uses their descriptor sets.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract; the pool frees the sets.
        unsafe { ctx.device.destroy_descriptor_pool(self.pool, None) };
        for i in [
            Some(self.depth),
            self.depth_resolved,
            self.msaa_color,
            Some(self.hdr),
            Some(self.bloom),
            Some(self.lowered),
            Some(self.volume),
        ]
        .into_iter()
        .flatten()
        {
            // SAFETY: this function's own contract.
            unsafe { i.destroy(ctx) };
        }
    }
}

/// The targets' images, in this order: the multisampled colour (when
/// multisampled), the depth, the resolved depth (when multisampled), the
/// HDR picture, the bloom chain, the lowered picture, the volumes'
/// picture; `names` in the order of [`SceneTargets::new`]'s.
fn image_descs<'a>(d: &TargetDesc, names: &'a [String; 7]) -> Vec<ImageDesc<'a>> {
    use vk::ImageUsageFlags as U;
    let color = vk::ImageAspectFlags::COLOR;
    let depth = vk::ImageAspectFlags::DEPTH;
    let multi = d.samples != vk::SampleCountFlags::TYPE_1;
    let one = vk::Extent2D {
        width: 1,
        height: 1,
    };
    let quarter = vk::Extent2D {
        width: (d.extent.width / 4).max(1),
        height: (d.extent.height / 4).max(1),
    };
    let scene_format = if d.hdr { HDR_FORMAT } else { d.output_format };
    let depth_usage = if multi {
        U::DEPTH_STENCIL_ATTACHMENT
    } else {
        U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED
    };
    // In this order; the multisampled ones only when multisampling.
    let mut descs = Vec::new();
    if multi {
        descs.push(
            ImageDesc::d2(
                &names[0],
                scene_format,
                d.extent,
                U::COLOR_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
                color,
            )
            .samples(d.samples),
        );
    }
    descs.push(
        ImageDesc::d2(&names[1], DEPTH_FORMAT, d.extent, depth_usage, depth).samples(d.samples),
    );
    if multi {
        descs.push(ImageDesc::d2(
            &names[2],
            DEPTH_FORMAT,
            d.extent,
            U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED,
            depth,
        ));
    }
    descs.push(ImageDesc::d2(
        &names[3],
        HDR_FORMAT,
        if d.hdr { d.extent } else { one },
        U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_DST,
        color,
    ));
    descs.push(
        ImageDesc::d2(
            &names[4],
            HDR_FORMAT,
            if d.bloom { quarter } else { one },
            U::STORAGE | U::SAMPLED | U::TRANSFER_DST,
            color,
        )
        .mips(if d.bloom {
            BLOOM_LEVELS.min(quarter.width.max(quarter.height).ilog2() + 1)
        } else {
            1
        }),
    );
    // A lowered frame's tone-mapped picture, at the scene's size, before
    // it is scaled up into the output (a 1x1 stand-in without HDR).
    descs.push(ImageDesc::d2(
        &names[5],
        d.output_format,
        if d.hdr { d.extent } else { one },
        U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_DST,
        color,
    ));
    descs.push(ImageDesc::d2(
        &names[6],
        HDR_FORMAT,
        if d.hdr {
            volume_extent(d.extent, MIN_VOLUME_DIVISOR)
        } else {
            one
        },
        U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_DST,
        color,
    ));
    descs
}

destroy_by_own_method!(SceneTargets);
