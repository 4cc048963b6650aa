//! Records the passes of one frame. Knows nothing of keyframes: it draws a
//! flat list of [`Draw`]s with a camera, a light, a sky and a shader time.
//!
//! The passes, each one a [`Settings`] switch:
//! 1. shadows: the meshes' depth seen from the point light, into a spot
//!    shadow map aimed at the scene's bounds;
//! 2. the scene: every mesh (push constants: model matrix and parameters),
//!    lit with hemisphere ambient and the shadowed light, then the sky
//!    behind them, into a multisampled HDR target resolved at the end (or
//!    straight into the output, without HDR);
//! 3. volumetric flames, added onto the resolved picture, clipped by its depth;
//! 4. bloom: the picture's emission, blurred down and back up (compute);
//! 5. tone mapping (PBR Neutral) with exposure, into the sRGB output.

use std::cell::RefCell;
use std::sync::Arc;

use ash::vk;
use glam::{Mat4, Vec3};
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::cull::{Frustum, LodView, world_sphere};
use super::error::{Context as _, Result};
use super::layout::{FrameUniforms, PUSH_CONSTANTS_SIZE, PushConstants};
use super::memory::{Buffer, Image, ImageDesc, Use, image_barrier};
use super::mesh::{MeshRange, Meshes};
use super::noise::NoiseVolume;
use super::pipeline::{
    BLOOM_PUSH_SIZE, Layouts, PassFormat, Recipe, compute_pipeline, graphics_pipeline,
    graphics_pipelines, material_name,
};
use super::shaders;
use super::targets::{DEPTH_FORMAT, HDR_FORMAT, SceneTargets, TargetDesc};
use crate::geometry::CustomMesh;
use crate::material::{Material, Shader, ShapeRef};

/// What one pass may skip (outside `frustum`) or coarsen (by `lod`, then
/// `coarser` levels more for a shape already coarsened).
#[derive(Clone, Copy, Debug)]
struct PassView {
    frustum: Option<Frustum>,
    lod: Option<LodView>,
    coarser: usize,
}

/// One mesh to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draw {
    pub model: Mat4,
    pub mesh: ShapeRef,
    pub material: Material,
    pub mark: Mark,
}

/// How the editor marks a draw; renders have none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mark {
    #[default]
    None = 0,
    /// Under the cursor.
    Hover = 1,
    Selected = 2,
    /// An onion-skin copy at another keyframe.
    Ghost = 3,
}

/// The point light: where, and its colour times its intensity (linear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub position: Vec3,
    pub color: Vec3,
}

/// The sky's colours (linear): straight up, at the horizon, below it; and
/// the height of an endless floor in the ground's colour, if there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Vec3,
    pub horizon: Vec3,
    pub ground: Vec3,
    pub floor: Option<f32>,
}

/// Everything one frame needs besides the target.
#[derive(Clone, Copy, Debug)]
pub struct FrameParams<'a> {
    pub view: Mat4,
    pub proj: Mat4,
    pub eye: Vec3,
    pub light: Light,
    pub sky: Sky,
    /// The scene's bounds over the whole animation: the shadow map is aimed
    /// at them, and fog starts beyond them.
    pub bounds: (Vec3, Vec3),
    /// Shader time in seconds.
    pub time: f32,
    /// The background when the sky is off (linear RGBA).
    pub clear: [f32; 4],
    pub draws: &'a [Draw],
}

/// What the renderer does; each switch is one feature, for measuring what
/// it costs. [`Settings::PLAIN`] is the first renderer: one sample, straight
/// into the sRGB output, a flat background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// MSAA samples asked for; the device's best at or below it is used.
    pub samples: u32,
    /// Render in floating point and tone-map (else straight into the output).
    pub hdr: bool,
    pub shadows: bool,
    /// Needs `hdr`.
    pub bloom: bool,
    /// A gradient sky behind the scene (else a flat colour).
    pub sky: bool,
    pub exposure: f32,
    pub bloom_strength: f32,
    /// Dither the tone-mapped picture (against banding in gradients).
    pub dither: bool,
    /// Skip draws whose bounding sphere is outside the view (or, for the
    /// shadow map, outside the light's view): the same picture, cheaper.
    pub cull: bool,
    /// Draw curved shapes that are small on screen with fewer segments, at
    /// most [`super::cull::LOD_MAX_ERROR_PX`] off their true outline.
    pub lod: bool,
    /// Draw runs of lambert nodes (and shadow casters) that share a mesh as
    /// one instanced draw, their model matrices and parameters read from the
    /// frame's instance buffer: the same picture, far fewer draws.
    pub instancing: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            samples: 4,
            hdr: true,
            shadows: true,
            bloom: true,
            sky: true,
            exposure: 1.0,
            bloom_strength: 0.08,
            dither: true,
            cull: true,
            lod: true,
            instancing: true,
        }
    }
}

