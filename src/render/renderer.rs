//! Records the draws of one frame: per-frame uniforms, then for every mesh
//! its pipeline, cull mode and push constant (model matrix + parameters).
//! Knows nothing of keyframes: it draws a flat list of [`Draw`]s.

use std::sync::Arc;

use ash::vk;
use glam::{Mat4, Vec3};
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::error::{Context as _, Result};
use super::layout::{FrameUniforms, PushConstants};
use super::memory::Buffer;
use super::mesh::Meshes;
use super::noise::NoiseVolume;
use super::pipeline::{Formats, Layouts, material_pipelines};
use crate::geometry::CustomMesh;
use crate::material::{Material, ShapeRef};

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

/// Everything one frame needs besides the target.
#[derive(Clone, Copy, Debug)]
pub struct FrameParams<'a> {
    pub view: Mat4,
    pub proj: Mat4,
    pub eye: Vec3,
    pub light: Vec3,
    /// Shader time in seconds.
    pub time: f32,
    pub clear: [f32; 4],
    pub draws: &'a [Draw],
}

/// Where a frame is drawn: views in COLOR_ATTACHMENT_OPTIMAL and
/// DEPTH_ATTACHMENT_OPTIMAL (the target's barriers put them there).
#[derive(Clone, Copy, Debug)]
pub struct TargetViews {
    pub color: vk::ImageView,
    pub depth: vk::ImageView,
    /// The whole target, all of which is cleared.
    pub extent: vk::Extent2D,
    /// Where the scene is drawn (the window leaves room for its panel).
    pub viewport: vk::Rect2D,
}

impl TargetViews {
    /// Drawing into all of the target.
    pub fn full(color: vk::ImageView, depth: vk::ImageView, extent: vk::Extent2D) -> Self {
        TargetViews {
            color,
            depth,
            extent,
            viewport: vk::Rect2D::default().extent(extent),
        }
    }
}

struct FrameSlot {
    uniforms: Buffer,
    set: vk::DescriptorSet,
}

pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct Renderer {
    meshes: Meshes,
    noise: NoiseVolume,
    layouts: Layouts,
    pipelines: Vec<vk::Pipeline>,
    pool: vk::DescriptorPool,
    slots: Vec<FrameSlot>,
    pub formats: Formats,
}

impl Renderer {
    /// A renderer drawing into `color_format`, with `frames_in_flight` sets of
    /// per-frame uniforms. Builds meshes, the noise volume and the pipelines.
    pub fn new(
        ctx: &Context,
        color_format: vk::Format,
        frames_in_flight: usize,
    ) -> Result<Renderer> {
        let formats = Formats {
            color: color_format,
            depth: DEPTH_FORMAT,
        };
        // Build in steps; on failure destroy what exists (Partial keeps it).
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
        let mut r = Renderer {
            meshes,
            noise,
            layouts,
            pipelines: Vec::new(),
            pool: vk::DescriptorPool::null(),
            slots: Vec::new(),
            formats,
        };
        match r.finish(ctx, frames_in_flight) {
            Ok(()) => Ok(r),
            Err(e) => {
                r.destroy(ctx);
                Err(e)
            }
        }
    }

    fn finish(&mut self, ctx: &Context, frames_in_flight: usize) -> Result<()> {
        self.pipelines = material_pipelines(ctx, self.layouts.pipeline, self.formats)?;
        let n = frames_in_flight as u32;
        let sizes = [
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(n),
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(n),
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(n)
            .pool_sizes(&sizes);
        // SAFETY: valid create info; destroyed in `destroy`.
        self.pool = unsafe { ctx.device.create_descriptor_pool(&info, None) }
            .ctx("creating the descriptor pool")?;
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
            let layouts = [self.layouts.set];
            let alloc = vk::DescriptorSetAllocateInfo::default()
                .descriptor_pool(self.pool)
                .set_layouts(&layouts);
            let set = match unsafe { ctx.device.allocate_descriptor_sets(&alloc) } {
                Ok(s) => s[0],
                Err(e) => {
                    uniforms.destroy(ctx);
                    return Err(e).ctx("allocating a frame descriptor set");
                }
            };
            ctx.namer.name(set, &format!("frame set {i}"));
            let buffer_info = [vk::DescriptorBufferInfo::default()
                .buffer(uniforms.raw)
                .range(size)];
            let image_info = [vk::DescriptorImageInfo::default()
                .sampler(self.noise.sampler)
                .image_view(self.noise.image.view)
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
                    .image_info(&image_info),
            ];
            unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
            self.slots.push(FrameSlot { uniforms, set });
        }
        Ok(())
    }

