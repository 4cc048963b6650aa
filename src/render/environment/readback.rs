//! What the tests read back of the environment: a level of a cube (its six
//! faces), the lookup table, the irradiance coefficients; half floats as
//! f32. Each waits for the device (`submit_once`), so call it between
//! frames once the frames that drew the environment have finished.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::{Environment, READ};
use crate::render::context::Context;
use crate::render::error::{RenderError, Result};
use crate::render::memory::{Buffer, Image, host_read, image_barrier};

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// One level of an image: RGBA per texel, faces (layers) one after the
/// other, each row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Texels across (and down: the faces are square, the table too).
    pub size: u32,
    pub layers: u32,
    pub texels: Vec<[f32; 4]>,
}

impl Level {
    /// The texel at (x, y) of `layer`.
    pub fn at(&self, layer: u32, x: u32, y: u32) -> [f32; 4] {
        self.texels[((layer * self.size + y) * self.size + x) as usize]
    }
}

/// An IEEE 754 binary16 value as f32 (normals, subnormals, infinities, NaN).
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((h >> 10) & 0x1f);
    let mantissa = f32::from(h & 0x3ff);
    match exponent {
        0 => sign * mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

/// Level `level` of `image` (RGBA16F, `layers` layers), copied to the host.
/// The image must be in the shaders' read state (as the environment leaves
/// it), and is left there.
pub fn read_level(ctx: &Context, image: &Image, level: u32, layers: u32) -> Result<Level> {
    if level >= image.mips {
        return Err(RenderError::Other(format!(
            "reading level {level} of an image of {} levels",
            image.mips
        )));
    }
    let extent = image.mip_extent(level);
    let texels = u64::from(extent.width * extent.height * layers);
    let buffer = Buffer::new(
        ctx,
        texels * 8,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
        "environment readback",
    )?;
    let color = vk::ImageAspectFlags::COLOR;
    let copied = ctx.submit_once("reading back the environment", |cmd| {
        image_barrier(
            ctx,
            cmd,
            image.raw,
            color,
            (READ.0, A::NONE, READ.2),
            (P::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
        );
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(color)
                    .mip_level(level)
                    .layer_count(layers),
            )
            .image_extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })];
        let to_host = [host_read(buffer.raw, P::COPY, A::TRANSFER_WRITE)];
        // SAFETY: recording; the image is a transfer source (the barrier above) and the
        // buffer holds every texel of the level's layers; both outlive the submission.
        unsafe {
            ctx.device.cmd_copy_image_to_buffer(
                cmd,
                image.raw,
                L::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &region,
            );
            ctx.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
            );
        }
        image_barrier(
            ctx,
            cmd,
            image.raw,
            color,
            (P::COPY, A::NONE, L::TRANSFER_SRC_OPTIMAL),
            READ,
        );
    });
    let out = copied.map(|_| {
        let halves: Vec<f32> = buffer
            .mapped()
            .chunks_exact(2)
            .map(|b| f16_to_f32(u16::from_ne_bytes([b[0], b[1]])))
            .collect();
        Level {
            size: extent.width,
            layers,
            texels: halves
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect(),
        }
    });
    // SAFETY: `submit_once` returned: the copy into it finished or never ran.
    unsafe { buffer.destroy(ctx) };
    out
}

impl Environment {
    /// Level `level` of the specular cube (`environment` in the shaders).
    pub fn read_specular(&self, ctx: &Context, level: u32) -> Result<Level> {
        self.drawn()?;
        read_level(ctx, &self.specular, level, 6)
    }

    /// Level `level` of the radiance cube.
    pub fn read_radiance(&self, ctx: &Context, level: u32) -> Result<Level> {
        self.drawn()?;
        read_level(ctx, &self.radiance, level, 6)
    }

    /// The lookup table: A in red, B in green, n.v across, roughness down.
    pub fn read_lut(&self, ctx: &Context) -> Result<Level> {
        read_level(ctx, &self.lut, 0, 1)
    }

    /// The nine irradiance coefficients (rgb), in sh.glsl's order.
    pub fn read_irradiance(&self, ctx: &Context) -> Result<[[f32; 3]; 9]> {
        self.drawn()?;
        // Whatever the shaders wrote is made visible to the host.
        ctx.submit_once("reading back the irradiance", |cmd| {
            self.buffer_barrier(
                ctx,
                cmd,
                (P::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE),
                (P::HOST, A::HOST_READ),
            );
        })?;
        let mut out = [[0.0; 3]; 9];
        for (o, c) in out
            .iter_mut()
            .zip(self.irradiance.mapped().chunks_exact(16))
        {
            for (v, b) in o.iter_mut().zip(c.chunks_exact(4)) {
                *v = f32::from_ne_bytes([b[0], b[1], b[2], b[3]]);
            }
        }
        Ok(out)
    }

    /// An environment was recorded (by a frame).
    fn drawn(&self) -> Result<()> {
        match self.holds {
            Some(_) => Ok(()),
            None => Err(RenderError::Other(
                "the environment is drawn by the first frame: render one first".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_floats_read_as_their_values() {
        assert_eq!(f16_to_f32(0x0000), 0.0);
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        assert_eq!(f16_to_f32(0x7bff), 65504.0);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x03ff), 1023.0 * 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
        assert_eq!(f16_to_f32(0xfc00), f32::NEG_INFINITY);
        assert!(f16_to_f32(0x7e00).is_nan());
    }

    #[test]
    fn a_level_finds_its_texels_face_by_face() {
        let texels = (0..2 * 3 * 3).map(|i| [i as f32, 0.0, 0.0, 1.0]).collect();
        let l = Level {
            size: 3,
            layers: 2,
            texels,
        };
        assert_eq!(l.at(0, 0, 0)[0], 0.0);
        assert_eq!(l.at(0, 2, 1)[0], 5.0);
        assert_eq!(l.at(1, 1, 2)[0], 16.0);
    }
}
