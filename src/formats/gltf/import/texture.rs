//! A material's textures: its base-colour texture, normal map and the pbr
//! maps (metal/rough, occlusion, emissive), each glTF image decoded once
//! however many textures use it (PNG or JPEG, its encoded bytes kept), each
//! texture with its sampler (an image that is missing or does not decode is
//! warned of and its map left off the material), and
//! how the textures read a mesh's texture coordinates ([`UvRead`]: the
//! TEXCOORD set and KHR_texture_transform).

use std::path::Path;
use std::sync::Arc;

use gltf::texture::{MagFilter, MinFilter, WrappingMode};

use super::buffers::uri_bytes;
use super::builder::SceneBuilder;
use crate::common::geometry::{EncodedImage, Filter, NormalMap, PbrMaps, Sampler, Texture, Wrap};
use crate::formats::gltf::GltfError;

/// Why an image gives no texture.
enum NoImage {
    /// The file itself is broken (the image's buffer view runs past its
    /// buffer): the import fails, naming it.
    Broken(GltfError),
    /// The image is missing or does not decode: the material is drawn
    /// without the map, and a warning says why.
    Unusable(String),
}

impl SceneBuilder<'_> {
    /// A material's base-colour texture, decoded (PNG or JPEG) once per
    /// glTF texture, with its sampler; None (warned) where its image is
    /// missing or does not decode.
    pub(super) fn base_color(
        &mut self,
        m: &gltf::Material,
    ) -> Result<Option<Arc<Texture>>, GltfError> {
        match m.pbr_metallic_roughness().base_color_texture() {
            Some(info) => self.load_texture(info.texture(), m, "base-colour texture"),
            None => Ok(None),
        }
    }

    /// A material's normal map, decoded once per glTF texture, and its
    /// scale; None (warned) where its image is missing or does not decode.
    pub(super) fn normal_map(
        &mut self,
        m: &gltf::Material,
    ) -> Result<Option<NormalMap>, GltfError> {
        let Some(info) = m.normal_texture() else {
            return Ok(None);
        };
        let scale = info.scale();
        if !scale.is_finite() {
            return Err(GltfError::invalid(
                self.path,
                format!("materials[{}].normalTexture.scale", m.index().unwrap_or(0)),
                "is not a finite number",
            ));
        }
        Ok(self
            .load_texture(info.texture(), m, "normal map")?
            .map(|texture| NormalMap { texture, scale }))
    }

    /// A material's metal/rough, occlusion and emissive maps, each decoded
    /// once per glTF texture (a missing or undecodable image warned of and
    /// left off); those that read other coordinates than the
    /// mesh keeps (`others`, from [`UvRead::of`]) are left out.
    pub(super) fn pbr_maps(
        &mut self,
        m: &gltf::Material,
        others: &[PbrMap],
    ) -> Result<PbrMaps, GltfError> {
        let pbr = m.pbr_metallic_roughness();
        let textures = [
            (
                PbrMap::MetalRough,
                pbr.metallic_roughness_texture().map(|i| i.texture()),
            ),
            (
                PbrMap::Occlusion,
                m.occlusion_texture().map(|o| o.texture()),
            ),
            (PbrMap::Emissive, m.emissive_texture().map(|i| i.texture())),
        ];
        let mut loaded = Vec::with_capacity(textures.len());
        for (map, texture) in textures {
            loaded.push(match texture.filter(|_| !others.contains(&map)) {
                Some(t) => self.load_texture(t, m, map.role())?,
                None => None,
            });
        }
        let [metal_rough, occlusion, emissive] = <[_; 3]>::try_from(loaded).expect("three maps");
        Ok(PbrMaps {
            metal_rough,
            occlusion,
            emissive,
        })
    }

    /// A glTF texture: its image decoded (PNG or JPEG) once however many
    /// textures use it, with the texture's sampler, as material `m`'s
    /// `role`; None where the image is missing or does not decode, with a
    /// warning naming the image and `m`.
    fn load_texture(
        &mut self,
        t: gltf::texture::Texture,
        m: &gltf::Material,
        role: &str,
    ) -> Result<Option<Arc<Texture>>, GltfError> {
        let done = match self.textures.get(&t.index()) {
            Some(done) => done.clone(),
            None => {
                let made = self.texture_of(&t)?;
                self.textures.insert(t.index(), made.clone());
                made
            }
        };
        match done {
            Ok(texture) => Ok(Some(texture)),
            Err(why) => {
                let material = match (m.index(), m.name()) {
                    (Some(i), Some(name)) => format!("materials[{i}] \"{name}\""),
                    (Some(i), None) => format!("materials[{i}]"),
                    (None, _) => "the default material".to_string(),
                };
                self.warnings
                    .add(format!("{why}; {material} is drawn without its {role}"));
                Ok(None)
            }
        }
    }

    /// Texture `t`, of its image as first decoded (or why that image gives
    /// none); Err where the file itself is broken.
    fn texture_of(
        &mut self,
        t: &gltf::texture::Texture,
    ) -> Result<Result<Arc<Texture>, String>, GltfError> {
        let image = t.source();
        let sampler = sampler_of(&t.sampler());
        let name = image
            .name()
            .or(t.name())
            .map_or_else(|| format!("image{}", image.index()), str::to_string);
        let first = match self.images.get(&image.index()) {
            Some(first) => first.clone(),
            None => {
                let decoded = match self.decode_image(&image, name.clone(), sampler) {
                    Ok(texture) => Ok(Arc::new(texture)),
                    Err(NoImage::Broken(e)) => return Err(e),
                    Err(NoImage::Unusable(why)) => Err(why),
                };
                self.images.insert(image.index(), decoded.clone());
                decoded
            }
        };
        Ok(first.map(|first| same_image(&first, name, sampler)))
    }

    /// Image `image` decoded as a texture named `name` sampled by
    /// `sampler`, keeping the PNG or JPEG bytes it came from, or why not
    /// (the reason names the image: `images[0] "skin" (skin.png): ...`).
    fn decode_image(
        &self,
        image: &gltf::Image,
        name: String,
        sampler: Sampler,
    ) -> Result<Texture, NoImage> {
        let at = format!("images[{}]", image.index());
        let uri = match image.source() {
            gltf::image::Source::Uri { uri, .. } => Some(uri),
            gltf::image::Source::View { .. } => None,
        };
        let named = image_label(&at, image.name(), uri);
        let bytes = self.image_bytes(image, &at, &named)?;
        let decoded = decode_image(&bytes)
            .map_err(|e| NoImage::Unusable(format!("{named}: not a PNG or JPEG image: {e}")))?
            .to_rgba8();
        let (w, h) = decoded.dimensions();
        let texture = Texture::new(&name, w, h, decoded.into_raw(), sampler)
            .ok_or_else(|| NoImage::Unusable(format!("{named}: is {w}x{h}: 1 to 16384 a side")))?;
        Ok(texture.with_encoded(EncodedImage::sniffed(bytes)))
    }

    /// An image's encoded bytes: a buffer view's, or its URI's (`at` names
    /// the image in errors, `named` in warnings). A view past its buffer is
    /// a broken file; a URI that cannot be read, an image that is not there.
    fn image_bytes(&self, image: &gltf::Image, at: &str, named: &str) -> Result<Vec<u8>, NoImage> {
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let data = &self.reader.buffers[view.buffer().index()];
                let (start, len) = (view.offset(), view.length());
                let bytes = start.checked_add(len).and_then(|end| data.get(start..end));
                bytes.map(<[u8]>::to_vec).ok_or_else(|| {
                    NoImage::Broken(GltfError::invalid(
                        self.path,
                        at,
                        format!("bufferViews[{}] runs past its buffer", view.index()),
                    ))
                })
            }
            gltf::image::Source::Uri { uri, .. } => {
                uri_bytes(uri, self.path, at).map_err(|e| match e {
                    GltfError::Invalid { detail, .. } => {
                        NoImage::Unusable(format!("{named}: {detail}"))
                    }
                    other => NoImage::Unusable(other.to_string()),
                })
            }
        }
    }
}

