//! The keyframe file's own meshes (version 2): each embedded in the file as
//! its normalised vertices and triangles with the placement back to its
//! own coordinates, so a file is still one self-contained thing to move,
//! mail and save atomically.
//!
//! ```json
//! "meshes": [
//!   { "name": "teapot", "placement": { "translation": [0, 0.8, 0], "scale": [1.5, 1.5, 1.5] },
//!     "positions": [[-1, -0.5, 0.2], ...], "normals": [[0, 1, 0], ...],
//!     "triangles": [[0, 1, 2], ...] }
//! ]
//! ```
//!
//! A node draws one with `"mesh": { "custom": 0, "shader": ... }` (its index
//! in `meshes`) where a built-in shape has `"shape": "cube"`. Positions lie
//! in [-1, 1]^3 (the shaders' model space); drawn at world × placement, the
//! mesh is where its own coordinates put it.
//!
//! Version 5 adds a mesh's texture: `"uvs"` (one `[u, v]` per position) and
//! `"texture"`, its base-colour image embedded as a base64 PNG with its
//! sampler, so the file stays one self-contained thing:
//!
//! ```json
//! "uvs": [[0, 0], [1, 0], ...],
//! "texture": { "name": "checker", "png": "iVBORw0KGgo...",
//!              "wrap": ["repeat", "repeat"], "filter": ["linear", "linear"], "mipmaps": true }
//! ```

use std::sync::Arc;

use base64::Engine as _;
use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::common::geometry::{
    CustomMesh, Filter, Geometry, Influence, Morph, MorphTarget, NormalMap, Sampler, Skin, Texture,
    Vertex, Wrap,
};

/// Positions may overshoot [-1, 1] by this much (rounding in other tools).
const SLACK: f32 = 1e-3;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlacementV2 {
    translation: [f32; 3],
    scale: [f32; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MeshDataV2 {
    name: String,
    placement: PlacementV2,
    #[serde(default, skip_serializing_if = "is_false")]
    two_sided: bool,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    /// Version 3: the skeleton that deforms the mesh.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    skin: Option<SkinDataV3>,
    /// Version 5: texture coordinates, one per position.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    uvs: Vec<[f32; 2]>,
    /// Version 5: the base-colour image.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    texture: Option<TextureDataV5>,
    /// Version 6: morph targets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    morph: Option<MorphDataV6>,
    /// Version 6: a normal map, read at `uvs`, and its scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal_map: Option<NormalMapDataV6>,
    /// Version 6: with a normal map, per position the tangent (x, y, z)
    /// and the bitangent's sign (±1).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    tangents: Vec<[f32; 4]>,
}

/// A normal map on disk (version 6): its image as a texture is stored,
/// and how much it bends.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NormalMapDataV6 {
    texture: TextureDataV5,
    scale: f32,
}

/// A mesh's morph targets on disk (version 6): offsets in the mesh's
/// normalised space, as `positions` are, and the weights of a node that
/// keys none.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MorphDataV6 {
    targets: Vec<TargetDataV6>,
    weights: Vec<f32>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TargetDataV6 {
    name: String,
    /// One per position.
    positions: Vec<[f32; 3]>,
    /// One per position, or none (the normals stay).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    normals: Vec<[f32; 3]>,
}

impl MorphDataV6 {
    fn of(m: &Morph) -> MorphDataV6 {
        MorphDataV6 {
            targets: m
                .targets
                .iter()
                .map(|t| TargetDataV6 {
                    name: t.name.clone(),
                    positions: t.positions.clone(),
                    normals: t.normals.clone(),
                })
                .collect(),
            weights: m.weights.clone(),
        }
    }

    fn build(self, at: &str, vertices: usize) -> Result<Morph, String> {
        if self.targets.is_empty() {
            return Err(format!("{at}: morph has no targets"));
        }
        if self.weights.len() != self.targets.len() {
            return Err(format!(
                "{at}: morph has {} weights for {} targets",
                self.weights.len(),
                self.targets.len()
            ));
        }
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err(format!("{at}: a morph weight is not finite"));
        }
        let mut targets = Vec::with_capacity(self.targets.len());
        for (k, t) in self.targets.into_iter().enumerate() {
            let at = format!("{at}: morph target {k} `{}`", t.name);
            if t.positions.len() != vertices {
                return Err(format!(
                    "{at} has {} positions for {vertices} vertices",
                    t.positions.len()
                ));
            }
            if !t.normals.is_empty() && t.normals.len() != vertices {
                return Err(format!(
                    "{at} has {} normals for {vertices} vertices (give one per vertex, or none)",
                    t.normals.len()
                ));
            }
            if t.positions
                .iter()
                .chain(&t.normals)
                .flatten()
                .any(|v| !v.is_finite())
            {
                return Err(format!("{at}: an offset is not finite"));
            }
            targets.push(MorphTarget {
                name: t.name,
                positions: t.positions,
                normals: t.normals,
            });
        }
        Ok(Morph {
            targets,
            weights: self.weights,
        })
    }
}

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
    fn of(t: &Texture) -> TextureDataV5 {
        let s = t.sampler;
        TextureDataV5 {
            name: t.name.clone(),
            png: base64::engine::general_purpose::STANDARD.encode(png_of(t)),
            wrap: [s.wrap_u.into(), s.wrap_v.into()],
            filter: [s.magnify.into(), s.minify.into()],
            mipmaps: s.mipmaps,
        }
    }

    fn build(self, at: &str) -> Result<Texture, String> {
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(&self.png)
            .map_err(|e| format!("{at}: texture `{}` is not base64: {e}", self.name))?;
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .map_err(|e| format!("{at}: texture `{}` is not a PNG image: {e}", self.name))?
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
            format!(
                "{at}: texture `{}` is {w}x{h}: 1 to 16384 a side",
                self.name
            )
        })
    }
}

