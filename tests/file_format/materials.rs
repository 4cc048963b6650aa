//! Version 7: a material's alpha mode, a mesh's vertex colours and the pbr
//! maps, and images kept as the bytes they came as (a JPEG stays that
//! JPEG): written where a document has them, read back bit for bit, refused
//! below version 7, and every bad field named.

use std::path::Path;

use base64::Engine as _;
use inbetween::anim::Document;
use inbetween::common::geometry::{CustomMesh, ImageFormat, Texture};
use inbetween::common::material::{Alpha, Shader};
use inbetween::formats::{gltf, keyframe};

use super::{parse, with};

/// Every map of `m`: base colour, normal map, metal/rough, occlusion,
/// emissive.
fn maps(m: &CustomMesh) -> [Option<&Texture>; 5] {
    [
        m.texture.as_deref(),
        m.normal_map.as_ref().map(|n| &*n.texture),
        m.maps.metal_rough.as_deref(),
        m.maps.occlusion.as_deref(),
        m.maps.emissive.as_deref(),
    ]
}

/// `a` and `b` hold the same surfaces: materials to the bit (shader,
/// alpha, every parameter), meshes equal, each map's encoded bytes equal.
fn assert_same_surfaces(a: &Document, b: &Document, what: &str) {
    let (sa, sb) = (a.timeline.scene(), b.timeline.scene());
    assert_eq!(sa.len(), sb.len(), "{what}");
    for (na, nb) in sa.nodes().iter().zip(sb.nodes()) {
        assert_eq!(na.mesh.is_some(), nb.mesh.is_some(), "{what}: {}", na.name);
        let (Some(ma), Some(mb)) = (na.mesh, nb.mesh) else {
            continue;
        };
        assert_eq!(ma.shape, mb.shape, "{what}: {}", na.name);
        assert_eq!(
            ma.material.shader, mb.material.shader,
            "{what}: {}",
            na.name
        );
        assert_eq!(ma.material.alpha, mb.material.alpha, "{what}: {}", na.name);
        assert_eq!(
            ma.material.params.map(f32::to_bits),
            mb.material.params.map(f32::to_bits),
            "{what}: {}",
            na.name
        );
    }
    assert_eq!(sa.meshes(), sb.meshes(), "{what}");
    for (ma, mb) in sa.meshes().iter().zip(sb.meshes()) {
        let bits = |m: &CustomMesh| -> Vec<u32> {
            m.colors.iter().flatten().map(|f| f.to_bits()).collect()
        };
        assert_eq!(bits(ma), bits(mb), "{what}: {}'s colours", ma.name);
        for (ta, tb) in maps(ma).into_iter().zip(maps(mb)) {
            if let (Some(ta), Some(tb)) = (ta, tb) {
                assert!(
                    ta.encoded.is_some() && ta.encoded == tb.encoded,
                    "{what}: {}",
                    ta.name
                );
            }
        }
    }
}

#[test]
fn blenders_materials_colours_and_maps_come_back_bit_for_bit_in_version_7() {
    for name in ["features", "spheres", "textured"] {
        let input = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/blender/{name}.glb"));
        let doc = gltf::import(&input, &gltf::Options::default())
            .unwrap()
            .document;
        let text = keyframe::to_text(&doc);
        let back = keyframe::parse(&text, Path::new("back.json")).unwrap_or_else(|e| panic!("{e}"));
        // glTF materials import as pbr, whose factors are its parameters
        // (any version holds them); features.glb's alpha modes, vertex
        // colours and sides need version 7.
        let pbr = doc
            .timeline
            .scene()
            .nodes()
            .iter()
            .any(|n| n.mesh.is_some_and(|m| m.material.shader == Shader::Pbr));
        assert!(pbr, "{name}: glTF materials import as pbr");
        assert_same_surfaces(&doc, &back, name);
        // Saved again, the text is the same: nothing re-encoded.
        assert_eq!(keyframe::to_text(&back), text, "{name}");
        if name == "features" {
            assert!(text.contains("\"version\": 7"), "{name}");
            let m = doc.timeline.scene();
            let alphas: Vec<Alpha> = m
                .nodes()
                .iter()
                .filter_map(|n| n.mesh)
                .map(|m| m.material.alpha)
                .collect();
            assert!(alphas.contains(&Alpha::Mask) && alphas.contains(&Alpha::Blend));
            assert!(m.meshes().iter().any(|m| !m.colors.is_empty()));
            assert!(m.meshes().iter().any(|m| m.two_sided));
        }
    }
}

/// A version `version` file of one triangle drawn by a pbr, with `extra`
/// fields in its mesh (after the positions, uvs and triangles).
fn triangle(version: u32, extra: &str, alpha: &str) -> String {
    format!(
        r#"{{ "format": "inbetween-keyframes", "version": {version},
  "meshes": [ {{ "name": "tri", "placement": {{ "translation": [0, 0, 0], "scale": [1, 1, 1] }},
      "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
      "triangles": [[0, 1, 2]], "uvs": [[0, 0], [1, 0], [0, 1]]{extra} }} ],
  "nodes": [ {{ "name": "body", "mesh": {{ "custom": 0, "shader": "pbr"{alpha} }} }} ],
  "keyframes": [ {{ "frame": 0, "nodes": {{ "body": {{}} }} }} ] }}"#
    )
}