/// How a warning names the image at `at` (`images[0]`): with its name and
/// its file, `images[0] "skin" (skin.png)`; an image in the file (a `data:`
/// URI, a buffer view) without its bytes.
fn image_label(at: &str, name: Option<&str>, uri: Option<&str>) -> String {
    let file = uri.filter(|u| !u.starts_with("data:"));
    match (name, file) {
        (Some(n), Some(f)) => format!("{at} \"{n}\" ({f})"),
        (None, Some(f)) => format!("{at} ({f})"),
        (Some(n), None) => format!("{at} \"{n}\""),
        (None, None) => at.to_string(),
    }
}

/// The largest side of an image decoded ([`Texture::new`]'s bound), given
/// to the decoder so that a header asking for more is refused before
/// anything is allocated for it.
const MAX_SIDE: u32 = 16384;

/// PNG or JPEG bytes decoded, within [`MAX_SIDE`] a side and the image
/// crate's default allocation limit (512 MiB).
fn decode_image(bytes: &[u8]) -> Result<image::DynamicImage, image::ImageError> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format()?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    reader.limits(limits);
    reader.decode()
}

/// Another texture of the image `first` was decoded from: `first` itself
/// where it has the same name and sampler (one texture to upload), else
/// its pixels and encoded bytes again under `name` and `sampler`.
fn same_image(first: &Arc<Texture>, name: String, sampler: Sampler) -> Arc<Texture> {
    if first.name == name && first.sampler == sampler {
        return first.clone();
    }
    Arc::new(Texture {
        name,
        sampler,
        ..Texture::clone(first)
    })
}

