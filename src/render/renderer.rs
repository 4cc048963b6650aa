//! One frame, from its [`FrameParams`] to its output. Knows nothing of
//! keyframes: it draws a flat list of [`Draw`]s with a camera, a light, a
//! sky and a shader time. It owns what every frame shares (meshes, noise,
//! pipelines, the shadow map, per-frame uniforms and instances, the
//! deletion queue) and decides, per frame, what to record:
//!
//! 1. the draw list ([`super::drawlist`]): culled and coarsened per pass,
//!    batched;
//! 2. which passes run ([`super::passes`], one file each): shadow (unless
//!    the map already holds these casters from this light), scene with the
//!    sky, volume (when a volume is in view), bloom, tone map; a frame equal
//!    to the last one drawn into the same targets runs only the tone map;
//! 3. at what fidelity ([`crate::common::frame::Fidelity`], per [`Output`]): a
//!    lowered frame draws the scene smaller and the tone map scales it up.

use std::sync::Arc;

use ash::vk;
use glam::{Mat4, Vec3};
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::cull::Frustum;
use super::drawlist::{FrameDraws, MAX_INSTANCES, MAX_JOINTS, PassKind, PassView};
use super::error::{Context as _, Result};
use super::inflight::{Finished, Idle};
use super::layout::{FrameUniforms, PUSH_CONSTANTS_SIZE};
use super::lod::LodView;
use super::memory::{Buffer, Image, ImageDesc};
use super::mesh::Meshes;
use super::noise;
use super::output::{Band, Output, rows_of};
use super::passes::{self, Pipelines, Recorder};
use super::pipeline::{
    Layouts, PassFormat, Recipe, compute_pipeline, graphics_pipeline, graphics_pipelines,
    material_name,
};
use super::profile::{PassTimes, Profiler};
use super::sampled::SampledImage;
use super::shaders;
use super::targets::{DEPTH_FORMAT, HDR_FORMAT, SceneTargets, TargetDesc};
use crate::common::frame::{Contents, Fidelity, FrameParams, Settings, Shot};
use crate::common::geometry::CustomMesh;
use crate::common::material::{Pass, Shader};

/// The bloom chain starts at a quarter of the picture's size: the glow
/// the half-size level added (about a fifth of the whole, measured on the
/// reel's bloom picture) is made up by this gain, so `bloom_strength` means
/// what it meant with five levels from half size.
const BLOOM_GAIN: f32 = 1.25;

/// Shadow map size (square).
pub const SHADOW_SIZE: u32 = 2048;

struct FrameSlot {
    uniforms: Buffer,
    /// Model matrices and parameters of batched draws (as push constants).
    instances: Buffer,
    /// Joint matrices of skinned draws.
    joints: Buffer,
    set: vk::DescriptorSet,
    /// The mesh upload (`Meshes::id`) whose influences the set points at.
    meshes_bound: u64,
}

impl FrameSlot {
    /// Points the set at `meshes`' influences and texture coordinates,
    /// unless it does already.
    ///
    /// # Safety
    /// No submission that uses the set may be pending.
    unsafe fn bind_meshes(&mut self, ctx: &Context, meshes: &Meshes) {
        if self.meshes_bound == meshes.id {
            return;
        }
        let info = [vk::DescriptorBufferInfo::default()
            .buffer(meshes.influences.raw)
            .range(vk::WHOLE_SIZE)];
        let uvs = [vk::DescriptorBufferInfo::default()
            .buffer(meshes.uvs.raw)
            .range(vk::WHOLE_SIZE)];
        let write = [
            vk::WriteDescriptorSet::default()
                .dst_set(self.set)
                .dst_binding(5)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&info),
            vk::WriteDescriptorSet::default()
                .dst_set(self.set)
                .dst_binding(6)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&uvs),
        ];
        // SAFETY: the caller's promise; the buffer lives as long as `meshes`,
        // which outlives every frame recorded with it (the deletion queue).
        unsafe { ctx.device.update_descriptor_sets(&write, &[]) };
        self.meshes_bound = meshes.id;
    }
}

/// What was replaced while frames that may still use it were in flight.
enum Garbage {
    Pipeline(vk::Pipeline),
    Meshes(Box<Meshes>),
}

/// A replaced object, and the frames (uniform slot, serial) it waits for.
struct Retired {
    garbage: Garbage,
    waits: Vec<(usize, u64)>,
}

