//! Compressed glTF files, as the web pipelines write them, against
//! three.js: the Blender fixtures packed by gltfpack with
//! EXT_meshopt_compression (`-c`, `-cc` with its three filters, `-cf` with
//! an uncompressed fallback, and the INDICES mode) and by glTF Transform
//! with KHR_draco_mesh_compression (tests/blender/compressed/README.md).
//! Each NAME.three.json is what three.js 0.170's GLTFLoader decoded and
//! posed (three.mjs there): every mesh's indices, positions, normals and
//! texture coordinates, and its world vertices and every node's world
//! position at five frames, all within 1e-6 of the model's size.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3};
use inbetween::anim::{Document, Interpolation, Pose};
use inbetween::common::material::ShapeRef;
use inbetween::formats::gltf::{self, Options};
use serde::Deserialize;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/blender/compressed")
        .join(name)
}

/// three.js's answer for one file (three.mjs).
#[derive(Deserialize)]
struct Three {
    fps: f32,
    frames: Vec<u32>,
    size: f32,
    meshes: Vec<ThreeMesh>,
    /// Per frame, each named object's world position.
    nodes: std::collections::BTreeMap<String, std::collections::BTreeMap<String, [f32; 3]>>,
}

/// One mesh as three.js decoded it: every `step`-th vertex's position,
/// normal (unit) and texture coordinates (through the map's transform),
/// every `index_step`-th index, and per frame the vertices' world positions.
#[derive(Deserialize)]
struct ThreeMesh {
    vertices: usize,
    step: usize,
    index_count: usize,
    index_step: usize,
    indices: Option<Vec<u32>>,
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    world: std::collections::BTreeMap<String, Vec<[f32; 3]>>,
}

