//! The passes of a frame, one file each, in the order they run:
//! [`shadow`], [`scene`] (with the [`sky`] behind the meshes), [`volume`],
//! [`bloom`], [`tonemap`]. A pass records into one command buffer from the
//! frame's draw list; it asks each image it touches for the use it needs
//! ([`super::memory::Image::transition`]) and the barrier follows from the
//! image's tracked state, so a pass can be left out without another pass
//! changing.

pub mod bloom;
pub mod scene;
pub mod shadow;
pub mod sky;
pub mod tonemap;
pub mod volume;

use ash::vk;

use crate::common::material::Alpha;

use super::bindings::{FRAME_SET, TEXTURE_SET};
use super::context::Context;
use super::drawlist::{Faces, Item, Pipe, Source, batched_push};
use super::memory::Use;
use super::mesh::Meshes;
use super::pipeline::Layouts;
use super::profile::Profiler;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// A colour attachment, written and blended.
pub const AS_COLOR: Use = (
    P::COLOR_ATTACHMENT_OUTPUT,
    A::from_raw(A::COLOR_ATTACHMENT_READ.as_raw() | A::COLOR_ATTACHMENT_WRITE.as_raw()),
    L::COLOR_ATTACHMENT_OPTIMAL,
);

/// The pipelines, in one list so that creating and destroying them is one loop.
pub struct Pipelines {
    /// One per `Shader::ALL`, in the pass its material names.
    pub materials: Vec<vk::Pipeline>,
    /// pbr's material with alpha MASK, and with alpha BLEND.
    pub masked: vk::Pipeline,
    pub blended: vk::Pipeline,
    pub sky: vk::Pipeline,
    pub shadow: vk::Pipeline,
    /// A masked caster's depth, with its holes.
    pub shadow_masked: vk::Pipeline,
    pub tonemap: vk::Pipeline,
    /// The tone map of a scene drawn smaller than the view.
    pub upscale: vk::Pipeline,
    /// The volumes drawn smaller, added onto the HDR picture.
    pub volume_upsample: vk::Pipeline,
    pub bloom: vk::Pipeline,
}

impl Pipelines {
    pub fn all(&self) -> impl Iterator<Item = vk::Pipeline> + '_ {
        self.materials.iter().copied().chain([
            self.masked,
            self.blended,
            self.sky,
            self.shadow,
            self.shadow_masked,
            self.tonemap,
            self.upscale,
            self.volume_upsample,
            self.bloom,
        ])
    }

    pub fn get(&self, pipe: Pipe) -> vk::Pipeline {
        match pipe {
            Pipe::Material(_, Alpha::Mask) => self.masked,
            Pipe::Material(_, Alpha::Blend) => self.blended,
            Pipe::Material(s, Alpha::Opaque) => self.materials[s as usize],
            Pipe::Shadow => self.shadow,
            Pipe::ShadowMasked => self.shadow_masked,
        }
    }
}

/// What every pass records with: one command buffer, the renderer's
/// layouts, pipelines and meshes, the frame's set 0.
pub struct Recorder<'a> {
    pub ctx: &'a Context,
    pub cmd: vk::CommandBuffer,
    pub layouts: &'a Layouts,
    pub pipelines: &'a Pipelines,
    pub meshes: &'a Meshes,
    /// Set 0: the frame's uniforms, noise, shadow map and instances.
    pub frame_set: vk::DescriptorSet,
    pub profiler: Option<&'a Profiler>,
}

impl Recorder<'_> {
    /// Marks the end of the pass `name` (GPU timestamps, when profiling).
    pub fn stamp(&self, name: &'static str) {
        if let Some(p) = self.profiler {
            p.stamp(self.ctx, self.cmd, name);
        }
    }

    pub fn viewport(&self, rect: vk::Rect2D) {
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
            self.ctx.device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.ctx.device.cmd_set_scissor(self.cmd, 0, &[rect]);
        }
    }

    /// Limits drawing to `rect` (after [`Recorder::viewport`], which sets
    /// the scissor to the whole viewport).
    pub fn scissor(&self, rect: vk::Rect2D) {
        // SAFETY: recording.
        unsafe { self.ctx.device.cmd_set_scissor(self.cmd, 0, &[rect]) };
    }

    /// Binds graphics sets from set 0 (the frame's, then the target's).
    pub fn bind_sets(&self, sets: &[vk::DescriptorSet]) {
        // SAFETY: recording; the sets outlive the submission.
        unsafe {
            self.ctx.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layouts.pipeline,
                FRAME_SET,
                sets,
                &[],
            )
        };
    }

    /// A vertex-less full-screen triangle with `pipeline` (glsl/fullscreen.vert).
    pub fn fullscreen(&self, pipeline: vk::Pipeline) {
        let d = &self.ctx.device;
        // SAFETY: recording inside a rendering; the pipeline is the renderer's and draws
        // without vertex buffers.
        unsafe {
            d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            d.cmd_set_cull_mode(self.cmd, vk::CullModeFlags::NONE);
            d.cmd_draw(self.cmd, 3, 1, 0, 0);
        }
    }

    /// Records the draw list's items, binding a pipeline or cull mode only
    /// when it changes.
    pub fn draw_items(&self, items: &[Item]) {
        if items.is_empty() {
            return;
        }
        let d = &self.ctx.device;
        let cmd = self.cmd;
        // SAFETY: recording; the mesh buffers are the renderer's and outlive the submission.
        unsafe {
            d.cmd_bind_vertex_buffers(cmd, 0, &[self.meshes.vertices.raw], &[0]);
            d.cmd_bind_index_buffer(cmd, self.meshes.indices.raw, 0, vk::IndexType::UINT32);
        }
        let batched = batched_push();
        let mut bound = None;
        let mut faces = None;
        let mut texture = None;
        for item in items {
            let set = self.meshes.texture_set(&item.range);
            if texture != Some(set) {
                // SAFETY: recording; the set is the meshes', which outlive the submission.
                unsafe {
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.layouts.pipeline,
                        TEXTURE_SET,
                        &[set],
                        &[],
                    )
                };
                texture = Some(set);
            }
            let pipeline = self.pipelines.get(item.pipe);
            if bound != Some(pipeline) {
                // SAFETY: recording; the pipeline is owned by the renderer and retired only
                // after the frames using it finish.
                unsafe { d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline) };
                bound = Some(pipeline);
            }
            if faces != Some(item.faces) {
                let mode = match item.faces {
                    Faces::CullBack => vk::CullModeFlags::BACK,
                    Faces::CullFront => vk::CullModeFlags::FRONT,
                    Faces::Both => vk::CullModeFlags::NONE,
                };
                // SAFETY: recording; the pipelines declare the cull mode dynamic.
                unsafe { d.cmd_set_cull_mode(cmd, mode) };
                faces = Some(item.faces);
            }
            // A batch pushes a model matrix with [3][3] = 0, which tells the
            // vertex shaders to read instance `first + i` (instance.glsl).
            let (push, count, first) = match &item.source {
                Source::Push(p) => (p, 1, 0),
                Source::Instances { first, count } => (&batched, *count, *first),
            };
            let r = item.range;
            // SAFETY: recording; the push range lies within the layout's 128 bytes (checked in
            // layout.rs); the range lies within the bound index and vertex buffers, and the
            // instances within the frame's instance buffer (the draw list keeps them within
            // MAX_INSTANCES), all of which outlive the submission.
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
    }
}
