//! Base-colour textures: Blender's textured cube (tests/blender/textured.glb,
//! a 64x64 checker of 8-texel squares) imports with its image, sampler and
//! texture coordinates, renders on lavapipe (validation on) with the
//! checker on its faces, and survives the keyframe file and glTF export;
//! a broken image is a warning (the cube drawn without it), broken
//! coordinates are refused with the file and the part named.

mod support;

use std::path::{Path, PathBuf};

use inbetween::anim::{Document, Interpolation};
use inbetween::formats::gltf::{self, Options};
use inbetween::formats::keyframe;
use inbetween::formats::open;
use std::sync::Arc;

use inbetween::common::geometry::{CustomMesh, Filter, Sampler, Texture, Wrap};
use inbetween::common::material::{Material, Shader, ShapeRef};
use inbetween::render::Draw;
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;
use support::*;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/blender")
        .join(name)
}

fn textured() -> Document {
    open::open(&fixture("textured.glb"))
        .unwrap_or_else(|e| panic!("{e}"))
        .document
}

/// The checker's two colours (sRGB), as checker.png has them.
const RED: [u8; 3] = [230, 51, 26];
const BLUE: [u8; 3] = [26, 77, 230];

#[test]
fn the_checker_imports_with_its_sampler_and_coordinates() {
    let doc = textured();
    let scene = doc.timeline.scene();
    assert_eq!(scene.meshes().len(), 1);
    let m = &scene.meshes()[0];
    let t = m.texture.as_ref().expect("the base-colour texture");
    assert_eq!((t.width, t.height), (64, 64));
    assert_eq!(t.name, "checker");
    // The PNG's own pixels: the top-left square red, the next blue.
    assert_eq!(t.rgba[..3], RED);
    assert_eq!(t.rgba[8 * 4..8 * 4 + 3], BLUE);
    assert_eq!(t.rgba[(8 * 64) * 4..(8 * 64) * 4 + 3], BLUE);
    // magFilter LINEAR, minFilter LINEAR_MIPMAP_LINEAR, wrap absent: repeat.
    let s = t.sampler;
    assert_eq!(
        (s.magnify, s.minify, s.mipmaps),
        (Filter::Linear, Filter::Linear, true)
    );
    assert_eq!((s.wrap_u, s.wrap_v), (Wrap::Repeat, Wrap::Repeat));
    assert_eq!(m.uvs.len(), m.geometry.vertices.len());
    assert!(
        m.uvs
            .iter()
            .all(|uv| (0.0..=1.0).contains(&uv[0]) && (0.0..=1.0).contains(&uv[1]))
    );
    // Blender's unwrap of the cube spreads its faces over the image.
    let (lo, hi) = m
        .uvs
        .iter()
        .fold(([1.0f32; 2], [0.0f32; 2]), |(lo, hi), uv| {
            (
                [lo[0].min(uv[0]), lo[1].min(uv[1])],
                [hi[0].max(uv[0]), hi[1].max(uv[1])],
            )
        });
    assert!(hi[0] - lo[0] > 0.5 && hi[1] - lo[1] > 0.5, "{lo:?} {hi:?}");
}

/// The cube at frame 0 as `render` frames it, 160x120.
fn rendered(doc: &Document) -> Vec<u8> {
    let (w, h) = (160, 120);
    let stage = Stage::for_document(doc);
    let mut framer = Framer::new();
    let params = framer.at(
        &doc.timeline,
        &stage,
        0,
        Interpolation::Linear,
        w as f32 / h as f32,
    );
    let mut gpu = gpu(w, h);
    gpu.set_custom_meshes(doc.timeline.scene().meshes())
        .unwrap();
    let px = gpu.still(&params).unwrap();
    assert_clean(gpu);
    if let Ok(dir) = std::env::var("INBETWEEN_TEXTURE_PICTURE") {
        let name = if doc.timeline.scene().meshes()[0].texture.is_some() {
            "textured"
        } else {
            "plain"
        };
        inbetween::sink::write_png(&Path::new(&dir).join(format!("{name}.png")), w, h, &px)
            .unwrap();
    }
    px
}

