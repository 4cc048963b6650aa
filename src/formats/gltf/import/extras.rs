//! Our own data in a glTF file: the object under `extras.inbetween` (see
//! [`EXTRAS_KEY`]) of a scene, node, mesh, material or animation, which
//! holds what glTF cannot (the shader, the built-in shape, fps, length,
//! camera and light, the interpolation).

use serde_json::Value;

use crate::formats::gltf::EXTRAS_KEY;

/// Our object under `extras.inbetween`, if there is one.
pub(super) fn our_extras(extras: &gltf::json::Extras) -> Option<Value> {
    let raw = extras.as_ref()?;
    let mut v: Value = serde_json::from_str(raw.get()).ok()?;
    v.get_mut(EXTRAS_KEY).map(Value::take)
}

/// Our object on the scene imported: the default scene, else the first.
pub(super) fn our_scene_extras(gltf: &gltf::Gltf) -> Option<Value> {
    gltf.default_scene()
        .or_else(|| gltf.scenes().next())
        .and_then(|s| our_extras(s.extras()))
}
