//! What the `gltf` crate would unwrap on, checked in the JSON before it
//! reads the file ([`check`]). gltf 1.4.1's accessors look up every index
//! they follow with `.nth(i).unwrap()` (`Target::node`, `Channel::sampler`,
//! `Texture::source`, `Skin::joints`, `Node::children`, ...), and its schema
//! validation checks most of those indices, but not all: an animation
//! channel's target (node and path) is never validated, nor an image's
//! source, nor that a camera's type has its object. Every index the crate
//! follows is checked here, so that each broken one is an error naming the
//! element (`animations[0].channels[2]: target node 57, but the file has
//! 12 nodes`), not a panic or the crate's "Index out of bounds".

use std::path::Path;

use serde_json::Value;

use crate::formats::gltf::GltfError;

/// The properties a channel may animate (glTF 2.0 §5.13).
const PATHS: [&str; 4] = ["translation", "rotation", "scale", "weights"];

/// The elements of `parent[key]`, where it is an array, with their indices.
fn items<'v>(parent: &'v Value, key: &str) -> impl Iterator<Item = (usize, &'v Value)> {
    parent
        .get(key)
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
}

/// How many elements `parent[key]` has (none where it is not an array).
fn count(parent: &Value, key: &str) -> usize {
    parent
        .get(key)
        .and_then(Value::as_array)
        .map_or(0, Vec::len)
}

/// The indices checked against one file's arrays.
struct Checker<'a> {
    json: &'a Value,
    path: &'a Path,
}