/// A skin on disk (version 3): joints by node name, an inverse bind matrix
/// per joint (column-major, 16 numbers), and per vertex four joints (indices
/// into `joints`) and their weights.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SkinDataV3 {
    joints: Vec<String>,
    inverse_bind: Vec<[f32; 16]>,
    vertex_joints: Vec<[u16; 4]>,
    vertex_weights: Vec<[f32; 4]>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl MeshDataV2 {
    pub(super) fn name(&self) -> &str {
        &self.name
    }

    /// The on-disk form. The placement is a translation and a scale (what
    /// [`CustomMesh::normalized`] makes).
    pub(super) fn of(m: &CustomMesh) -> MeshDataV2 {
        let p = m.placement;
        MeshDataV2 {
            name: m.name.clone(),
            placement: PlacementV2 {
                translation: p.w_axis.truncate().to_array(),
                scale: [p.x_axis.x, p.y_axis.y, p.z_axis.z],
            },
            two_sided: m.two_sided,
            positions: m.geometry.vertices.iter().map(|v| v.position).collect(),
            normals: m.geometry.vertices.iter().map(|v| v.normal).collect(),
            triangles: m
                .geometry
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
            skin: m.skin.as_ref().map(|s| SkinDataV3 {
                joints: s.joints.clone(),
                inverse_bind: s.inverse_bind.iter().map(Mat4::to_cols_array).collect(),
                vertex_joints: s.influences.iter().map(|i| i.joints).collect(),
                vertex_weights: s.influences.iter().map(|i| i.weights).collect(),
            }),
            uvs: m.uvs.clone(),
            texture: m.texture.as_deref().map(TextureDataV5::of),
            morph: m.morph.as_ref().map(MorphDataV6::of),
            normal_map: m.normal_map.as_ref().map(|n| NormalMapDataV6 {
                texture: TextureDataV5::of(&n.texture),
                scale: n.scale,
            }),
            tangents: if m.normal_map.is_some() {
                m.tangents.clone()
            } else {
                Vec::new()
            },
        }
    }

    /// Whether it holds what version 6 added (morph targets, a normal map).
    pub(super) fn needs_version_6(&self) -> bool {
        self.morph.is_some() || self.normal_map.is_some() || !self.tangents.is_empty()
    }

    pub(super) fn has_skin(&self) -> bool {
        self.skin.is_some()
    }

    /// Whether it holds what version 5 added (texture coordinates, a texture).
    pub(super) fn has_texture(&self) -> bool {
        !self.uvs.is_empty() || self.texture.is_some()
    }

    /// The names of the nodes the mesh's skin needs.
    pub(super) fn joints(&self) -> &[String] {
        self.skin.as_ref().map_or(&[], |s| &s.joints)
    }

    /// The mesh, checked: `at` names it in errors (`mesh 0 "teapot"`).
    pub(super) fn build(self, at: &str) -> Result<CustomMesh, String> {
        let t = Vec3::from(self.placement.translation);
        let s = Vec3::from(self.placement.scale);
        if !t.is_finite() || !s.is_finite() || s.min_element() <= 0.0 {
            return Err(format!(
                "{at}: placement must be finite with a positive scale"
            ));
        }
        if self.normals.len() != self.positions.len() {
            return Err(format!(
                "{at}: {} normals for {} positions",
                self.normals.len(),
                self.positions.len()
            ));
        }
        for (i, p) in self.positions.iter().enumerate() {
            let p = Vec3::from(*p);
            if !p.is_finite() || p.abs().max_element() > 1.0 + SLACK {
                return Err(format!(
                    "{at}: position {i} {p} is outside the model space [-1, 1]^3"
                ));
            }
        }
        if let Some(i) = self
            .normals
            .iter()
            .position(|n| !Vec3::from(*n).is_finite())
        {
            return Err(format!("{at}: normal {i} is not finite"));
        }
        let count = self.positions.len() as u32;
        if let Some(t) = self
            .triangles
            .iter()
            .find(|t| t.iter().any(|&v| v >= count))
        {
            return Err(format!(
                "{at}: triangle {t:?} names a vertex beyond the {count} positions"
            ));
        }
        let skin = match self.skin {
            Some(skin) => Some(skin.build(at, self.positions.len())?),
            None => None,
        };
        if !self.uvs.is_empty() && self.uvs.len() != self.positions.len() {
            return Err(format!(
                "{at}: {} uvs for {} positions",
                self.uvs.len(),
                self.positions.len()
            ));
        }
        if let Some(i) = self
            .uvs
            .iter()
            .position(|uv| !uv[0].is_finite() || !uv[1].is_finite())
        {
            return Err(format!("{at}: uv {i} is not finite"));
        }
        let texture = match self.texture {
            Some(t) => Some(Arc::new(t.build(at)?)),
            None => None,
        };
        let morph = match self.morph {
            Some(m) => Some(m.build(at, self.positions.len())?),
            None => None,
        };
        let n = self.positions.len();
        let normal_map = match self.normal_map {
            Some(m) => {
                if self.uvs.len() != n {
                    return Err(format!("{at}: a normal map needs uvs, one per position"));
                }
                if self.tangents.len() != n {
                    return Err(format!(
                        "{at}: a normal map needs tangents, one per position ({} for {n})",
                        self.tangents.len()
                    ));
                }
                if !m.scale.is_finite() {
                    return Err(format!("{at}: the normal map's scale is not finite"));
                }
                Some(NormalMap {
                    texture: Arc::new(m.texture.build(at)?),
                    scale: m.scale,
                })
            }
            None if !self.tangents.is_empty() => {
                return Err(format!("{at}: tangents without a normal map"));
            }
            None => None,
        };
        if let Some(i) = self.tangents.iter().position(|t| {
            let v = Vec3::new(t[0], t[1], t[2]);
            !(v.is_finite() && (v.length() - 1.0).abs() < 1e-3 && (t[3] == 1.0 || t[3] == -1.0))
        }) {
            return Err(format!(
                "{at}: tangent {i} is not a unit vector with a sign of 1 or -1"
            ));
        }
        Ok(CustomMesh {
            name: self.name,
            geometry: Geometry {
                vertices: self
                    .positions
                    .iter()
                    .zip(&self.normals)
                    .map(|(&position, &normal)| Vertex { position, normal })
                    .collect(),
                indices: self.triangles.into_iter().flatten().collect(),
            },
            placement: Mat4::from_translation(t) * Mat4::from_scale(s),
            two_sided: self.two_sided,
            skin,
            uvs: self.uvs,
            texture,
            morph,
            normal_map,
            tangents: self.tangents,
        })
    }
}

