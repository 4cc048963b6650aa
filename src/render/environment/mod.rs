//! Image-based light from the sky: the sky the sky pass draws, rendered
//! into a cube seen from the middle of the scene whenever it changes
//! ([`CubeLook`]), and what shaders read of it through glsl/ibl.glsl:
//!
//! - `radiance`: the sky, [`CUBE_SIZE`] texels a face, with its chain of
//!   2x2 means ([`RADIANCE_LEVELS`]): what the passes below read;
//! - `specular` (`environment` in the shaders): level m the sky convolved
//!   with the GGX lobe of roughness m / ([`SPECULAR_LEVELS`] - 1), by the
//!   split sum of Karis, "Real Shading in Unreal Engine 4" (SIGGRAPH 2013),
//!   level 0 the sky itself;
//! - `irradiance`: the sky's irradiance over pi, nine spherical-harmonic
//!   coefficients (Ramamoorthi and Hanrahan, SIGGRAPH 2001);
//! - `lut`: the split sum's scale and bias of F0 by n.v and roughness,
//!   made once at start-up.
//!
//! The renderer records [`Environment::update`] at the start of each frame;
//! it records nothing while the sky stays the same. `passes` holds the
//! compute pipelines and sets, `record` what a new sky records, `lut` the
//! table, `look` what a cube is drawn from, `readback` and `probe` what the
//! tests read of it.

pub mod look;
mod lut;
mod passes;
pub mod probe;
pub mod readback;
mod record;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::error::{Context as _, Result};
use super::guard::{Guard, destroy_by_own_method};
use super::memory::{Buffer, Image, ImageDesc, Use};
use look::CubeLook;
use passes::{Named, Passes};

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Texels across each face of the cube's level 0.
///
/// Sized to the prefilter's budget (at most 50 ms on lavapipe on a 2-core
/// EPYC): what it holds is lighting, read through GGX lobes and spherical
/// harmonics that blur it further. The sky pass draws the sky itself per
/// pixel: read from this cube, its gradient stepped at the horizon, where
/// pow(y, 0.55) is steepest.
pub const CUBE_SIZE: u32 = 64;
/// The radiance cube's levels: 64 texels down to 1.
pub const RADIANCE_LEVELS: u32 = 7;
/// The specular cube's levels (64 texels down to 2), for roughness 0, 0.2,
/// .. 1; glsl/ibl.glsl's IBL_SPECULAR_LEVELS.
pub const SPECULAR_LEVELS: u32 = 6;
/// GGX samples per texel of a specular level: few, as each reads the
/// radiance chain at the level its solid angle covers (filtered importance
/// sampling, glsl/env_prefilter.comp).
pub const PREFILTER_SAMPLES: u32 = 32;
/// The radiance level the irradiance is projected from (32 texels a face).
pub const SH_LEVEL: u32 = 1;
/// Texels across the lookup table (n.v) and down it (roughness).
pub const LUT_SIZE: u32 = 32;
/// GGX samples per texel of the lookup table.
pub const LUT_SAMPLES: u32 = 512;
/// Every image of the environment.
pub const FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Bytes of the irradiance coefficients: nine vec4s.
pub const IRRADIANCE_BYTES: u64 = 9 * 16;

const _: () = assert!(CUBE_SIZE >> (RADIANCE_LEVELS - 1) == 1);
const _: () = assert!(SPECULAR_LEVELS <= RADIANCE_LEVELS && SH_LEVEL < RADIANCE_LEVELS);

/// How the shaders read the environment's images: fragment shaders, and the
/// probe's compute shader.
pub const READ: Use = (
    P::from_raw(P::FRAGMENT_SHADER.as_raw() | P::COMPUTE_SHADER.as_raw()),
    A::SHADER_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);

/// The sky's environment and the passes that make it.
pub struct Environment {
    radiance: Image,
    pub specular: Image,
    pub irradiance: Buffer,
    pub lut: Image,
    /// Trilinear and clamped: the cubes' and the table's.
    pub sampler: vk::Sampler,
    passes: Passes,
    /// The sky whose environment the images hold, once one was recorded.
    holds: Option<CubeLook>,
    /// How many times an environment was recorded.
    renders: u64,
}