pub struct Renderer {
    meshes: Meshes,
    noise: SampledImage,
    layouts: Layouts,
    pipelines: Pipelines,
    shadow_map: Image,
    shadow_sampler: vk::Sampler,
    linear: vk::Sampler,
    nearest: vk::Sampler,
    pool: vk::DescriptorPool,
    slots: Vec<FrameSlot>,
    pub settings: Settings,
    /// The MSAA samples in use.
    pub samples: vk::SampleCountFlags,
    /// The output's format (what the caller's images are).
    pub output_format: vk::Format,
    /// The deletion queue: each frame recorded gets a serial; a slot's
    /// previous frame is known finished by a [`Finished`] for it (its fence
    /// was waited on), every frame by an [`Idle`].
    serial: u64,
    recorded: Vec<u64>,
    finished: Vec<u64>,
    retired: Vec<Retired>,
    /// The draw list of the frame being recorded (kept: its lists'
    /// allocations are reused frame after frame).
    draws: FrameDraws,
    profiler: Option<Profiler>,
    /// What the last frame showed, when it went through the HDR picture.
    shown: Option<Shown>,
    /// A full picture being drawn band by band, and how far it got.
    progress: Option<Progress>,
    /// The last lowered picture in `SceneTargets::lowered`: which targets,
    /// for which viewport, in which rectangle. Banded frames show it where
    /// their bands are not drawn yet.
    lowered_kept: Option<(u64, vk::Rect2D, vk::Rect2D)>,
    /// What the shadow map holds, once drawn.
    shadow_holds: Option<ShadowHolds>,
}

/// A full picture drawn over frames ([`Fidelity::bands`]): of which frame
/// (as [`Shown`] keys it) and how many of its bands are in the targets.
#[derive(Debug)]
struct Progress {
    of: Shown,
    bands: u32,
    done: u32,
}

/// What one frame drew into its targets: the same again reuses them.
#[derive(Debug)]
struct Shown {
    shot: Shot,
    time: f32,
    contents: Contents,
    scene: vk::Rect2D,
    fidelity: Fidelity,
    settings: Settings,
    targets: u64,
}

impl Shown {
    fn matches(&self, f: &FrameParams, out: &Output, t: &SceneTargets, s: &Settings) -> bool {
        self.shot == f.shot
            && self.time == f.time
            && self.scene == out.scene_rect()
            && self.fidelity == out.fidelity.whole()
            && self.settings == *s
            && self.targets == t.id
            && self.contents.same(f)
    }

    /// Remembers a frame in `slot`, reusing its lists.
    fn remember(
        slot: &mut Option<Shown>,
        f: &FrameParams,
        out: &Output,
        t: &SceneTargets,
        s: &Settings,
    ) {
        let mut contents = slot.take().map(|old| old.contents).unwrap_or_default();
        contents.remember(f);
        *slot = Some(Shown {
            shot: f.shot,
            time: f.time,
            contents,
            scene: out.scene_rect(),
            fidelity: out.fidelity.whole(),
            settings: *s,
            targets: t.id,
        });
    }
}

/// The shadow map's contents: the light's projection and the casters drawn.
#[derive(Debug, Default)]
struct ShadowHolds {
    matrix: Mat4,
    /// The skinned casters' joints.
    joints: Vec<Mat4>,
    items: Vec<super::drawlist::Item>,
    instances: Vec<super::drawlist::Push>,
}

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

/// The spot shadow map's projection: from the light, aimed at the bounding
/// sphere of `bounds`. None when the light is inside it (a spot cannot
/// cover all around; the scene is drawn without shadows then).
pub fn shadow_matrix(light: Vec3, bounds: (Vec3, Vec3)) -> Option<Mat4> {
    shadow_view(light, bounds).map(|(view, proj)| proj * view)
}

