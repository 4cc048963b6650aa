//! Shader modules, layouts and pipelines. One pipeline layout for every
//! graphics pass (set 0: frame uniforms, noise volume, shadow map; set 1:
//! the target's depth, HDR picture and bloom; a 128-byte push constant), one
//! for the bloom compute passes. Pipelines: one per material shader for the
//! scene pass (the flame's additive, for the pass after it), the sky, the
//! shadow map's depth-only pass, tone mapping, and bloom.

use std::ffi::CStr;

use ash::vk;

use super::bindings::{
    BLOOM_SLOTS, FRAME_SET, FRAME_SLOTS, Slot, TARGET_SET, TARGET_SLOTS, TEXTURE_SET, TEXTURE_SLOTS,
};
use super::context::Context;
use super::error::{Context as _, RenderError, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::layout::PUSH_CONSTANTS_SIZE;
use super::shaders;
use crate::common::geometry::Vertex;
use crate::common::material::Shader;

const ENTRY: &CStr = c"main";

pub fn shader_module(ctx: &Context, spirv: &[u8], name: &str) -> Result<vk::ShaderModule> {
    let words = shaders::words(spirv);
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: valid SPIR-V from build.rs or shaderc; the caller destroys the module.
    let module = unsafe { ctx.device.create_shader_module(&info, None) }
        .ctx(format!("creating shader {name}"))?;
    ctx.namer.name(module, name);
    Ok(module)
}

/// A descriptor set layout of `slots` (one descriptor each).
pub fn set_layout(ctx: &Context, name: &str, slots: &[Slot]) -> Result<vk::DescriptorSetLayout> {
    let bindings: Vec<_> = slots
        .iter()
        .map(|&(binding, ty, stages)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    // SAFETY: valid create info; destroyed by the owner.
    let layout = unsafe { ctx.device.create_descriptor_set_layout(&info, None) }
        .ctx(format!("creating the {name} set layout"))?;
    ctx.namer.name(layout, &format!("{name} set layout"));
    Ok(layout)
}

/// What a pool that holds exactly `sets` needs, each set given by its
/// layout's slots (one descriptor a slot): the descriptors of each type,
/// in the order the types first appear.
pub fn pool_sizes(sets: &[&[Slot]]) -> Vec<vk::DescriptorPoolSize> {
    let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
    for &(_, ty, _) in sets.iter().flat_map(|s| s.iter()) {
        match sizes.iter_mut().find(|p| p.ty == ty) {
            Some(p) => p.descriptor_count += 1,
            None => sizes.push(vk::DescriptorPoolSize {
                ty,
                descriptor_count: 1,
            }),
        }
    }
    sizes
}

/// A descriptor pool for exactly `sets` ([`pool_sizes`]), named `name`;
/// the caller destroys it.
pub fn descriptor_pool(ctx: &Context, name: &str, sets: &[&[Slot]]) -> Result<vk::DescriptorPool> {
    let sizes = pool_sizes(sets);
    let info = vk::DescriptorPoolCreateInfo::default()
        .max_sets(sets.len() as u32)
        .pool_sizes(&sizes);
    // SAFETY: valid create info; destroyed by the owner.
    let pool = unsafe { ctx.device.create_descriptor_pool(&info, None) }
        .ctx(format!("creating the {name} descriptor pool"))?;
    ctx.namer.name(pool, &format!("{name} descriptor pool"));
    Ok(pool)
}

/// The descriptor set layouts and pipeline layouts every pipeline uses.
pub struct Layouts {
    /// Set 0, per frame: uniforms, noise volume, shadow map, instances,
    /// joint matrices, the mesh registry's influences.
    pub frame: vk::DescriptorSetLayout,
    /// Set 1, per target: scene depth, HDR picture, bloom, the small
    /// tone-mapped picture of a lowered frame.
    pub target: vk::DescriptorSetLayout,
    /// Set 2, per draw: the mesh's base-colour texture.
    pub texture: vk::DescriptorSetLayout,
    pub pipeline: vk::PipelineLayout,
    /// The bloom passes: a sampled source and a storage destination.
    pub bloom_set: vk::DescriptorSetLayout,
    pub bloom: vk::PipelineLayout,
}

/// Bytes of the bloom passes' push constant (texel size, mode, threshold).
pub const BLOOM_PUSH_SIZE: u32 = 16;

impl Layouts {
    pub fn new(ctx: &Context) -> Result<Layouts> {
        if ctx.limits.max_push_constants_size < PUSH_CONSTANTS_SIZE {
            return Err(RenderError::Other(format!(
                "{} allows {} bytes of push constants; inbetween needs {PUSH_CONSTANTS_SIZE}",
                ctx.device_name, ctx.limits.max_push_constants_size
            )));
        }
        use vk::ShaderStageFlags as S;
        // SAFETY: no pipeline is built with them before they are returned.
        let mut l = unsafe {
            Guard::new(
                ctx,
                Layouts {
                    frame: vk::DescriptorSetLayout::null(),
                    target: vk::DescriptorSetLayout::null(),
                    texture: vk::DescriptorSetLayout::null(),
                    pipeline: vk::PipelineLayout::null(),
                    bloom_set: vk::DescriptorSetLayout::null(),
                    bloom: vk::PipelineLayout::null(),
                },
            )
        };
        l.frame = set_layout(ctx, "frame", &FRAME_SLOTS)?;
        l.texture = set_layout(ctx, "texture", &TEXTURE_SLOTS)?;
        l.target = set_layout(ctx, "target", &TARGET_SLOTS)?;
        l.bloom_set = set_layout(ctx, "bloom", &BLOOM_SLOTS)?;
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(S::VERTEX | S::FRAGMENT)
            .size(PUSH_CONSTANTS_SIZE)];
        // In the order of their numbers.
        const _: () = assert!(FRAME_SET == 0 && TARGET_SET == 1 && TEXTURE_SET == 2);
        let sets = [l.frame, l.target, l.texture];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&sets)
            .push_constant_ranges(&ranges);
        // SAFETY: valid create infos; destroyed in `destroy`.
        l.pipeline = unsafe { ctx.device.create_pipeline_layout(&info, None) }
            .ctx("creating the pipeline layout")?;
        ctx.namer.name(l.pipeline, "graphics pipeline layout");
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(S::COMPUTE)
            .size(BLOOM_PUSH_SIZE)];
        let sets = [l.bloom_set];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&sets)
            .push_constant_ranges(&ranges);
        // SAFETY: the device is live and `info` points at the set layouts and ranges above,
        // which outlive the call; the layout is owned by `l` and destroyed with it.
        l.bloom = unsafe { ctx.device.create_pipeline_layout(&info, None) }
            .ctx("creating the bloom pipeline layout")?;
        ctx.namer.name(l.bloom, "bloom pipeline layout");
        Ok(l.keep())
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pipeline built with these layouts is bound by a pending command buffer, and none is created with them afterwards.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract (null handles are skipped by Vulkan).
        unsafe {
            ctx.device.destroy_pipeline_layout(self.pipeline, None);
            ctx.device.destroy_pipeline_layout(self.bloom, None);
            ctx.device.destroy_descriptor_set_layout(self.frame, None);
            ctx.device.destroy_descriptor_set_layout(self.target, None);
            ctx.device.destroy_descriptor_set_layout(self.texture, None);
            ctx.device
                .destroy_descriptor_set_layout(self.bloom_set, None);
        }
    }
}