impl Environment {
    /// The images, the buffer, the passes, and the lookup table (made and
    /// waited for); the cube is drawn by the first frame's
    /// [`Environment::update`].
    pub fn new(ctx: &Context) -> Result<Environment> {
        use vk::ImageUsageFlags as U;
        let color = vk::ImageAspectFlags::COLOR;
        let cube = |name, mips, usage| {
            let square = vk::Extent2D {
                width: CUBE_SIZE,
                height: CUBE_SIZE,
            };
            let d = ImageDesc::d2(name, FORMAT, square, usage, color).mips(mips);
            let image = Image::cube(ctx, &d)?;
            // SAFETY: (each guard here) nothing is submitted with them before they are kept,
            // but the lookup table's fill, which `submit_once` waits for.
            Ok::<_, super::error::RenderError>(unsafe { Guard::new(ctx, image) })
        };
        let usage = U::STORAGE | U::SAMPLED | U::TRANSFER_SRC;
        let radiance = cube(
            "environment radiance",
            RADIANCE_LEVELS,
            usage | U::TRANSFER_DST,
        )?;
        let specular = cube("environment specular", SPECULAR_LEVELS, usage)?;
        let side = vk::Extent2D {
            width: LUT_SIZE,
            height: LUT_SIZE,
        };
        let lut = Image::new(
            ctx,
            &ImageDesc::d2("brdf lookup table", FORMAT, side, usage, color),
        )?;
        // SAFETY: as above.
        let lut = unsafe { Guard::new(ctx, lut) };
        let irradiance = Buffer::new(
            ctx,
            IRRADIANCE_BYTES,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::GpuToCpu,
            "environment irradiance",
        )?;
        // SAFETY: as above.
        let irradiance = unsafe { Guard::new(ctx, irradiance) };
        let sampler = sampler(ctx)?;
        // SAFETY: as above.
        let sampler = unsafe { Guard::new(ctx, sampler) };
        let named = Named {
            radiance: &radiance,
            specular: &specular,
            lut: &lut,
            irradiance: &irradiance,
            sampler: *sampler,
        };
        let passes = Passes::new(ctx, &named)?;
        // SAFETY: as above.
        let passes = unsafe { Guard::new(ctx, passes) };
        lut::generate(ctx, &passes, &lut)?;
        Ok(Environment {
            radiance: radiance.keep(),
            specular: specular.keep(),
            irradiance: irradiance.keep(),
            lut: lut.keep(),
            sampler: sampler.keep(),
            passes: passes.keep(),
            holds: None,
            renders: 0,
        })
    }

    /// How many environments were recorded (once per sky that changed).
    pub fn renders(&self) -> u64 {
        self.renders
    }

    /// The sky the environment holds (after the first frame).
    pub fn holds(&self) -> Option<&CubeLook> {
        self.holds.as_ref()
    }

    /// The radiance cube: the sky, and its chain of means.
    pub fn radiance(&self) -> &Image {
        &self.radiance
    }

    /// Destroys what it owns.
    ///
    /// # Safety
    /// The GPU no longer uses it: no pending command buffer records its
    /// passes or binds a set that names its images.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract.
        unsafe {
            self.passes.destroy(ctx);
            ctx.device.destroy_sampler(self.sampler, None);
            self.lut.destroy(ctx);
            self.irradiance.destroy(ctx);
            self.specular.destroy(ctx);
            self.radiance.destroy(ctx);
        }
    }
}

destroy_by_own_method!(Environment);

/// The trilinear, clamped sampler of the cubes and the table (every level).
fn sampler(ctx: &Context) -> Result<vk::Sampler> {
    let clamp = vk::SamplerAddressMode::CLAMP_TO_EDGE;
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::LINEAR)
        .min_filter(vk::Filter::LINEAR)
        .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
        .address_mode_u(clamp)
        .address_mode_v(clamp)
        .address_mode_w(clamp)
        .max_lod(vk::LOD_CLAMP_NONE);
    // SAFETY: valid create info; destroyed with the environment.
    let s = unsafe { ctx.device.create_sampler(&info, None) }
        .ctx("creating the environment sampler")?;
    ctx.namer.name(s, "environment sampler");
    Ok(s)
}