    /// Uploads the scene's own meshes, when they are not the ones uploaded
    /// already (a pointer compare per mesh when they are). Waits for the
    /// device before replacing the buffers: this happens when a document is
    /// opened or imported, not per frame.
    pub fn set_custom_meshes(&mut self, ctx: &Context, custom: &[Arc<CustomMesh>]) -> Result<()> {
        if self.meshes.holds(custom) {
            return Ok(());
        }
        let meshes = Meshes::new(ctx, custom)?;
        ctx.wait_idle()?;
        std::mem::replace(&mut self.meshes, meshes).destroy(ctx);
        Ok(())
    }

    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// The noise volume, for tests that read it back.
    pub fn noise_image(&self) -> &super::memory::Image {
        &self.noise.image
    }

    /// Records one frame into `cmd`: dynamic rendering into `target`, clearing
    /// it first. `slot` picks the uniform buffer; the caller guarantees the
    /// GPU is done with that slot's previous frame.
    pub fn record(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        slot: usize,
        target: &TargetViews,
        frame: &FrameParams,
    ) {
        let d = &ctx.device;
        let s = &mut self.slots[slot];
        let u = FrameUniforms::new(frame.view, frame.proj, frame.eye, frame.light, frame.time);
        s.uniforms.mapped_mut().copy_from_slice(&u.bytes());
        let color = [vk::RenderingAttachmentInfo::default()
            .image_view(target.color)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: frame.clear,
                },
            })];
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(target.depth)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        let area = vk::Rect2D::default().extent(target.extent);
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth);
        let v = target.viewport;
        let viewport = vk::Viewport {
            x: v.offset.x as f32,
            y: v.offset.y as f32,
            width: v.extent.width as f32,
            height: v.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: cmd is recording; every bound object outlives the submission.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[v]);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layouts.pipeline,
                0,
                &[s.set],
                &[],
            );
            d.cmd_bind_vertex_buffers(cmd, 0, &[self.meshes.vertices.raw], &[0]);
            d.cmd_bind_index_buffer(cmd, self.meshes.indices.raw, 0, vk::IndexType::UINT32);
            let mut bound: Option<usize> = None;
            let mut cull: Option<vk::CullModeFlags> = None;
            for draw in frame.draws {
                let p = draw.material.shader as usize;
                if bound != Some(p) {
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines[p]);
                    bound = Some(p);
                }
                let Some(r) = self.meshes.range(draw.mesh) else {
                    continue; // a custom mesh not uploaded: nothing to draw
                };
                // Planes and open meshes are drawn from both sides.
                let want = if r.two_sided {
                    vk::CullModeFlags::NONE
                } else {
                    vk::CullModeFlags::BACK
                };
                if cull != Some(want) {
                    d.cmd_set_cull_mode(cmd, want);
                    cull = Some(want);
                }
                let push = PushConstants::new(draw.model, &draw.material.params, draw.mark);
                d.cmd_push_constants(
                    cmd,
                    self.layouts.pipeline,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    &push.bytes(),
                );
                d.cmd_draw_indexed(cmd, r.index_count, 1, r.first_index, r.vertex_offset, 0);
            }
            d.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, ctx: &Context) {
        // SAFETY: the caller waited for the GPU to finish with these.
        unsafe {
            for p in &self.pipelines {
                ctx.device.destroy_pipeline(*p, None);
            }
            ctx.device.destroy_descriptor_pool(self.pool, None);
        }
        for s in self.slots {
            s.uniforms.destroy(ctx);
        }
        self.layouts.destroy(ctx);
        self.noise.destroy(ctx);
        self.meshes.destroy(ctx);
    }
}