/// A glTF sampler as ours: wrapping, filters and whether to mipmap
/// (glTF's default minification is linear with mipmaps).
fn sampler_of(s: &gltf::texture::Sampler) -> Sampler {
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let (minify, mipmaps) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Filter::Nearest, false),
        Some(MinFilter::Linear) => (Filter::Linear, false),
        Some(MinFilter::NearestMipmapNearest | MinFilter::NearestMipmapLinear) => {
            (Filter::Nearest, true)
        }
        Some(MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear) | None => {
            (Filter::Linear, true)
        }
    };
    Sampler {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        magnify: match s.mag_filter() {
            Some(MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        },
        minify,
        mipmaps,
    }
}

/// How a material's textures read a mesh's texture coordinates: the
/// TEXCOORD set, and the affine map of KHR_texture_transform on it, which
/// import applies to the coordinates themselves (exactly: texture lookups
/// interpolate coordinates linearly, and the map is affine).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct UvRead {
    pub(super) set: u32,
    /// The rows of uv' = T·R·S·uv (KHR_texture_transform's specification:
    /// scale, then rotation by `rotation` radians, then offset).
    rows: [[f32; 3]; 2],
}

/// The coordinates a material's textures read ([`UvRead::of`]).
pub(super) struct MaterialUvs {
    /// What its base colour reads, or without one its normal map (set 0
    /// without either).
    pub(super) read: UvRead,
    /// The normal map reads other coordinates than `read`, which the one
    /// set a mesh keeps cannot give it.
    pub(super) normal_map_reads_others: bool,
    /// The pbr maps that read other coordinates than `read`.
    pub(super) pbr_maps_reading_others: Vec<PbrMap>,
}

/// One of the pbr shader's maps besides the base colour and normal map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PbrMap {
    MetalRough,
    Occlusion,
    Emissive,
}

impl PbrMap {
    /// Its name in the glTF material.
    pub(super) fn gltf_name(self) -> &'static str {
        match self {
            PbrMap::MetalRough => "metallicRoughnessTexture",
            PbrMap::Occlusion => "occlusionTexture",
            PbrMap::Emissive => "emissiveTexture",
        }
    }

    /// What a warning calls it: "drawn without its ...".
    fn role(self) -> &'static str {
        match self {
            PbrMap::MetalRough => "metal/rough map",
            PbrMap::Occlusion => "occlusion map",
            PbrMap::Emissive => "emissive map",
        }
    }
}