impl Checker<'_> {
    /// `index` (where it is a whole number: the crate's parse refuses any
    /// other) is below `len`, the length of the `array` it names `within`
    /// ("the file", "the animation"); else an error at `at` saying `what`
    /// it was.
    fn below(
        &self,
        at: &str,
        what: &str,
        index: Option<&Value>,
        len: usize,
        (within, array): (&str, &str),
    ) -> Result<(), GltfError> {
        match index.and_then(Value::as_u64) {
            Some(i) if i >= len as u64 => Err(GltfError::invalid(
                self.path,
                at,
                format!("{what} {i}, but {within} has {len} {array}"),
            )),
            _ => Ok(()),
        }
    }

    /// `index` names one of the file's `array` (a top-level array).
    fn names(
        &self,
        at: &str,
        what: &str,
        index: Option<&Value>,
        array: &str,
    ) -> Result<(), GltfError> {
        let len = count(self.json, array);
        self.below(at, what, index, len, ("the file", array))
    }

    /// Each of the numbers in the array `indices` names one of `array`.
    fn all_name(
        &self,
        at: &str,
        what: &str,
        indices: Option<&Value>,
        array: &str,
    ) -> Result<(), GltfError> {
        for v in indices.and_then(Value::as_array).into_iter().flatten() {
            self.names(at, what, Some(v), array)?;
        }
        Ok(())
    }

    /// The scene, the scenes' and nodes' nodes, and what nodes and skins
    /// name.
    fn scenes_nodes_skins(&self) -> Result<(), GltfError> {
        let json = self.json;
        self.names("scene", "names scene", json.get("scene"), "scenes")?;
        for (s, scene) in items(json, "scenes") {
            let at = format!("scenes[{s}]");
            self.all_name(&at, "names node", scene.get("nodes"), "nodes")?;
        }
        let lights = json
            .pointer("/extensions/KHR_lights_punctual/lights")
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        for (n, node) in items(json, "nodes") {
            let at = format!("nodes[{n}]");
            self.all_name(&at, "child", node.get("children"), "nodes")?;
            self.names(&at, "mesh", node.get("mesh"), "meshes")?;
            self.names(&at, "skin", node.get("skin"), "skins")?;
            self.names(&at, "camera", node.get("camera"), "cameras")?;
            let light = node.pointer("/extensions/KHR_lights_punctual/light");
            self.below(&at, "light", light, lights, ("the file", "lights"))?;
        }
        for (s, skin) in items(json, "skins") {
            let at = format!("skins[{s}]");
            self.all_name(&at, "joint", skin.get("joints"), "nodes")?;
            self.names(&at, "skeleton", skin.get("skeleton"), "nodes")?;
            let ibm = skin.get("inverseBindMatrices");
            self.names(&at, "inverseBindMatrices accessor", ibm, "accessors")?;
        }
        Ok(())
    }

    /// Every accessor, material and buffer view a primitive names.
    fn meshes(&self) -> Result<(), GltfError> {
        for (m, mesh) in items(self.json, "meshes") {
            for (p, prim) in items(mesh, "primitives") {
                let at = format!("meshes[{m}].primitives[{p}]");
                let attrs = prim.get("attributes").and_then(Value::as_object);
                for (name, v) in attrs.into_iter().flatten() {
                    self.names(&at, &format!("{name} names accessor"), Some(v), "accessors")?;
                }
                self.names(&at, "indices accessor", prim.get("indices"), "accessors")?;
                self.names(&at, "material", prim.get("material"), "materials")?;
                for (t, target) in items(prim, "targets") {
                    for (name, v) in target.as_object().into_iter().flatten() {
                        let what = format!("targets[{t}].{name} names accessor");
                        self.names(&at, &what, Some(v), "accessors")?;
                    }
                }
                let draco = prim.pointer("/extensions/KHR_draco_mesh_compression/bufferView");
                let what = "KHR_draco_mesh_compression bufferView";
                self.names(&at, what, draco, "bufferViews")?;
            }
        }
        Ok(())
    }

    /// Each channel's sampler, target node and path (which the crate's
    /// validation does not check), and each sampler's accessors.
    fn animations(&self) -> Result<(), GltfError> {
        for (a, anim) in items(self.json, "animations") {
            let samplers = count(anim, "samplers");
            for (c, ch) in items(anim, "channels") {
                let at = format!("animations[{a}].channels[{c}]");
                let sampler = ch.get("sampler");
                let within = ("the animation", "samplers");
                self.below(&at, "sampler", sampler, samplers, within)?;
                self.names(&at, "target node", ch.pointer("/target/node"), "nodes")?;
                if let Some(p) = ch.pointer("/target/path").and_then(Value::as_str)
                    && !PATHS.contains(&p)
                {
                    return Err(GltfError::invalid(
                        self.path,
                        &at,
                        format!("target path `{p}` is none of {}", PATHS.join(", ")),
                    ));
                }
            }
            for (s, sampler) in items(anim, "samplers") {
                let at = format!("animations[{a}].samplers[{s}]");
                self.names(&at, "input accessor", sampler.get("input"), "accessors")?;
                self.names(&at, "output accessor", sampler.get("output"), "accessors")?;
            }
        }
        Ok(())
    }

    /// The buffer views accessors and images read, the buffers views
    /// read, and what each image is read from (the crate unwraps a view's
    /// MIME type, and a URI where there is no view).
    fn buffers_and_images(&self) -> Result<(), GltfError> {
        let json = self.json;
        for (i, acc) in items(json, "accessors") {
            let at = format!("accessors[{i}]");
            self.names(&at, "bufferView", acc.get("bufferView"), "bufferViews")?;
            for part in ["indices", "values"] {
                let view = acc.get("sparse").and_then(|s| s.get(part));
                let what = format!("sparse {part} bufferView");
                let view = view.and_then(|v| v.get("bufferView"));
                self.names(&at, &what, view, "bufferViews")?;
            }
        }
        for (v, view) in items(json, "bufferViews") {
            let at = format!("bufferViews[{v}]");
            self.names(&at, "buffer", view.get("buffer"), "buffers")?;
            let meshopt = view.pointer("/extensions/EXT_meshopt_compression/buffer");
            self.names(&at, "EXT_meshopt_compression buffer", meshopt, "buffers")?;
        }
        for (i, image) in items(json, "images") {
            let at = format!("images[{i}]");
            let view = image.get("bufferView");
            self.names(&at, "bufferView", view, "bufferViews")?;
            let problem = match (view, image.get("uri"), image.get("mimeType")) {
                (Some(_), _, None) => Some("has a bufferView but no mimeType"),
                (None, None, _) => Some("has neither a uri nor a bufferView"),
                _ => None,
            };
            if let Some(problem) = problem {
                return Err(GltfError::invalid(self.path, &at, problem));
            }
        }
        Ok(())
    }

    /// Each texture's image and sampler (and the images of its extensions,
    /// EXT_texture_webp and the like), and each texture a material names,
    /// in the core material and in its extensions (`clearcoatTexture`, ...).
    fn textures_and_materials(&self) -> Result<(), GltfError> {
        let json = self.json;
        for (t, texture) in items(json, "textures") {
            let at = format!("textures[{t}]");
            self.names(&at, "source image", texture.get("source"), "images")?;
            self.names(&at, "sampler", texture.get("sampler"), "samplers")?;
            let exts = texture.get("extensions").and_then(Value::as_object);
            for (name, ext) in exts.into_iter().flatten() {
                let what = format!("{name} source image");
                self.names(&at, &what, ext.get("source"), "images")?;
            }
        }
        for (m, material) in items(json, "materials") {
            let at = format!("materials[{m}]");
            let pbr = material.get("pbrMetallicRoughness");
            let mut infos: Vec<(String, &Value)> = Vec::new();
            for key in ["baseColorTexture", "metallicRoughnessTexture"] {
                infos.extend(pbr.and_then(|p| p.get(key)).map(|v| (key.to_string(), v)));
            }
            for key in ["normalTexture", "occlusionTexture", "emissiveTexture"] {
                infos.extend(material.get(key).map(|v| (key.to_string(), v)));
            }
            let exts = material.get("extensions").and_then(Value::as_object);
            for (name, ext) in exts.into_iter().flatten() {
                let fields = ext.as_object().into_iter().flatten();
                infos.extend(
                    fields
                        .filter(|(k, _)| k.ends_with("Texture"))
                        .map(|(k, v)| (format!("{name}.{k}"), v)),
                );
            }
            for (key, info) in infos {
                let what = format!("{key} names texture");
                self.names(&at, &what, info.get("index"), "textures")?;
            }
        }
        Ok(())
    }

    /// Each camera has the object its type names (the crate unwraps it).
    fn cameras(&self) -> Result<(), GltfError> {
        for (c, camera) in items(self.json, "cameras") {
            if let Some(kind) = camera.get("type").and_then(Value::as_str)
                && matches!(kind, "perspective" | "orthographic")
                && camera.get(kind).is_none()
            {
                return Err(GltfError::invalid(
                    self.path,
                    format!("cameras[{c}]"),
                    format!("is {kind} but has no `{kind}` object"),
                ));
            }
        }
        Ok(())
    }
}

