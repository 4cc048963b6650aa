//! The descriptor sets the shaders read, named once: each set's number,
//! and each binding's number, type and stages, as the set layouts are made
//! from them (`pipeline::Layouts`) and the descriptor writes address them.
//! glsl/common.glsl `#define`s the graphics sets' numbers under the same
//! names (`FRAME_SET`, `FRAME_UNIFORMS`, ...; post.glsl uses them); the
//! tests below check the Rust numbers against that text and against the
//! bindings every compiled shader declares, as layout.rs's tests check the
//! push constants and the frame uniforms.

use ash::vk;

use vk::DescriptorType as T;
use vk::ShaderStageFlags as S;

/// One binding of a set layout: its number, what it holds, which stages
/// read it.
pub type Slot = (u32, vk::DescriptorType, vk::ShaderStageFlags);

/// Set 0 of every graphics pipeline: per frame.
pub const FRAME_SET: u32 = 0;
/// Set 1: per target, what the passes after the scene pass read.
pub const TARGET_SET: u32 = 1;
/// Set 2: per draw, the mesh's textures.
pub const TEXTURE_SET: u32 = 2;

/// Set 0's bindings (glsl/common.glsl).
pub mod frame {
    /// The frame uniforms (`FrameUniforms`).
    pub const UNIFORMS: u32 = 0;
    /// The noise volume.
    pub const NOISE: u32 = 1;
    /// The shadow map, with its comparison sampler.
    pub const SHADOW_MAP: u32 = 2;
    /// The batched draws' model matrices and parameters.
    pub const INSTANCES: u32 = 3;
    /// The skinned draws' joint matrices (and the morph weights).
    pub const JOINTS: u32 = 4;
    /// The mesh registry's influence records.
    pub const INFLUENCES: u32 = 5;
    /// The mesh registry's surface records (texture coordinates, tangents).
    pub const SURFACES: u32 = 6;
    /// The sky's environment cube, prefiltered by roughness (glsl/ibl.glsl).
    pub const ENVIRONMENT: u32 = 7;
    /// Its irradiance, nine spherical-harmonic coefficients (glsl/ibl.glsl).
    pub const IRRADIANCE: u32 = 8;
    /// The split sum's lookup table (glsl/ibl.glsl).
    pub const BRDF_LUT: u32 = 9;
}

/// Set 1's bindings (glsl/post.glsl, glsl/upscale.frag).
pub mod target {
    /// The scene's depth, one sample.
    pub const SCENE_DEPTH: u32 = 0;
    /// The resolved HDR picture.
    pub const HDR: u32 = 1;
    /// The bloom chain's top level.
    pub const BLOOM: u32 = 2;
    /// A lowered frame's tone-mapped picture, which the upscale reads.
    pub const LOWERED: u32 = 3;
    /// The volumes drawn smaller than the scene, which their upsample reads.
    pub const VOLUME: u32 = 4;
}

/// Set 2's bindings (glsl/surface.glsl, glsl/pbr.frag).
pub mod texture {
    pub const BASE_COLOR: u32 = 0;
    pub const NORMAL_MAP: u32 = 1;
    /// glTF's metallicRoughnessTexture (blue metalness, green roughness).
    pub const METAL_ROUGH: u32 = 2;
    /// glTF's occlusionTexture (red).
    pub const OCCLUSION: u32 = 3;
    pub const EMISSIVE: u32 = 4;
}

/// The bloom passes' only set (glsl/bloom.comp).
pub mod bloom {
    /// Its number in the bloom pipeline layout.
    pub const SET: u32 = 0;
    /// The level read (or the HDR picture).
    pub const SOURCE: u32 = 0;
    /// The level written.
    pub const DESTINATION: u32 = 1;
}

/// The environment's compute passes (glsl/env_*.comp, glsl/brdf_lut.comp):
/// each pass's only set holds some of these, under these numbers.
pub mod environment {
    /// Its number in each pass's pipeline layout.
    pub const SET: u32 = 0;
    /// The level or cube read.
    pub const SOURCE: u32 = 0;
    /// The level (or the lookup table) written.
    pub const DESTINATION: u32 = 1;
    /// The irradiance coefficients written.
    pub const IRRADIANCE: u32 = 2;
}

