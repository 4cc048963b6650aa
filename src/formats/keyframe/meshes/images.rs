//! The images several textures share (version 7): each stored once at the
//! top of the file (`"images": [{ "jpeg": "..." }, { "png": "..." }]`), the
//! textures naming it by index (`"image": 0`), and decoded once on reading.
//! Images are the same when their encoded bytes are: an image used by one
//! texture stays in that texture, as versions 5 and 6 have it.

use std::collections::HashMap;
use std::sync::Arc;

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use super::error::MeshFault;
use crate::common::geometry::{CustomMesh, EncodedImage, ImageFormat, Sampler, Texture};

/// An image on disk (version 7): its PNG or JPEG, base64, and no more.
#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an image: { \"png\": \"...\" } or { \"jpeg\": \"...\" }"
)]
pub struct ImageDataV7 {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) png: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) jpeg: Option<String>,
}

impl ImageDataV7 {
    /// `e` as the file stores it.
    pub(super) fn of(e: &EncodedImage) -> ImageDataV7 {
        let text = Some(base64::engine::general_purpose::STANDARD.encode(&e.bytes));
        match e.format {
            ImageFormat::Png => ImageDataV7 {
                png: text,
                jpeg: None,
            },
            ImageFormat::Jpeg => ImageDataV7 {
                png: None,
                jpeg: text,
            },
        }
    }
}

/// Every texture a mesh draws with: base colour, normal map, metal/rough,
/// occlusion, emissive.
pub(super) fn textures_of(m: &CustomMesh) -> impl Iterator<Item = &Arc<Texture>> {
    [
        m.texture.as_ref(),
        m.normal_map.as_ref().map(|n| &n.texture),
        m.maps.metal_rough.as_ref(),
        m.maps.occlusion.as_ref(),
        m.maps.emissive.as_ref(),
    ]
    .into_iter()
    .flatten()
}

/// The images the file stores once, on writing: those of two or more of
/// the textures (by their encoded bytes), in the order first used.
#[derive(Default)]
pub struct SharedImages {
    index_of: HashMap<Arc<[u8]>, usize>,
    data: Vec<ImageDataV7>,
}

impl SharedImages {
    /// The images of `meshes` that two or more of their textures hold
    /// (each texture an image in memory counts as its pixels' PNG:
    /// `encoded`).
    pub fn of<'a>(
        meshes: impl IntoIterator<Item = &'a Arc<CustomMesh>>,
        encoded: impl Fn(&Texture) -> EncodedImage,
    ) -> SharedImages {
        let mut uses: Vec<(EncodedImage, usize)> = Vec::new();
        let mut at: HashMap<Arc<[u8]>, usize> = HashMap::new();
        for m in meshes {
            for t in textures_of(m) {
                let e = encoded(t);
                match at.get(&e.bytes) {
                    Some(&i) => uses[i].1 += 1,
                    None => {
                        at.insert(e.bytes.clone(), uses.len());
                        uses.push((e, 1));
                    }
                }
            }
        }
        let mut shared = SharedImages::default();
        for (e, n) in uses {
            if n > 1 {
                shared.index_of.insert(e.bytes.clone(), shared.data.len());
                shared.data.push(ImageDataV7::of(&e));
            }
        }
        shared
    }

    /// The images, as the file's `images`.
    pub fn into_data(self) -> Vec<ImageDataV7> {
        self.data
    }

    /// The index of the image of bytes `bytes`, if it is shared.
    pub(super) fn index(&self, bytes: &[u8]) -> Option<usize> {
        self.index_of.get(bytes).copied()
    }
}

/// A file's shared images on reading: each decoded the first time a
/// texture names it, and each texture of one image, name and sampler made
/// once (so that it is uploaded once).
pub struct ImageTable {
    data: Vec<ImageDataV7>,
    decoded: Vec<Option<Texture>>,
    textures: HashMap<(usize, String, Sampler), Arc<Texture>>,
}

