//! SPIR-V compiled from `glsl/` by build.rs.

use crate::common::material::Shader;

macro_rules! spirv {
    ($file:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $file, ".spv"))
    };
}

pub const MESH_VERT: &[u8] = spirv!("mesh.vert");
pub const NOISE_COMP: &[u8] = spirv!("noise.comp");
pub const SHADOW_VERT: &[u8] = spirv!("shadow.vert");
pub const SHADOW_MASK_VERT: &[u8] = spirv!("shadow_mask.vert");
pub const SHADOW_MASK_FRAG: &[u8] = spirv!("shadow_mask.frag");
pub const FULLSCREEN_VERT: &[u8] = spirv!("fullscreen.vert");
pub const SKY_FRAG: &[u8] = spirv!("sky.frag");
pub const TONEMAP_FRAG: &[u8] = spirv!("tonemap.frag");
pub const UPSCALE_FRAG: &[u8] = spirv!("upscale.frag");
pub const VOLUME_UPSAMPLE_FRAG: &[u8] = spirv!("volume_upsample.frag");
pub const FLAME_VERT: &[u8] = spirv!("flame.vert");
pub const BLOOM_COMP: &[u8] = spirv!("bloom.comp");
pub const ENV_SKY_COMP: &[u8] = spirv!("env_sky.comp");
pub const ENV_PREFILTER_COMP: &[u8] = spirv!("env_prefilter.comp");
pub const ENV_SH_COMP: &[u8] = spirv!("env_sh.comp");
pub const BRDF_LUT_COMP: &[u8] = spirv!("brdf_lut.comp");
pub const IBL_PROBE_COMP: &[u8] = spirv!("ibl_probe.comp");

/// The fragment shader of each material shader.
pub fn fragment(shader: Shader) -> &'static [u8] {
    match shader {
        Shader::Lambert => spirv!("lambert.frag"),
        Shader::Fire => spirv!("fire.frag"),
        Shader::Clouds => spirv!("clouds.frag"),
        Shader::Marble => spirv!("marble.frag"),
        Shader::Lava => spirv!("lava.frag"),
        Shader::Plasma => spirv!("plasma.frag"),
        Shader::Flame => spirv!("flame.frag"),
        Shader::Pbr => spirv!("pbr.frag"),
    }
}

/// SPIR-V bytes as words (checks the magic number and alignment).
pub fn words(bytes: &[u8]) -> Vec<u32> {
    ash::util::read_spv(&mut std::io::Cursor::new(bytes)).expect("build.rs wrote valid SPIR-V")
}
