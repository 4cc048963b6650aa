//! Normal maps: a square whose map tilts every normal toward +x (in the
//! square's tangent frame) is lit brighter from +x and darker from −x than
//! the same square without, a flat map changes nothing, on lavapipe with
//! validation on; tangents come from TANGENT or from the texture
//! coordinates; the map survives the keyframe file and glTF export.

mod support;

use std::path::Path;
use std::sync::Arc;

use base64::Engine;
use glam::Vec3;
use inbetween::common::geometry::{CustomMesh, NormalMap, Sampler, Texture, tangents_of};
use inbetween::common::material::{Material, Shader, ShapeRef};
use inbetween::formats::gltf::{self, Options};
use inbetween::formats::{keyframe, open};
use inbetween::render::Draw;
use support::*;

/// A 2x2 map of one normal (tangent space), as glTF encodes it.
fn map_of(n: Vec3) -> Texture {
    let px = ((n.normalize() * 0.5 + 0.5) * 255.0).round();
    let rgba = [px.x as u8, px.y as u8, px.z as u8, 255];
    Texture::new("map", 2, 2, rgba.repeat(4), Sampler::default()).unwrap()
}

fn mapped(n: Option<Vec3>) -> CustomMesh {
    let (g, uvs) = unit_square();
    let tangents = tangents_of(&g, &uvs);
    let mesh = CustomMesh::normalized("square", g, false).textured(uvs, None);
    match n {
        Some(n) => mesh.normal_mapped(
            NormalMap {
                texture: Arc::new(map_of(n)),
                scale: 1.0,
            },
            tangents,
        ),
        None => mesh,
    }
}

/// The square's mean brightness lit from `light`.
fn brightness(mesh: CustomMesh, light: Vec3) -> f32 {
    let mut gpu = gpu(64, 64);
    gpu.set_custom_meshes(&[Arc::new(mesh)]).unwrap();
    let draw = Draw {
        mesh: ShapeRef::Custom(0),
        material: Material::new(Shader::Lambert),
        ..sphere(Shader::Lambert)
    };
    let px = still(&mut gpu, &[draw], light, 0.0);
    assert_clean(gpu);
    let covered: Vec<&[u8]> = px.chunks(4).filter(|p| p[..3] != px[..3]).collect();
    assert!(
        covered.len() > 500,
        "the square is drawn ({})",
        covered.len()
    );
    covered
        .iter()
        .map(|p| p[0] as f32 + p[1] as f32 + p[2] as f32)
        .sum::<f32>()
        / covered.len() as f32
}

#[test]
fn tangents_run_along_u_with_the_bitangent_up_the_image() {
    let (g, uvs) = unit_square();
    for t in tangents_of(&g, &uvs) {
        assert_eq!(t, [1.0, 0.0, 0.0, 1.0]);
    }
    // Mirrored in u: the tangent turns and so does the sign.
    let flipped: Vec<[f32; 2]> = uvs.iter().map(|uv| [1.0 - uv[0], uv[1]]).collect();
    for t in tangents_of(&g, &flipped) {
        assert_eq!(t, [-1.0, 0.0, 0.0, -1.0]);
    }
    // Without coordinates: some unit tangent across the normal.
    for t in tangents_of(&g, &[]) {
        let v = Vec3::new(t[0], t[1], t[2]);
        assert!((v.length() - 1.0).abs() < 1e-6 && v.dot(Vec3::Z).abs() < 1e-6);
    }
}

#[test]
fn a_normal_map_bends_the_light_the_way_it_tilts() {
    let tilt = Vec3::new(0.6, 0.0, 0.8);
    let right = Vec3::new(4.0, 0.0, 2.0);
    let left = Vec3::new(-4.0, 0.0, 2.0);
    let (plain_r, plain_l) = (
        brightness(mapped(None), right),
        brightness(mapped(None), left),
    );
    let (bent_r, bent_l) = (
        brightness(mapped(Some(tilt)), right),
        brightness(mapped(Some(tilt)), left),
    );
    assert!((plain_r - plain_l).abs() < 3.0, "{plain_r} {plain_l}");
    assert!(
        bent_r > plain_r + 20.0,
        "toward the light: {bent_r} vs {plain_r}"
    );
    assert!(
        bent_l < plain_l - 20.0,
        "away from it: {bent_l} vs {plain_l}"
    );
    // Up the image (+y in tangent space) is +y on the square.
    let up = brightness(
        mapped(Some(Vec3::new(0.0, 0.6, 0.8))),
        Vec3::new(0.0, 4.0, 2.0),
    );
    let down = brightness(
        mapped(Some(Vec3::new(0.0, -0.6, 0.8))),
        Vec3::new(0.0, 4.0, 2.0),
    );
    assert!(up > down + 40.0, "{up} vs {down}");
    // A flat map (128, 128, 255: a tilt of 1/255 the 8 bits cannot avoid)
    // draws about as without one, within a level a channel.
    let flat = brightness(mapped(Some(Vec3::Z)), right);
    assert!((flat - plain_r).abs() < 3.0, "{flat} vs {plain_r}");
}