/// A small JPEG and a small PNG, base64.
fn images() -> (Vec<u8>, String, String) {
    let img = image::RgbImage::from_fn(8, 8, |x, y| {
        image::Rgb([(x * 32) as u8, (y * 32) as u8, 99])
    });
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&img)
        .unwrap();
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
    (jpeg.clone(), b64(&jpeg), b64(&png))
}

fn texture(name: &str, image: &str) -> String {
    format!(
        r#"{{ "name": "{name}", {image}, "wrap": ["repeat", "repeat"], "filter": ["linear", "linear"], "mipmaps": true }}"#
    )
}

#[test]
fn a_version_7_mesh_reads_its_colours_maps_and_jpeg() {
    let (jpeg, jpeg64, png64) = images();
    let extra = format!(
        r#", "colors": [[1, 0, 0, 1], [0, 1, 0, 0.5], [0, 0, 1, 0]],
      "texture": {}, "metal_rough_map": {}, "occlusion_map": {}, "emissive_map": {}"#,
        texture("photo", &format!("\"jpeg\": \"{jpeg64}\"")),
        texture("mr", &format!("\"png\": \"{png64}\"")),
        texture("ao", &format!("\"jpeg\": \"{jpeg64}\"")),
        texture("glow", &format!("\"jpeg\": \"{jpeg64}\"")),
    );
    let text = triangle(7, &extra, r#", "alpha": "mask""#);
    let doc = parse(&text).unwrap();
    let node = doc.timeline.scene().nodes()[0].mesh.unwrap();
    assert_eq!(node.material.alpha, Alpha::Mask);
    let m = &doc.timeline.scene().meshes()[0];
    assert_eq!(
        m.colors,
        [
            [1.0, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 0.5],
            [0.0, 0.0, 1.0, 0.0]
        ]
    );
    let [base, _, mr, ao, glow] = maps(m);
    let (base, mr, ao, glow) = (base.unwrap(), mr.unwrap(), ao.unwrap(), glow.unwrap());
    for t in [base, ao, glow] {
        let e = t.encoded.as_ref().unwrap();
        assert_eq!(e.format, ImageFormat::Jpeg, "{}", t.name);
        assert!(*e.bytes == jpeg[..]);
        assert_eq!((t.width, t.height), (8, 8));
    }
    assert_eq!(mr.encoded.as_ref().unwrap().format, ImageFormat::Png);
    assert_eq!(&mr.rgba[..4], &[0, 0, 99, 255], "the PNG is lossless");
    // Written back: version 7, the JPEGs as themselves.
    let again = keyframe::to_text(&doc);
    assert!(again.contains("\"version\": 7"));
    // The JPEG three textures read is stored once, at the top; the PNG
    // only one reads stays in its texture.
    assert_eq!(again.matches(&jpeg64).count(), 1);
    assert_eq!(again.matches(&png64).count(), 1);
    let file: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(file["images"].as_array().unwrap().len(), 1);
    assert!(file["images"][0]["jpeg"].is_string());
    assert_eq!(again.matches("\"image\": 0").count(), 3);
    assert!(file["meshes"][0]["metal_rough_map"]["png"].is_string());
    assert_same_surfaces(&doc, &parse(&again).unwrap(), "again");
    // A document of none of it stays at its old version.
    assert!(keyframe::to_text(&parse(&triangle(7, "", "")).unwrap()).contains("\"version\": 5"));
}

#[test]
fn version_7_fields_are_refused_below_it_and_every_bad_one_is_named() {
    let (_, jpeg64, png64) = images();
    let jpeg = |name: &str| texture(name, &format!("\"jpeg\": \"{jpeg64}\""));
    let png = |name: &str| texture(name, &format!("\"png\": \"{png64}\""));
    let colors = r#", "colors": [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]]"#;
    let need7 = "a mesh's \"colors\", \"metal_rough_map\", \"occlusion_map\", \"emissive_map\", \
                 \"jpeg\" textures and shared \"images\" need version 7 (this file says version 6)";
    let cases: Vec<(String, String)> = vec![
        (triangle(6, colors, ""), need7.into()),
        (
            triangle(6, &format!(", \"texture\": {}", jpeg("photo")), ""),
            need7.into(),
        ),
        (
            triangle(6, &format!(", \"emissive_map\": {}", png("glow")), ""),
            need7.into(),
        ),
        (
            triangle(6, &format!(", \"metal_rough_map\": {}", png("mr")), ""),
            need7.into(),
        ),
        (
            triangle(6, &format!(", \"occlusion_map\": {}", png("ao")), ""),
            need7.into(),
        ),
        (
            triangle(6, "", r#", "alpha": "blend""#),
            "node `body`: \"alpha\" needs version 7 (this file says version 6)".into(),
        ),
        (
            triangle(7, &colors.replacen("[1, 0, 0, 1], ", "", 1), ""),
            "mesh 0 `tri`: 2 colors for 3 positions".into(),
        ),
        (
            triangle(7, &colors.replace("[0, 1, 0, 1]", "[0, 1.5, 0, 1]"), ""),
            "mesh 0 `tri`: color 1 [0.0, 1.5, 0.0, 1.0] is not four numbers from 0 to 1".into(),
        ),
        (
            triangle(7, &colors.replace("[0, 1, 0, 1]", "[0, 1, 0]"), ""),
            "invalid length 3, expected an array of length 4".into(),
        ),
        (
            triangle(
                7,
                &format!(
                    ", \"texture\": {}",
                    texture("photo", &format!("\"jpeg\": \"{png64}\""))
                ),
                "",
            ),
            "mesh 0 `tri`: texture `photo` is not a JPEG image".into(),
        ),
        (
            triangle(
                7,
                &format!(
                    ", \"texture\": {}",
                    texture(
                        "photo",
                        &format!("\"jpeg\": \"{jpeg64}\", \"png\": \"{png64}\"")
                    )
                ),
                "",
            ),
            "mesh 0 `tri`: texture `photo` has more than one of \"png\", \"jpeg\" and \"image\" (one image a texture)"
                .into(),
        ),
        (
            triangle(
                7,
                &format!(", \"texture\": {}", texture("photo", "\"mipmaps\": false")),
                "",
            ),
            "duplicate field `mipmaps`".into(),
        ),
        (
            triangle(
                7,
                &format!(", \"emissive_map\": {}", texture("glow", "\"png\": \"@@\"")),
                "",
            ),
            "mesh 0 `tri`: texture `glow` is not base64".into(),
        ),
        (
            triangle(7, "", r#", "alpha": "glass""#),
            "unknown variant `glass`, expected one of `opaque`, `mask`, `blend`".into(),
        ),
    ];
    for (text, want) in cases {
        let e = parse(&text).expect_err(&want);
        assert!(
            e.starts_with("test.json") && e.contains(&want),
            "`{e}` should say `{want}`"
        );
    }
    // No image at all, and a map without coordinates.
    let no_image = r#", "texture": { "name": "photo", "wrap": ["repeat", "repeat"], "filter": ["linear", "linear"], "mipmaps": true }"#;
    let e = parse(&triangle(7, no_image, "")).unwrap_err();
    assert!(
        e.ends_with(
            "mesh 0 `tri`: texture `photo` has no image (a \"png\" or, in version 7, a \"jpeg\" or an \"image\")"
        ),
        "{e}"
    );
    let no_uvs = triangle(7, &format!(", \"occlusion_map\": {}", png("ao")), "")
        .replace(r#", "uvs": [[0, 0], [1, 0], [0, 1]]"#, "");
    let e = parse(&no_uvs).unwrap_err();
    assert!(
        e.ends_with("mesh 0 `tri`: a occlusion_map needs uvs, one per position"),
        "{e}"
    );
    // The shared images: named in range, decoded, at version 7.
    let shared = |version: u32, images: &str, texture: &str| {
        triangle(version, &format!(", \"texture\": {texture}"), "").replacen(
            &format!("\"version\": {version},"),
            &format!("\"version\": {version}, \"images\": [{images}],"),
            1,
        )
    };
    let good = format!("{{ \"jpeg\": \"{jpeg64}\" }}");
    let named = |i: &str| self::texture("photo", &format!("\"image\": {i}"));
    let doc = parse(&shared(7, &good, &named("0"))).unwrap();
    let t = doc.timeline.scene().meshes()[0].texture.clone().unwrap();
    assert_eq!(t.encoded.as_ref().unwrap().format, ImageFormat::Jpeg);
    for (text, want) in [
        (shared(6, &good, &png("photo")), need7.to_string()),
        (shared(6, "", &named("0")), need7.to_string()),
        (
            shared(7, &good, &named("1")),
            "mesh 0 `tri`: texture `photo` names image 1, but the file has 1 images".into(),
        ),
        (
            shared(
                7,
                &good,
                &texture("photo", &format!("\"image\": 0, \"png\": \"{png64}\"")),
            ),
            "mesh 0 `tri`: texture `photo` has more than one of".into(),
        ),
        (
            shared(7, &format!("{{ \"jpeg\": \"{png64}\" }}"), &named("0")),
            "mesh 0 `tri`: texture `photo` is not a JPEG image".into(),
        ),
        (
            shared(7, "{}", &named("0")),
            "mesh 0 `tri`: texture `photo` has no image".into(),
        ),
        (
            shared(7, &format!("{{ \"gif\": \"{png64}\" }}"), &named("0")),
            "unknown field `gif`, expected `png` or `jpeg`".into(),
        ),
    ] {
        let e = parse(&text).expect_err(&want);
        assert!(
            e.starts_with("test.json") && e.contains(&want),
            "`{e}` should say `{want}`"
        );
    }
    // The pinned file stays what it was: an alpha of "opaque" is as good as none.
    let opaque = with(
        "\"shape\": \"cube\"",
        "\"shape\": \"cube\", \"alpha\": \"opaque\"",
    );
    assert_eq!(parse(&opaque).unwrap(), parse(super::GOOD).unwrap());
}
