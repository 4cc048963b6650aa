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

/// The noise generator's only set (glsl/noise.comp).
pub mod noise {
    /// Its number in the noise pipeline layout.
    pub const SET: u32 = 0;
    /// The volume written.
    pub const VOLUME: u32 = 0;
}

/// Set 0's layout.
pub const FRAME_SLOTS: [Slot; 7] = [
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
];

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

    /// The sets a pipeline layout has: each set's number and its slots.
    type Sets = Vec<(u32, &'static [Slot])>;

    /// The bindings each compiled shader declares are in the layouts its
    /// pipeline is made with, at the same number and of the same type.
    #[test]
    fn every_shader_binds_what_its_layout_declares() {
        let graphics: Sets = vec![
            (FRAME_SET, &FRAME_SLOTS),
            (TARGET_SET, &TARGET_SLOTS),
            (TEXTURE_SET, &TEXTURE_SLOTS),
        ];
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
            (
                "volume_upsample.frag",
                shaders::VOLUME_UPSAMPLE_FRAG,
                graphics.clone(),
            ),
            (
                "bloom.comp",
                shaders::BLOOM_COMP,
                vec![(bloom::SET, &BLOOM_SLOTS)],
            ),
            (
                "noise.comp",
                shaders::NOISE_COMP,
                vec![(noise::SET, &NOISE_SLOTS)],
            ),
        ];
        for s in crate::common::material::Shader::ALL {
            shaders.push((s.name(), shaders::fragment(s), graphics.clone()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for (name, spirv, layouts) in shaders {
            let declared = spirv_descriptors(&shaders::words(spirv));
            for (set, binding, ty) in declared {
                let slot = layouts
                    .iter()
                    .find(|(n, _)| *n == set)
                    .and_then(|(_, slots)| slots.iter().find(|s| s.0 == binding));
                assert_eq!(
                    slot.map(|s| s.1),
                    Some(ty),
                    "{name}: set {set} binding {binding}"
                );
                seen.insert((name.contains(".comp"), set, binding));
            }
        }
        // Every binding of the graphics sets is read by some shader.
        for (set, slots) in graphics {
            for slot in slots {
                assert!(
                    seen.contains(&(false, set, slot.0)),
                    "set {set} binding {}",
                    slot.0
                );
            }
        }
        for (set, slots) in [(bloom::SET, &BLOOM_SLOTS[..]), (noise::SET, &NOISE_SLOTS)] {
            for slot in slots {
                assert!(
                    seen.contains(&(true, set, slot.0)),
                    "compute set {set} binding {}",
                    slot.0
                );
            }
        }
    }
}