impl UvRead {
    /// Set `set` as written.
    fn plain(set: u32) -> Self {
        UvRead {
            set,
            rows: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        }
    }

    /// Set `set` (or the transform's own `tex_coord`) under a
    /// KHR_texture_transform of `offset`, `rotation` and `scale`.
    fn transformed(
        set: u32,
        [ox, oy]: [f32; 2],
        rotation: f32,
        [sx, sy]: [f32; 2],
        tex_coord: Option<u32>,
    ) -> Self {
        let (sin, cos) = rotation.sin_cos();
        UvRead {
            set: tex_coord.unwrap_or(set),
            rows: [[cos * sx, sin * sy, ox], [-sin * sx, cos * sy, oy]],
        }
    }

    /// `uv` as the texture reads it.
    pub(super) fn map(&self, [u, v]: [f32; 2]) -> [f32; 2] {
        let [a, b] = self.rows;
        [a[0] * u + a[1] * v + a[2], b[0] * u + b[1] * v + b[2]]
    }

    /// The coordinates `m`'s base colour reads, or without one its normal
    /// map's (set 0 without either); and whether the normal map would read
    /// others, which the one set a mesh keeps cannot give it.
    pub(super) fn of(m: &gltf::Material, path: &Path) -> Result<MaterialUvs, GltfError> {
        let pbr = m.pbr_metallic_roughness();
        let base = pbr.base_color_texture().map(|t| UvRead::of_info(&t));
        let normal = match m.normal_texture() {
            Some(n) => Some(UvRead::of_extension(
                n.tex_coord(),
                n.extension_value("KHR_texture_transform"),
                format!("materials[{}].normalTexture", m.index().unwrap_or(0)),
                path,
            )?),
            None => None,
        };
        let occlusion = match m.occlusion_texture() {
            Some(o) => Some(UvRead::of_extension(
                o.tex_coord(),
                o.extension_value("KHR_texture_transform"),
                format!("materials[{}].occlusionTexture", m.index().unwrap_or(0)),
                path,
            )?),
            None => None,
        };
        let read = base.or(normal).unwrap_or(UvRead::plain(0));
        let maps = [
            (
                PbrMap::MetalRough,
                pbr.metallic_roughness_texture()
                    .map(|t| UvRead::of_info(&t)),
            ),
            (PbrMap::Occlusion, occlusion),
            (
                PbrMap::Emissive,
                m.emissive_texture().map(|t| UvRead::of_info(&t)),
            ),
        ];
        Ok(MaterialUvs {
            read,
            normal_map_reads_others: normal.is_some_and(|n| n != read),
            pbr_maps_reading_others: maps
                .into_iter()
                .filter(|(_, r)| r.is_some_and(|r| r != read))
                .map(|(map, _)| map)
                .collect(),
        })
    }

    /// The coordinates a texture of the core material reads: its set, or
    /// its KHR_texture_transform's.
    fn of_info(t: &gltf::texture::Info) -> UvRead {
        match t.texture_transform() {
            Some(x) => UvRead::transformed(
                t.tex_coord(),
                x.offset(),
                x.rotation(),
                x.scale(),
                x.tex_coord(),
            ),
            None => UvRead::plain(t.tex_coord()),
        }
    }