destroy_by_own_method!(Layouts);

/// What a graphics pass renders into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassFormat {
    /// None: depth only.
    pub color: Option<vk::Format>,
    /// None: no depth attachment.
    pub depth: Option<vk::Format>,
    pub samples: vk::SampleCountFlags,
}

/// How a graphics pipeline draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recipe<'a> {
    pub name: &'a str,
    pub vertex: &'a [u8],
    /// None: no fragment shader (depth only).
    pub fragment: Option<&'a [u8]>,
    /// Reads the mesh vertex buffer (else draws from gl_VertexIndex).
    pub meshes: bool,
    /// Reads the normals too (the shadow pass needs only positions).
    pub normals: bool,
    pub pass: PassFormat,
    pub depth_test: Option<vk::CompareOp>,
    pub depth_write: bool,
    pub blending: Blending,
    /// The fragment's alpha is its coverage of the pixel's samples (a
    /// masked material under MSAA).
    pub alpha_to_coverage: bool,
    /// The fragment shader's specialization constant 0 (pbr.frag's
    /// `ALPHA_MODE`; shaders without it ignore it).
    pub alpha_mode: u32,
    /// Depth bias set per draw (the shadow pass).
    pub depth_bias: bool,
}

/// How a pipeline's colour meets what is already there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blending {
    /// It replaces it.
    Replace,
    /// It is added to it (the flame).
    Add,
    /// It is laid over it by its alpha (glTF's BLEND: c·a + d·(1 − a)).
    Over,
}