/// [`shadow_matrix`]'s view and projection, apart (for the light's level
/// of detail).
pub fn shadow_view(light: Vec3, bounds: (Vec3, Vec3)) -> Option<(Mat4, Mat4)> {
    let (lo, hi) = bounds;
    let center = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let to_center = center - light;
    let dist = to_center.length();
    if dist <= radius * 1.05 {
        return None;
    }
    let fov = 2.0 * (radius / dist).asin() * 1.04;
    let up = if to_center.normalize().y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let view = glam::camera::rh::view::look_at_mat4(light, center, up);
    let near = (dist - radius).max(dist * 0.01);
    let far = dist + radius;
    let proj = glam::camera::rh::proj::vulkan::perspective(fov, 1.0, near, far);
    Some((view, proj))
}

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
        // Build in steps; on failure destroy what exists.
        let layouts = Layouts::new(ctx)?;
        let meshes = match Meshes::new(ctx, &[], layouts.texture) {
            Ok(m) => m,
            Err(e) => {
                // SAFETY: made just above; no pipeline was built with them yet.
                unsafe { layouts.destroy(ctx) };
                return Err(e);
            }
        };
        let noise = match noise::volume(ctx) {
            Ok(n) => n,
            Err(e) => {
                // SAFETY: made just above; its uploads waited and nothing draws from it yet.
                unsafe {
                    meshes.destroy(ctx);
                    layouts.destroy(ctx);
                }
                return Err(e);
            }
        };
        let shadow_map = match Image::new(
            ctx,
            &ImageDesc::d2(
                "shadow map",
                DEPTH_FORMAT,
                vk::Extent2D {
                    width: if settings.shadows { SHADOW_SIZE } else { 1 },
                    height: if settings.shadows { SHADOW_SIZE } else { 1 },
                },
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                    | vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_DST,
                vk::ImageAspectFlags::DEPTH,
            ),
        ) {
            Ok(i) => i,
            Err(e) => {
                // SAFETY: made just above; their uploads waited and nothing uses them yet.
                unsafe {
                    meshes.destroy(ctx);
                    noise.destroy(ctx);
                    layouts.destroy(ctx);
                }
                return Err(e);
            }
        };
        let mut r = Renderer {
            meshes,
            noise,
            layouts,
            pipelines: Pipelines {
                materials: Vec::new(),
                sky: vk::Pipeline::null(),
                shadow: vk::Pipeline::null(),
                tonemap: vk::Pipeline::null(),
                upscale: vk::Pipeline::null(),
                bloom: vk::Pipeline::null(),
            },
            shadow_map,
            shadow_sampler: vk::Sampler::null(),
            linear: vk::Sampler::null(),
            nearest: vk::Sampler::null(),
            pool: vk::DescriptorPool::null(),
            slots: Vec::new(),
            settings,
            samples,
            output_format,
            serial: 0,
            recorded: vec![0; frames_in_flight],
            finished: vec![0; frames_in_flight],
            retired: Vec::new(),
            draws: FrameDraws::default(),
            profiler: None,
            shown: None,
            progress: None,
            lowered_kept: None,
            shadow_holds: None,
        };
        match r.finish(ctx, frames_in_flight) {
            Ok(()) => Ok(r),
            Err(e) => {
                // SAFETY: it has recorded no frame; what `finish` uploaded, it waited for.
                unsafe { r.destroy(ctx) };
                Err(e)
            }
        }
    }

    /// The scene pass's formats.
    fn scene_format(&self) -> PassFormat {
        PassFormat {
            color: Some(if self.settings.hdr {
                HDR_FORMAT
            } else {
                self.output_format
            }),
            depth: Some(DEPTH_FORMAT),
            samples: self.samples,
        }
    }

    /// The flame pass: onto the resolved picture, one sample, no depth.
    fn flame_format(&self) -> PassFormat {
        PassFormat {
            depth: None,
            samples: vk::SampleCountFlags::TYPE_1,
            ..self.scene_format()
        }
    }

    /// The recipe of a material shader's pipeline, from its fragment SPIR-V.
    fn material_recipe<'a>(&self, shader: Shader, name: &'a str, frag: &'a [u8]) -> Recipe<'a> {
        if shader.pass() == Pass::Volume {
            Recipe {
                name,
                vertex: shaders::FLAME_VERT,
                fragment: Some(frag),
                meshes: true,
                normals: true,
                pass: self.flame_format(),
                depth_test: None,
                depth_write: false,
                additive: true,
                depth_bias: false,
            }
        } else {
            Recipe::material(name, frag, self.scene_format())
        }
    }

    fn finish(&mut self, ctx: &Context, frames_in_flight: usize) -> Result<()> {
        let names: Vec<String> = Shader::ALL.iter().map(|&s| material_name(s)).collect();
        let mut recipes: Vec<Recipe> = Shader::ALL
            .iter()
            .zip(&names)
            .map(|(&s, name)| self.material_recipe(s, name, shaders::fragment(s)))
            .collect();
        recipes.push(Recipe {
            name: "sky",
            vertex: shaders::FULLSCREEN_VERT,
            fragment: Some(shaders::SKY_FRAG),
            meshes: false,
            normals: false,
            pass: self.scene_format(),
            depth_test: Some(vk::CompareOp::LESS_OR_EQUAL),
            depth_write: false,
            additive: false,
            depth_bias: false,
        });
        recipes.push(Recipe {
            name: "shadow",
            vertex: shaders::SHADOW_VERT,
            fragment: None,
            meshes: true,
            normals: false,
            pass: PassFormat {
                color: None,
                depth: Some(DEPTH_FORMAT),
                samples: vk::SampleCountFlags::TYPE_1,
            },
            depth_test: Some(vk::CompareOp::LESS),
            depth_write: true,
            additive: false,
            depth_bias: true,
        });
        for (name, fragment) in [
            ("tone mapping", shaders::TONEMAP_FRAG),
            ("tone mapping, scaled up", shaders::UPSCALE_FRAG),
        ] {
            recipes.push(Recipe {
                name,
                vertex: shaders::FULLSCREEN_VERT,
                fragment: Some(fragment),
                meshes: false,
                normals: false,
                pass: PassFormat {
                    color: Some(self.output_format),
                    depth: None,
                    samples: vk::SampleCountFlags::TYPE_1,
                },
                depth_test: None,
                depth_write: false,
                additive: false,
                depth_bias: false,
            });
        }
        let mut made = graphics_pipelines(ctx, self.layouts.pipeline, &recipes)?;
        self.pipelines.upscale = made.pop().expect("made");
        self.pipelines.tonemap = made.pop().expect("made");
        self.pipelines.shadow = made.pop().expect("made");
        self.pipelines.sky = made.pop().expect("made");
        self.pipelines.materials = made;
        self.pipelines.bloom =
            compute_pipeline(ctx, self.layouts.bloom, shaders::BLOOM_COMP, "bloom")?;

        let d = &ctx.device;
        let sampler = |info: &vk::SamplerCreateInfo, name: &str| -> Result<vk::Sampler> {
            // SAFETY: valid create info; destroyed in `destroy`.
            let s = unsafe { d.create_sampler(info, None) }.ctx(format!("creating the {name}"))?;
            ctx.namer.name(s, name);
            Ok(s)
        };
        let clamp = vk::SamplerAddressMode::CLAMP_TO_EDGE;
        let base = vk::SamplerCreateInfo::default()
            .address_mode_u(clamp)
            .address_mode_v(clamp)
            .address_mode_w(clamp)
            .max_lod(0.0);
        self.linear = sampler(
            &base
                .mag_filter(vk::Filter::LINEAR)
                .min_filter(vk::Filter::LINEAR),
            "linear sampler",
        )?;
        self.nearest = sampler(&base, "nearest sampler")?;
        self.shadow_sampler = sampler(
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
        // The shadow map is sampled before its first pass: start it cleared.
        self.clear_shadow_map(ctx)?;

        let n = frames_in_flight as u32;
        let sizes = [
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(n),
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(2 * n),
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(4 * n),
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(n)
            .pool_sizes(&sizes);
        // SAFETY: valid create info; destroyed in `destroy`.
        self.pool =
            unsafe { d.create_descriptor_pool(&info, None) }.ctx("creating the descriptor pool")?;
        ctx.namer.name(self.pool, "frame descriptor pool");
        let size = std::mem::size_of::<FrameUniforms>() as u64;
        for i in 0..frames_in_flight {
            let uniforms = Buffer::new(
                ctx,
                size,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                MemoryLocation::CpuToGpu,
                &format!("frame uniforms {i}"),
            )?;
            let instance_bytes = (MAX_INSTANCES * PUSH_CONSTANTS_SIZE as usize) as u64;
            let instances = match Buffer::new(
                ctx,
                instance_bytes,
                vk::BufferUsageFlags::STORAGE_BUFFER,
                MemoryLocation::CpuToGpu,
                &format!("frame instances {i}"),
            ) {
                Ok(b) => b,
                Err(e) => {
                    // SAFETY: made just above; nothing refers to it yet.
                    unsafe { uniforms.destroy(ctx) };
                    return Err(e);
                }
            };
            let joint_bytes = (MAX_JOINTS * std::mem::size_of::<Mat4>()) as u64;
            let joints = match Buffer::new(
                ctx,
                joint_bytes,
                vk::BufferUsageFlags::STORAGE_BUFFER,
                MemoryLocation::CpuToGpu,
                &format!("frame joints {i}"),
            ) {
                Ok(b) => b,
                Err(e) => {
                    // SAFETY: made just above; nothing refers to them yet.
                    unsafe {
                        uniforms.destroy(ctx);
                        instances.destroy(ctx);
                    }
                    return Err(e);
                }
            };
            let layouts = [self.layouts.frame];
            let alloc = vk::DescriptorSetAllocateInfo::default()
                .descriptor_pool(self.pool)
                .set_layouts(&layouts);
            // SAFETY: the pool was sized for one set per frame in flight and the layouts are live.
            let set = match unsafe { d.allocate_descriptor_sets(&alloc) } {
                Ok(s) => s[0],
                Err(e) => {
                    // SAFETY: made just above; nothing refers to them yet.
                    unsafe {
                        uniforms.destroy(ctx);
                        instances.destroy(ctx);
                        joints.destroy(ctx);
                    }
                    return Err(e).ctx("allocating a frame descriptor set");
                }
            };
            ctx.namer.name(set, &format!("frame set {i}"));
            let buffer_info = [vk::DescriptorBufferInfo::default()
                .buffer(uniforms.raw)
                .range(size)];
            let instance_info = [vk::DescriptorBufferInfo::default()
                .buffer(instances.raw)
                .range(instance_bytes)];
            let joint_info = [vk::DescriptorBufferInfo::default()
                .buffer(joints.raw)
                .range(joint_bytes)];
            let noise_info = [vk::DescriptorImageInfo::default()
                .sampler(self.noise.sampler)
                .image_view(self.noise.image.view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
            let shadow_info = [vk::DescriptorImageInfo::default()
                .sampler(self.shadow_sampler)
                .image_view(self.shadow_map.view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
            let writes = [
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(0)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&buffer_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(1)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&noise_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(2)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&shadow_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(3)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(&instance_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(4)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(&joint_info),
            ];
            // SAFETY: the sets were just allocated and no submission uses them yet; the buffers
            // and images they name are owned by the renderer.
            unsafe { d.update_descriptor_sets(&writes, &[]) };
            let mut slot = FrameSlot {
                uniforms,
                instances,
                joints,
                set,
                meshes_bound: 0,
            };
            // SAFETY: no submission uses the new set yet.
            unsafe { slot.bind_meshes(ctx, &self.meshes) };
            self.slots.push(slot);
        }
        Ok(())
    }

    fn clear_shadow_map(&self, ctx: &Context) -> Result<()> {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let map = &self.shadow_map;
        ctx.submit_once("clearing the shadow map", |cmd| {
            map.transition(
                ctx,
                cmd,
                (P::CLEAR, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
            );
            let range = [super::memory::subresource(map.aspect)];
            // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
            unsafe {
                ctx.device.cmd_clear_depth_stencil_image(
                    cmd,
                    map.raw,
                    L::TRANSFER_DST_OPTIMAL,
                    &vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                    &range,
                )
            };
            map.transition(ctx, cmd, passes::shadow::SAMPLED);
        })
    }

    /// How many instances the last recorded frame drew in batches (0 when
    /// every draw was a single one).
    pub fn batched_instances(&self) -> usize {
        self.draws.instances.len()
    }

    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// The noise volume, for tests that read it back.
    pub fn noise_image(&self) -> &Image {
        &self.noise.image
    }

    /// The targets a frame of this size is drawn through.
    pub fn targets(&self, ctx: &Context, extent: vk::Extent2D, name: &str) -> Result<SceneTargets> {
        SceneTargets::new(
            ctx,
            &self.layouts,
            (self.linear, self.nearest),
            &TargetDesc {
                extent,
                samples: self.samples,
                hdr: self.settings.hdr,
                bloom: self.settings.bloom,
                output_format: self.output_format,
            },
            name,
        )
    }

    /// Uploads the scene's own meshes, when they are not the ones uploaded
    /// already (a pointer compare per mesh when they are). The old buffers
    /// wait in the deletion queue for the frames that use them.
    pub fn set_custom_meshes(&mut self, ctx: &Context, custom: &[Arc<CustomMesh>]) -> Result<()> {
        if self.meshes.holds(custom) {
            return Ok(());
        }
        let meshes = Meshes::new(ctx, custom, self.layouts.texture)?;
        let old = std::mem::replace(&mut self.meshes, meshes);
        self.forget_pictures();
        self.retire(ctx, Garbage::Meshes(Box::new(old)));
        Ok(())
    }

    /// Swaps a material shader's pipeline for one built from new fragment
    /// SPIR-V (a shader edited while the program runs). On failure the old
    /// pipeline keeps drawing; the old one is destroyed once every frame
    /// that used it has finished.
    pub fn replace_material(
        &mut self,
        ctx: &Context,
        shader: Shader,
        fragment: &[u8],
    ) -> Result<()> {
        let name = format!("{} (edited)", material_name(shader));
        let recipe = self.material_recipe(shader, &name, fragment);
        let pipeline = graphics_pipeline(ctx, self.layouts.pipeline, &recipe)?;
        let old = std::mem::replace(&mut self.pipelines.materials[shader as usize], pipeline);
        self.forget_pictures();
        self.retire(ctx, Garbage::Pipeline(old));
        Ok(())
    }

    /// The shadow map and the last picture were drawn with meshes or
    /// shaders that changed: the next frame draws them anew.
    fn forget_pictures(&mut self) {
        self.shown = None;
        self.progress = None;
        self.shadow_holds = None;
    }

    /// Queues `garbage` until the frames in flight now have finished (or
    /// destroys it at once when there are none).
    fn retire(&mut self, ctx: &Context, garbage: Garbage) {
        let waits: Vec<(usize, u64)> = (0..self.recorded.len())
            .filter(|&s| self.recorded[s] > self.finished[s])
            .map(|s| (s, self.recorded[s]))
            .collect();
        let r = Retired { garbage, waits };
        if r.waits.is_empty() {
            // SAFETY: no frame in flight was recorded with it (no waits).
            unsafe { Self::dispose(ctx, r.garbage) };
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
            unsafe { Self::dispose(ctx, r.garbage) };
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

    /// The device is idle: every frame has finished.
    pub fn device_idle(&mut self, ctx: &Context, _idle: &Idle) {
        self.finished.clone_from(&self.recorded);
        self.collect(ctx);
        if let Some(p) = &self.profiler {
            p.read_all(ctx);
        }
    }

    fn uniforms(
        &self,
        frame: &FrameParams,
        targets: &SceneTargets,
        out: &Output,
        band: Option<Band>,
    ) -> (FrameUniforms, Option<Mat4>) {
        let shadow = self
            .shadows_on(out)
            .then(|| shadow_matrix(frame.shot.light.position, frame.shot.bounds))
            .flatten();
        let (lo, hi) = frame.shot.bounds;
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1.0);
        // Fog begins past the far side of the scene and is full a few
        // scene-sizes out: the scene stays clear, the floor's far edge fades.
        let to_center = (center - frame.shot.eye).length();
        let fog = [
            to_center + radius * 0.6,
            to_center + radius * 3.0,
            self.settings.exposure,
            // Bloom reads the whole picture: only the last band has it.
            if self.bloom_on(out) && band.is_none_or(Band::last) {
                self.settings.bloom_strength * BLOOM_GAIN
            } else {
                0.0
            },
        ];
        let v = out.scene_rect();
        let o = out.viewport;
        // What the upscale reads: this frame's lowered picture, or (while
        // bands are drawn) the one kept from the last lowered frame.
        let l = match band {
            Some(_) => self.kept_lowered(targets, out).unwrap_or_default(),
            None => v,
        };
        let u = FrameUniforms {
            view: frame.shot.view.to_cols_array(),
            proj: frame.shot.proj.to_cols_array(),
            shadow: shadow.unwrap_or(Mat4::IDENTITY).to_cols_array(),
            inv_view_proj: (frame.shot.proj * frame.shot.view)
                .inverse()
                .to_cols_array(),
            camera_pos: frame.shot.eye.extend(1.0).into(),
            light_pos: frame
                .shot
                .light
                .position
                .extend(if shadow.is_some() { 1.0 } else { 0.0 })
                .into(),
            light_color: frame
                .shot
                .light
                .color
                .extend(if self.settings.dither { 1.0 } else { 0.0 })
                .into(),
            sky_zenith: frame.shot.sky.zenith.extend(1.0).into(),
            sky_horizon: frame
                .shot
                .sky
                .horizon
                .extend(if frame.shot.sky.floor.is_some() {
                    1.0
                } else {
                    0.0
                })
                .into(),
            ground: frame
                .shot
                .sky
                .ground
                .extend(frame.shot.sky.floor.unwrap_or(0.0))
                .into(),
            fog: if self.settings.sky {
                fog
            } else {
                // No sky: no fog toward it.
                [f32::MAX, f32::MAX, fog[2], fog[3]]
            },
            time: [
                frame.time,
                1.0 / SHADOW_SIZE as f32,
                targets.extent.width as f32,
                targets.extent.height as f32,
            ],
            viewport: [
                v.offset.x as f32,
                v.offset.y as f32,
                v.extent.width as f32,
                v.extent.height as f32,
            ],
            output: [
                o.offset.x as f32,
                o.offset.y as f32,
                o.extent.width as f32,
                o.extent.height as f32,
            ],
            lowered: [
                l.offset.x as f32,
                l.offset.y as f32,
                l.extent.width as f32,
                l.extent.height as f32,
            ],
        };
        (u, shadow)
    }

    /// Records one frame into `cmd`: every pass, into `out` through
    /// `targets` (the same size). The slot `finished` names is reused: the
    /// GPU is done with its last frame, so its uniforms, instances and
    /// timestamps are rewritten, and what it was the last to use may go.
    pub fn record(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        finished: Finished,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
    ) {
        let slot = finished.slot();
        self.finished[slot] = self.recorded[slot];
        self.serial += 1;
        self.recorded[slot] = self.serial;
        self.collect(ctx);
        // Only the tone map scales a smaller scene up: without HDR the scene
        // goes straight into the output, at its full size.
        let out = &Output {
            fidelity: Fidelity {
                scale: if self.settings.hdr {
                    out.fidelity.scale
                } else {
                    1.0
                },
                ..out.fidelity
            },
            ..*out
        };
        // The same picture as the last frame drawn into these targets: its
        // HDR picture (and bloom) are still there; only the tone map runs.
        let again = self.settings.hdr
            && self
                .shown
                .as_ref()
                .is_some_and(|s| s.matches(frame, out, targets, &self.settings));
        let band = (!again && self.settings.hdr && out.fidelity.banded())
            .then(|| self.next_band(frame, out, targets));
        if band.is_none() {
            self.progress = None;
        }
        let (uniforms, shadow) = self.uniforms(frame, targets, out, band);
        self.slots[slot]
            .uniforms
            .mapped_mut()
            .copy_from_slice(&uniforms.bytes());
        if let Some(p) = &self.profiler {
            p.begin(ctx, cmd, &finished);
        }
        if !again {
            self.build_draws(frame, out, shadow);
            // The batched draws read their instances when the frame runs,
            // after this copy (host writes before the submission are
            // visible to it).
            let bytes = self.draws.instances.as_flattened();
            self.slots[slot].instances.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
            let mapped = self.slots[slot].joints.mapped_mut();
            for (out, m) in mapped.chunks_exact_mut(64).zip(frame.joints) {
                for (o, f) in out.chunks_exact_mut(4).zip(m.to_cols_array()) {
                    o.copy_from_slice(&f.to_ne_bytes());
                }
            }
        }
        // SAFETY: this slot's last frame finished (record's contract).
        unsafe { self.slots[slot].bind_meshes(ctx, &self.meshes) };
        // The shadow map holds what these casters cast from this light.
        let redraw_shadow = !again
            && shadow.is_some_and(|m| {
                let k = &mut self.shadow_holds;
                let same = k.as_ref().is_some_and(|k| {
                    k.matrix == m
                        && k.joints == frame.joints
                        && k.items == self.draws.shadow
                        && k.instances == self.draws.instances[self.draws.shadow_instances.clone()]
                });
                if !same {
                    let held = k.get_or_insert_with(ShadowHolds::default);
                    held.matrix = m;
                    held.joints.clear();
                    held.joints.extend_from_slice(frame.joints);
                    held.items.clone_from(&self.draws.shadow);
                    held.instances.clear();
                    held.instances.extend_from_slice(
                        &self.draws.instances[self.draws.shadow_instances.clone()],
                    );
                }
                !same
            });
        let rec = Recorder {
            ctx,
            cmd,
            layouts: &self.layouts,
            pipelines: &self.pipelines,
            meshes: &self.meshes,
            frame_set: self.slots[slot].set,
            profiler: self.profiler.as_ref(),
        };
        let draws = &self.draws;
        let scene_rect = out.scene_rect();
        let last = band.is_none_or(Band::last);
        // The rows of the targets this frame draws (all of them, unbanded).
        let area = band.map(|b| {
            rows_of(
                vk::Rect2D::default().extent(targets.extent),
                b.rows(targets.extent.height, false),
            )
        });
        if redraw_shadow {
            passes::shadow::record(&rec, &self.shadow_map, &draws.shadow);
        }
        if !again {
            let scene = passes::scene::SceneDesc {
                clear: frame.shot.clear,
                sky: self.settings.sky,
                keep_depth: !draws.volume.is_empty(),
                items: &draws.scene,
                rect: scene_rect,
                band: area,
                keep_bands: band.is_some_and(|b| b.index > 0),
            };
            passes::scene::record(&rec, targets, out, &scene);
            if !draws.volume.is_empty() {
                let within = area.map_or(scene_rect, |a| {
                    rows_of(
                        scene_rect,
                        (a.offset.y as u32, a.offset.y as u32 + a.extent.height),
                    )
                });
                if within.extent.height > 0 {
                    passes::volume::record(&rec, targets, out, scene_rect, within, &draws.volume);
                }
            }
            if self.bloom_on(out) && last {
                passes::bloom::record(&rec, targets);
            }
        }
        if self.settings.hdr {
            match band.filter(|b| !b.last()) {
                // The bands so far, over the last lowered picture.
                Some(b) => {
                    let done = rows_of(out.viewport, b.rows(targets.extent.height, true));
                    let kept = self.kept_lowered(targets, out).is_some();
                    passes::tonemap::record_partial(&rec, targets, out, done, kept);
                }
                None => passes::tonemap::record(&rec, targets, out),
            }
            if scene_rect != out.viewport {
                self.lowered_kept = Some((targets.id, out.viewport, scene_rect));
            }
        }
        if !self.settings.hdr {
            self.shown = None;
        } else if !again && last {
            Shown::remember(&mut self.shown, frame, out, targets, &self.settings);
            self.progress = None;
        }
    }

    /// The band a banded frame draws: the next of the picture in progress
    /// when this frame is that picture, else the first of a new one (the
    /// targets' earlier bands are of another picture).
    fn next_band(&mut self, frame: &FrameParams, out: &Output, targets: &SceneTargets) -> Band {
        let s = &self.settings;
        let going = self
            .progress
            .take()
            .filter(|p| p.of.matches(frame, out, targets, s) && p.done < p.bands);
        let mut p = going.unwrap_or_else(|| {
            let mut of = None;
            Shown::remember(&mut of, frame, out, targets, s);
            Progress {
                of: of.expect("remembered"),
                bands: out.fidelity.bands,
                done: 0,
            }
        });
        let band = Band {
            index: p.done,
            of: p.bands,
        };
        p.done += 1;
        // The targets hold part of a picture: not the last one shown.
        self.shown = None;
        self.progress = Some(p);
        band
    }

    /// The last lowered picture's rectangle, if it is in these targets for
    /// this viewport.
    fn kept_lowered(&self, targets: &SceneTargets, out: &Output) -> Option<vk::Rect2D> {
        self.lowered_kept
            .filter(|&(id, viewport, _)| id == targets.id && viewport == out.viewport)
            .map(|(.., rect)| rect)
    }

    /// How far the picture being drawn band by band got: (bands drawn,
    /// bands), while one is.
    pub fn refining(&self) -> Option<(u32, u32)> {
        self.progress.as_ref().map(|p| (p.done, p.bands))
    }

    /// Whether this frame casts shadows: the settings have them and the
    /// output's fidelity keeps them.
    fn shadows_on(&self, out: &Output) -> bool {
        self.settings.shadows && out.fidelity.shadows
    }

    /// Whether this frame blooms: the settings have it and the fidelity
    /// keeps it, at full scale (the chain reads the whole picture).
    fn bloom_on(&self, out: &Output) -> bool {
        self.settings.bloom && out.fidelity.bloom && out.fidelity.scale >= 1.0
    }

    /// The frame's draw list: the shadow casters seen by the light (when
    /// there is a shadow map), the scene's and the volumes' seen by the camera.
    fn build_draws(&mut self, frame: &FrameParams, out: &Output, shadow: Option<Mat4>) {
        let s = self.settings;
        let v = out.scene_rect().extent;
        let camera = PassView {
            frustum: s
                .cull
                .then(|| Frustum::new(frame.shot.proj * frame.shot.view)),
            lod: s.lod.then(|| {
                LodView::new(
                    frame.shot.view,
                    frame.shot.proj,
                    v.width as f32,
                    v.height as f32,
                )
            }),
            no_finer_than: None,
        };
        let draws = &mut self.draws;
        draws.clear();
        if let Some(shadow) = shadow {
            // The casters' detail is what the shadow map sees of them, at
            // its own resolution.
            let light_lod = s
                .lod
                .then(|| shadow_view(frame.shot.light.position, frame.shot.bounds))
                .flatten();
            let light = PassView {
                frustum: s.cull.then(|| Frustum::new(shadow)),
                lod: light_lod.map(|(view, proj)| {
                    LodView::new(view, proj, SHADOW_SIZE as f32, SHADOW_SIZE as f32)
                }),
                no_finer_than: camera.lod,
            };
            draws.add_pass(
                PassKind::Shadow,
                frame.draws,
                &self.meshes,
                &light,
                s.instancing,
            );
        }
        draws.add_pass(
            PassKind::Scene,
            frame.draws,
            &self.meshes,
            &camera,
            s.instancing,
        );
        draws.add_pass(
            PassKind::Volume,
            frame.draws,
            &self.meshes,
            &camera,
            s.instancing,
        );
    }

    /// Turns on GPU timestamps per pass (see [`Renderer::pass_times`]).
    pub fn enable_profiling(&mut self, ctx: &Context) -> Result<()> {
        if self.profiler.is_none() {
            self.profiler = Some(Profiler::new(ctx, self.slots.len())?);
        }
        Ok(())
    }

    /// GPU time per pass of the finished frames, when profiling (frames
    /// still running count once they finish).
    pub fn pass_times(&self, ctx: &Context) -> Option<PassTimes> {
        self.profiler.as_ref().map(|p| {
            p.read_all(ctx);
            p.times()
        })
    }

    /// Forgets the pass times measured so far (e.g. the warm-up frames).
    pub fn reset_pass_times(&self) {
        if let Some(p) = &self.profiler {
            p.reset();
        }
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
            for r in self.retired {
                Self::dispose(ctx, r.garbage);
            }
            for p in self.pipelines.all() {
                ctx.device.destroy_pipeline(p, None);
            }
            ctx.device.destroy_descriptor_pool(self.pool, None);
            for s in [self.shadow_sampler, self.linear, self.nearest] {
                ctx.device.destroy_sampler(s, None);
            }
            for s in self.slots {
                s.uniforms.destroy(ctx);
                s.instances.destroy(ctx);
                s.joints.destroy(ctx);
            }
            self.shadow_map.destroy(ctx);
            self.layouts.destroy(ctx);
            self.noise.destroy(ctx);
            self.meshes.destroy(ctx);
        }
    }
}