    /// The coordinates a normal or occlusion texture (at `at`) reads, whose
    /// KHR_texture_transform the crate gives as JSON (`transform`).
    fn of_extension(
        tex_coord: u32,
        transform: Option<&serde_json::Value>,
        at: String,
        path: &Path,
    ) -> Result<UvRead, GltfError> {
        Ok(match transform {
            Some(v) => {
                let x: gltf::json::extensions::texture::TextureTransform =
                    serde_json::from_value(v.clone()).map_err(|e| {
                        GltfError::invalid(path, at, format!("KHR_texture_transform: {e}"))
                    })?;
                UvRead::transformed(tex_coord, x.offset.0, x.rotation.0, x.scale.0, x.tex_coord)
            }
            None => UvRead::plain(tex_coord),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn near(a: [f32; 2], b: [f32; 2]) {
        assert!(
            (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6,
            "{a:?} against {b:?}"
        );
    }

    /// KHR_texture_transform's uv' = T·R·S·uv, worked by hand for a quarter
    /// turn, scale (2, 3) and offset (0.5, 0.25): S takes (1, 0) to (2, 0),
    /// R (cos 0, sin 1) to (0, -2), T to (0.5, -1.75); (0, 1) goes to
    /// (0, 3), (3, 0), (3.5, 0.25).
    #[test]
    fn a_transform_scales_then_turns_then_offsets() {
        let quarter = std::f32::consts::FRAC_PI_2;
        let r = UvRead::transformed(0, [0.5, 0.25], quarter, [2.0, 3.0], None);
        near(r.map([1.0, 0.0]), [0.5, -1.75]);
        near(r.map([0.0, 1.0]), [3.5, 0.25]);
        near(r.map([0.0, 0.0]), [0.5, 0.25]);
        // Unturned, each axis scales by its own factor.
        let r = UvRead::transformed(0, [0.0; 2], 0.0, [2.0, 3.0], None);
        near(r.map([1.0, 1.0]), [2.0, 3.0]);
        assert_eq!(r.set, 0);
        // The transform's own tex_coord wins over the texture's.
        assert_eq!(
            UvRead::transformed(0, [0.0; 2], 0.0, [1.0; 2], Some(1)).set,
            1
        );
        let plain = UvRead::plain(2);
        near(plain.map([0.3, 0.7]), [0.3, 0.7]);
        assert_eq!(plain.set, 2);
    }

    #[test]
    fn an_image_is_named_by_its_name_and_file_but_never_its_bytes() {
        let label = |name, uri| image_label("images[2]", name, uri);
        assert_eq!(
            label(Some("skin"), Some("skin.png")),
            "images[2] \"skin\" (skin.png)"
        );
        assert_eq!(label(None, Some("skin.png")), "images[2] (skin.png)");
        assert_eq!(label(Some("skin"), None), "images[2] \"skin\"");
        assert_eq!(label(None, None), "images[2]");
        let embedded = Some("data:image/png;base64,iVBORw0KGgo=");
        assert_eq!(label(Some("skin"), embedded), "images[2] \"skin\"");
        assert_eq!(label(None, embedded), "images[2]");
    }

    /// The names warnings give the pbr maps: glTF's, and ours.
    #[test]
    fn each_pbr_map_is_named_as_gltf_names_it_and_as_the_warnings_do() {
        let maps = [PbrMap::MetalRough, PbrMap::Occlusion, PbrMap::Emissive];
        assert_eq!(
            maps.map(PbrMap::gltf_name),
            [
                "metallicRoughnessTexture",
                "occlusionTexture",
                "emissiveTexture"
            ]
        );
        assert_eq!(
            maps.map(PbrMap::role),
            ["metal/rough map", "occlusion map", "emissive map"]
        );
    }

    /// Two textures of one image share the decoded texture only when
    /// nothing about them differs; otherwise the second is its own, with
    /// the same pixels and bytes.
    #[test]
    fn a_second_texture_of_an_image_is_the_first_only_when_it_is_the_same() {
        let texture = Texture::new("skin", 1, 1, vec![1, 2, 3, 4], Sampler::default()).unwrap();
        let first = Arc::new(texture);
        assert!(Arc::ptr_eq(
            &same_image(&first, "skin".into(), Sampler::default()),
            &first
        ));
        let renamed = same_image(&first, "skin 2".into(), Sampler::default());
        assert!(!Arc::ptr_eq(&renamed, &first));
        assert_eq!(
            (renamed.name.as_str(), &renamed.rgba),
            ("skin 2", &first.rgba)
        );
        let clamped = Sampler {
            wrap_u: Wrap::ClampToEdge,
            ..Sampler::default()
        };
        let other = same_image(&first, "skin".into(), clamped);
        assert!(!Arc::ptr_eq(&other, &first));
        assert_eq!((other.sampler, &other.rgba), (clamped, &first.rgba));
    }
}
