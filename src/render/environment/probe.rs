//! glsl/ibl.glsl on the device, for tests: glsl/ibl_probe.comp evaluates
//! `ibl_specular`, `ibl_diffuse`, `brdf_lut` and `ibl_radiance` at the
//! points asked, through a frame's own set 0 (the renderer's environment
//! bindings), and the answers are read back. What a material shader that
//! includes ibl.glsl gets, without drawing one.

use ash::vk;
use glam::Vec3;
use gpu_allocator::MemoryLocation;

use super::passes::pipeline_layout;
use crate::render::bindings::{FRAME_SET, PROBE_SLOTS, probe};
use crate::render::context::Context;
use crate::render::error::{Context as _, Result};
use crate::render::guard::{Destroy, Guard};
use crate::render::memory::{Buffer, host_read};
use crate::render::pipeline::{compute_pipeline, descriptor_pool, set_layout};
use crate::render::shaders;

/// One question for ibl.glsl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Question {
    /// The unit normal.
    pub n: Vec3,
    /// The unit direction toward the eye.
    pub v: Vec3,
    pub f0: Vec3,
    /// Perceptual roughness.
    pub roughness: f32,
}

/// What ibl.glsl answered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    /// `ibl_specular(n, v, f0, roughness)`.
    pub specular: Vec3,
    /// `ibl_diffuse(n)`.
    pub diffuse: Vec3,
    /// `brdf_lut(n.v, roughness)`.
    pub lut: [f32; 2],
    /// The n.v it was asked at (clamped as ibl.glsl clamps it).
    pub n_dot_v: f32,
    /// `ibl_radiance(n, roughness)`.
    pub radiance: Vec3,
}

/// Floats of one `Probe` record (seven vec4s).
const RECORD: usize = 28;

/// Asks ibl.glsl `questions` through `frame_set` (a set 0 of `frame_layout`
/// whose environment was drawn) and waits for the answers.
pub fn ask(
    ctx: &Context,
    frame_layout: vk::DescriptorSetLayout,
    frame_set: vk::DescriptorSet,
    questions: &[Question],
) -> Result<Vec<Answer>> {
    // SAFETY: dropped when this function returns, after `submit_once` waited (or never ran).
    let mut p = unsafe { Guard::new(ctx, Prober::default()) };
    p.set_layout = set_layout(ctx, "ibl probe", &PROBE_SLOTS)?;
    p.layout = pipeline_layout(ctx, &[frame_layout, p.set_layout], "ibl probe")?;
    p.pipeline = compute_pipeline(ctx, p.layout, shaders::IBL_PROBE_COMP, "ibl probe")?;
    let floats: Vec<f32> = questions.iter().flat_map(record).collect();
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_ne_bytes()).collect();
    let mut buffer = Buffer::new(
        ctx,
        bytes.len() as u64,
        vk::BufferUsageFlags::STORAGE_BUFFER,
        MemoryLocation::CpuToGpu,
        "ibl probes",
    )?;
    buffer.mapped_mut().copy_from_slice(&bytes);
    p.buffer = Some(buffer);
    p.pool = descriptor_pool(ctx, "ibl probe", &[&PROBE_SLOTS])?;
    let set = p.make_set(ctx)?;
    p.run(ctx, frame_set, set, questions.len() as u32)?;
    let mapped = p.buffer.as_ref().expect("made above").mapped();
    let got: Vec<f32> = mapped
        .chunks_exact(4)
        .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok(got.chunks_exact(RECORD).map(answer).collect())
}

/// A question as the shader's `Probe` record (the answers zero).
fn record(q: &Question) -> [f32; RECORD] {
    let mut r = [0.0; RECORD];
    r[0..3].copy_from_slice(&q.n.to_array());
    r[3] = q.roughness;
    r[4..7].copy_from_slice(&q.v.to_array());
    r[8..11].copy_from_slice(&q.f0.to_array());
    r
}