impl Recipe<'_> {
    /// A material shader in the scene pass.
    pub fn material<'a>(name: &'a str, fragment: &'a [u8], pass: PassFormat) -> Recipe<'a> {
        Recipe {
            name,
            vertex: shaders::MESH_VERT,
            fragment: Some(fragment),
            meshes: true,
            normals: true,
            pass,
            depth_test: Some(vk::CompareOp::LESS),
            depth_write: true,
            blending: Blending::Replace,
            alpha_to_coverage: false,
            alpha_mode: 0,
            depth_bias: false,
        }
    }
}

/// Creates graphics pipelines, two threads at a time: lavapipe compiles each
/// with LLVM at creation. Destroys what it made if any fails.
pub fn graphics_pipelines(
    ctx: &Context,
    layout: vk::PipelineLayout,
    recipes: &[Recipe],
) -> Result<Vec<vk::Pipeline>> {
    // Two threads, the recipes dealt out in turn (lavapipe compiles a
    // pipeline on the calling thread, and neighbouring recipes cost alike:
    // pbr's three, the passes'), put back in order.
    const LANES: usize = 2;
    let mut results: Vec<(usize, Result<vk::Pipeline>)> = std::thread::scope(|scope| {
        let lanes: Vec<_> = (0..LANES)
            .map(|lane| {
                scope.spawn(move || {
                    (lane..recipes.len())
                        .step_by(LANES)
                        .map(|i| (i, graphics_pipeline(ctx, layout, &recipes[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        lanes
            .into_iter()
            .flat_map(|h| {
                h.join().unwrap_or_else(|_| {
                    vec![(
                        0,
                        Err(RenderError::Other("pipeline thread panicked".into())),
                    )]
                })
            })
            .collect()
    });
    results.sort_by_key(|r| r.0);
    let results = results.into_iter().map(|r| r.1);
    // SAFETY: never used before they are returned.
    let mut pipelines = unsafe { Guard::new(ctx, Vec::new()) };
    let mut error = None;
    for r in results {
        match r {
            Ok(p) => pipelines.push(p),
            Err(e) => error = error.or(Some(e)),
        }
    }
    match error {
        Some(e) => Err(e),
        None => Ok(pipelines.keep()),
    }
}

/// One graphics pipeline as `r` says, with `layout`.
pub fn graphics_pipeline(
    ctx: &Context,
    layout: vk::PipelineLayout,
    r: &Recipe,
) -> Result<vk::Pipeline> {
    let vert = shader_module(ctx, r.vertex, &format!("{} vertex", r.name))?;
    // SAFETY: only the pipeline creation below reads the modules, and it is done with them
    // when it returns.
    let vert = unsafe { Guard::new(ctx, vert) };
    let frag = match r.fragment {
        Some(spirv) => {
            let frag = shader_module(ctx, spirv, &format!("{} fragment", r.name))?;
            // SAFETY: as for the vertex shader's module.
            Some(unsafe { Guard::new(ctx, frag) })
        }
        None => None,
    };
    let constants = [vk::SpecializationMapEntry {
        constant_id: 0,
        offset: 0,
        size: 4,
    }];
    let data = r.alpha_mode.to_ne_bytes();
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&constants)
        .data(&data);
    let stages = shader_stages(*vert, frag.as_deref().copied(), &specialization);
    let vertex_input = vertex_input(r);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::BACK)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .depth_bias_enable(r.depth_bias)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(r.pass.samples)
        .alpha_to_coverage_enable(r.alpha_to_coverage);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(r.depth_test.is_some())
        .depth_write_enable(r.depth_write)
        .depth_compare_op(r.depth_test.unwrap_or(vk::CompareOp::ALWAYS));
    let attachments = [blend_attachment(r)];
    let blend = if r.pass.color.is_some() {
        vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments)
    } else {
        vk::PipelineColorBlendStateCreateInfo::default()
    };
    let dynamic_states = dynamic_states(r);
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats: Vec<vk::Format> = r.pass.color.into_iter().collect();
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(r.pass.depth.unwrap_or(vk::Format::UNDEFINED));
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering)];
    // SAFETY: valid create info; the caller destroys the pipeline.
    let result = unsafe {
        ctx.device
            .create_graphics_pipelines(vk::PipelineCache::null(), &info, None)
    };
    // The modules are no longer needed once the pipeline exists.
    drop(vert);
    drop(frag);
    let pipeline = result
        .map_err(|(_, e)| e)
        .ctx(format!("creating the {} pipeline", r.name))?[0];
    ctx.namer.name(pipeline, &format!("{} pipeline", r.name));
    Ok(pipeline)
}

/// The vertex stage, and the fragment stage when there is one.
fn shader_stages<'a>(
    vert: vk::ShaderModule,
    frag: Option<vk::ShaderModule>,
    specialization: &'a vk::SpecializationInfo<'a>,
) -> Vec<vk::PipelineShaderStageCreateInfo<'a>> {
    let mut stages = vec![
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(ENTRY),
    ];
    if let Some(frag) = frag {
        stages.push(
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(ENTRY)
                .specialization_info(specialization),
        );
    }
    stages
}

/// The mesh vertex buffer: one binding of [`Vertex`]es.
const VERTEX_BINDINGS: [vk::VertexInputBindingDescription; 1] =
    [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];

/// A vertex's position (location 0) and normal (location 1).
const VERTEX_ATTRIBUTES: [vk::VertexInputAttributeDescription; 2] = [
    vk::VertexInputAttributeDescription {
        location: 0,
        binding: 0,
        format: vk::Format::R32G32B32_SFLOAT,
        offset: std::mem::offset_of!(Vertex, position) as u32,
    },
    vk::VertexInputAttributeDescription {
        location: 1,
        binding: 0,
        format: vk::Format::R32G32B32_SFLOAT,
        offset: std::mem::offset_of!(Vertex, normal) as u32,
    },
];

/// What the pipeline reads of the vertex buffer: positions and normals,
/// positions only, or nothing (drawn from gl_VertexIndex).
fn vertex_input(r: &Recipe) -> vk::PipelineVertexInputStateCreateInfo<'static> {
    let used = if r.normals { 2 } else { 1 };
    if r.meshes {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&VERTEX_BINDINGS)
            .vertex_attribute_descriptions(&VERTEX_ATTRIBUTES[..used])
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
    }
}