impl Settings {
    pub const PLAIN: Settings = Settings {
        samples: 1,
        hdr: false,
        shadows: false,
        bloom: false,
        sky: false,
        exposure: 1.0,
        bloom_strength: 0.0,
        dither: false,
        cull: true,
        lod: true,
        instancing: true,
    };
}

/// Background when the sky is off, and around the view in the window.
pub const CLEAR: [f32; 4] = [0.02, 0.022, 0.03, 1.0];
/// Shadow map size (square).
pub const SHADOW_SIZE: u32 = 2048;

/// Where a frame ends up: a colour view the caller put into
/// COLOR_ATTACHMENT_OPTIMAL; the renderer leaves it there, written.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    pub view: vk::ImageView,
    /// The whole image, all of which is cleared.
    pub extent: vk::Extent2D,
    /// Where the scene is drawn (the window leaves room for its panels).
    pub viewport: vk::Rect2D,
}

impl Output {
    /// Drawing into all of the image.
    pub fn full(view: vk::ImageView, extent: vk::Extent2D) -> Self {
        Output {
            view,
            extent,
            viewport: vk::Rect2D::default().extent(extent),
        }
    }
}

struct FrameSlot {
    uniforms: Buffer,
    /// Model matrices and parameters of batched draws (as push constants).
    instances: Buffer,
    set: vk::DescriptorSet,
}

/// Instances a frame's batched draws may hold; runs beyond it are drawn one
/// by one.
const MAX_INSTANCES: usize = 65_536;

/// Draws recorded as one when they may be (see `Renderer::draw_meshes`).
struct Run {
    pipeline: vk::Pipeline,
    cull: vk::CullModeFlags,
    range: MeshRange,
    batchable: bool,
}

impl Run {
    fn joins(&self, pipeline: vk::Pipeline, cull: vk::CullModeFlags, r: &MeshRange) -> bool {
        self.pipeline == pipeline
            && self.cull == cull
            && self.range.first_index == r.first_index
            && self.range.index_count == r.index_count
            && self.range.vertex_offset == r.vertex_offset
    }
}

/// Pipelines, in one list so that creating and destroying them is one loop.
struct Pipelines {
    /// One per `Shader::ALL`: the scene pass's (the flame's: its own pass).
    materials: Vec<vk::Pipeline>,
    sky: vk::Pipeline,
    shadow: vk::Pipeline,
    tonemap: vk::Pipeline,
    bloom: vk::Pipeline,
}