impl ImageTable {
    pub fn new(data: Vec<ImageDataV7>) -> ImageTable {
        let n = data.len();
        ImageTable {
            data,
            decoded: (0..n).map(|_| None).collect(),
            textures: HashMap::new(),
        }
    }

    /// Texture `name` of image `index` sampled by `sampler`: its pixels
    /// decoded once (faults named by the texture), one texture per name
    /// and sampler.
    pub(super) fn texture(
        &mut self,
        index: usize,
        name: &str,
        sampler: Sampler,
    ) -> Result<Arc<Texture>, MeshFault> {
        let key = (index, name.to_string(), sampler);
        if let Some(t) = self.textures.get(&key) {
            return Ok(t.clone());
        }
        if index >= self.decoded.len() {
            return Err(MeshFault::NoSuchImage {
                texture: name.to_string(),
                index,
                images: self.decoded.len(),
            });
        }
        if self.decoded[index].is_none() {
            let data = &self.data[index];
            let (format, text) = one_image(name, data.png.as_ref(), data.jpeg.as_ref(), None)?;
            self.decoded[index] = Some(decode(name, format, text, sampler)?);
        }
        let first = self.decoded[index].as_ref().expect("decoded above");
        let t = Arc::new(Texture {
            name: name.to_string(),
            sampler,
            ..first.clone()
        });
        self.textures.insert(key, t.clone());
        Ok(t)
    }
}

/// Which of a texture's `png`, `jpeg` and `image` (a shared image's index)
/// it has: exactly one of them.
pub(super) fn one_image<'a>(
    texture: &str,
    png: Option<&'a String>,
    jpeg: Option<&'a String>,
    image: Option<usize>,
) -> Result<(ImageFormat, &'a str), MeshFault> {
    match (png, jpeg, image) {
        (Some(png), None, None) => Ok((ImageFormat::Png, png)),
        (None, Some(jpeg), None) => Ok((ImageFormat::Jpeg, jpeg)),
        (None, None, None) => Err(MeshFault::TextureNoImage(texture.to_string())),
        _ => Err(MeshFault::TextureTwoImages(texture.to_string())),
    }
}

/// Base64 `text` of a `format` image decoded as texture `name` sampled
/// by `sampler`, keeping the bytes it was decoded from.
pub(super) fn decode(
    name: &str,
    format: ImageFormat,
    text: &str,
    sampler: Sampler,
) -> Result<Texture, MeshFault> {
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(text)
        .map_err(|source| MeshFault::NotBase64 {
            texture: name.to_string(),
            source,
        })?;
    let decoded = match format {
        ImageFormat::Png => image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .map_err(|source| MeshFault::NotPng {
                texture: name.to_string(),
                source,
            }),
        ImageFormat::Jpeg => image::load_from_memory_with_format(&bytes, image::ImageFormat::Jpeg)
            .map_err(|source| MeshFault::NotJpeg {
                texture: name.to_string(),
                source,
            }),
    };
    let img = decoded?.to_rgba8();
    let (width, height) = img.dimensions();
    let texture = Texture::new(name, width, height, img.into_raw(), sampler).ok_or_else(|| {
        MeshFault::TextureSize {
            texture: name.to_string(),
            width,
            height,
        }
    })?;
    Ok(texture.with_encoded(Some(EncodedImage {
        format,
        bytes: Arc::from(bytes),
    })))
}

#[cfg(test)]
mod tests {
    use super::super::tests::square;
    use super::*;

    /// A square whose one texture is named `name`.
    fn textured(name: &str) -> Arc<CustomMesh> {
        let t = Texture::new(name, 1, 1, vec![0; 4], Sampler::default()).unwrap();
        let m = square(Sampler::default());
        let uvs = m.uvs.clone();
        Arc::new(m.textured(uvs, Some(Arc::new(t))))
    }