/// How the colour attachment is written: added to (the flame), or replaced.
fn blend_attachment(r: &Recipe) -> vk::PipelineColorBlendAttachmentState {
    let plain = vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA);
    let (src, dst) = match r.blending {
        Blending::Replace => return plain,
        Blending::Add => (vk::BlendFactor::ONE, vk::BlendFactor::ONE),
        Blending::Over => (
            vk::BlendFactor::SRC_ALPHA,
            vk::BlendFactor::ONE_MINUS_SRC_ALPHA,
        ),
    };
    // The target's alpha stays what the opaque scene left.
    plain
        .blend_enable(true)
        .src_color_blend_factor(src)
        .dst_color_blend_factor(dst)
        .color_blend_op(vk::BlendOp::ADD)
        .src_alpha_blend_factor(vk::BlendFactor::ZERO)
        .dst_alpha_blend_factor(vk::BlendFactor::ONE)
        .alpha_blend_op(vk::BlendOp::ADD)
}

/// Cull mode is dynamic: planes and open meshes two-sided, closed shapes
/// back-face culled, the flame's box front-face culled; viewport and
/// scissor too, and the shadow pass's depth bias.
fn dynamic_states(r: &Recipe) -> Vec<vk::DynamicState> {
    let mut dynamic_states = vec![
        vk::DynamicState::VIEWPORT,
        vk::DynamicState::SCISSOR,
        vk::DynamicState::CULL_MODE,
    ];
    if r.depth_bias {
        dynamic_states.push(vk::DynamicState::DEPTH_BIAS);
    }
    dynamic_states
}

