//! Writing a keyframe file: the document as the on-disk structs, in the
//! oldest version that holds it, then as JSON text laid out for reading.

use serde_json::Value;

use super::layout::{layout, shorten_floats};
use super::meshes::{MeshDataV2, SharedImages, encoded_of};
use super::schema::{ClipV3, Entries, FileV1, KeyframeV1, MeshV1, NodeV1, StripV8, TransformV1};
use super::version::{
    FORMAT, VERSION, VERSION_1, VERSION_2, VERSION_3, VERSION_4, VERSION_5, VERSION_6, VERSION_7,
};
use crate::anim::curve::KeyShape;
use crate::anim::document::Document;
use crate::anim::scene::{Scene, Transform};
use crate::anim::timeline::Timeline;
use crate::common::material::{Alpha, ShaderRegistry, ShapeRef};

/// The document as the file's structs, materials written with `tables`.
fn to_file(doc: &Document, tables: &ShaderRegistry) -> FileV1 {
    let tl = &doc.timeline;
    let scene = tl.scene();
    let shared = SharedImages::of(scene.meshes(), encoded_of);
    let meshes: Vec<MeshDataV2> = scene
        .meshes()
        .iter()
        .map(|m| MeshDataV2::of(m, &shared))
        .collect();
    FileV1 {
        format: FORMAT.into(),
        version: version_of(doc, &meshes),
        fps: tl.fps(),
        length: Some(tl.length() as u64),
        tangents: tl.tangents(),
        rotation: tl.rotation_curve(),
        camera: doc.camera,
        light: doc.light,
        sky: doc.sky,
        images: shared.into_data(),
        meshes,
        nodes: scene
            .children(None)
            .map(|r| node_v1(scene, r, tables))
            .collect(),
        keyframes: keyframes_v1(tl),
        clip: doc.active_clip().map(str::to_string),
        clips: clips_to_file(doc),
        strips: doc
            .strips
            .iter()
            .map(|s| StripV8 {
                clip: s.clip.clone(),
                start: s.start as u64,
                fade: s.fade as u64,
            })
            .collect(),
    }
}

/// The oldest version that holds everything in the document (its meshes
/// as the file stores them: `meshes`).
fn version_of(doc: &Document, meshes: &[MeshDataV2]) -> u64 {
    let scene = doc.timeline.scene();
    if !doc.strips.is_empty() {
        VERSION
    } else if needs_version_7(scene, meshes) {
        VERSION_7
    } else if scene
        .meshes()
        .iter()
        .any(|m| m.morph.is_some() || m.normal_map.is_some())
    {
        VERSION_6
    } else if scene
        .meshes()
        .iter()
        .any(|m| !m.uvs.is_empty() || m.texture.is_some())
    {
        VERSION_5
    } else if partial_keys(doc) {
        VERSION_4
    } else if !doc.clips.all.is_empty() || scene.meshes().iter().any(|m| m.skin.is_some()) {
        VERSION_3
    } else if !scene.meshes().is_empty() {
        VERSION_2
    } else {
        VERSION_1
    }
}

/// Whether the scene holds what version 7 added: a material's alpha mode,
/// or in its `meshes` vertex colours, pbr maps, a texture stored as a JPEG.
fn needs_version_7(scene: &Scene, meshes: &[MeshDataV2]) -> bool {
    let alpha = scene
        .nodes()
        .iter()
        .any(|n| n.mesh.is_some_and(|m| m.material.alpha != Alpha::Opaque));
    alpha || meshes.iter().any(MeshDataV2::needs_version_7)
}

/// Node `i` of the scene and, nested, its children.
fn node_v1(scene: &Scene, i: usize, tables: &ShaderRegistry) -> NodeV1 {
    let n = &scene.nodes()[i];
    NodeV1 {
        name: n.name.clone(),
        mesh: n.mesh.map(|m| MeshV1 {
            shape: m.shape.builtin(),
            custom: match m.shape {
                ShapeRef::Custom(c) => Some(c),
                ShapeRef::Builtin(_) => None,
            },
            shader: m.material.shader,
            params: Entries(m.material.params_json_in(tables).into_iter().collect()),
            alpha: m.material.alpha,
        }),
        children: scene
            .children(Some(i))
            .map(|c| node_v1(scene, c, tables))
            .collect(),
    }
}

