//! The textures of one mesh upload on the device, and the descriptor sets
//! (set 2) draws bind: a set per set of maps (base colour, normal map,
//! metal/rough, occlusion, emissive) some mesh draws with, and the plain
//! set of white texels and the flat one for meshes with none.

use std::sync::Arc;

use ash::vk;

use super::pack::TextureSet;
use crate::common::geometry::{Sampler, Texture};
use crate::render::bindings::TEXTURE_SLOTS;
use crate::render::bindings::texture::NORMAL_MAP;
use crate::render::context::Context;
use crate::render::error::Result;
use crate::render::guard::{Guard, destroy_by_own_method};
use crate::render::pipeline::descriptor_pool;
use crate::render::sampled::SampledImage;
use crate::render::texture::{self, MAPS};

/// The textures of one upload: each image once per use, the white texel
/// (no base colour, metal/rough, occlusion or emission: 1 times the
/// factor) and the flat one (no normal map), a set per set of maps some
/// mesh draws with, the set of none, and their pool.
pub struct Textures {
    all: Vec<SampledImage>,
    white: SampledImage,
    flat: SampledImage,
    sets: Vec<vk::DescriptorSet>,
    plain: vk::DescriptorSet,
    pool: vk::DescriptorPool,
}

impl Textures {
    /// Uploads `images` and makes a set for each of `maps` (and the plain
    /// set) with `layout`.
    pub fn new(
        ctx: &Context,
        images: &[(Arc<Texture>, bool)],
        maps: &[TextureSet],
        layout: vk::DescriptorSetLayout,
    ) -> Result<Textures> {
        let pool = descriptor_pool(ctx, "texture", &vec![&TEXTURE_SLOTS[..]; maps.len() + 1])?;
        // SAFETY: no command buffer binds its sets before the textures are returned.
        let pool = unsafe { Guard::new(ctx, pool) };
        // SAFETY: their uploads ran through `submit_once`, which waited; nothing uses them
        // before they are returned.
        let mut all = unsafe { Guard::new(ctx, Vec::new()) };
        // A flat normal: (0, 0, 1) as 128, 128, 255.
        all.push(texture::upload(ctx, &texel("white", [255; 4]), true)?);
        all.push(texture::upload(
            ctx,
            &texel("flat", [128, 128, 255, 255]),
            false,
        )?);
        for (t, srgb) in images {
            all.push(texture::upload(ctx, t, *srgb)?);
        }
        // The white texel stands in for every missing map but the normal
        // map, which the flat one stands in for.
        let set = |m: &TextureSet| {
            let images: [&SampledImage; MAPS] = std::array::from_fn(|k| {
                let stand_in = usize::from(k == NORMAL_MAP as usize);
                &all[m[k].map_or(stand_in, |i| i + 2)]
            });
            texture::material_set(ctx, *pool, layout, &images)
        };
        let plain = set(&[None; MAPS])?;
        let sets = maps.iter().map(set).collect::<Result<Vec<_>>>()?;
        let mut all = all.keep().into_iter();
        let (white, flat) = (all.next().expect("white"), all.next().expect("flat"));
        Ok(Textures {
            all: all.collect(),
            white,
            flat,
            sets,
            plain,
            pool: pool.keep(),
        })
    }

    /// The set of `maps` (an index into the upload's sets of maps), or the
    /// plain set.
    pub fn set(&self, maps: Option<u32>) -> vk::DescriptorSet {
        maps.and_then(|t| self.sets.get(t as usize))
            .copied()
            .unwrap_or(self.plain)
    }

    /// How many images the upload holds (each once per use).
    pub fn count(&self) -> usize {
        self.all.len()
    }

    /// # Safety
    /// The GPU no longer uses them: no pending command buffer binds a set.
    pub unsafe fn destroy(self, ctx: &Context) {
        // SAFETY: this function's own contract (the sets go with their pool).
        unsafe {
            for t in self.all {
                t.destroy(ctx);
            }
            self.white.destroy(ctx);
            self.flat.destroy(ctx);
            ctx.device.destroy_descriptor_pool(self.pool, None);
        }
    }
}

/// A 1x1 texture of one colour, without mip levels.
fn texel(name: &str, rgba: [u8; 4]) -> Texture {
    Texture::new(
        name,
        1,
        1,
        rgba.to_vec(),
        Sampler {
            mipmaps: false,
            ..Default::default()
        },
    )
    .expect("a 1x1 texture")
}

destroy_by_own_method!(Textures);
