//! The frame slots: per frame in flight, the uniform buffer, the batched
//! draws' instances and the skinned draws' joints, and set 0 (see
//! [`crate::render::bindings::frame`]) naming them with the noise volume,
//! the shadow map and the mesh registry's buffers. A slot is rewritten
//! only once its last frame has finished.

use ash::vk;
use glam::Mat4;
use gpu_allocator::MemoryLocation;

use crate::render::bindings::{FRAME_SLOTS, frame};
use crate::render::context::Context;
use crate::render::drawlist::{MAX_INSTANCES, MAX_JOINTS, Push};
use crate::render::environment::{Environment, IRRADIANCE_BYTES};
use crate::render::error::{Context as _, Result};
use crate::render::guard::Guard;
use crate::render::layout::{FrameUniforms, PUSH_CONSTANTS_SIZE};
use crate::render::memory::{Buffer, Image};
use crate::render::mesh::Meshes;
use crate::render::pipeline::descriptor_pool;
use crate::render::sampled::SampledImage;

/// One frame in flight's buffers and set 0.
pub struct FrameSlot {
    pub uniforms: Buffer,
    /// Model matrices and parameters of batched draws (as push constants).
    instances: Buffer,
    /// Joint matrices of skinned draws.
    joints: Buffer,
    pub set: vk::DescriptorSet,
    /// The mesh upload (`Meshes::id`) whose influences the set points at.
    meshes_bound: u64,
}

/// What every slot's set 0 names besides its own buffers.
pub struct SharedImages<'a> {
    pub noise: &'a SampledImage,
    pub shadow_map: &'a Image,
    pub shadow_sampler: vk::Sampler,
    /// The sky's environment: its cube, irradiance and lookup table.
    pub environment: &'a Environment,
}

/// A descriptor pool for `frames_in_flight` sets 0.
pub fn frame_pool(ctx: &Context, frames_in_flight: usize) -> Result<vk::DescriptorPool> {
    descriptor_pool(ctx, "frame", &vec![&FRAME_SLOTS[..]; frames_in_flight])
}

/// Bytes of a slot's uniform buffer.
const UNIFORM_BYTES: u64 = std::mem::size_of::<FrameUniforms>() as u64;
/// Bytes of a slot's instance buffer.
const INSTANCE_BYTES: u64 = (MAX_INSTANCES * PUSH_CONSTANTS_SIZE as usize) as u64;
/// Bytes of a slot's joint buffer.
const JOINT_BYTES: u64 = (MAX_JOINTS * std::mem::size_of::<Mat4>()) as u64;

impl FrameSlot {
    /// Slot `i`: its buffers, and its set 0 from `pool` with `layout`,
    /// pointing at them, at `shared` and at `meshes`.
    pub fn new(
        ctx: &Context,
        i: usize,
        (pool, layout): (vk::DescriptorPool, vk::DescriptorSetLayout),
        shared: &SharedImages,
        meshes: &Meshes,
    ) -> Result<FrameSlot> {
        let buffer = |bytes, usage, name: String| -> Result<Guard<Buffer>> {
            let b = Buffer::new(ctx, bytes, usage, MemoryLocation::CpuToGpu, &name)?;
            // SAFETY: nothing refers to it before the slot is returned.
            Ok(unsafe { Guard::new(ctx, b) })
        };
        use vk::BufferUsageFlags as U;
        let uniforms = buffer(
            UNIFORM_BYTES,
            U::UNIFORM_BUFFER,
            format!("frame uniforms {i}"),
        )?;
        let instances = buffer(
            INSTANCE_BYTES,
            U::STORAGE_BUFFER,
            format!("frame instances {i}"),
        )?;
        let joints = buffer(JOINT_BYTES, U::STORAGE_BUFFER, format!("frame joints {i}"))?;
        let layouts = [layout];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: the pool was sized for one set per frame in flight and the layouts are live.
        let set = match unsafe { ctx.device.allocate_descriptor_sets(&alloc) } {
            Ok(s) => s[0],
            Err(e) => return Err(e).ctx("allocating a frame descriptor set"),
        };
        ctx.namer.name(set, &format!("frame set {i}"));
        let mut slot = FrameSlot {
            uniforms: uniforms.keep(),
            instances: instances.keep(),
            joints: joints.keep(),
            set,
            meshes_bound: 0,
        };
        // SAFETY: the set was just allocated and no submission uses it yet.
        unsafe {
            slot.describe(ctx, shared);
            slot.bind_meshes(ctx, meshes);
        }
        Ok(slot)
    }