/// The timeline's keyframes, each with the nodes it keys.
fn keyframes_v1(tl: &Timeline) -> Vec<KeyframeV1> {
    let scene = tl.scene();
    tl.frames()
        .iter()
        .map(|&frame| {
            let key = tl.keyframe(frame).expect("listed frame");
            KeyframeV1 {
                frame: frame as i64,
                camera: key.camera().copied(),
                nodes: Entries(
                    scene
                        .nodes()
                        .iter()
                        .enumerate()
                        .filter_map(|(i, n)| {
                            let mut t = transform_v1(key.transform(i)?);
                            shape_v1(&mut t, key.shape(i));
                            t.weights = key.weights(i).to_vec();
                            Some((n.name.clone(), t))
                        })
                        .collect(),
                ),
            }
        })
        .collect()
}

fn transform_v1(t: &Transform) -> TransformV1 {
    TransformV1 {
        translation: t.translation.into(),
        rotation_deg: t.rotation_deg.into(),
        scale: t.scale.into(),
        tcb: None,
        hold: false,
        weights: Vec::new(),
    }
}

/// A key's shape in the file: only where it is not the default.
fn shape_v1(t: &mut TransformV1, shape: KeyShape) {
    if !shape.is_smooth() {
        t.tcb = Some([shape.tension, shape.continuity, shape.bias]);
    }
    t.hold = shape.hold;
}

/// Whether some keyframe, of the timeline or of a clip, holds only some of
/// the scene's nodes: the file needs version 4.
fn partial_keys(doc: &Document) -> bool {
    let scene = doc.timeline.scene();
    doc.timeline.has_partial_keys()
        || doc.timeline.has_key_shapes()
        || doc.clips.all.iter().any(|c| !c.shapes.is_empty())
        || doc.clips.all.iter().any(|c| {
            c.keys.iter().skip(1).any(|(_, named)| {
                let present = named.iter().filter(|(m, _)| scene.index_of(m).is_some());
                present.count() < scene.len()
            })
        })
}

/// The document's clips for the file. Frame 0 of a clip holds every node of
/// the scene (a node added since the clip was played keeps the timeline's
/// frame-0 transform; one deleted is left out); a later keyframe holds the
/// nodes the clip keys there, which is every node below version 4.
fn clips_to_file(doc: &Document) -> Vec<ClipV3> {
    let tl = &doc.timeline;
    let scene = tl.scene();
    let rest = tl.rest();
    let partial = partial_keys(doc);
    doc.clips
        .all
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if i == doc.clips.active {
                return ClipV3 {
                    name: c.name.clone(),
                    fps: None,
                    length: None,
                    keyframes: Vec::new(),
                };
            }
            ClipV3 {
                name: c.name.clone(),
                fps: Some(c.fps),
                length: Some(c.length as u64),
                keyframes: c
                    .keys
                    .iter()
                    .map(|(frame, named)| {
                        let mut t: Vec<Option<Transform>> = if *frame == 0 || !partial {
                            rest.iter().copied().map(Some).collect()
                        } else {
                            vec![None; rest.len()]
                        };
                        for (n, tr) in named {
                            if let Some(k) = scene.index_of(n) {
                                t[k] = Some(*tr);
                            }
                        }
                        let shape = |n: &str| {
                            c.shapes
                                .iter()
                                .find(|(f, m, _)| f == frame && m == n)
                                .map_or(KeyShape::DEFAULT, |s| s.2)
                        };
                        KeyframeV1 {
                            frame: *frame as i64,
                            camera: None,
                            nodes: Entries(
                                scene
                                    .nodes()
                                    .iter()
                                    .zip(&t)
                                    .filter_map(|(n, t)| {
                                        let mut v = transform_v1(t.as_ref()?);
                                        shape_v1(&mut v, shape(&n.name));
                                        v.weights = c
                                            .weights
                                            .iter()
                                            .find(|(f, m, _)| f == frame && *m == n.name)
                                            .map_or_else(Vec::new, |w| w.2.clone());
                                        Some((n.name.clone(), v))
                                    })
                                    .collect(),
                            ),
                        }
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The file's text: JSON indented by two spaces, with arrays of numbers and
/// short objects kept on one line so that keyframes stay readable.
/// Materials are written with the built-in parameter tables.
pub fn to_text(doc: &Document) -> String {
    to_text_in(doc, ShaderRegistry::builtin())
}

/// [`to_text`], materials written with the parameters of `tables`.
pub fn to_text_in(doc: &Document, tables: &ShaderRegistry) -> String {
    layout(&to_value(doc, tables))
}

pub(super) fn to_value(doc: &Document, tables: &ShaderRegistry) -> Value {
    let mut value = serde_json::to_value(to_file(doc, tables)).expect("keyframe file serialises");
    shorten_floats(&mut value);
    value
}