/// Pixels clearly of the checker's red and of its blue (lit, so compared
/// by which channel leads).
fn checker_pixels(px: &[u8]) -> (usize, usize) {
    let reds = px
        .chunks(4)
        .filter(|p| p[0] as i32 > p[2] as i32 + 60 && p[0] as i32 > p[1] as i32 + 40)
        .count();
    let blues = px
        .chunks(4)
        .filter(|p| p[2] as i32 > p[0] as i32 + 60 && p[2] as i32 > p[1] as i32 + 40)
        .count();
    (reds, blues)
}

#[test]
fn the_cube_renders_with_the_checker_on_its_faces() {
    let doc = textured();
    let px = rendered(&doc);
    let (reds, blues) = checker_pixels(&px);
    assert!(reds > 800 && blues > 800, "red {reds}, blue {blues}");
    // Squares alternate (two a side on each face of Blender's unwrap):
    // along the middle row, across two faces, the colour changes.
    let row = 60;
    let mut changes = 0;
    let mut last = None;
    for x in 0..160 {
        let p = &px[(row * 160 + x) * 4..][..4];
        let now = if p[0] as i32 > p[2] as i32 + 60 {
            Some(true)
        } else if p[2] as i32 > p[0] as i32 + 60 {
            Some(false)
        } else {
            None
        };
        if now.is_some() && last.is_some() && now != last {
            changes += 1;
        }
        last = now.or(last);
    }
    assert!(changes >= 3, "{changes} changes along row {row}");
    // The same cube without its texture is neither red nor blue.
    let mut value: serde_json::Value = serde_json::from_str(&keyframe::to_text(&doc)).unwrap();
    let mesh = value["meshes"][0].as_object_mut().unwrap();
    mesh.remove("texture");
    mesh.remove("uvs");
    let plain = keyframe::parse(&value.to_string(), Path::new("plain.json")).unwrap();
    let (reds, blues) = checker_pixels(&rendered(&plain));
    assert_eq!((reds, blues), (0, 0));
}