/// A glTF of the square with a normal map (a data URI PNG), TANGENT given
/// or not.
fn gltf_square(dir: &Path, name: &str, with_tangents: bool) -> std::path::PathBuf {
    let (g, uvs) = unit_square();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |floats: Vec<f32>, kind: &str, count: usize, bounds: bool| {
        let offset = bin.len();
        bin.extend(floats.iter().flat_map(|f| f.to_le_bytes()));
        views.push(serde_json::json!({ "buffer": 0, "byteOffset": offset, "byteLength": floats.len() * 4 }));
        let mut a = serde_json::json!({ "bufferView": views.len() - 1, "componentType": 5126, "count": count, "type": kind });
        if bounds {
            a["min"] = serde_json::json!([-1.0, -1.0, 0.0]);
            a["max"] = serde_json::json!([1.0, 1.0, 0.0]);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let pos = add(
        g.vertices.iter().flat_map(|v| v.position).collect(),
        "VEC3",
        4,
        true,
    );
    let nrm = add(
        g.vertices.iter().flat_map(|v| v.normal).collect(),
        "VEC3",
        4,
        false,
    );
    let uv = add(uvs.iter().flatten().copied().collect(), "VEC2", 4, false);
    // A tangent along −x with sign −1 (a map mirrored in u): given, it is used.
    let tan = add([-1.0, 0.0, 0.0, -1.0].repeat(4), "VEC4", 4, false);
    let idx_offset = bin.len();
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    views.push(serde_json::json!({ "buffer": 0, "byteOffset": idx_offset, "byteLength": 12 }));
    accessors.push(serde_json::json!({ "bufferView": views.len() - 1, "componentType": 5123, "count": 6, "type": "SCALAR" }));
    let idx = accessors.len() - 1;
    let map = map_of(Vec3::new(0.6, 0.0, 0.8));
    let mut png = Vec::new();
    image::RgbaImage::from_raw(map.width, map.height, map.rgba.clone())
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut attributes = serde_json::json!({ "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv });
    if with_tangents {
        attributes["TANGENT"] = serde_json::json!(tan);
    }
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "square", "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": attributes, "indices": idx, "material": 0 }] }],
        "materials": [{ "normalTexture": { "index": 0, "scale": 0.5 } }],
        "textures": [{ "source": 0 }],
        "images": [{ "uri": format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png)) }],
        "buffers": [{ "byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin)) }],
        "bufferViews": views,
        "accessors": accessors,
    });
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    path
}

#[test]
fn a_normal_map_imports_saves_and_exports_with_its_tangents() {
    let dir = scratch("normal_maps", "files");
    std::fs::create_dir_all(&dir).unwrap();
    for with_tangents in [false, true] {
        let path = gltf_square(&dir, &format!("square-{with_tangents}"), with_tangents);
        let opened = open::open(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(opened.warnings.is_empty(), "{:?}", opened.warnings);
        let doc = opened.document;
        let m = &doc.timeline.scene().meshes()[0];
        let map = m.normal_map.as_ref().expect("the normal map");
        assert_eq!(map.scale, 0.5);
        assert_eq!(
            map.texture.rgba[..3],
            map_of(Vec3::new(0.6, 0.0, 0.8)).rgba[..3]
        );
        let want = if with_tangents {
            [-1.0, 0.0, 0.0, -1.0]
        } else {
            [1.0, 0.0, 0.0, 1.0]
        };
        assert_eq!(m.tangents, vec![want; 4], "tangents given: {with_tangents}");
        assert!(m.texture.is_none() && m.uvs.len() == 4);
        // The keyframe file (version 6) and back.
        let saved = dir.join(format!("square-{with_tangents}.json"));
        keyframe::save(&doc, &saved).unwrap();
        let text = std::fs::read_to_string(&saved).unwrap();
        assert!(text.contains("\"version\": 6") && text.contains("\"normal_map\""));
        assert_eq!(keyframe::load(&saved).unwrap(), doc);
        // glTF out (validator clean in tests/gltf_export.rs's way) and in.
        let out = dir.join(format!("square-{with_tangents}.glb"));
        gltf::save(&doc, &out, inbetween::anim::Interpolation::Linear).unwrap();
        let back = gltf::import(&out, &Options::default()).unwrap().document;
        let b = &back.timeline.scene().meshes()[0];
        assert_eq!(b.normal_map, m.normal_map);
        assert_eq!(b.tangents, m.tangents);
        assert_eq!(b.uvs, m.uvs);
    }
    // Without texture coordinates the map cannot be read: skipped, said.
    let path = gltf_square(&dir, "square-no-uvs", false);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let attributes = &mut v["meshes"][0]["primitives"][0]["attributes"];
    attributes.as_object_mut().unwrap().remove("TEXCOORD_0");
    std::fs::write(&path, v.to_string()).unwrap();
    let opened = open::open(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        opened.document.timeline.scene().meshes()[0]
            .normal_map
            .is_none()
    );
    assert_eq!(
        opened.warnings,
        ["a normal map of a mesh without texture coordinates was skipped"]
    );
    // Broken: tangents without a map, a map without tangents.
    let path = gltf_square(&dir, "square-broken", true);
    let doc = open::open(&path).unwrap().document;
    let saved = dir.join("square-broken.json");
    keyframe::save(&doc, &saved).unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    let no_map = {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["meshes"][0].as_object_mut().unwrap().remove("normal_map");
        v.to_string()
    };
    let err = keyframe::parse(&no_map, &saved).unwrap_err().to_string();
    assert!(err.contains("tangents without a normal map"), "{err}");
    let no_tangents = {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["meshes"][0].as_object_mut().unwrap().remove("tangents");
        v.to_string()
    };
    let err = keyframe::parse(&no_tangents, &saved)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("a normal map needs tangents, one per position (0 for 4)"),
        "{err}"
    );
}