pub fn compute_pipeline(
    ctx: &Context,
    layout: vk::PipelineLayout,
    spirv: &[u8],
    name: &str,
) -> Result<vk::Pipeline> {
    let module = shader_module(ctx, spirv, name)?;
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(ENTRY);
    let info = [vk::ComputePipelineCreateInfo::default()
        .stage(stage)
        .layout(layout)];
    // SAFETY: valid create info; the caller destroys the pipeline.
    let result = unsafe {
        ctx.device
            .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
    };
    // SAFETY: no longer needed.
    unsafe { ctx.device.destroy_shader_module(module, None) };
    let pipeline = result
        .map_err(|(_, e)| e)
        .ctx(format!("creating the {name} pipeline"))?[0];
    ctx.namer.name(pipeline, &format!("{name} pipeline"));
    Ok(pipeline)
}

/// The material shaders' fragment SPIR-V names, for the pipelines' labels.
pub fn material_name(shader: Shader) -> String {
    format!("{} material", shader.name())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::bindings::{ENV_PREFILTER_SLOTS, ENV_SH_SLOTS, ENV_WRITE_SLOTS};

    fn count(sizes: &[vk::DescriptorPoolSize], ty: vk::DescriptorType) -> u32 {
        sizes
            .iter()
            .filter(|p| p.ty == ty)
            .map(|p| p.descriptor_count)
            .sum()
    }

    /// A pool is sized by the slots of the sets it holds: each type once,
    /// counted over every set, in the order the types first appear.
    #[test]
    fn a_pool_holds_every_slot_of_its_sets_by_type() {
        use vk::DescriptorType as T;
        let sets: [&[Slot]; 4] = [&TARGET_SLOTS, &BLOOM_SLOTS, &BLOOM_SLOTS, &FRAME_SLOTS];
        let sizes = pool_sizes(&sets);
        let types: Vec<_> = sizes.iter().map(|p| p.ty).collect();
        // The target set's five samplers come first, then bloom's storage
        // image, then what only set 0 has.
        assert_eq!(&types[..2], [T::COMBINED_IMAGE_SAMPLER, T::STORAGE_IMAGE]);
        let each = |ty| {
            sets.iter()
                .flat_map(|s| s.iter())
                .filter(|slot| slot.1 == ty)
                .count() as u32
        };
        for ty in [
            T::COMBINED_IMAGE_SAMPLER,
            T::STORAGE_IMAGE,
            T::UNIFORM_BUFFER,
            T::STORAGE_BUFFER,
        ] {
            assert_eq!(count(&sizes, ty), each(ty), "{ty:?}");
            assert_eq!(
                sizes.iter().filter(|p| p.ty == ty).count(),
                1,
                "{ty:?} once"
            );
        }
        assert_eq!(count(&sizes, T::STORAGE_IMAGE), 2);
        // The environment's nine sets: sky, irradiance and table write an
        // image each; six prefilter levels read the cube and write a level.
        let mut env: Vec<&[Slot]> = vec![&ENV_WRITE_SLOTS, &ENV_SH_SLOTS, &ENV_WRITE_SLOTS];
        env.extend([&ENV_PREFILTER_SLOTS[..]; 6]);
        let sizes = pool_sizes(&env);
        assert_eq!(count(&sizes, T::STORAGE_IMAGE), 8);
        assert_eq!(count(&sizes, T::COMBINED_IMAGE_SAMPLER), 7);
        assert_eq!(count(&sizes, T::STORAGE_BUFFER), 1);
        assert!(pool_sizes(&[]).is_empty());
    }
}
