//! The keyframe file on disk, as serde reads and writes it: the header read
//! first, the file, its nodes, meshes, keyframes, transforms and clips (the
//! `*V1` structs are version 1's, with the fields later versions added),
//! and [`Entries`], a JSON object that keeps its order and its duplicates.

use std::fmt;

use serde::de::{Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::error::WHAT_A_FILE_IS;
use super::meshes::{ImageDataV7, MeshDataV2};
use crate::anim::curve::{RotationCurve, Tangents};
use crate::anim::stage_spec::{CameraSpec, LightSpec, SkySpec};
use crate::anim::timeline::DEFAULT_FPS;
use crate::common::material::{Alpha, Shader, Shape};

/// The top of the file, read first so that a file of another kind or
/// version is named as such before its fields are checked. Only an object
/// is one (serde's derive would also take an array).
pub(super) struct Header {
    pub(super) format: Option<Value>,
    pub(super) version: Option<Value>,
}

impl<'de> Deserialize<'de> for Header {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Header;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(WHAT_A_FILE_IS)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Header, A::Error> {
                let mut header = Header {
                    format: None,
                    version: None,
                };
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "format" => header.format = Some(map.next_value()?),
                        "version" => header.version = Some(map.next_value()?),
                        _ => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                Ok(header)
            }
        }
        d.deserialize_map(V)
    }
}

/// A keyframe's frame: a whole number, also when written as 12.0. Negative
/// ones are read, to be refused by name; ones past i64 read as i64::MAX, to
/// be refused as too late.
fn frame_number<'de, D: Deserializer<'de>>(d: D) -> Result<i64, D::Error> {
    struct V;
    impl Visitor<'_> for V {
        type Value = i64;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a whole frame number")
        }
        fn visit_i64<E>(self, v: i64) -> Result<i64, E> {
            Ok(v)
        }
        fn visit_u64<E>(self, v: u64) -> Result<i64, E> {
            Ok(i64::try_from(v).unwrap_or(i64::MAX))
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<i64, E> {
            if v.fract() == 0.0 {
                Ok(v as i64) // saturating
            } else {
                Err(E::invalid_type(serde::de::Unexpected::Float(v), &self))
            }
        }
    }
    d.deserialize_i64(V)
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a keyframe file (a JSON object)")]
pub(super) struct FileV1 {
    pub(super) format: String,
    pub(super) version: u64,
    #[serde(default = "default_fps")]
    pub(super) fps: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) length: Option<u64>,
    #[serde(default, skip_serializing_if = "is_uniform")]
    pub(super) tangents: Tangents,
    #[serde(default, skip_serializing_if = "is_slerp")]
    pub(super) rotation: RotationCurve,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) camera: Option<CameraSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) light: Option<LightSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) sky: Option<SkySpec>,
    /// Version 7: the images two or more of the meshes' textures share,
    /// each stored once.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) images: Vec<ImageDataV7>,
    /// Version 2: the scene's own meshes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) meshes: Vec<MeshDataV2>,
    pub(super) nodes: Vec<NodeV1>,
    pub(super) keyframes: Vec<KeyframeV1>,
    /// Version 3: the name of the clip `keyframes` hold, when there are clips.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) clip: Option<String>,
    /// Version 3: every clip by name, in order; the one named by `clip` has
    /// no keyframes of its own (they are the top-level ones).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) clips: Vec<ClipV3>,
    /// Version 8: the strip track, in the order the strips play.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) strips: Vec<StripV8>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a strip: { \"clip\": \"Walk\", \"start\": 0, \"fade\": 12 }"
)]
pub(super) struct StripV8 {
    pub(super) clip: String,
    pub(super) start: u64,
    #[serde(default, skip_serializing_if = "is_no_fade")]
    pub(super) fade: u64,
}

fn is_no_fade(n: &u64) -> bool {
    *n == 0
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a clip: { \"name\": ..., \"fps\": 30, \"length\": 60, \"keyframes\": [ ... ] }"
)]
pub(super) struct ClipV3 {
    pub(super) name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fps: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) length: Option<u64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) keyframes: Vec<KeyframeV1>,
}

fn default_fps() -> f32 {
    DEFAULT_FPS
}

fn is_uniform(t: &Tangents) -> bool {
    *t == Tangents::Uniform
}

fn is_slerp(r: &RotationCurve) -> bool {
    *r == RotationCurve::Slerp
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a node: { \"name\": ..., \"mesh\": { ... }, \"children\": [ ... ] }"
)]
pub(super) struct NodeV1 {
    pub(super) name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mesh: Option<MeshV1>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) children: Vec<NodeV1>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a mesh: { \"shape\": ..., \"shader\": ..., \"params\": { ... }, \"alpha\": ... }"
)]
pub(super) struct MeshV1 {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) shape: Option<Shape>,
    /// Version 2: one of the file's own `meshes`, by index, instead of a shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) custom: Option<u32>,
    #[serde(default = "default_shader")]
    pub(super) shader: Shader,
    #[serde(default, skip_serializing_if = "Entries::is_empty")]
    pub(super) params: Entries<Value>,
    /// Version 7: how the material's alpha counts (`"mask"`, `"blend"`;
    /// absent: opaque).
    #[serde(default, skip_serializing_if = "is_opaque")]
    pub(super) alpha: Alpha,
}

fn is_opaque(a: &Alpha) -> bool {
    *a == Alpha::Opaque
}

fn default_shader() -> Shader {
    Shader::Lambert
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a keyframe: { \"frame\": N, \"nodes\": { \"node name\": { ... }, ... } }"
)]
pub(super) struct KeyframeV1 {
    /// Signed so that a negative frame gets its own message.
    #[serde(deserialize_with = "frame_number")]
    pub(super) frame: i64,
    /// An animated camera: in every keyframe or in none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) camera: Option<CameraSpec>,
    pub(super) nodes: Entries<TransformV1>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a transform: { \"translation\": [x, y, z], \"rotation_deg\": [x, y, z], \
                 \"scale\": [x, y, z] }"
)]
pub(super) struct TransformV1 {
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(super) translation: [f32; 3],
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(super) rotation_deg: [f32; 3],
    #[serde(default = "ones", skip_serializing_if = "is_one")]
    pub(super) scale: [f32; 3],
    /// Version 4: the key's tension, continuity and bias (cubic mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) tcb: Option<[f32; 3]>,
    /// Version 4: the value holds until the next key.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(super) hold: bool,
    /// Version 6: the weights of the node's morph targets, one per target
    /// of its mesh (none: the mesh's own).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) weights: Vec<f32>,
}

fn ones() -> [f32; 3] {
    [1.0; 3]
}

fn is_zero(v: &[f32; 3]) -> bool {
    *v == [0.0; 3]
}

fn is_one(v: &[f32; 3]) -> bool {
    *v == [1.0; 3]
}

/// A JSON object read in file order, keeping duplicate keys so that they can
/// be reported instead of silently overwritten.
pub(super) struct Entries<T>(pub(super) Vec<(String, T)>);

impl<T> Default for Entries<T> {
    fn default() -> Self {
        Entries(Vec::new())
    }
}

impl<T> Entries<T> {
    pub(super) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Entries<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Entries<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, T>()? {
                    out.push((k, v));
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

impl<T: Serialize> Serialize for Entries<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}