impl SkinDataV3 {
    /// The skin, checked against a mesh of `vertices` vertices (that its
    /// joints are nodes is checked with the nodes).
    fn build(self, at: &str, vertices: usize) -> Result<Skin, String> {
        let n = self.joints.len();
        if n == 0 || n > u16::MAX as usize {
            return Err(format!(
                "{at}: a skin has 1 to {} joints, not {n}",
                u16::MAX
            ));
        }
        if self.inverse_bind.len() != n {
            return Err(format!(
                "{at}: {} inverse bind matrices for {n} joints",
                self.inverse_bind.len()
            ));
        }
        let mut inverse_bind = Vec::with_capacity(n);
        for (k, m) in self.inverse_bind.iter().enumerate() {
            let m = Mat4::from_cols_array(m);
            if !m.is_finite() || m.determinant().abs() < 1e-12 {
                return Err(format!(
                    "{at}: the inverse bind matrix of joint `{}` is not finite and invertible",
                    self.joints[k]
                ));
            }
            inverse_bind.push(m);
        }
        for (what, len) in [
            ("vertex_joints", self.vertex_joints.len()),
            ("vertex_weights", self.vertex_weights.len()),
        ] {
            if len != vertices {
                return Err(format!("{at}: {len} {what} for {vertices} positions"));
            }
        }
        let mut influences = Vec::with_capacity(vertices);
        for (v, (joints, weights)) in self
            .vertex_joints
            .iter()
            .zip(&self.vertex_weights)
            .enumerate()
        {
            if weights.iter().any(|w| !w.is_finite() || *w < 0.0)
                || weights.iter().sum::<f32>() <= 0.0
            {
                return Err(format!(
                    "{at}: vertex {v}'s weights {weights:?} must be at least 0 and not all 0"
                ));
            }
            if let Some(j) = joints
                .iter()
                .zip(weights)
                .find(|&(&j, &w)| w > 0.0 && j as usize >= n)
            {
                return Err(format!(
                    "{at}: vertex {v} names joint {}, but the skin has {n}",
                    j.0
                ));
            }
            influences.push(Influence {
                joints: *joints,
                weights: *weights,
            });
        }
        Ok(Skin {
            joints: self.joints,
            inverse_bind,
            influences,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A textured square: four vertices, two triangles, a 2x1 image.
    fn square(sampler: Sampler) -> CustomMesh {
        let mut g = Geometry::default();
        for p in [
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ] {
            g.vertex(Vec3::from(p), Vec3::Z);
        }
        g.indices = vec![0, 1, 2, 0, 2, 3];
        let image = vec![255, 0, 0, 255, 0, 0, 255, 128];
        let t = Texture::new("two", 2, 1, image, sampler).unwrap();
        CustomMesh::normalized("square", g, true).textured(
            vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            Some(Arc::new(t)),
        )
    }

    fn again(m: &CustomMesh) -> Result<CustomMesh, String> {
        let text = serde_json::to_string(&MeshDataV2::of(m)).unwrap();
        let data: MeshDataV2 = serde_json::from_str(&text).unwrap();
        assert!(data.has_texture());
        data.build("mesh 0 `square`")
    }

    #[test]
    fn every_sampler_and_the_pixels_survive_the_file() {
        let wraps = [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge];
        let filters = [Filter::Nearest, Filter::Linear];
        for (i, &wrap_u) in wraps.iter().enumerate() {
            for &magnify in &filters {
                for &minify in &filters {
                    for mipmaps in [false, true] {
                        let sampler = Sampler {
                            wrap_u,
                            wrap_v: wraps[(i + 1) % 3],
                            magnify,
                            minify,
                            mipmaps,
                        };
                        let m = square(sampler);
                        let back = again(&m).unwrap();
                        assert_eq!(back, m, "{sampler:?}");
                    }
                }
            }
        }
        // The PNG is lossless, alpha too.
        let m = square(Sampler::default());
        let t = again(&m).unwrap().texture.unwrap();
        assert_eq!(t.rgba, [255, 0, 0, 255, 0, 0, 255, 128]);
        assert_eq!((t.width, t.height, t.name.as_str()), (2, 1, "two"));
        // Without a texture the mesh holds nothing of version 5.
        let plain = CustomMesh::normalized("plain", m.geometry.clone(), false);
        assert!(!MeshDataV2::of(&plain).has_texture());
        let only_uvs = plain.clone().textured(m.uvs.clone(), None);
        assert!(MeshDataV2::of(&only_uvs).has_texture());
    }

    #[test]
    fn broken_textures_and_coordinates_say_what_is_wrong() {
        let m = square(Sampler::default());
        let mut data = serde_json::to_value(MeshDataV2::of(&m)).unwrap();
        let fail = |v: &serde_json::Value| {
            let d: MeshDataV2 = serde_json::from_value(v.clone()).unwrap();
            d.build("mesh 0 `square`").unwrap_err()
        };
        let good = data.clone();
        data["uvs"][1] = serde_json::json!([0.5, null]);
        assert!(
            serde_json::from_value::<MeshDataV2>(data).is_err(),
            "a uv is two numbers"
        );
        let mut bad = good.clone();
        bad["uvs"].as_array_mut().unwrap().pop();
        assert_eq!(fail(&bad), "mesh 0 `square`: 3 uvs for 4 positions");
        let mut bad = good.clone();
        bad["texture"]["png"] = serde_json::json!("@@@");
        assert!(
            fail(&bad).starts_with("mesh 0 `square`: texture `two` is not base64"),
            "{}",
            fail(&bad)
        );
        let mut bad = good.clone();
        bad["texture"]["png"] = serde_json::json!("aGVsbG8=");
        assert!(
            fail(&bad).contains("texture `two` is not a PNG image"),
            "{}",
            fail(&bad)
        );
    }
}
