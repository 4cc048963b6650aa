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
//!
//! Version 7 adds what glTF's metallic-roughness material reads from a
//! mesh: `"colors"` (one linear `[r, g, b, a]` per position, each 0 to 1,
//! glTF's COLOR_0), the pbr shader's other maps (`"metal_rough_map"`,
//! `"occlusion_map"`, `"emissive_map"`, each a texture as `"texture"` is,
//! read at `uvs`), and a texture stored as the JPEG it came from
//! (`"jpeg"` in place of `"png"`).

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::common::geometry::{CustomMesh, Geometry, PbrMaps, Vertex};

mod error;
mod images;
mod morph;
mod skin;
mod texture;

pub use error::{MeshError, MeshFault};
pub use images::{ImageDataV7, ImageTable, SharedImages};
use morph::MorphDataV6;
use skin::SkinDataV3;
pub(crate) use texture::encoded_of;
use texture::{NormalMapDataV6, TextureDataV5};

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
    /// Version 7: a linear RGBA colour per position.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    colors: Vec<[f32; 4]>,
    /// Version 7: the pbr shader's metal (blue) and roughness (green) map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    metal_rough_map: Option<TextureDataV5>,
    /// Version 7: the pbr shader's occlusion map (red).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    occlusion_map: Option<TextureDataV5>,
    /// Version 7: the pbr shader's emissive map (sRGB).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    emissive_map: Option<TextureDataV5>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl PlacementV2 {
    /// The placement as a matrix, checked.
    fn matrix(&self) -> Result<Mat4, MeshFault> {
        let t = Vec3::from(self.translation);
        let s = Vec3::from(self.scale);
        if !t.is_finite() || !s.is_finite() || s.min_element() <= 0.0 {
            return Err(MeshFault::BadPlacement);
        }
        Ok(Mat4::from_translation(t) * Mat4::from_scale(s))
    }
}

impl MeshDataV2 {
    pub(super) fn name(&self) -> &str {
        &self.name
    }