/// A 128x128 map of 4x4 round bumps (each a half sphere's normals).
fn bumps() -> Texture {
    let mut rgba = Vec::with_capacity(128 * 128 * 4);
    for y in 0..128 {
        for x in 0..128 {
            let (u, v) = ((x % 32) as f32 / 16.0 - 1.0, (y % 32) as f32 / 16.0 - 1.0);
            let r2 = u * u + v * v;
            // +y of the map is up the image: v runs down it.
            let n = if r2 < 0.8 {
                Vec3::new(u, -v, (1.0 - r2).sqrt()).normalize()
            } else {
                Vec3::Z
            };
            let px = ((n * 0.5 + 0.5) * 255.0).round();
            rgba.extend([px.x as u8, px.y as u8, px.z as u8, 255]);
        }
    }
    Texture::new("bumps", 128, 128, rgba, Sampler::default()).unwrap()
}

#[test]
fn bumps_show_where_the_light_comes_from() {
    let (g, uvs) = unit_square();
    let tangents = tangents_of(&g, &uvs);
    let plain = CustomMesh::normalized("square", g, false).textured(uvs, None);
    let bumpy = plain.clone().normal_mapped(
        NormalMap {
            texture: Arc::new(bumps()),
            scale: 1.0,
        },
        tangents,
    );
    let mut gpu = gpu(160, 160);
    gpu.set_custom_meshes(&[Arc::new(bumpy)]).unwrap();
    let draw = Draw {
        mesh: ShapeRef::Custom(0),
        material: Material::new(Shader::Lambert),
        ..sphere(Shader::Lambert)
    };
    // Lit from the upper left: each bump's upper left brighter than its
    // lower right (bump centres at texels 16 + 32k; the square fills the
    // middle of the picture).
    let px = still(&mut gpu, &[draw], Vec3::new(-3.0, 3.0, 2.0), 0.0);
    assert_clean(gpu);
    let at = |x: usize, y: usize| -> u32 {
        let i = (y * 160 + x) * 4;
        px[i] as u32 + px[i + 1] as u32 + px[i + 2] as u32
    };
    let (lo, hi) = {
        let covered: Vec<usize> = (0..160 * 160)
            .filter(|&i| px[i * 4..i * 4 + 3] != px[..3])
            .collect();
        let xs = covered.iter().map(|i| i % 160);
        (xs.clone().min().unwrap(), xs.max().unwrap())
    };
    let side = (hi - lo) as f32;
    let mut brighter = 0;
    for by in 0..4 {
        for bx in 0..4 {
            let cx = lo as f32 + side * (bx as f32 * 0.25 + 0.125);
            let cy = lo as f32 + side * (by as f32 * 0.25 + 0.125);
            let d = side * 0.06;
            let ul = at((cx - d) as usize, (cy - d) as usize);
            let lr = at((cx + d) as usize, (cy + d) as usize);
            brighter += (ul > lr + 30) as u32;
        }
    }
    assert!(
        brighter >= 14,
        "{brighter} of 16 bumps lit from the upper left"
    );
    // docs/images/normal-map.png is this picture, when asked.
    if let Some(png) = std::env::var_os("INBETWEEN_NORMAL_MAP_PICTURE") {
        let rgb: Vec<u8> = px.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        image::RgbImage::from_raw(160, 160, rgb)
            .unwrap()
            .save(png)
            .unwrap();
    }
}