    /// The file stores an image at the top only when two or more textures
    /// hold it, in the order first used, each as the format it is.
    #[test]
    fn only_images_used_twice_are_shared_in_the_order_first_used() {
        let meshes: Vec<_> = ["a", "b", "a", "jc", "jc"].map(textured).into();
        // Each texture's "encoded bytes" are its name; a `j` name a JPEG.
        let encoded = |t: &Texture| EncodedImage {
            format: if t.name.starts_with('j') {
                ImageFormat::Jpeg
            } else {
                ImageFormat::Png
            },
            bytes: Arc::from(t.name.as_bytes()),
        };
        let shared = SharedImages::of(&meshes, encoded);
        assert_eq!(shared.index(b"a"), Some(0));
        assert_eq!(shared.index(b"jc"), Some(1));
        assert_eq!(shared.index(b"b"), None, "used once: kept in its texture");
        let data = shared.into_data();
        let text = |s: &str| Some(base64::engine::general_purpose::STANDARD.encode(s));
        assert_eq!(data.len(), 2);
        assert_eq!((&data[0].png, &data[0].jpeg), (&text("a"), &None));
        assert_eq!((&data[1].png, &data[1].jpeg), (&None, &text("jc")));
    }

    #[test]
    fn a_texture_has_exactly_one_image() {
        let (png, jpeg) = ("p".to_string(), "j".to_string());
        assert!(matches!(
            one_image("t", Some(&png), None, None),
            Ok((ImageFormat::Png, "p"))
        ));
        assert!(matches!(
            one_image("t", None, Some(&jpeg), None),
            Ok((ImageFormat::Jpeg, "j"))
        ));
        assert!(matches!(
            one_image("t", None, None, None),
            Err(MeshFault::TextureNoImage(t)) if t == "t"
        ));
        for (p, j, i) in [
            (Some(&png), Some(&jpeg), None),
            (Some(&png), None, Some(0)),
            (None, Some(&jpeg), Some(0)),
        ] {
            assert!(matches!(
                one_image("t", p, j, i),
                Err(MeshFault::TextureTwoImages(_))
            ));
        }
        // A shared image's index alone is not an image of its own here: the
        // caller looks it up.
        assert!(matches!(
            one_image("t", None, None, Some(0)),
            Err(MeshFault::TextureTwoImages(_))
        ));
    }

    /// A shared image is decoded once; each texture of it keeps its own
    /// name and sampler; an index past the images is refused by name.
    #[test]
    fn textures_of_a_shared_image_keep_their_names_and_samplers() {
        let mut png = Vec::new();
        image::RgbaImage::from_pixel(1, 1, image::Rgba([10, 20, 30, 255]))
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let png = Some(base64::engine::general_purpose::STANDARD.encode(&png));
        let mut table = ImageTable::new(vec![ImageDataV7 { png, jpeg: None }]);
        let clamped = Sampler {
            wrap_u: crate::common::geometry::Wrap::ClampToEdge,
            ..Sampler::default()
        };
        let a = table.texture(0, "a", Sampler::default()).unwrap();
        let b = table.texture(0, "b", clamped).unwrap();
        assert_eq!((a.name.as_str(), a.sampler), ("a", Sampler::default()));
        assert_eq!((b.name.as_str(), b.sampler), ("b", clamped));
        assert_eq!(
            (&a.rgba, &b.rgba),
            (&vec![10, 20, 30, 255], &vec![10, 20, 30, 255])
        );
        assert!(Arc::ptr_eq(
            &a,
            &table.texture(0, "a", Sampler::default()).unwrap()
        ));
        match table.texture(1, "c", Sampler::default()) {
            Err(MeshFault::NoSuchImage {
                texture,
                index,
                images,
            }) => {
                assert_eq!((texture.as_str(), index, images), ("c", 1, 1));
            }
            other => panic!("{other:?}"),
        }
    }
}