impl Pipelines {
    fn all(&self) -> impl Iterator<Item = vk::Pipeline> + '_ {
        self.materials
            .iter()
            .copied()
            .chain([self.sky, self.shadow, self.tonemap, self.bloom])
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
    noise: NoiseVolume,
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
    /// previous frame is known finished when the slot is recorded again (the
    /// caller waited for its fence) or when the device is idle.
    serial: u64,
    recorded: Vec<u64>,
    finished: Vec<u64>,
    retired: Vec<Retired>,
    /// The instances of the frame being recorded, copied into its slot's
    /// instance buffer when the recording is done.
    batch: RefCell<Vec<[u8; PUSH_CONSTANTS_SIZE as usize]>>,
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
    Some(proj * view)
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
        let meshes = Meshes::new(ctx, &[])?;
        let noise = match NoiseVolume::new(ctx) {
            Ok(n) => n,
            Err(e) => {
                meshes.destroy(ctx);
                return Err(e);
            }
        };
        let layouts = match Layouts::new(ctx) {
            Ok(l) => l,
            Err(e) => {
                meshes.destroy(ctx);
                noise.destroy(ctx);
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
                meshes.destroy(ctx);
                noise.destroy(ctx);
                layouts.destroy(ctx);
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
            batch: RefCell::new(Vec::new()),
        };
        match r.finish(ctx, frames_in_flight) {
            Ok(()) => Ok(r),
            Err(e) => {
                r.destroy(ctx);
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
        if shader == Shader::Flame {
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
        recipes.push(Recipe {
            name: "tone mapping",
            vertex: shaders::FULLSCREEN_VERT,
            fragment: Some(shaders::TONEMAP_FRAG),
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
        let mut made = graphics_pipelines(ctx, self.layouts.pipeline, &recipes)?;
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
                .descriptor_count(n),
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
                    uniforms.destroy(ctx);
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
                    uniforms.destroy(ctx);
                    instances.destroy(ctx);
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
            ];
            // SAFETY: the sets were just allocated and no submission uses them yet; the buffers
            // and images they name are owned by the renderer.
            unsafe { d.update_descriptor_sets(&writes, &[]) };
            self.slots.push(FrameSlot {
                uniforms,
                instances,
                set,
            });
        }
        Ok(())
    }

    fn clear_shadow_map(&self, ctx: &Context) -> Result<()> {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let image = self.shadow_map.raw;
        ctx.submit_once("clearing the shadow map", |cmd| {
            let depth = vk::ImageAspectFlags::DEPTH;
            image_barrier(
                ctx,
                cmd,
                image,
                depth,
                (P::NONE, A::NONE, L::UNDEFINED),
                (P::CLEAR, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
            );
            let range = [super::memory::subresource(depth)];
            // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
            unsafe {
                ctx.device.cmd_clear_depth_stencil_image(
                    cmd,
                    image,
                    L::TRANSFER_DST_OPTIMAL,
                    &vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                    &range,
                )
            };
            image_barrier(
                ctx,
                cmd,
                image,
                depth,
                (P::CLEAR, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
                (
                    P::FRAGMENT_SHADER,
                    A::SHADER_READ,
                    L::SHADER_READ_ONLY_OPTIMAL,
                ),
            );
        })
    }

    /// How many instances the last recorded frame drew in batches (0 when
    /// every draw was a single one).
    pub fn batched_instances(&self) -> usize {
        self.batch.borrow().len()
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
        let meshes = Meshes::new(ctx, custom)?;
        let old = std::mem::replace(&mut self.meshes, meshes);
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
        self.retire(ctx, Garbage::Pipeline(old));
        Ok(())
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
            Self::dispose(ctx, r.garbage);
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
            Self::dispose(ctx, r.garbage);
        }
    }

    fn dispose(ctx: &Context, garbage: Garbage) {
        match garbage {
            // SAFETY: no frame in flight uses it (the deletion queue waited).
            Garbage::Pipeline(p) => unsafe { ctx.device.destroy_pipeline(p, None) },
            Garbage::Meshes(m) => m.destroy(ctx),
        }
    }

    /// The caller waited for the device: every frame has finished.
    pub fn device_idle(&mut self, ctx: &Context) {
        self.finished.clone_from(&self.recorded);
        self.collect(ctx);
    }

    fn uniforms(
        &self,
        frame: &FrameParams,
        targets: &SceneTargets,
        out: &Output,
    ) -> (FrameUniforms, Option<Mat4>) {
        let shadow = self
            .settings
            .shadows
            .then(|| shadow_matrix(frame.light.position, frame.bounds))
            .flatten();
        let (lo, hi) = frame.bounds;
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1.0);
        // Fog begins past the far side of the scene and is full a few
        // scene-sizes out: the scene stays clear, the floor's far edge fades.
        let to_center = (center - frame.eye).length();
        let fog = [
            to_center + radius * 0.6,
            to_center + radius * 3.0,
            self.settings.exposure,
            if self.settings.bloom {
                self.settings.bloom_strength
            } else {
                0.0
            },
        ];
        let v = out.viewport;
        let u = FrameUniforms {
            view: frame.view.to_cols_array(),
            proj: frame.proj.to_cols_array(),
            shadow: shadow.unwrap_or(Mat4::IDENTITY).to_cols_array(),
            inv_view_proj: (frame.proj * frame.view).inverse().to_cols_array(),
            camera_pos: frame.eye.extend(1.0).into(),
            light_pos: frame
                .light
                .position
                .extend(if shadow.is_some() { 1.0 } else { 0.0 })
                .into(),
            light_color: frame
                .light
                .color
                .extend(if self.settings.dither { 1.0 } else { 0.0 })
                .into(),
            sky_zenith: frame.sky.zenith.extend(1.0).into(),
            sky_horizon: frame
                .sky
                .horizon
                .extend(if frame.sky.floor.is_some() { 1.0 } else { 0.0 })
                .into(),
            ground: frame
                .sky
                .ground
                .extend(frame.sky.floor.unwrap_or(0.0))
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
        };
        (u, shadow)
    }

    /// Records one frame into `cmd`: every pass, into `out` through
    /// `targets` (the same size). `slot` picks the uniform buffer; the caller
    /// guarantees the GPU is done with that slot's previous frame.
    pub fn record(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        slot: usize,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
    ) {
        // The slot's previous frame has finished (the caller's promise).
        self.finished[slot] = self.recorded[slot];
        self.serial += 1;
        self.recorded[slot] = self.serial;
        self.collect(ctx);
        let (uniforms, shadow) = self.uniforms(frame, targets, out);
        self.slots[slot]
            .uniforms
            .mapped_mut()
            .copy_from_slice(&uniforms.bytes());
        let set = self.slots[slot].set;
        self.batch.get_mut().clear();
        let camera = self.pass_view(frame.proj * frame.view, frame, out);
        if let Some(shadow) = shadow {
            let light = PassView {
                frustum: self.settings.cull.then(|| Frustum::new(shadow)),
                // A shape small enough on screen to be coarsened casts a
                // shadow as small: one level coarser still, which halves
                // the shadow pass's triangles in big scenes. A shape at
                // full detail (every one in the examples) casts its own.
                lod: camera.lod,
                coarser: 1,
            };
            self.shadow_pass(ctx, cmd, set, frame, &light);
        }
        self.scene_pass(ctx, cmd, set, targets, out, frame);
        let flames = frame
            .draws
            .iter()
            .any(|d| d.material.shader == Shader::Flame);
        if flames {
            self.flame_pass(ctx, cmd, set, targets, out, frame);
        }
        if self.settings.hdr {
            if self.settings.bloom {
                self.bloom_pass(ctx, cmd, targets);
            }
            self.tonemap_pass(ctx, cmd, set, targets, out);
        }
        // The batched draws read their instances when the frame runs, after
        // this copy (host writes before the submission are visible to it).
        let batch = self.batch.get_mut();
        let bytes = batch.as_flattened();
        self.slots[slot].instances.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
    }

    /// What a pass drawn through `view_proj` may skip or coarsen, as the
    /// settings say.
    fn pass_view(&self, view_proj: Mat4, frame: &FrameParams, out: &Output) -> PassView {
        let v = out.viewport.extent;
        PassView {
            frustum: self.settings.cull.then(|| Frustum::new(view_proj)),
            lod: self
                .settings
                .lod
                .then(|| LodView::new(frame.view, frame.proj, v.width as f32, v.height as f32)),
            coarser: 0,
        }
    }

    fn viewport_state(&self, ctx: &Context, cmd: vk::CommandBuffer, rect: vk::Rect2D) {
        let viewport = vk::Viewport {
            x: rect.offset.x as f32,
            y: rect.offset.y as f32,
            width: rect.extent.width as f32,
            height: rect.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: recording.
        unsafe {
            ctx.device.cmd_set_viewport(cmd, 0, &[viewport]);
            ctx.device.cmd_set_scissor(cmd, 0, &[rect]);
        }
    }

    fn bind_sets(&self, ctx: &Context, cmd: vk::CommandBuffer, sets: &[vk::DescriptorSet]) {
        // SAFETY: recording; the sets outlive the submission.
        unsafe {
            ctx.device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layouts.pipeline,
                0,
                sets,
                &[],
            )
        };
    }

    /// Draws `draws` (those `keep` accepts) with their pipelines (or with
    /// `only`), cull mode and push constants.
    fn draw_meshes(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        draws: &[Draw],
        keep: impl Fn(&Draw) -> bool,
        only: Option<vk::Pipeline>,
        pass: &PassView,
    ) {
        let d = &ctx.device;
        // SAFETY: recording; every bound object outlives the submission.
        // (This holds for every unsafe block of this function.)
        unsafe {
            d.cmd_bind_vertex_buffers(cmd, 0, &[self.meshes.vertices.raw], &[0]);
            d.cmd_bind_index_buffer(cmd, self.meshes.indices.raw, 0, vk::IndexType::UINT32);
        }
        let mut bound: Option<vk::Pipeline> = None;
        let mut cull: Option<vk::CullModeFlags> = None;
        // Consecutive draws of one pipeline, cull mode and mesh range that
        // may share a draw: lambert nodes (their shading reads nothing but
        // the instance) and every shadow caster (depth only).
        let mut run: Option<Run> = None;
        // The open run's push constants; reused, so a pass allocates once.
        let mut items: Vec<[u8; PUSH_CONSTANTS_SIZE as usize]> = Vec::new();
        let mut batch = self.batch.borrow_mut();
        let batched = PushConstants::batched().bytes();
        let mut flush = |run: &Run, items: &mut Vec<_>, batch: &mut Vec<_>| {
            if bound != Some(run.pipeline) {
                // SAFETY: `cmd` is recording; the pipeline is owned by the renderer and retired
                // only after frames using it finish.
                unsafe { d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, run.pipeline) };
                bound = Some(run.pipeline);
            }
            if cull != Some(run.cull) {
                // SAFETY: `cmd` is recording and the pipelines declare cull mode dynamic.
                unsafe { d.cmd_set_cull_mode(cmd, run.cull) };
                cull = Some(run.cull);
            }
            let r = run.range;
            let n = items.len();
            // One instanced draw when the run has several and they fit the
            // frame's buffer: a model matrix with [3][3] = 0 tells the vertex
            // shaders to read instance `first + i` (instance.glsl). Else a
            // draw each, from its push constants.
            let one_draw = n > 1 && batch.len() + n <= MAX_INSTANCES;
            let first = batch.len() as u32;
            if one_draw {
                batch.extend_from_slice(items);
            }
            let draws = if one_draw { &[batched][..] } else { &items[..] };
            let (count, first) = if one_draw { (n as u32, first) } else { (1, 0) };
            for push in draws {
                // SAFETY: `cmd` is recording; the push range lies within the layout's 128
                // bytes (checked in layout.rs); the range `r` lies within the bound index and
                // vertex buffers, and the instances within the frame's instance buffer, all of
                // which outlive the submission.
                unsafe {
                    d.cmd_push_constants(
                        cmd,
                        self.layouts.pipeline,
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                        0,
                        push,
                    );
                    d.cmd_draw_indexed(
                        cmd,
                        r.index_count,
                        count,
                        r.first_index,
                        r.vertex_offset,
                        first,
                    );
                }
            }
            items.clear();
        };
        for draw in draws.iter().filter(|d| keep(d)) {
            // A flame fills its node's box, whatever the node's shape.
            let mesh = if draw.material.shader == Shader::Flame {
                crate::material::Shape::Cube.into()
            } else {
                draw.mesh
            };
            let Some(full) = self.meshes.range(mesh) else {
                continue; // a custom mesh not uploaded: nothing to draw
            };
            let (center, radius) = world_sphere(&draw.model, Vec3::ZERO, full.radius);
            if pass.frustum.is_some_and(|f| !f.sees(center, radius)) {
                continue;
            }
            let r = match pass.lod {
                Some(lod) if draw.material.shader != Shader::Flame => self
                    .meshes
                    .range_at(mesh, {
                        let level = lod.level(center, radius);
                        if level > 0 { level + pass.coarser } else { 0 }
                    })
                    .unwrap_or(full),
                _ => full,
            };
            let p = only.unwrap_or(self.pipelines.materials[draw.material.shader as usize]);
            // The flame draws its box's far side; planes and open meshes
            // both sides; closed shapes only the sides facing the eye.
            let want = if draw.material.shader == Shader::Flame && only.is_none() {
                vk::CullModeFlags::FRONT
            } else if r.two_sided || only.is_some() {
                vk::CullModeFlags::NONE
            } else {
                vk::CullModeFlags::BACK
            };
            let push = PushConstants::new(draw.model, &draw.material.params, draw.mark).bytes();
            let batchable = self.settings.instancing
                && (only.is_some() || draw.material.shader == Shader::Lambert);
            let joins = run
                .as_ref()
                .is_some_and(|open| batchable && open.batchable && open.joins(p, want, &r));
            if !joins {
                if let Some(done) = &run {
                    flush(done, &mut items, &mut batch);
                }
                run = Some(Run {
                    pipeline: p,
                    cull: want,
                    range: r,
                    batchable,
                });
            }
            items.push(push);
        }
        if let Some(done) = &run {
            flush(done, &mut items, &mut batch);
        }
    }

    fn shadow_pass(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        frame: &FrameParams,
        pass: &PassView,
    ) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let depth = vk::ImageAspectFlags::DEPTH;
        let tests = P::EARLY_FRAGMENT_TESTS | P::LATE_FRAGMENT_TESTS;
        image_barrier(
            ctx,
            cmd,
            self.shadow_map.raw,
            depth,
            (P::FRAGMENT_SHADER, A::NONE, L::UNDEFINED),
            (
                tests,
                A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                L::DEPTH_ATTACHMENT_OPTIMAL,
            ),
        );
        let size = vk::Extent2D {
            width: SHADOW_SIZE,
            height: SHADOW_SIZE,
        };
        let attachment = vk::RenderingAttachmentInfo::default()
            .image_view(self.shadow_map.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(size))
            .layer_count(1)
            .depth_attachment(&attachment);
        // SAFETY: recording.
        // (This holds for every unsafe block of this function.)
        unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
        self.viewport_state(ctx, cmd, vk::Rect2D::default().extent(size));
        self.bind_sets(ctx, cmd, &[set]);
        // Slope-scaled bias against acne; the receivers add a normal offset.
        // SAFETY: `cmd` is recording and the shadow pipeline declares depth bias dynamic.
        unsafe { ctx.device.cmd_set_depth_bias(cmd, 1.25, 0.0, 2.0) };
        let casts = |d: &Draw| d.material.shader != Shader::Flame && d.mark != Mark::Ghost;
        self.draw_meshes(
            ctx,
            cmd,
            frame.draws,
            casts,
            Some(self.pipelines.shadow),
            pass,
        );
        // SAFETY: `cmd` is recording inside the rendering begun above.
        unsafe { ctx.device.cmd_end_rendering(cmd) };
        image_barrier(
            ctx,
            cmd,
            self.shadow_map.raw,
            depth,
            (
                tests,
                A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                L::DEPTH_ATTACHMENT_OPTIMAL,
            ),
            (
                P::FRAGMENT_SHADER,
                A::SHADER_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
    }

    /// Where the scene pass's single-sample colour goes: the HDR picture, or
    /// the output itself.
    fn resolved_view(&self, targets: &SceneTargets, out: &Output) -> vk::ImageView {
        if self.settings.hdr {
            targets.hdr.view
        } else {
            out.view
        }
    }

    fn scene_pass(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
    ) {
        let pass = &self.pass_view(frame.proj * frame.view, frame, out);
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let color = vk::ImageAspectFlags::COLOR;
        let depth = vk::ImageAspectFlags::DEPTH;
        // Whatever the last frame left in the shared targets is discarded,
        // after all earlier work on them.
        let before: Use = (P::ALL_COMMANDS, A::MEMORY_WRITE, L::UNDEFINED);
        let attachment_rw = A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE;
        let as_color: Use = (
            P::COLOR_ATTACHMENT_OUTPUT,
            attachment_rw,
            L::COLOR_ATTACHMENT_OPTIMAL,
        );
        let tests = P::EARLY_FRAGMENT_TESTS | P::LATE_FRAGMENT_TESTS;
        let as_depth: Use = (
            tests | P::COLOR_ATTACHMENT_OUTPUT,
            A::DEPTH_STENCIL_ATTACHMENT_READ
                | A::DEPTH_STENCIL_ATTACHMENT_WRITE
                | A::COLOR_ATTACHMENT_READ,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        );
        if let Some(m) = &targets.msaa_color {
            image_barrier(ctx, cmd, m.raw, color, before, as_color);
        }
        if self.settings.hdr {
            image_barrier(ctx, cmd, targets.hdr.raw, color, before, as_color);
        }
        image_barrier(ctx, cmd, targets.depth.raw, depth, before, as_depth);
        if let Some(r) = &targets.depth_resolved {
            // Resolves are written in the colour output stage, as colour writes.
            image_barrier(
                ctx,
                cmd,
                r.raw,
                depth,
                before,
                (
                    P::COLOR_ATTACHMENT_OUTPUT,
                    A::COLOR_ATTACHMENT_WRITE,
                    L::DEPTH_ATTACHMENT_OPTIMAL,
                ),
            );
        }
        let clear = vk::ClearValue {
            color: vk::ClearColorValue {
                float32: frame.clear,
            },
        };
        let single = self.resolved_view(targets, out);
        let mut color_attachment = vk::RenderingAttachmentInfo::default()
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .clear_value(clear);
        color_attachment = match &targets.msaa_color {
            Some(m) => color_attachment
                .image_view(m.view)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                .resolve_image_view(single)
                .resolve_image_layout(L::COLOR_ATTACHMENT_OPTIMAL),
            None => color_attachment
                .image_view(single)
                .store_op(vk::AttachmentStoreOp::STORE),
        };
        let mut depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(targets.depth.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        depth_attachment = match &targets.depth_resolved {
            Some(r) => depth_attachment
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .resolve_mode(vk::ResolveModeFlags::SAMPLE_ZERO)
                .resolve_image_view(r.view)
                .resolve_image_layout(L::DEPTH_ATTACHMENT_OPTIMAL),
            None => depth_attachment.store_op(vk::AttachmentStoreOp::STORE),
        };
        let colors = [color_attachment];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(targets.extent))
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth_attachment);
        // SAFETY: recording.
        // (This holds for every unsafe block of this function.)
        unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
        self.viewport_state(ctx, cmd, out.viewport);
        self.bind_sets(ctx, cmd, &[set]);
        self.draw_meshes(
            ctx,
            cmd,
            frame.draws,
            |d| d.material.shader != Shader::Flame,
            None,
            pass,
        );
        if self.settings.sky {
            // SAFETY: `cmd` is recording inside the scene rendering; the sky pipeline is owned by
            // the renderer and draws a vertex-less triangle.
            unsafe {
                ctx.device.cmd_bind_pipeline(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.pipelines.sky,
                );
                ctx.device.cmd_set_cull_mode(cmd, vk::CullModeFlags::NONE);
                ctx.device.cmd_draw(cmd, 3, 1, 0, 0);
            }
        }
        // SAFETY: `cmd` is recording inside the rendering begun above.
        unsafe { ctx.device.cmd_end_rendering(cmd) };
    }

    fn flame_pass(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
    ) {
        let pass = &self.pass_view(frame.proj * frame.view, frame, out);
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let depth = targets.sampled_depth();
        // The depth was written by the tests (one sample) or by the resolve.
        let written = if targets.depth_resolved.is_some() {
            (P::COLOR_ATTACHMENT_OUTPUT, A::COLOR_ATTACHMENT_WRITE)
        } else {
            (
                P::EARLY_FRAGMENT_TESTS | P::LATE_FRAGMENT_TESTS,
                A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            )
        };
        image_barrier(
            ctx,
            cmd,
            depth.raw,
            vk::ImageAspectFlags::DEPTH,
            (written.0, written.1, L::DEPTH_ATTACHMENT_OPTIMAL),
            (
                P::FRAGMENT_SHADER,
                A::SHADER_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
        // The picture the scene pass wrote is read and added to.
        let memory = [vk::MemoryBarrier2::default()
            .src_stage_mask(P::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(P::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE)];
        // SAFETY: recording.
        // (This holds for every unsafe block of this function.)
        unsafe {
            ctx.device
                .cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&memory))
        };
        let colors = [vk::RenderingAttachmentInfo::default()
            .image_view(self.resolved_view(targets, out))
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::LOAD)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(targets.extent))
            .layer_count(1)
            .color_attachments(&colors);
        // SAFETY: `cmd` is recording; the attachment view is owned by the targets or the output,
        // both outliving the submission.
        unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
        self.viewport_state(ctx, cmd, out.viewport);
        self.bind_sets(ctx, cmd, &[set, targets.set]);
        self.draw_meshes(
            ctx,
            cmd,
            frame.draws,
            |d| d.material.shader == Shader::Flame,
            None,
            pass,
        );
        // SAFETY: `cmd` is recording inside the rendering begun above.
        unsafe { ctx.device.cmd_end_rendering(cmd) };
    }

    fn bloom_pass(&self, ctx: &Context, cmd: vk::CommandBuffer, targets: &SceneTargets) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let color = vk::ImageAspectFlags::COLOR;
        let d = &ctx.device;
        image_barrier(
            ctx,
            cmd,
            targets.hdr.raw,
            color,
            (
                P::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
            (
                P::COMPUTE_SHADER | P::FRAGMENT_SHADER,
                A::SHADER_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
        image_barrier(
            ctx,
            cmd,
            targets.bloom.raw,
            color,
            (P::ALL_COMMANDS, A::MEMORY_WRITE, L::UNDEFINED),
            (
                P::COMPUTE_SHADER,
                A::SHADER_READ | A::SHADER_WRITE,
                L::GENERAL,
            ),
        );
        // SAFETY: recording; the sets and images outlive it.
        // (This holds for every unsafe block of this function.)
        unsafe { d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipelines.bloom) };
        let steps = targets.bloom_steps();
        for (i, (&set, &(level, down))) in targets.bloom_sets.iter().zip(&steps).enumerate() {
            let dst = targets.bloom.mip_extent(level);
            // The source: the HDR picture, or the level above (down) or below (up).
            let src = if i == 0 {
                targets.extent
            } else if down {
                targets.bloom.mip_extent(level - 1)
            } else {
                targets.bloom.mip_extent(level + 1)
            };
            let mode: i32 = if i == 0 {
                0
            } else if down {
                1
            } else {
                2
            };
            let mut push = [0u8; BLOOM_PUSH_SIZE as usize];
            push[0..4].copy_from_slice(&(1.0 / src.width as f32).to_ne_bytes());
            push[4..8].copy_from_slice(&(1.0 / src.height as f32).to_ne_bytes());
            push[8..12].copy_from_slice(&mode.to_ne_bytes());
            push[12..16].copy_from_slice(&1.0f32.to_ne_bytes());
            // SAFETY: `cmd` is recording outside any rendering; the bloom pipeline, layout and
            // sets are owned by the renderer and targets, and the dispatch covers the level's
            // extent.
            unsafe {
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::COMPUTE,
                    self.layouts.bloom,
                    0,
                    &[set],
                    &[],
                );
                d.cmd_push_constants(
                    cmd,
                    self.layouts.bloom,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    &push,
                );
                d.cmd_dispatch(cmd, dst.width.div_ceil(8), dst.height.div_ceil(8), 1);
            }
            // Each pass reads what the one before wrote.
            let memory = [vk::MemoryBarrier2::default()
                .src_stage_mask(P::COMPUTE_SHADER)
                .src_access_mask(A::SHADER_WRITE)
                .dst_stage_mask(P::COMPUTE_SHADER | P::FRAGMENT_SHADER)
                .dst_access_mask(A::SHADER_READ | A::SHADER_WRITE)];
            // SAFETY: `cmd` is recording outside any rendering.
            unsafe {
                d.cmd_pipeline_barrier2(
                    cmd,
                    &vk::DependencyInfo::default().memory_barriers(&memory),
                )
            };
        }
    }

    fn tonemap_pass(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        targets: &SceneTargets,
        out: &Output,
    ) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        if !self.settings.bloom {
            image_barrier(
                ctx,
                cmd,
                targets.hdr.raw,
                vk::ImageAspectFlags::COLOR,
                (
                    P::COLOR_ATTACHMENT_OUTPUT,
                    A::COLOR_ATTACHMENT_WRITE,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                ),
                (
                    P::FRAGMENT_SHADER,
                    A::SHADER_READ,
                    L::SHADER_READ_ONLY_OPTIMAL,
                ),
            );
        }
        let colors = [vk::RenderingAttachmentInfo::default()
            .image_view(out.view)
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue { float32: CLEAR },
            })];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(out.extent))
            .layer_count(1)
            .color_attachments(&colors);
        // SAFETY: recording.
        // (This holds for every unsafe block of this function.)
        unsafe {
            ctx.device.cmd_begin_rendering(cmd, &rendering);
        }
        self.viewport_state(ctx, cmd, out.viewport);
        self.bind_sets(ctx, cmd, &[set, targets.set]);
        // SAFETY: `cmd` is recording inside the rendering begun above; the pipeline and sets are
        // live until the submission finishes.
        unsafe {
            ctx.device.cmd_bind_pipeline(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.pipelines.tonemap,
            );
            ctx.device.cmd_set_cull_mode(cmd, vk::CullModeFlags::NONE);
            ctx.device.cmd_draw(cmd, 3, 1, 0, 0);
            ctx.device.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, ctx: &Context) {
        for r in self.retired {
            Self::dispose(ctx, r.garbage);
        }
        // SAFETY: the caller waited for the GPU to finish with these.
        unsafe {
            for p in self.pipelines.all() {
                ctx.device.destroy_pipeline(p, None);
            }
            ctx.device.destroy_descriptor_pool(self.pool, None);
            for s in [self.shadow_sampler, self.linear, self.nearest] {
                ctx.device.destroy_sampler(s, None);
            }
        }
        for s in self.slots {
            s.uniforms.destroy(ctx);
            s.instances.destroy(ctx);
        }
        self.shadow_map.destroy(ctx);
        self.layouts.destroy(ctx);
        self.noise.destroy(ctx);
        self.meshes.destroy(ctx);
    }
}