    /// Points the set at the slot's buffers and at `shared`.
    ///
    /// # Safety
    /// No submission that uses the set may be pending.
    unsafe fn describe(&self, ctx: &Context, shared: &SharedImages) {
        let buffer_info = [vk::DescriptorBufferInfo::default()
            .buffer(self.uniforms.raw)
            .range(UNIFORM_BYTES)];
        let instance_info = [vk::DescriptorBufferInfo::default()
            .buffer(self.instances.raw)
            .range(INSTANCE_BYTES)];
        let joint_info = [vk::DescriptorBufferInfo::default()
            .buffer(self.joints.raw)
            .range(JOINT_BYTES)];
        let noise_info = [vk::DescriptorImageInfo::default()
            .sampler(shared.noise.sampler)
            .image_view(shared.noise.image.view)
            .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
        let shadow_info = [vk::DescriptorImageInfo::default()
            .sampler(shared.shadow_sampler)
            .image_view(shared.shadow_map.view)
            .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
        let env = shared.environment;
        let sampled = |view| {
            [vk::DescriptorImageInfo::default()
                .sampler(env.sampler)
                .image_view(view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
        };
        let cube_info = sampled(env.specular.view);
        let lut_info = sampled(env.lut.view);
        let irradiance_info = [vk::DescriptorBufferInfo::default()
            .buffer(env.irradiance.raw)
            .range(IRRADIANCE_BYTES)];
        let write = |binding, ty| {
            vk::WriteDescriptorSet::default()
                .dst_set(self.set)
                .dst_binding(binding)
                .descriptor_type(ty)
        };
        use vk::DescriptorType as T;
        let writes = [
            write(frame::UNIFORMS, T::UNIFORM_BUFFER).buffer_info(&buffer_info),
            write(frame::NOISE, T::COMBINED_IMAGE_SAMPLER).image_info(&noise_info),
            write(frame::SHADOW_MAP, T::COMBINED_IMAGE_SAMPLER).image_info(&shadow_info),
            write(frame::INSTANCES, T::STORAGE_BUFFER).buffer_info(&instance_info),
            write(frame::JOINTS, T::STORAGE_BUFFER).buffer_info(&joint_info),
            write(frame::ENVIRONMENT, T::COMBINED_IMAGE_SAMPLER).image_info(&cube_info),
            write(frame::IRRADIANCE, T::STORAGE_BUFFER).buffer_info(&irradiance_info),
            write(frame::BRDF_LUT, T::COMBINED_IMAGE_SAMPLER).image_info(&lut_info),
        ];
        // SAFETY: the caller's promise; the buffers and images the set names are the
        // renderer's, which outlive every frame recorded with them.
        unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
    }

    /// Points the set at `meshes`' influences and texture coordinates,
    /// unless it does already.
    ///
    /// # Safety
    /// No submission that uses the set may be pending.
    pub unsafe fn bind_meshes(&mut self, ctx: &Context, meshes: &Meshes) {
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
                .dst_binding(frame::INFLUENCES)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&info),
            vk::WriteDescriptorSet::default()
                .dst_set(self.set)
                .dst_binding(frame::SURFACES)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&uvs),
        ];
        // SAFETY: the caller's promise; the buffer lives as long as `meshes`,
        // which outlives every frame recorded with it (the deletion queue).
        unsafe { ctx.device.update_descriptor_sets(&write, &[]) };
        self.meshes_bound = meshes.id;
    }

    /// Writes the frame's batched instances and joint matrices (the host
    /// writes before the submission are visible to it).
    pub fn write_draws(&mut self, instances: &[Push], joints: &[Mat4]) {
        let bytes = instances.as_flattened();
        self.instances.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
        let mapped = self.joints.mapped_mut();
        for (out, m) in mapped.chunks_exact_mut(64).zip(joints) {
            for (o, f) in out.chunks_exact_mut(4).zip(m.to_cols_array()) {
                o.copy_from_slice(&f.to_ne_bytes());
            }
        }
    }

    /// Destroys its buffers (the set goes with its pool).
    ///
    /// # Safety
    /// No pending command buffer uses them.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract.
        unsafe {
            self.uniforms.destroy(ctx);
            self.instances.destroy(ctx);
            self.joints.destroy(ctx);
        }
    }
}