#[test]
fn a_texture_survives_the_keyframe_file_and_gltf_export() {
    let doc = textured();
    let dir = scratch("textures", "round-trip");
    let json = dir.join("crate.json");
    keyframe::save(&doc, &json).unwrap();
    let text = std::fs::read_to_string(&json).unwrap();
    assert!(text.contains("\"version\": 5"), "textures need version 5");
    assert!(
        text.contains("\"png\": \"iVBORw0KGgo"),
        "embedded as a base64 PNG"
    );
    let back = keyframe::load(&json).unwrap();
    assert_eq!(back, doc);
    // Below version 5 the same mesh is refused, saying why.
    let old = text.replace("\"version\": 5", "\"version\": 4");
    let e = keyframe::parse(&old, Path::new("old.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("old.json") && e.contains("need version 5"),
        "{e}"
    );
    // Texture coordinates without a texture need version 5 as well.
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["meshes"][0]
        .as_object_mut()
        .unwrap()
        .remove("texture");
    let bare = keyframe::parse(&value.to_string(), Path::new("bare.json")).unwrap();
    let again = keyframe::to_text(&bare);
    assert!(
        again.contains("\"version\": 5"),
        "coordinates need version 5"
    );
    assert_eq!(
        keyframe::parse(&again, Path::new("bare.json")).unwrap(),
        bare
    );

    for name in ["crate.glb", "crate.gltf"] {
        let out = dir.join(name);
        gltf::save(&doc, &out, Interpolation::Linear).unwrap();
        let again = gltf::import(&out, &Options::default()).unwrap().document;
        let (a, b) = (
            &doc.timeline.scene().meshes()[0],
            &again.timeline.scene().meshes()[0],
        );
        let (ta, tb) = (a.texture.as_ref().unwrap(), b.texture.as_ref().unwrap());
        assert_eq!(ta.rgba, tb.rgba, "{name}: the pixels, losslessly");
        assert_eq!(ta.sampler, tb.sampler, "{name}");
        assert_eq!(a.uvs, b.uvs, "{name}");
        assert!(matches!(
            again.timeline.scene().nodes()[0].mesh.unwrap().shape,
            ShapeRef::Custom(0)
        ));
    }
}

#[test]
fn broken_images_are_warned_of_and_broken_coordinates_refused_with_the_part_named() {
    let glb = std::fs::read(fixture("textured.glb")).unwrap();
    // The PNG's signature sits in the binary chunk: break it. The cube
    // opens without its texture, the warning naming the image.
    let at = glb
        .windows(8)
        .position(|w| w == b"\x89PNG\r\n\x1a\n")
        .expect("the embedded PNG");
    let mut broken = glb.clone();
    broken[at + 1..at + 4].copy_from_slice(b"XYZ");
    let path = Path::new("broken.glb");
    let im = gltf::import_bytes(&broken, path, &Options::default()).unwrap();
    let w = im.warnings.join("\n");
    assert!(
        w.contains("images[0]") && w.contains("not a PNG or JPEG image"),
        "{w}"
    );
    assert!(
        w.contains("is drawn without its base-colour texture"),
        "{w}"
    );
    let meshes = im.document.timeline.scene().meshes();
    assert!(meshes[0].texture.is_none());
    assert_eq!(
        meshes[0].geometry,
        textured().timeline.scene().meshes()[0].geometry
    );

    // In a keyframe file: a texture that is not base64, and uvs that do not
    // match the positions.
    let doc = textured();
    let text = keyframe::to_text(&doc);
    let bad = text.replacen("\"png\": \"", "\"png\": \"!!", 1);
    let e = keyframe::parse(&bad, Path::new("bad.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.json") && e.contains("not base64"), "{e}");
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut fewer = value.clone();
    fewer["meshes"][0]["uvs"].as_array_mut().unwrap().pop();
    let e = keyframe::parse(&fewer.to_string(), Path::new("few.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("uvs for") && e.contains("positions"), "{e}");
}

/// A square facing the camera with a 2x2 checker (red, blue / blue, red)
/// and texture coordinates from -1 to 2, drawn at 96x96 with `sampler`.
fn square_with(sampler: Sampler) -> Vec<u8> {
    let (g, _) = unit_square();
    let (r, b) = ([230u8, 51, 26, 255], [26u8, 77, 230, 255]);
    let image = [r, b, b, r].concat();
    let t = Texture::new("2x2", 2, 2, image, sampler).unwrap();
    let mesh = CustomMesh::normalized("square", g, true).textured(
        vec![[-1.0, 2.0], [2.0, 2.0], [2.0, -1.0], [-1.0, -1.0]],
        Some(Arc::new(t)),
    );
    let mut gpu = gpu(96, 96);
    gpu.set_custom_meshes(&[Arc::new(mesh)]).unwrap();
    let draw = Draw {
        mesh: ShapeRef::Custom(0),
        material: Material::new(Shader::Lambert),
        ..sphere(Shader::Lambert)
    };
    let px = still(&mut gpu, &[draw], glam::Vec3::new(0.0, 0.0, 5.0), 0.0);
    assert_clean(gpu);
    px
}

#[test]
fn the_sampler_wraps_and_filters_as_the_file_says() {
    let nearest = Sampler {
        magnify: Filter::Nearest,
        minify: Filter::Nearest,
        mipmaps: false,
        ..Sampler::default()
    };
    let with = |wrap: Wrap, filter: Filter| {
        square_with(Sampler {
            wrap_u: wrap,
            wrap_v: wrap,
            magnify: filter,
            ..nearest
        })
    };
    let repeat = with(Wrap::Repeat, Filter::Nearest);
    let mirrored = with(Wrap::MirroredRepeat, Filter::Nearest);
    let clamped = with(Wrap::ClampToEdge, Filter::Nearest);
    let linear = with(Wrap::Repeat, Filter::Linear);
    assert_ne!(repeat, mirrored, "mirrored repeat flips every other tile");
    assert_ne!(repeat, clamped, "clamping stretches the edge texels");
    assert_ne!(mirrored, clamped);
    // Nearest: every texel a hard-edged block, so pixels are red or blue;
    // linear blends them, so many are neither.
    let mixed = |px: &[u8]| {
        px.chunks(4)
            .filter(|p| (p[0] as i32 - p[2] as i32).abs() < 100 && p[0].max(p[2]) > 60)
            .count()
    };
    assert!(
        mixed(&linear) > 4 * mixed(&repeat) + 50,
        "{} vs {}",
        mixed(&linear),
        mixed(&repeat)
    );
}

#[test]
fn every_sampler_goes_through_the_file_and_glb_and_back() {
    let doc = textured();
    let text = keyframe::to_text(&doc);
    let dir = scratch("textures", "samplers");
    let cases = [
        (
            ["mirrored_repeat", "clamp_to_edge"],
            ["nearest", "nearest"],
            false,
        ),
        (["clamp_to_edge", "repeat"], ["nearest", "linear"], true),
        (["repeat", "mirrored_repeat"], ["linear", "nearest"], true),
        (["repeat", "repeat"], ["linear", "linear"], false),
    ];
    for (k, (wrap, filter, mipmaps)) in cases.into_iter().enumerate() {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let t = &mut v["meshes"][0]["texture"];
        t["wrap"] = serde_json::json!(wrap);
        t["filter"] = serde_json::json!(filter);
        t["mipmaps"] = serde_json::json!(mipmaps);
        let doc = keyframe::parse(&v.to_string(), Path::new("case.json")).unwrap();
        let s = doc.timeline.scene().meshes()[0]
            .texture
            .as_ref()
            .unwrap()
            .sampler;
        let wraps = |w: &str| match w {
            "repeat" => Wrap::Repeat,
            "mirrored_repeat" => Wrap::MirroredRepeat,
            _ => Wrap::ClampToEdge,
        };
        let filters = |f: &str| {
            if f == "nearest" {
                Filter::Nearest
            } else {
                Filter::Linear
            }
        };
        let want = Sampler {
            wrap_u: wraps(wrap[0]),
            wrap_v: wraps(wrap[1]),
            magnify: filters(filter[0]),
            minify: filters(filter[1]),
            mipmaps,
        };
        assert_eq!(s, want, "case {k}: from the keyframe file");
        let out = dir.join(format!("case{k}.glb"));
        gltf::save(&doc, &out, Interpolation::Linear).unwrap();
        let back = gltf::import(&out, &Options::default()).unwrap().document;
        let b = back.timeline.scene().meshes()[0]
            .texture
            .as_ref()
            .unwrap()
            .sampler;
        assert_eq!(b, want, "case {k}: through glTF");
    }
}

/// gltfpack's packing of the cube (tests/blender/gltfpack/README.md):
/// its texture coordinates quantized to 12 bits and moved back by a
/// KHR_texture_transform, its positions to 14 bits under a node that
/// scales them back. It renders as the original (no pixel differs by more
/// than 24 here on lavapipe; 1 % may, for other rasterisers' rounding).
#[test]
fn the_cube_packed_by_gltfpack_renders_as_the_original() {
    let packed = open::open(&fixture("gltfpack/textured.glb"))
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let (a, b) = (rendered(&textured()), rendered(&packed));
    let differ = a
        .chunks(4)
        .zip(b.chunks(4))
        .filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    assert!(differ < a.len() / 4 / 100, "{differ} pixels differ");
    let (reds, blues) = checker_pixels(&b);
    assert!(reds > 800 && blues > 800, "red {reds}, blue {blues}");
}