/// The IBL probe's own set, after the frame set (glsl/ibl_probe.comp).
pub mod probe {
    /// Its number in the probe pipeline layout (set 0 is the frame's).
    pub const SET: u32 = 1;
    /// The questions, and the answers written into them.
    pub const PROBES: u32 = 0;
}

/// The noise generator's only set (glsl/noise.comp).
pub mod noise {
    /// Its number in the noise pipeline layout.
    pub const SET: u32 = 0;
    /// The volume written.
    pub const VOLUME: u32 = 0;
}

/// Set 0's layout. The environment's bindings are read by compute too (the
/// IBL probe, glsl/ibl_probe.comp).
pub const FRAME_SLOTS: [Slot; 10] = [
    (
        frame::UNIFORMS,
        T::UNIFORM_BUFFER,
        S::from_raw(S::VERTEX.as_raw() | S::FRAGMENT.as_raw()),
    ),
    (frame::NOISE, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (frame::SHADOW_MAP, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (frame::INSTANCES, T::STORAGE_BUFFER, S::VERTEX),
    (frame::JOINTS, T::STORAGE_BUFFER, S::VERTEX),
    (frame::INFLUENCES, T::STORAGE_BUFFER, S::VERTEX),
    (frame::SURFACES, T::STORAGE_BUFFER, S::VERTEX),
    (
        frame::ENVIRONMENT,
        T::COMBINED_IMAGE_SAMPLER,
        FRAGMENT_COMPUTE,
    ),
    (frame::IRRADIANCE, T::STORAGE_BUFFER, FRAGMENT_COMPUTE),
    (frame::BRDF_LUT, T::COMBINED_IMAGE_SAMPLER, FRAGMENT_COMPUTE),
];

/// The stages that read the environment.
const FRAGMENT_COMPUTE: S = S::from_raw(S::FRAGMENT.as_raw() | S::COMPUTE.as_raw());

/// Set 1's layout.
pub const TARGET_SLOTS: [Slot; 5] = [
    (target::SCENE_DEPTH, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (target::HDR, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (target::BLOOM, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (target::LOWERED, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (target::VOLUME, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
];

/// Set 2's layout.
pub const TEXTURE_SLOTS: [Slot; 5] = [
    (texture::BASE_COLOR, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (texture::NORMAL_MAP, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (texture::METAL_ROUGH, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (texture::OCCLUSION, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
    (texture::EMISSIVE, T::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
];

/// The bloom set's layout.
pub const BLOOM_SLOTS: [Slot; 2] = [
    (bloom::SOURCE, T::COMBINED_IMAGE_SAMPLER, S::COMPUTE),
    (bloom::DESTINATION, T::STORAGE_IMAGE, S::COMPUTE),
];

/// The environment passes' set layouts: each names only what its pass
/// reads and writes (a set layout with bindings left unwritten crashed
/// lavapipe 22.3 when bound). The sky into the cube (glsl/env_sky.comp)
/// and the lookup table (glsl/brdf_lut.comp) write an image.
pub const ENV_WRITE_SLOTS: [Slot; 1] = [(environment::DESTINATION, T::STORAGE_IMAGE, S::COMPUTE)];
/// The prefilter (glsl/env_prefilter.comp): the cube read, a level written.
pub const ENV_PREFILTER_SLOTS: [Slot; 2] = [
    (environment::SOURCE, T::COMBINED_IMAGE_SAMPLER, S::COMPUTE),
    (environment::DESTINATION, T::STORAGE_IMAGE, S::COMPUTE),
];
/// The irradiance (glsl/env_sh.comp): a level read, the coefficients written.
pub const ENV_SH_SLOTS: [Slot; 2] = [
    (environment::SOURCE, T::COMBINED_IMAGE_SAMPLER, S::COMPUTE),
    (environment::IRRADIANCE, T::STORAGE_BUFFER, S::COMPUTE),
];

/// The probe set's layout.
pub const PROBE_SLOTS: [Slot; 1] = [(probe::PROBES, T::STORAGE_BUFFER, S::COMPUTE)];

/// The noise set's layout.
pub const NOISE_SLOTS: [Slot; 1] = [(noise::VOLUME, T::STORAGE_IMAGE, S::COMPUTE)];

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::render::shaders;
    use crate::render::spirv::spirv_descriptors;

    const COMMON_GLSL: &str = include_str!("../../glsl/common.glsl");
    const POST_GLSL: &str = include_str!("../../glsl/post.glsl");

    /// The `#define NAME NUMBER` lines of a GLSL text.
    fn defines(glsl: &str) -> BTreeMap<String, u32> {
        glsl.lines()
            .filter_map(|l| {
                let mut words = l.split_whitespace();
                (words.next()? == "#define").then_some(())?;
                let name = words.next()?.to_string();
                let value = words.next()?.parse().ok()?;
                Some((name, value))
            })
            .collect()
    }

    #[test]
    fn common_glsl_defines_the_rust_numbers() {
        let want: BTreeMap<String, u32> = [
            ("FRAME_SET", FRAME_SET),
            ("FRAME_UNIFORMS", frame::UNIFORMS),
            ("FRAME_NOISE", frame::NOISE),
            ("FRAME_SHADOW_MAP", frame::SHADOW_MAP),
            ("FRAME_INSTANCES", frame::INSTANCES),
            ("FRAME_JOINTS", frame::JOINTS),
            ("FRAME_INFLUENCES", frame::INFLUENCES),
            ("FRAME_SURFACES", frame::SURFACES),
            ("FRAME_ENVIRONMENT", frame::ENVIRONMENT),
            ("FRAME_IRRADIANCE", frame::IRRADIANCE),
            ("FRAME_BRDF_LUT", frame::BRDF_LUT),
            ("TARGET_SET", TARGET_SET),
            ("TARGET_SCENE_DEPTH", target::SCENE_DEPTH),
            ("TARGET_HDR", target::HDR),
            ("TARGET_BLOOM", target::BLOOM),
            ("TARGET_LOWERED", target::LOWERED),
            ("TARGET_VOLUME", target::VOLUME),
            ("TEXTURE_SET", TEXTURE_SET),
            ("TEXTURE_BASE_COLOR", texture::BASE_COLOR),
            ("TEXTURE_NORMAL_MAP", texture::NORMAL_MAP),
            ("TEXTURE_METAL_ROUGH", texture::METAL_ROUGH),
            ("TEXTURE_OCCLUSION", texture::OCCLUSION),
            ("TEXTURE_EMISSIVE", texture::EMISSIVE),
        ]
        .into_iter()
        .map(|(name, n)| (name.to_string(), n))
        .collect();
        let got: BTreeMap<String, u32> = defines(COMMON_GLSL)
            .into_iter()
            .filter(|(name, _)| {
                ["FRAME_", "TARGET_", "TEXTURE_"]
                    .iter()
                    .any(|p| name.starts_with(p))
            })
            .collect();
        assert_eq!(got, want);
    }

    #[test]
    fn the_includes_name_their_sets_and_bindings() {
        // Every `set =` and `binding =` of the shared includes is a name
        // from the list above, never a number.
        for (file, glsl) in [("common.glsl", COMMON_GLSL), ("post.glsl", POST_GLSL)] {
            let mut qualifiers = 0;
            for l in glsl
                .lines()
                .filter(|l| l.trim_start().starts_with("layout("))
            {
                for key in ["set = ", "binding = "] {
                    if let Some(at) = l.find(key) {
                        qualifiers += 1;
                        let value = &l[at + key.len()..];
                        assert!(
                            !value.starts_with(|c: char| c.is_ascii_digit()),
                            "{file}: a number where a name belongs: {l}"
                        );
                    }
                }
            }
            assert!(qualifiers > 0, "{file} declares no bindings");
        }
    }

    /// The sets a pipeline layout has: each set's number, the name of its
    /// slot list and its slots.
    type Sets = Vec<(u32, &'static str, &'static [Slot])>;

    /// The bindings each compiled shader declares are in the layouts its
    /// pipeline is made with, at the same number and of the same type.
    #[test]
    fn every_shader_binds_what_its_layout_declares() {
        let frame: (u32, &str, &[Slot]) = (FRAME_SET, "frame", &FRAME_SLOTS);
        let graphics: Sets = vec![
            frame,
            (TARGET_SET, "target", &TARGET_SLOTS),
            (TEXTURE_SET, "texture", &TEXTURE_SLOTS),
        ];
        let bloom: Sets = vec![(bloom::SET, "bloom", &BLOOM_SLOTS)];
        let noise: Sets = vec![(noise::SET, "noise", &NOISE_SLOTS)];
        let env_write: Sets = vec![(environment::SET, "environment write", &ENV_WRITE_SLOTS)];
        let env_prefilter: Sets = vec![(environment::SET, "prefilter", &ENV_PREFILTER_SLOTS)];
        let env_sh: Sets = vec![(environment::SET, "irradiance", &ENV_SH_SLOTS)];
        // The probe reads the frame's set 0 and its own set 1.
        let probe: Sets = vec![frame, (probe::SET, "probe", &PROBE_SLOTS)];
        let mut shaders: Vec<(&str, &[u8], Sets)> = vec![
            ("mesh.vert", shaders::MESH_VERT, graphics.clone()),
            ("shadow.vert", shaders::SHADOW_VERT, graphics.clone()),
            ("flame.vert", shaders::FLAME_VERT, graphics.clone()),
            (
                "fullscreen.vert",
                shaders::FULLSCREEN_VERT,
                graphics.clone(),
            ),
            ("sky.frag", shaders::SKY_FRAG, graphics.clone()),
            ("tonemap.frag", shaders::TONEMAP_FRAG, graphics.clone()),
            ("upscale.frag", shaders::UPSCALE_FRAG, graphics.clone()),
            ("bloom.comp", shaders::BLOOM_COMP, bloom.clone()),
            ("noise.comp", shaders::NOISE_COMP, noise.clone()),
            ("env_sky.comp", shaders::ENV_SKY_COMP, env_write.clone()),
            (
                "env_prefilter.comp",
                shaders::ENV_PREFILTER_COMP,
                env_prefilter.clone(),
            ),
            (
                "volume_upsample.frag",
                shaders::VOLUME_UPSAMPLE_FRAG,
                graphics.clone(),
            ),
            ("env_sh.comp", shaders::ENV_SH_COMP, env_sh.clone()),
            ("brdf_lut.comp", shaders::BRDF_LUT_COMP, env_write.clone()),
            ("ibl_probe.comp", shaders::IBL_PROBE_COMP, probe.clone()),
        ];
        for s in crate::common::material::Shader::ALL {
            shaders.push((s.name(), shaders::fragment(s), graphics.clone()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for (name, spirv, layouts) in shaders {
            let declared = spirv_descriptors(&shaders::words(spirv));
            for (set, binding, ty) in declared {
                let found = layouts.iter().find(|(n, _, _)| *n == set);
                let slot = found.and_then(|(_, _, slots)| slots.iter().find(|s| s.0 == binding));
                assert_eq!(
                    slot.map(|s| s.1),
                    Some(ty),
                    "{name}: set {set} binding {binding}"
                );
                if let Some((_, list, _)) = found {
                    seen.insert((*list, binding));
                }
            }
        }
        // Every binding of every set is read by some shader.
        let all = [
            graphics,
            bloom,
            noise,
            env_write,
            env_prefilter,
            env_sh,
            probe,
        ]
        .concat();
        for (set, list, slots) in all {
            for slot in slots {
                assert!(
                    seen.contains(&(list, slot.0)),
                    "{list} set {set} binding {}",
                    slot.0
                );
            }
        }
    }
}