fn three(name: &str) -> Three {
    let text = std::fs::read_to_string(fixture(&format!("{name}.three.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn open(name: &str) -> Document {
    gltf::import(&fixture(&format!("{name}.glb")), &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document
}

/// The nodes that draw a mesh of the file's own, in scene order (three.js
/// traverses the same order).
fn mesh_nodes(doc: &Document) -> Vec<(usize, u32)> {
    let scene = doc.timeline.scene();
    scene
        .nodes()
        .iter()
        .enumerate()
        .filter_map(|(i, n)| match n.mesh?.shape {
            ShapeRef::Custom(c) => Some((i, c)),
            ShapeRef::Builtin(_) => None,
        })
        .collect()
}

/// The worst differences from three.js, over every mesh and frame.
#[derive(Debug, Default)]
struct Worst {
    /// Local positions, over the mesh's own size (in the file's units:
    /// a quantized mesh's are its integers).
    positions: f32,
    /// Unit normals and texture coordinates, as they are.
    normals_uvs: f32,
    /// World vertices (skinned, morphed) and world node positions, over
    /// the model's size.
    world: f32,
    nodes: f32,
}

fn compare(name: &str) -> Worst {
    let doc = open(name);
    let want = three(name);
    let tl = &doc.timeline;
    assert_eq!(tl.fps(), want.fps, "{name}: fps");
    let scene = tl.scene();
    let nodes = mesh_nodes(&doc);
    assert_eq!(nodes.len(), want.meshes.len(), "{name}: meshes");
    let mut worst = Worst::default();
    let far = |a: Vec3, b: [f32; 3]| (a - Vec3::from(b)).abs().max_element();
    for (&(_, c), w) in nodes.iter().zip(&want.meshes) {
        let m = &scene.meshes()[c as usize];
        let verts = &m.geometry.vertices;
        assert_eq!(verts.len(), w.vertices, "{name}: vertices");
        assert_eq!(m.geometry.indices.len(), w.index_count, "{name}: indices");
        if let Some(ix) = &w.indices {
            let ours: Vec<u32> = m
                .geometry
                .indices
                .iter()
                .step_by(w.index_step)
                .copied()
                .collect();
            assert_eq!(&ours, ix, "{name}: indices");
        }
        let size = m.placement.transform_vector3(Vec3::splat(2.0)).length();
        for (k, p) in w.positions.iter().enumerate() {
            let v = m
                .placement
                .transform_point3(verts[k * w.step].position.into());
            worst.positions = worst.positions.max(far(v, *p) / size);
        }
        for (k, n) in w.normals.iter().flatten().enumerate() {
            // The placement is a uniform scale and a move: normals keep.
            let d = far(Vec3::from(verts[k * w.step].normal), *n);
            worst.normals_uvs = worst.normals_uvs.max(d);
        }
        for (k, uv) in w.uvs.iter().flatten().enumerate() {
            let d = (Vec2::from(m.uvs[k * w.step]) - Vec2::from(*uv))
                .abs()
                .max_element();
            worst.normals_uvs = worst.normals_uvs.max(d);
        }
    }
    let mut pose = Pose::new(scene);
    for &frame in &want.frames {
        pose.update(tl, frame, Interpolation::Linear);
        for (&(n, c), w) in nodes.iter().zip(&want.meshes) {
            let ours: Vec<Vec3> = pose.deformed(n).unwrap_or_else(|| {
                let model: Mat4 = pose.world(n) * scene.meshes()[c as usize].placement;
                let verts = &scene.meshes()[c as usize].geometry.vertices;
                verts
                    .iter()
                    .map(|v| model.transform_point3(v.position.into()))
                    .collect()
            });
            for (k, p) in w.world[&frame.to_string()].iter().enumerate() {
                worst.world = worst.world.max(far(ours[k * w.step], *p) / want.size);
            }
        }
        for (node, p) in &want.nodes[&frame.to_string()] {
            if let Some(i) = scene.index_of(node) {
                let d = far(pose.world(i).w_axis.truncate(), *p);
                worst.nodes = worst.nodes.max(d / want.size);
            }
        }
    }
    worst
}

fn assert_matches_three(name: &str) {
    let w = compare(name);
    eprintln!("{name}: {w:?}");
    assert!(
        w.positions <= 1e-6 && w.normals_uvs <= 1e-6 && w.world <= 1e-6 && w.nodes <= 1e-6,
        "{name}: {w:?}"
    );
}

#[test]
fn meshopt_files_decode_as_three_js_decodes_them() {
    for name in [
        "rig-c",
        "rig-cc",
        "textured-cc",
        "actions-c",
        "morph-indices",
    ] {
        assert_matches_three(name);
    }
}

/// `gltfpack -cf`: the compressed views decoded, with the uncompressed
/// copy in a fallback buffer beside the file (the extension used, not
/// required) read too.
#[test]
fn a_file_with_an_uncompressed_fallback_decodes_the_same() {
    let json = glb_json(&std::fs::read(fixture("morph-cf.glb")).unwrap());
    let required = json["extensionsRequired"].as_array().unwrap();
    assert!(
        !required.iter().any(|e| e == "EXT_meshopt_compression"),
        "{required:?}"
    );
    assert_eq!(
        json["buffers"][1]["uri"], "morph-cf.fallback.bin",
        "the fallback"
    );
    assert_matches_three("morph-cf");
}

/// A GLB's JSON chunk, parsed.
fn glb_json(glb: &[u8]) -> serde_json::Value {
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + len]).unwrap()
}

/// `glb` with its JSON chunk replaced by `json` (padded with spaces) and
/// its BIN chunk kept.
fn with_json(glb: &[u8], json: &serde_json::Value) -> Vec<u8> {
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let bin = &glb[20 + len..];
    let mut text = serde_json::to_vec(json).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + text.len() + bin.len()) as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend(bin);
    out
}

/// The first view of `json` compressed in `mode`, and its index.
fn compressed_view(json: &serde_json::Value, mode: &str) -> usize {
    json["bufferViews"]
        .as_array()
        .unwrap()
        .iter()
        .position(|v| v["extensions"]["EXT_meshopt_compression"]["mode"] == mode)
        .unwrap_or_else(|| panic!("no {mode} view"))
}

fn import_error(name: &str, glb: &[u8]) -> String {
    let path = std::env::temp_dir().join(format!(
        "inbetween-compressed-{}-{name}.glb",
        std::process::id()
    ));
    std::fs::write(&path, glb).unwrap();
    let got = gltf::import(&path, &Options::default());
    std::fs::remove_file(&path).unwrap();
    match got {
        Ok(_) => panic!("{name}: opened"),
        Err(e) => e.to_string(),
    }
}

/// What does not fit is refused with an error naming the file and the
/// view: compressed bytes that do not decode, or that run past their
/// buffer, and more elements than the view holds.
#[test]
fn compressed_views_that_do_not_fit_are_errors_naming_the_file_and_the_view() {
    let glb = std::fs::read(fixture("rig-c.glb")).unwrap();
    let json = glb_json(&glb);
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let bin_start = 20 + len + 8;
    for mode in ["ATTRIBUTES", "TRIANGLES"] {
        let v = compressed_view(&json, mode);
        let ext = &json["bufferViews"][v]["extensions"]["EXT_meshopt_compression"];
        let at = format!("bufferViews[{v}]");

        // The codec's header byte (0xa0 for vertices, 0xe1 for triangles)
        // zeroed: not a version meshoptimizer knows.
        let mut broken = glb.clone();
        let start = bin_start + ext["byteOffset"].as_u64().unwrap_or(0) as usize;
        broken[start] = 0;
        let e = import_error(&format!("{mode}-header"), &broken);
        assert!(
            e.contains(".glb") && e.contains(&at) && e.contains("does not decode"),
            "{mode}: {e}"
        );

        // Cut short: half its bytes.
        let mut j = json.clone();
        let half = ext["byteLength"].as_u64().unwrap() / 2;
        j["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["byteLength"] = half.into();
        let e = import_error(&format!("{mode}-short"), &with_json(&glb, &j));
        assert!(
            e.contains(&at) && e.contains("does not decode"),
            "{mode}: {e}"
        );

        // Past the end of its buffer.
        let mut j = json.clone();
        j["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["byteOffset"] =
            (1u64 << 30).into();
        let e = import_error(&format!("{mode}-past"), &with_json(&glb, &j));
        assert!(
            e.contains(&at) && e.contains("run past the end"),
            "{mode}: {e}"
        );

        // More elements than the view has room for.
        let mut j = json.clone();
        let count = ext["count"].as_u64().unwrap();
        j["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["count"] = (count * 3).into();
        let e = import_error(&format!("{mode}-count"), &with_json(&glb, &j));
        assert!(e.contains(&at) && e.contains("do not fit"), "{mode}: {e}");
    }
}

/// glTF Transform's Draco files (edgebreaker, quantized positions,
/// normals and coordinates): the points and triangles Google's decoder
/// gives three.js.
#[test]
fn draco_files_decode_as_three_js_decodes_them() {
    for name in ["rig-draco", "textured-draco", "morph-draco"] {
        assert_matches_three(name);
    }
}

/// A Draco stream cut short, or accessors that do not say what it
/// decodes, are errors naming the file and the primitive.
#[test]
fn draco_streams_that_do_not_fit_are_errors_naming_the_file_and_the_primitive() {
    let glb = std::fs::read(fixture("textured-draco.glb")).unwrap();
    let json = glb_json(&glb);
    let prim = &json["meshes"][0]["primitives"][0];
    let ext = &prim["extensions"]["KHR_draco_mesh_compression"];
    let view = ext["bufferView"].as_u64().unwrap() as usize;
    let at = "meshes[0].primitives[0]: KHR_draco_mesh_compression: ";

    let mut j = json.clone();
    let half = json["bufferViews"][view]["byteLength"].as_u64().unwrap() / 2;
    j["bufferViews"][view]["byteLength"] = half.into();
    let e = import_error("draco-short", &with_json(&glb, &j));
    assert!(
        e.contains(".glb") && e.contains(at) && e.contains("does not decode"),
        "{e}"
    );

    let mut j = json.clone();
    j["bufferViews"][view]["byteOffset"] = (1u64 << 30).into();
    let e = import_error("draco-past", &with_json(&glb, &j));
    assert!(e.contains(at) && e.contains("runs past the end"), "{e}");

    let position = prim["attributes"]["POSITION"].as_u64().unwrap() as usize;
    let mut j = json.clone();
    j["accessors"][position]["count"] = 25.into();
    let e = import_error("draco-count", &with_json(&glb, &j));
    assert!(
        e.contains(&format!(
            "accessors[{position}]: count 25, but the Draco stream decodes 24 points"
        )),
        "{e}"
    );

    let indices = prim["indices"].as_u64().unwrap() as usize;
    let mut j = json.clone();
    j["accessors"][indices]["count"] = 33.into();
    let e = import_error("draco-indices", &with_json(&glb, &j));
    assert!(
        e.contains("33 indices, but the Draco stream decodes 12 triangles"),
        "{e}"
    );

    let mut j = json.clone();
    j["accessors"][position]["componentType"] = 5123.into();
    let e = import_error("draco-type", &with_json(&glb, &j));
    assert!(e.contains("componentType 5123, but Draco attribute"), "{e}");

    let mut j = json.clone();
    j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] =
        99.into();
    let e = import_error("draco-view", &with_json(&glb, &j));
    assert!(
        e.contains(at.trim_end_matches(": ")) && e.contains("bufferView 99"),
        "{e}"
    );
}
