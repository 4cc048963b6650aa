//! Shader modules and the graphics pipelines: one per material shader, all
//! sharing one layout (frame uniforms + noise volume, 128-byte push constant).

use std::ffi::CStr;

use ash::vk;

use super::context::Context;
use super::error::{Context as _, RenderError, Result};
use super::layout::PUSH_CONSTANTS_SIZE;
use super::shaders;
use crate::geometry::Vertex;
use crate::material::Shader;

const ENTRY: &CStr = c"main";

pub fn shader_module(ctx: &Context, spirv: &[u8], name: &str) -> Result<vk::ShaderModule> {
    let words = shaders::words(spirv);
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: valid SPIR-V from build.rs; the caller destroys the module.
    let module = unsafe { ctx.device.create_shader_module(&info, None) }
        .ctx(format!("creating shader {name}"))?;
    ctx.namer.name(module, name);
    Ok(module)
}

/// The descriptor set layout and pipeline layout every material pipeline uses.
pub struct Layouts {
    pub set: vk::DescriptorSetLayout,
    pub pipeline: vk::PipelineLayout,
}

impl Layouts {
    pub fn new(ctx: &Context) -> Result<Layouts> {
        if ctx.limits.max_push_constants_size < PUSH_CONSTANTS_SIZE {
            return Err(RenderError::Other(format!(
                "{} allows {} bytes of push constants; inbetween needs {PUSH_CONSTANTS_SIZE}",
                ctx.device_name, ctx.limits.max_push_constants_size
            )));
        }
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT),
        ];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: valid create info; destroyed in `destroy`.
        let set = unsafe { ctx.device.create_descriptor_set_layout(&info, None) }
            .ctx("creating the descriptor set layout")?;
        ctx.namer.name(set, "frame set layout");
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(PUSH_CONSTANTS_SIZE)];
        let sets = [set];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&sets)
            .push_constant_ranges(&ranges);
        let pipeline = match unsafe { ctx.device.create_pipeline_layout(&info, None) } {
            Ok(p) => p,
            Err(e) => {
                unsafe { ctx.device.destroy_descriptor_set_layout(set, None) };
                return Err(e).ctx("creating the pipeline layout");
            }
        };
        ctx.namer.name(pipeline, "material pipeline layout");
        Ok(Layouts { set, pipeline })
    }

    pub fn destroy(self, ctx: &Context) {
        unsafe {
            ctx.device.destroy_pipeline_layout(self.pipeline, None);
            ctx.device.destroy_descriptor_set_layout(self.set, None);
        }
    }
}

/// Formats of what the pipelines render into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    pub color: vk::Format,
    pub depth: vk::Format,
}

/// Creates one pipeline per shader in `Shader::ALL` order. Lavapipe compiles
/// each with LLVM at creation, so they are created from two threads.
pub fn material_pipelines(
    ctx: &Context,
    layout: vk::PipelineLayout,
    formats: Formats,
) -> Result<Vec<vk::Pipeline>> {
    let vert = shader_module(ctx, shaders::MESH_VERT, "mesh.vert")?;
    let results: Vec<Result<vk::Pipeline>> = std::thread::scope(|scope| {
        let halves: Vec<_> = Shader::ALL
            .chunks(Shader::ALL.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&s| material_pipeline(ctx, layout, formats, vert, s))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        halves
            .into_iter()
            .flat_map(|h| {
                h.join().unwrap_or_else(|_| {
                    vec![Err(RenderError::Other("pipeline thread panicked".into()))]
                })
            })
            .collect()
    });
    unsafe { ctx.device.destroy_shader_module(vert, None) };
    let mut pipelines = Vec::new();
    let mut error = None;
    for r in results {
        match r {
            Ok(p) => pipelines.push(p),
            Err(e) => error = error.or(Some(e)),
        }
    }
    if let Some(e) = error {
        for p in pipelines {
            unsafe { ctx.device.destroy_pipeline(p, None) };
        }
        return Err(e);
    }
    Ok(pipelines)
}

fn material_pipeline(
    ctx: &Context,
    layout: vk::PipelineLayout,
    formats: Formats,
    vert: vk::ShaderModule,
    shader: Shader,
) -> Result<vk::Pipeline> {
    let name = format!("{}.frag", shader.name());
    let frag = shader_module(ctx, shaders::fragment(shader), &name)?;
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(ENTRY),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag)
            .name(ENTRY),
    ];
    let bindings = [vk::VertexInputBindingDescription::default()
        .binding(0)
        .stride(std::mem::size_of::<Vertex>() as u32)
        .input_rate(vk::VertexInputRate::VERTEX)];
    let attributes = [
        vk::VertexInputAttributeDescription::default()
            .location(0)
            .binding(0)
            .format(vk::Format::R32G32B32_SFLOAT)
            .offset(std::mem::offset_of!(Vertex, position) as u32),
        vk::VertexInputAttributeDescription::default()
            .location(1)
            .binding(0)
            .format(vk::Format::R32G32B32_SFLOAT)
            .offset(std::mem::offset_of!(Vertex, normal) as u32),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::BACK)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let attachments = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
    // Cull mode is dynamic: planes are drawn two-sided, closed shapes back-face culled.
    let dynamic_states = [
        vk::DynamicState::VIEWPORT,
        vk::DynamicState::SCISSOR,
        vk::DynamicState::CULL_MODE,
    ];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats = [formats.color];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(formats.depth);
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
    unsafe { ctx.device.destroy_shader_module(frag, None) };
    let pipeline = result
        .map_err(|(_, e)| e)
        .ctx(format!("creating the {} pipeline", shader.name()))?[0];
    ctx.namer
        .name(pipeline, &format!("{} pipeline", shader.name()));
    Ok(pipeline)
}
