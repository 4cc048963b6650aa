//! The glTF importer on broken input: every file made from a good one by a
//! mutation opens or is refused with an error naming the file, and nothing
//! panics. Two kinds of mutation, both deterministic:
//!
//! - structural, on the JSON: every whole number replaced by values past
//!   the end of any array (the indices the `gltf` crate follows with an
//!   unwrap), every string by one no enum holds, every member removed;
//! - random, on the bytes: bits flipped and bytes overwritten anywhere in a
//!   GLB (the JSON chunk, the binary buffers: images, accessors, compressed
//!   data), and the file cut short;
//! - aimed, on the bytes a view holds: meshopt-compressed views, Draco
//!   streams and embedded images broken inside their own ranges, where a
//!   random mutation of the whole file seldom lands. A broken image must
//!   not stop the file opening (a warning names it).
//!
//! A panic is reported with the mutation that made it.

mod support;
use support::Rng;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use inbetween::formats::gltf::{self, Options};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(name)
}

/// Imports `bytes` as if read from `path`; the panic message if it panics.
/// An error must name the file.
fn import_survives(bytes: &[u8], path: &Path) -> Result<(), String> {
    match catch_unwind(AssertUnwindSafe(|| {
        gltf::import_bytes(bytes, path, &Options::default())
    })) {
        Ok(Ok(_)) => Ok(()),
        Ok(Err(e)) => {
            let e = e.to_string();
            if e.starts_with(&path.display().to_string()) {
                Ok(())
            } else {
                Err(format!("an error that does not name the file: {e}"))
            }
        }
        Err(panic) => Err(panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())),
    }
}

/// The JSON of a .gltf, or of a GLB's JSON chunk, and the GLB's binary
/// chunk (empty for a .gltf).
fn split(bytes: &[u8]) -> (Value, Vec<u8>) {
    if !bytes.starts_with(b"glTF") {
        return (serde_json::from_slice(bytes).unwrap(), Vec::new());
    }
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let rest = &bytes[20 + len..];
    let bin = if rest.len() >= 8 {
        let n = u32::from_le_bytes(rest[0..4].try_into().unwrap()) as usize;
        rest[8..8 + n].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// A GLB of `json` and `bin` (or the JSON alone where `bin` is empty and
/// the original was a .gltf).
fn join(json: &Value, bin: &[u8], glb: bool) -> Vec<u8> {
    let mut js = serde_json::to_vec(json).unwrap();
    if !glb {
        return js;
    }
    js.resize(js.len().next_multiple_of(4), b' ');
    let mut bin = bin.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + js.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(js);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
    }
    out
}

/// JSON pointers to every number, string and object member in `v`.
fn leaves(v: &Value, at: String, out: &mut Vec<(String, bool)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                out.push((p.clone(), true));
                leaves(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, format!("{at}/{i}"), out);
            }
        }
        Value::Number(_) | Value::String(_) => out.push((at, false)),
        _ => {}
    }
}

/// Removes the member at pointer `p` from its object.
fn remove(json: &mut Value, p: &str) {
    let (parent, key) = p.rsplit_once('/').unwrap();
    let key = key.replace("~1", "/").replace("~0", "~");
    if let Some(Value::Object(m)) = json.pointer_mut(parent) {
        m.shift_remove(&key);
    }
}

/// The files mutated: hand-made ones and Blender's (and gltfpack's), each
/// with skins, morph targets, animations, textures or quantized attributes.
const FILES: [&str; 14] = [
    "gltf/imperfect/good.gltf",
    "gltf/nested.gltf",
    "gltf/skin.gltf",
    "gltf/external.gltf",
    "gltf/box.glb",
    "blender/textured.glb",
    "blender/actions.glb",
    "blender/morph.glb",
    "blender/gltfpack/textured.glb",
    "blender/gltfpack/morph.glb",
    "blender/compressed/textured-cc.glb",
    "blender/compressed/morph-indices.glb",
    "blender/compressed/morph-cf.glb",
    "blender/compressed/textured-draco.glb",
];

