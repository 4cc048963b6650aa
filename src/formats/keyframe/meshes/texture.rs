//! A mesh's images on disk: the base-colour texture (version 5), a base64
//! PNG with its sampler; the normal map (version 6), a texture and how
//! much it bends; and (version 7) a texture may be a base64 JPEG instead,
//! the bytes it was decoded from kept as they were, or name one of the
//! file's shared images (`images`).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use super::images::{ImageDataV7, ImageTable, SharedImages, decode, one_image};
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
    /// Version 7: the image as the file's shared image of this index,
    /// instead of `png` or `jpeg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    image: Option<usize>,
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
    /// `t` as the file stores it: its image as the shared one of `shared`
    /// where it is one, else its bytes (PNG or JPEG) in place.
    pub(super) fn of(t: &Texture, shared: &SharedImages) -> TextureDataV5 {
        let s = t.sampler;
        let encoded = encoded_of(t);
        let image = shared.index(&encoded.bytes);
        let ImageDataV7 { png, jpeg } = match image {
            Some(_) => ImageDataV7 {
                png: None,
                jpeg: None,
            },
            None => ImageDataV7::of(&encoded),
        };
        TextureDataV5 {
            name: t.name.clone(),
            png,
            jpeg,
            image,
            wrap: [s.wrap_u.into(), s.wrap_v.into()],
            filter: [s.magnify.into(), s.minify.into()],
            mipmaps: s.mipmaps,
        }
    }

    /// Whether it holds what version 7 added (a JPEG, a shared image).
    pub(super) fn is_version_7(&self) -> bool {
        self.jpeg.is_some() || self.image.is_some()
    }

    /// The texture, decoded from its PNG or JPEG, which it keeps, or made
    /// of its shared image in `images`.
    pub(super) fn build(self, images: &mut ImageTable) -> Result<Arc<Texture>, MeshFault> {
        let sampler = Sampler {
            wrap_u: self.wrap[0].into(),
            wrap_v: self.wrap[1].into(),
            magnify: self.filter[0].into(),
            minify: self.filter[1].into(),
            mipmaps: self.mipmaps,
        };
        if let (None, None, Some(index)) = (&self.png, &self.jpeg, self.image) {
            return images.texture(index, &self.name, sampler);
        }
        let (format, text) = one_image(
            &self.name,
            self.png.as_ref(),
            self.jpeg.as_ref(),
            self.image,
        )?;
        decode(&self.name, format, text, sampler).map(Arc::new)
    }
}

impl NormalMapDataV6 {
    /// Its image, as a texture is stored.
    pub(super) fn texture(&self) -> &TextureDataV5 {
        &self.texture
    }

    pub(super) fn of(n: &NormalMap, shared: &SharedImages) -> NormalMapDataV6 {
        NormalMapDataV6 {
            texture: TextureDataV5::of(&n.texture, shared),
            scale: n.scale,
        }
    }

    /// The normal map, checked (that the mesh has the uvs and tangents it
    /// needs is checked with the mesh, first).
    pub(super) fn build(self, images: &mut ImageTable) -> Result<NormalMap, MeshFault> {
        if !self.scale.is_finite() {
            return Err(MeshFault::NormalMapScaleNotFinite);
        }
        Ok(NormalMap {
            texture: self.texture.build(images)?,
            scale: self.scale,
        })
    }
}