/// Every index in `json` (a glTF file's JSON; `path` names it) that the
/// `gltf` crate would follow names an element that exists, and what else
/// the crate unwraps is there: an error naming the first that does not.
pub(super) fn check(json: &Value, path: &Path) -> Result<(), GltfError> {
    let c = Checker { json, path };
    c.scenes_nodes_skins()?;
    c.meshes()?;
    c.animations()?;
    c.buffers_and_images()?;
    c.textures_and_materials()?;
    c.cameras()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn problem(json: Value) -> String {
        match check(&json, Path::new("f.gltf")) {
            Ok(()) => "ok".into(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn an_index_one_past_the_end_is_refused_and_the_last_is_not() {
        let doc = |node: u64| {
            json!({
                "nodes": [{}, {}],
                "animations": [{"samplers": [{"input": 0, "output": 0}],
                    "channels": [{}, {"sampler": 0, "target": {"node": node, "path": "scale"}}]}],
                "accessors": [{}],
            })
        };
        assert_eq!(problem(doc(1)), "ok");
        assert_eq!(
            problem(doc(2)),
            "f.gltf: animations[0].channels[1]: target node 2, but the file has 2 nodes"
        );
    }

    #[test]
    fn each_kind_of_reference_is_checked_with_its_element_named() {
        for (doc, want) in [
            (
                json!({"scene": 0}),
                "scene: names scene 0, but the file has 0 scenes",
            ),
            (
                json!({"scenes": [{"nodes": [0, 3]}], "nodes": [{}]}),
                "scenes[0]: names node 3, but the file has 1 nodes",
            ),
            (json!({"nodes": [{"children": [1]}]}), "nodes[0]: child 1"),
            (
                json!({"nodes": [{"mesh": 0}]}),
                "nodes[0]: mesh 0, but the file has 0 meshes",
            ),
            (json!({"nodes": [{"skin": 0}]}), "nodes[0]: skin 0"),
            (json!({"nodes": [{"camera": 0}]}), "nodes[0]: camera 0"),
            (
                json!({"nodes": [{"extensions": {"KHR_lights_punctual": {"light": 0}}}]}),
                "nodes[0]: light 0, but the file has 0 lights",
            ),
            (json!({"skins": [{"joints": [4]}]}), "skins[0]: joint 4"),
            (json!({"skins": [{"skeleton": 4}]}), "skins[0]: skeleton 4"),
            (
                json!({"skins": [{"inverseBindMatrices": 4}]}),
                "skins[0]: inverseBindMatrices accessor 4",
            ),
            (
                json!({"meshes": [{"primitives": [{"attributes": {"NORMAL": 9}}]}]}),
                "meshes[0].primitives[0]: NORMAL names accessor 9, but the file has 0",
            ),
            (
                json!({"meshes": [{"primitives": [{"indices": 9}]}]}),
                "meshes[0].primitives[0]: indices accessor 9",
            ),
            (
                json!({"meshes": [{"primitives": [{"material": 9}]}]}),
                "meshes[0].primitives[0]: material 9",
            ),
            (
                json!({"meshes": [{"primitives": [{"targets": [{}, {"POSITION": 2}]}]}]}),
                "meshes[0].primitives[0]: targets[1].POSITION names accessor 2",
            ),
            (
                json!({"meshes": [{"primitives": [{"extensions":
                    {"KHR_draco_mesh_compression": {"bufferView": 2}}}]}]}),
                "meshes[0].primitives[0]: KHR_draco_mesh_compression bufferView 2",
            ),
            (
                json!({"animations": [{"channels": [{"sampler": 1}], "samplers": [{}]}]}),
                "animations[0].channels[0]: sampler 1, but the animation has 1 samplers",
            ),
            (
                json!({"animations": [{"channels": [{"target": {"path": "colour"}}]}]}),
                "animations[0].channels[0]: target path `colour` is none of translation, \
                 rotation, scale, weights",
            ),
            (
                json!({"animations": [{"samplers": [{"input": 3}]}]}),
                "animations[0].samplers[0]: input accessor 3",
            ),
            (
                json!({"animations": [{"samplers": [{"output": 3}]}]}),
                "animations[0].samplers[0]: output accessor 3",
            ),
            (
                json!({"accessors": [{"bufferView": 1}]}),
                "accessors[0]: bufferView 1",
            ),
            (
                json!({"accessors": [{"sparse": {"indices": {"bufferView": 1}}}]}),
                "accessors[0]: sparse indices bufferView 1",
            ),
            (
                json!({"accessors": [{"sparse": {"values": {"bufferView": 1}}}]}),
                "accessors[0]: sparse values bufferView 1",
            ),
            (
                json!({"bufferViews": [{"buffer": 1}]}),
                "bufferViews[0]: buffer 1",
            ),
            (
                json!({"bufferViews": [{"buffer": 0,
                    "extensions": {"EXT_meshopt_compression": {"buffer": 1}}}],
                    "buffers": [{}]}),
                "bufferViews[0]: EXT_meshopt_compression buffer 1, but the file has 1 buffers",
            ),
            (
                json!({"images": [{"bufferView": 0, "mimeType": "image/png"}]}),
                "images[0]: bufferView 0",
            ),
            (
                json!({"images": [{"bufferView": 0}], "bufferViews": [{}]}),
                "images[0]: has a bufferView but no mimeType",
            ),
            (
                json!({"images": [{}]}),
                "images[0]: has neither a uri nor a bufferView",
            ),
            (
                json!({"textures": [{"source": 0}]}),
                "textures[0]: source image 0",
            ),
            (
                json!({"textures": [{"sampler": 0}]}),
                "textures[0]: sampler 0, but the file has 0 samplers",
            ),
            (
                json!({"textures": [{"extensions": {"EXT_texture_webp": {"source": 2}}}]}),
                "textures[0]: EXT_texture_webp source image 2",
            ),
            (
                json!({"materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}),
                "materials[0]: baseColorTexture names texture 0, but the file has 0 textures",
            ),
            (
                json!({"materials": [{"pbrMetallicRoughness":
                    {"metallicRoughnessTexture": {"index": 0}}}]}),
                "materials[0]: metallicRoughnessTexture names texture 0",
            ),
            (
                json!({"materials": [{"normalTexture": {"index": 0}}]}),
                "materials[0]: normalTexture names texture 0",
            ),
            (
                json!({"materials": [{"occlusionTexture": {"index": 0}}]}),
                "materials[0]: occlusionTexture names texture 0",
            ),
            (
                json!({"materials": [{"emissiveTexture": {"index": 0}}]}),
                "materials[0]: emissiveTexture names texture 0",
            ),
            (
                json!({"materials": [{"extensions":
                    {"KHR_materials_clearcoat": {"clearcoatTexture": {"index": 0}}}}]}),
                "materials[0]: KHR_materials_clearcoat.clearcoatTexture names texture 0",
            ),
            (
                json!({"cameras": [{"type": "orthographic", "perspective": {}}]}),
                "cameras[0]: is orthographic but has no `orthographic` object",
            ),
            (
                json!({"cameras": [{"type": "perspective"}]}),
                "cameras[0]: is perspective but has no `perspective` object",
            ),
        ] {
            let got = problem(doc.clone());
            assert!(got.contains(want), "{doc}: `{got}` should say `{want}`");
        }
    }

    #[test]
    fn what_exists_or_is_not_a_whole_number_passes() {
        let doc = json!({
            "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0, "children": [], "camera": 0, "skin": 0}],
            "skins": [{"joints": [0], "skeleton": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
            "materials": [{"normalTexture": {"index": 0}}],
            "textures": [{"source": 0, "sampler": "x"}],
            "images": [{"uri": "a.png"}, {"bufferView": 0, "mimeType": "image/png"}],
            "bufferViews": [{"buffer": 0}], "buffers": [{}],
            "accessors": [{"bufferView": 0}],
            "cameras": [{"type": "perspective", "perspective": {}}, {"type": "other"}],
            "animations": [{"channels": [{"sampler": -1, "target": {"node": 0.5, "path": "weights"}}]}],
        });
        assert_eq!(problem(doc), "ok");
    }
}