    /// The on-disk form. The placement is a translation and a scale (what
    /// [`CustomMesh::normalized`] makes).
    /// `m` as the file stores it, the images of `shared` named by index.
    pub(super) fn of(m: &CustomMesh, shared: &SharedImages) -> MeshDataV2 {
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
            skin: m.skin.as_ref().map(SkinDataV3::of),
            uvs: m.uvs.clone(),
            texture: m.texture.as_deref().map(|t| TextureDataV5::of(t, shared)),
            morph: m.morph.as_ref().map(MorphDataV6::of),
            normal_map: m
                .normal_map
                .as_ref()
                .map(|n| NormalMapDataV6::of(n, shared)),
            tangents: if m.normal_map.is_some() {
                m.tangents.clone()
            } else {
                Vec::new()
            },
            colors: m.colors.clone(),
            metal_rough_map: m
                .maps
                .metal_rough
                .as_deref()
                .map(|t| TextureDataV5::of(t, shared)),
            occlusion_map: m
                .maps
                .occlusion
                .as_deref()
                .map(|t| TextureDataV5::of(t, shared)),
            emissive_map: m
                .maps
                .emissive
                .as_deref()
                .map(|t| TextureDataV5::of(t, shared)),
        }
    }

    /// Whether it holds what version 7 added (vertex colours, the pbr
    /// maps, a JPEG texture).
    pub(super) fn needs_version_7(&self) -> bool {
        let images = [
            self.texture.as_ref(),
            self.normal_map.as_ref().map(NormalMapDataV6::texture),
            self.metal_rough_map.as_ref(),
            self.occlusion_map.as_ref(),
            self.emissive_map.as_ref(),
        ];
        !self.colors.is_empty()
            || self.metal_rough_map.is_some()
            || self.occlusion_map.is_some()
            || self.emissive_map.is_some()
            || images
                .into_iter()
                .flatten()
                .any(TextureDataV5::is_version_7)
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
        self.skin.as_ref().map_or(&[], SkinDataV3::joints)
    }

    /// The mesh, checked: `at` names it in errors (`mesh 0 "teapot"`);
    /// its textures that name a shared image are made from `images`.
    pub(super) fn build(self, at: &str, images: &mut ImageTable) -> Result<CustomMesh, MeshError> {
        self.checked(images).map_err(|fault| MeshError {
            mesh: at.to_string(),
            fault,
        })
    }

    /// The mesh, checked part by part in the order the faults are reported.
    fn checked(self, images: &mut ImageTable) -> Result<CustomMesh, MeshFault> {
        let MeshDataV2 {
            name,
            placement,
            two_sided,
            positions,
            normals,
            triangles,
            skin,
            uvs,
            texture,
            morph,
            normal_map,
            tangents,
            colors,
            metal_rough_map,
            occlusion_map,
            emissive_map,
        } = self;
        let placement = placement.matrix()?;
        check_vertices(&positions, &normals, &triangles)?;
        let n = positions.len();
        let skin = skin.map(|s| s.build(n)).transpose()?;
        check_uvs(&uvs, n)?;
        let texture = texture.map(|t| t.build(images)).transpose()?;
        let morph = morph.map(|m| m.build(n)).transpose()?;
        let normal_map = match normal_map {
            Some(m) => {
                check_normal_map_inputs(&uvs, &tangents, n)?;
                Some(m.build(images)?)
            }
            None if !tangents.is_empty() => return Err(MeshFault::TangentsWithoutNormalMap),
            None => None,
        };
        check_tangents(&tangents)?;
        check_colors(&colors, n)?;
        let mut map = |name: &'static str, data: Option<TextureDataV5>| match data {
            Some(_) if uvs.len() != n => Err(MeshFault::MapWithoutUvs { map: name }),
            Some(t) => t.build(images).map(Some),
            None => Ok(None),
        };
        let maps = PbrMaps {
            metal_rough: map("metal_rough_map", metal_rough_map)?,
            occlusion: map("occlusion_map", occlusion_map)?,
            emissive: map("emissive_map", emissive_map)?,
        };
        Ok(CustomMesh {
            name,
            geometry: Geometry {
                vertices: positions
                    .iter()
                    .zip(&normals)
                    .map(|(&position, &normal)| Vertex { position, normal })
                    .collect(),
                indices: triangles.into_iter().flatten().collect(),
            },
            placement,
            two_sided,
            skin,
            uvs,
            texture,
            morph,
            normal_map,
            tangents,
            colors,
            maps,
        })
    }
}

/// One normal per position, positions in the model space, finite normals,
/// triangles of existing vertices.
fn check_vertices(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> Result<(), MeshFault> {
    if normals.len() != positions.len() {
        return Err(MeshFault::NormalCount {
            normals: normals.len(),
            positions: positions.len(),
        });
    }
    for (i, p) in positions.iter().enumerate() {
        let p = Vec3::from(*p);
        if !p.is_finite() || p.abs().max_element() > 1.0 + SLACK {
            return Err(MeshFault::PositionOutside {
                index: i,
                position: p,
            });
        }
    }
    if let Some(i) = normals.iter().position(|n| !Vec3::from(*n).is_finite()) {
        return Err(MeshFault::NormalNotFinite(i));
    }
    let count = positions.len() as u32;
    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&v| v >= count)) {
        return Err(MeshFault::TriangleBeyond {
            triangle: *t,
            positions: count,
        });
    }
    Ok(())
}

/// Texture coordinates: none, or one finite pair per position.
fn check_uvs(uvs: &[[f32; 2]], positions: usize) -> Result<(), MeshFault> {
    if !uvs.is_empty() && uvs.len() != positions {
        return Err(MeshFault::UvCount {
            uvs: uvs.len(),
            positions,
        });
    }
    if let Some(i) = uvs
        .iter()
        .position(|uv| !uv[0].is_finite() || !uv[1].is_finite())
    {
        return Err(MeshFault::UvNotFinite(i));
    }
    Ok(())
}