/// The answers of a `Probe` record.
fn answer(r: &[f32]) -> Answer {
    let v = |at: usize| Vec3::new(r[at], r[at + 1], r[at + 2]);
    Answer {
        specular: v(12),
        diffuse: v(16),
        lut: [r[20], r[21]],
        n_dot_v: r[22],
        radiance: v(24),
    }
}

/// What one run of the probe is made of; destroyed together (null handles,
/// not made yet, are skipped by Vulkan).
#[derive(Default)]
struct Prober {
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    buffer: Option<Buffer>,
}

impl Prober {
    /// The probe set, naming the buffer.
    fn make_set(&self, ctx: &Context) -> Result<vk::DescriptorSet> {
        let layouts = [self.set_layout];
        // SAFETY: the pool holds one storage-buffer set and the layout is live.
        let set = unsafe {
            ctx.device.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(self.pool)
                    .set_layouts(&layouts),
            )
        }
        .ctx("allocating the ibl probe's set")?[0];
        let info = [vk::DescriptorBufferInfo::default()
            .buffer(self.buffer.as_ref().expect("made before the set").raw)
            .range(vk::WHOLE_SIZE)];
        let write = [vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(probe::PROBES)
            .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
            .buffer_info(&info)];
        // SAFETY: a fresh set no submission uses; the buffer outlives it.
        unsafe { ctx.device.update_descriptor_sets(&write, &[]) };
        Ok(set)
    }

    /// One dispatch over `count` questions, waited for.
    fn run(
        &self,
        ctx: &Context,
        frame_set: vk::DescriptorSet,
        set: vk::DescriptorSet,
        count: u32,
    ) -> Result<()> {
        let d = &ctx.device;
        let buffer = self.buffer.as_ref().expect("made before the run").raw;
        ctx.submit_once("probing ibl.glsl", |cmd| {
            use vk::{AccessFlags2 as A, PipelineStageFlags2 as P};
            let to_host = [host_read(
                buffer,
                P::COMPUTE_SHADER,
                A::SHADER_STORAGE_WRITE,
            )];
            // SAFETY: recording; the pipeline, layout and sets are live until the submit has
            // waited; the frame set's images are in their read layouts (a frame drew them).
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::COMPUTE,
                    self.layout,
                    FRAME_SET,
                    &[frame_set, set],
                    &[],
                );
                d.cmd_dispatch(cmd, count.div_ceil(16), 1, 1);
                d.cmd_pipeline_barrier2(
                    cmd,
                    &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
                );
            }
        })
    }
}

impl Destroy for Prober {
    unsafe fn destroy(self, ctx: &Context) {
        let d = &ctx.device;
        // SAFETY: the caller's promise: the dispatch finished (or never ran).
        unsafe {
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
            if let Some(b) = self.buffer {
                b.destroy(ctx);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_question_and_its_answers_sit_where_the_shader_reads_them() {
        let q = Question {
            n: Vec3::new(1.0, 2.0, 3.0),
            v: Vec3::new(4.0, 5.0, 6.0),
            f0: Vec3::new(7.0, 8.0, 9.0),
            roughness: 0.5,
        };
        let r = record(&q);
        assert_eq!(&r[0..4], &[1.0, 2.0, 3.0, 0.5]);
        assert_eq!(&r[4..7], &[4.0, 5.0, 6.0]);
        assert_eq!(&r[8..11], &[7.0, 8.0, 9.0]);
        assert!(r[12..].iter().all(|&x| x == 0.0));
        let mut out = [0.0f32; RECORD];
        for (i, o) in out.iter_mut().enumerate() {
            *o = i as f32;
        }
        let a = answer(&out);
        assert_eq!(a.specular, Vec3::new(12.0, 13.0, 14.0));
        assert_eq!(a.diffuse, Vec3::new(16.0, 17.0, 18.0));
        assert_eq!(a.lut, [20.0, 21.0]);
        assert_eq!(a.n_dot_v, 22.0);
        assert_eq!(a.radiance, Vec3::new(24.0, 25.0, 26.0));
    }
}
