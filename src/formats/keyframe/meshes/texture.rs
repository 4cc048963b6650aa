//! A mesh's images on disk: the base-colour texture (version 5), a base64
//! PNG with its sampler; the normal map (version 6), a texture and how
//! much it bends; and (version 7) a texture may be a base64 JPEG instead,
//! the bytes it was decoded from kept as they were.

use std::sync::Arc;

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use crate::common::geometry::{
    EncodedImage, Filter, ImageFormat, NormalMap, Sampler, Texture, Wrap,
};

/// A texture on disk (version 5): a base64 PNG (version 7: or JPEG) and
/// its sampler.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TextureDataV5 {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    png: Option<String>,
    /// Version 7: the image as the JPEG it came from, instead of `png`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    jpeg: Option<String>,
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

/// The bytes a texture is stored as: those it was decoded from, as they
/// came; an image made in memory, its pixels as PNG.
pub(crate) fn encoded_of(t: &Texture) -> EncodedImage {
    match &t.encoded {
        Some(e) => e.clone(),
        None => EncodedImage {
            format: ImageFormat::Png,
            bytes: png_of(t).into(),
        },
    }
}

impl TextureDataV5 {
    pub(super) fn of(t: &Texture) -> TextureDataV5 {
        let s = t.sampler;
        let encoded = encoded_of(t);
        let base64 = Some(base64::engine::general_purpose::STANDARD.encode(&encoded.bytes));
        let (png, jpeg) = match encoded.format {
            ImageFormat::Png => (base64, None),
            ImageFormat::Jpeg => (None, base64),
        };
        TextureDataV5 {
            name: t.name.clone(),
            png,
            jpeg,
            wrap: [s.wrap_u.into(), s.wrap_v.into()],
            filter: [s.magnify.into(), s.minify.into()],
            mipmaps: s.mipmaps,
        }
    }

    /// Whether it holds what version 7 added (a JPEG).
    pub(super) fn is_jpeg(&self) -> bool {
        self.jpeg.is_some()
    }

    /// The texture, decoded from its PNG or JPEG, which it keeps.
    pub(super) fn build(self) -> Result<Texture, MeshFault> {
        let (format, text) = match (&self.png, &self.jpeg) {
            (Some(png), None) => (ImageFormat::Png, png),
            (None, Some(jpeg)) => (ImageFormat::Jpeg, jpeg),
            (None, None) => return Err(MeshFault::TextureNoImage(self.name)),
            (Some(_), Some(_)) => return Err(MeshFault::TextureTwoImages(self.name)),
        };
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(text)
            .map_err(|source| MeshFault::NotBase64 {
                texture: self.name.clone(),
                source,
            })?;
        let decoded = match format {
            ImageFormat::Png => {
                image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).map_err(
                    |source| MeshFault::NotPng {
                        texture: self.name.clone(),
                        source,
                    },
                )
            }
            ImageFormat::Jpeg => {
                image::load_from_memory_with_format(&bytes, image::ImageFormat::Jpeg).map_err(
                    |source| MeshFault::NotJpeg {
                        texture: self.name.clone(),
                        source,
                    },
                )
            }
        };
        let img = decoded?.to_rgba8();
        let (w, h) = img.dimensions();
        let sampler = Sampler {
            wrap_u: self.wrap[0].into(),
            wrap_v: self.wrap[1].into(),
            magnify: self.filter[0].into(),
            minify: self.filter[1].into(),
            mipmaps: self.mipmaps,
        };
        let texture = Texture::new(&self.name, w, h, img.into_raw(), sampler).ok_or_else(|| {
            MeshFault::TextureSize {
                texture: self.name.clone(),
                width: w,
                height: h,
            }
        })?;
        Ok(texture.with_encoded(Some(EncodedImage {
            format,
            bytes: Arc::from(bytes),
        })))
    }
}

impl NormalMapDataV6 {
    /// Its image, as a texture is stored.
    pub(super) fn texture(&self) -> &TextureDataV5 {
        &self.texture
    }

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
            texture: Arc::new(self.texture.build()?),
            scale: self.scale,
        })
    }
}