/// What a normal map reads: a uv and a tangent per position.
fn check_normal_map_inputs(
    uvs: &[[f32; 2]],
    tangents: &[[f32; 4]],
    positions: usize,
) -> Result<(), MeshFault> {
    if uvs.len() != positions {
        return Err(MeshFault::NormalMapWithoutUvs);
    }
    if tangents.len() != positions {
        return Err(MeshFault::NormalMapTangentCount {
            tangents: tangents.len(),
            positions,
        });
    }
    Ok(())
}

/// Vertex colours: none, or one per position, each four numbers from 0 to
/// 1 (glTF's COLOR_0 is linear and in that range).
fn check_colors(colors: &[[f32; 4]], positions: usize) -> Result<(), MeshFault> {
    if !colors.is_empty() && colors.len() != positions {
        return Err(MeshFault::ColorCount {
            colors: colors.len(),
            positions,
        });
    }
    if let Some(index) = colors
        .iter()
        .position(|c| !c.iter().all(|v| (0.0..=1.0).contains(v)))
    {
        return Err(MeshFault::ColorOutside {
            index,
            color: colors[index],
        });
    }
    Ok(())
}

/// Every tangent a unit vector with a bitangent sign of 1 or -1.
fn check_tangents(tangents: &[[f32; 4]]) -> Result<(), MeshFault> {
    if let Some(i) = tangents.iter().position(|t| {
        let v = Vec3::new(t[0], t[1], t[2]);
        !(v.is_finite() && (v.length() - 1.0).abs() < 1e-3 && (t[3] == 1.0 || t[3] == -1.0))
    }) {
        return Err(MeshFault::BadTangent(i));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::common::geometry::{Filter, Sampler, Texture, Wrap};

    /// A textured square: four vertices, two triangles, a 2x1 image.
    pub(super) fn square(sampler: Sampler) -> CustomMesh {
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

    /// `m` written as the file writes it, read back and checked.
    fn through_the_file(m: &CustomMesh) -> Result<CustomMesh, MeshError> {
        let text = serde_json::to_string(&MeshDataV2::of(m, &SharedImages::default())).unwrap();
        let data: MeshDataV2 = serde_json::from_str(&text).unwrap();
        assert!(data.has_texture());
        data.build("mesh 0 `square`", &mut ImageTable::new(Vec::new()))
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
                        let back = through_the_file(&m).unwrap();
                        assert_eq!(back, m, "{sampler:?}");
                    }
                }
            }
        }
        // The PNG is lossless, alpha too.
        let m = square(Sampler::default());
        let t = through_the_file(&m).unwrap().texture.unwrap();
        assert_eq!(t.rgba, [255, 0, 0, 255, 0, 0, 255, 128]);
        assert_eq!((t.width, t.height, t.name.as_str()), (2, 1, "two"));
        // Without a texture the mesh holds nothing of version 5.
        let plain = CustomMesh::normalized("plain", m.geometry.clone(), false);
        assert!(!MeshDataV2::of(&plain, &SharedImages::default()).has_texture());
        let only_uvs = plain.clone().textured(m.uvs.clone(), None);
        assert!(MeshDataV2::of(&only_uvs, &SharedImages::default()).has_texture());
    }

    #[test]
    fn broken_textures_and_coordinates_say_what_is_wrong() {
        let m = square(Sampler::default());
        let mut data = serde_json::to_value(MeshDataV2::of(&m, &SharedImages::default())).unwrap();
        let fail = |v: &serde_json::Value| {
            let d: MeshDataV2 = serde_json::from_value(v.clone()).unwrap();
            d.build("mesh 0 `square`", &mut ImageTable::new(Vec::new()))
                .unwrap_err()
                .to_string()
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
