//! A mesh's images on disk: the base-colour texture (version 5), a base64
//! PNG with its sampler, and the normal map (version 6), a texture and how
//! much it bends.

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use crate::common::geometry::{Filter, NormalMap, Sampler, Texture, Wrap};

/// A texture on disk (version 5): a base64 PNG and its sampler.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TextureDataV5 {
    name: String,
    png: String,
    /// u, v.
    wrap: [WrapV5; 2],
    /// Magnified, minified.
    filter: [FilterV5; 2],
    mipmaps: bool,
}

/// A normal map on disk (version 6): its image as a texture is stored,
/// and how much it bends.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NormalMapDataV6 {
    texture: TextureDataV5,
    scale: f32,
}

#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum WrapV5 {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FilterV5 {
    Nearest,
    Linear,
}

impl From<Wrap> for WrapV5 {
    fn from(w: Wrap) -> WrapV5 {
        match w {
            Wrap::Repeat => WrapV5::Repeat,
            Wrap::MirroredRepeat => WrapV5::MirroredRepeat,
            Wrap::ClampToEdge => WrapV5::ClampToEdge,
        }
    }
}

impl From<WrapV5> for Wrap {
    fn from(w: WrapV5) -> Wrap {
        match w {
            WrapV5::Repeat => Wrap::Repeat,
            WrapV5::MirroredRepeat => Wrap::MirroredRepeat,
            WrapV5::ClampToEdge => Wrap::ClampToEdge,
        }
    }
}

impl From<Filter> for FilterV5 {
    fn from(f: Filter) -> FilterV5 {
        match f {
            Filter::Nearest => FilterV5::Nearest,
            Filter::Linear => FilterV5::Linear,
        }
    }
}

impl From<FilterV5> for Filter {
    fn from(f: FilterV5) -> Filter {
        match f {
            FilterV5::Nearest => Filter::Nearest,
            FilterV5::Linear => Filter::Linear,
        }
    }
}

/// A texture's pixels as PNG bytes (lossless: decoding gives them back).
pub(crate) fn png_of(t: &Texture) -> Vec<u8> {
    let mut out = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut out);
    image::ImageEncoder::write_image(
        encoder,
        &t.rgba,
        t.width,
        t.height,
        image::ExtendedColorType::Rgba8,
    )
    .expect("PNG into memory");
    out
}

impl TextureDataV5 {
    pub(super) fn of(t: &Texture) -> TextureDataV5 {
        let s = t.sampler;
        TextureDataV5 {
            name: t.name.clone(),
            png: base64::engine::general_purpose::STANDARD.encode(png_of(t)),
            wrap: [s.wrap_u.into(), s.wrap_v.into()],
            filter: [s.magnify.into(), s.minify.into()],
            mipmaps: s.mipmaps,
        }
    }

    pub(super) fn build(self) -> Result<Texture, MeshFault> {
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(&self.png)
            .map_err(|source| MeshFault::NotBase64 {
                texture: self.name.clone(),
                source,
            })?;
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .map_err(|source| MeshFault::NotPng {
                texture: self.name.clone(),
                source,
            })?
            .to_rgba8();
        let (w, h) = img.dimensions();
        let sampler = Sampler {
            wrap_u: self.wrap[0].into(),
            wrap_v: self.wrap[1].into(),
            magnify: self.filter[0].into(),
            minify: self.filter[1].into(),
            mipmaps: self.mipmaps,
        };
        Texture::new(&self.name, w, h, img.into_raw(), sampler).ok_or_else(|| {
            MeshFault::TextureSize {
                texture: self.name.clone(),
                width: w,
                height: h,
            }
        })
    }
}

impl NormalMapDataV6 {
    pub(super) fn of(n: &NormalMap) -> NormalMapDataV6 {
        NormalMapDataV6 {
            texture: TextureDataV5::of(&n.texture),
            scale: n.scale,
        }
    }

    /// The normal map, checked (that the mesh has the uvs and tangents it
    /// needs is checked with the mesh, first).
    pub(super) fn build(self) -> Result<NormalMap, MeshFault> {
        if !self.scale.is_finite() {
            return Err(MeshFault::NormalMapScaleNotFinite);
        }
        Ok(NormalMap {
            texture: std::sync::Arc::new(self.texture.build()?),
            scale: self.scale,
        })
    }
}