#[test]
fn every_number_string_and_member_of_the_json_broken_in_turn_gives_no_panic() {
    let mut failures = Vec::new();
    let mut cases = 0;
    for name in FILES {
        let path = fixture(name);
        let bytes = std::fs::read(&path).unwrap();
        let glb = bytes.starts_with(b"glTF");
        let (json, bin) = split(&bytes);
        let mut at = Vec::new();
        leaves(&json, String::new(), &mut at);
        for (p, member) in at {
            let mut variants: Vec<Value> = Vec::new();
            if member {
                let mut j = json.clone();
                remove(&mut j, &p);
                variants.push(j);
            } else {
                let old = json.pointer(&p).unwrap().clone();
                let news: Vec<Value> = match old {
                    Value::Number(_) => vec![
                        (old.as_u64().unwrap_or(0) + 1).into(),
                        999.into(),
                        (u32::MAX as u64).into(),
                        (-1).into(),
                        0.5.into(),
                    ],
                    _ => vec!["x".into(), "".into()],
                };
                for new in news {
                    let mut j = json.clone();
                    *j.pointer_mut(&p).unwrap() = new.clone();
                    variants.push(j);
                }
            }
            for j in variants {
                cases += 1;
                if let Err(why) = import_survives(&join(&j, &bin, glb), &path) {
                    failures.push(format!("{name} {p}: {why}"));
                }
            }
        }
    }
    assert!(cases > 3000, "{cases} cases");
    assert!(
        failures.is_empty(),
        "{} of {cases} mutations failed:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}

#[test]
fn flipped_bits_overwritten_bytes_and_cut_files_give_no_panic() {
    let mut rng = Rng(0x1b_e7_0e_e1);
    let mut failures = Vec::new();
    let glbs: Vec<&str> = FILES.into_iter().filter(|f| f.ends_with(".glb")).collect();
    let runs = 2000;
    for run in 0..runs {
        let name = glbs[run % glbs.len()];
        let path = fixture(name);
        let mut bytes = std::fs::read(&path).unwrap();
        let what = match rng.below(3) {
            0 => {
                for _ in 0..=rng.below(8) {
                    let i = rng.below(bytes.len());
                    bytes[i] ^= 1 << rng.below(8);
                }
                "bits flipped"
            }
            1 => {
                let at = rng.below(bytes.len());
                for b in bytes.iter_mut().skip(at).take(1 + rng.below(16)) {
                    *b = rng.next() as u8;
                }
                "bytes overwritten"
            }
            _ => {
                bytes.truncate(rng.below(bytes.len()));
                "cut short"
            }
        };
        if let Err(why) = import_survives(&bytes, &path) {
            failures.push(format!("run {run}, {name}, {what}: {why}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} mutated files failed:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}

/// The byte ranges in a GLB (from its start) of what `json` says is
/// compressed (meshopt views' compressed bytes, Draco streams) and of its
/// embedded images, each with what it is.
fn aimed_ranges(json: &Value, bin_start: usize) -> Vec<(usize, usize, &'static str)> {
    let view_range = |v: &Value| {
        let start = bin_start + v["byteOffset"].as_u64().unwrap_or(0) as usize;
        (start, start + v["byteLength"].as_u64().unwrap() as usize)
    };
    let views = json["bufferViews"].as_array().cloned().unwrap_or_default();
    let mut out = Vec::new();
    for v in &views {
        let ext = &v["extensions"]["EXT_meshopt_compression"];
        if ext.is_object() && ext["buffer"].as_u64() == Some(0) {
            let (a, b) = view_range(ext);
            out.push((a, b, "meshopt"));
        }
    }
    for m in json["meshes"].as_array().into_iter().flatten() {
        for p in m["primitives"].as_array().into_iter().flatten() {
            if let Some(i) = p["extensions"]["KHR_draco_mesh_compression"]["bufferView"].as_u64() {
                let (a, b) = view_range(&views[i as usize]);
                out.push((a, b, "draco"));
            }
        }
    }
    for img in json["images"].as_array().into_iter().flatten() {
        if let Some(i) = img["bufferView"].as_u64() {
            let (a, b) = view_range(&views[i as usize]);
            out.push((a, b, "image"));
        }
    }
    out
}

#[test]
fn broken_compressed_data_and_broken_images_give_no_panic_and_images_no_error() {
    let files = [
        "blender/compressed/rig-cc.glb",
        "blender/compressed/textured-cc.glb",
        "blender/compressed/morph-indices.glb",
        "blender/compressed/actions-c.glb",
        "blender/compressed/rig-draco.glb",
        "blender/compressed/textured-draco.glb",
        "blender/compressed/morph-draco.glb",
        "blender/textured.glb",
    ];
    let mut rng = Rng(0x5eed_c0de);
    let mut failures = Vec::new();
    let mut kinds = std::collections::BTreeMap::new();
    let runs = 1500;
    for run in 0..runs {
        let name = files[run % files.len()];
        let path = fixture(name);
        let mut bytes = std::fs::read(&path).unwrap();
        let (json, _) = split(&bytes);
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let ranges = aimed_ranges(&json, 20 + len + 8);
        assert!(!ranges.is_empty(), "{name}");
        let (start, end, kind) = ranges[rng.below(ranges.len())];
        *kinds.entry(kind).or_insert(0) += 1;
        let what = match rng.below(3) {
            0 => {
                for _ in 0..=rng.below(8) {
                    let i = start + rng.below(end - start);
                    bytes[i] ^= 1 << rng.below(8);
                }
                "bits flipped"
            }
            1 => {
                let at = start + rng.below(end - start);
                for b in bytes[at..end].iter_mut().take(1 + rng.below(16)) {
                    *b = rng.next() as u8;
                }
                "bytes overwritten"
            }
            _ => {
                // Zeros from a point to the range's end: a stream cut short.
                let at = start + rng.below(end - start);
                bytes[at..end].fill(0);
                "zeroed to its end"
            }
        };
        let outcome = if kind == "image" {
            match gltf::import_bytes(&bytes, &path, &Options::default()) {
                Ok(_) => Ok(()),
                Err(e) => Err(format!("the file did not open: {e}")),
            }
        } else {
            import_survives(&bytes, &path)
        };
        if let Err(why) = outcome {
            failures.push(format!("run {run}, {name}, {kind} {what}: {why}"));
        }
    }
    assert!(kinds.values().all(|&n| n > 100), "{kinds:?}");
    assert!(
        failures.is_empty(),
        "{} of {runs} mutated files failed:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}
