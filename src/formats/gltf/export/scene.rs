//! The glTF scene: a node per node of ours, with its frame-0 translation,
//! rotation and scale, its mesh, skin and morph weights; a skinned mesh
//! under a parent drawn from a root node of its own; the roots; and our
//! extras (fps, length, camera, light, sky).

use glam::{Quat, Vec3};
use serde_json::{Map, Value, json};

use super::buffer::Builder;
use super::mesh::Meshes;
use super::schema::Node;
use super::skin::Skins;
use crate::anim::document::Document;
use crate::formats::gltf::EXTRAS_KEY;

/// The glTF nodes of a document.
pub(super) struct Hierarchy {
    /// Ours in their order (our indices are theirs), then the lifted
    /// skinned meshes' own.
    pub(super) nodes: Vec<Node>,
    /// The scene's root nodes.
    pub(super) roots: Vec<usize>,
    /// Per node of ours, the glTF node that draws its mesh (what its
    /// morph weights target): the node itself, or its lifted one.
    pub(super) draws_at: Vec<usize>,
}

impl Hierarchy {
    /// Every node at frame 0 (`rotations`: every node's rotation at each of
    /// its keys, as the animation writes them), its mesh and skin written
    /// on the way.
    pub(super) fn new(
        b: &mut Builder,
        meshes: &mut Meshes,
        skins: &mut Skins,
        doc: &Document,
        rotations: &[Vec<Quat>],
    ) -> Hierarchy {
        let tl = &doc.timeline;
        let scene = tl.scene();
        let first = tl.rest();
        let mut nodes: Vec<Node> = Vec::with_capacity(scene.len());
        // Skinned meshes of nodes that have a parent, drawn from extra root nodes.
        let mut lifted: Vec<Node> = Vec::new();
        // Per node, the glTF node that draws its mesh (what weights target):
        // the node itself, or (as `!lifted`) its lifted one.
        let mut draws_at: Vec<usize> = (0..scene.len()).collect();
        for (i, node) in scene.nodes().iter().enumerate() {
            // Frame 0's weights, where they are not the mesh's own.
            let weights = scene
                .morph_of(i)
                .map(|m| (tl.keyframe(0).expect("frame 0").weights(i), &m.weights))
                .filter(|(w, own)| w != own)
                .map(|(w, _)| w.to_vec());
            let (t, q) = (first[i], rotations[i][0]);
            let mut mesh = node
                .mesh
                .and_then(|m| meshes.mesh(b, doc, m.shape, &m.material));
            let mut skin = node.mesh.and_then(|m| skins.skin(b, doc, m.shape));
            // A skinned mesh ignores its node's transform, and glTF validators
            // warn where it has a parent (whose transform looks as if it should
            // move it): such a mesh is drawn by a root node of its own that our
            // import folds back onto its node (extras `mesh_of`).
            let mut own_weights = weights;
            if skin.is_some() && node.parent.is_some() {
                draws_at[i] = !lifted.len();
                lifted.push(Node {
                    name: format!("{} (skinned mesh)", node.name),
                    translation: None,
                    rotation: None,
                    scale: None,
                    mesh: mesh.take(),
                    skin: skin.take(),
                    weights: own_weights.take(),
                    children: Vec::new(),
                    extras: Some(json!({ EXTRAS_KEY: { "mesh_of": node.name } })),
                });
            }
            nodes.push(Node {
                name: node.name.clone(),
                translation: (t.translation != Vec3::ZERO).then(|| t.translation.to_array()),
                rotation: (q != Quat::IDENTITY).then(|| q.to_array()),
                scale: (t.scale != Vec3::ONE).then(|| t.scale.to_array()),
                mesh,
                skin,
                weights: own_weights,
                children: scene.children(Some(i)).collect(),
                extras: None,
            });
        }
        let mut roots: Vec<usize> = scene.children(None).collect();
        roots.extend(nodes.len()..nodes.len() + lifted.len());
        for at in &mut draws_at {
            if *at >= scene.len() {
                *at = nodes.len() + !*at;
            }
        }
        nodes.extend(lifted);
        Hierarchy {
            nodes,
            roots,
            draws_at,
        }
    }
}

/// The one glTF scene: its roots, and our extras.
pub(super) fn scene_json(doc: &Document, roots: &[usize]) -> Value {
    let tl = &doc.timeline;
    let mut scene_extras = Map::new();
    scene_extras.insert("fps".into(), json!(tl.fps()));
    scene_extras.insert("length".into(), json!(tl.length()));
    if let Some(c) = &doc.camera {
        scene_extras.insert("camera".into(), json!(c));
    }
    if let Some(l) = &doc.light {
        scene_extras.insert("light".into(), json!(l));
    }
    if let Some(sky) = &doc.sky {
        scene_extras.insert("sky".into(), json!(sky));
    }
    json!({ "name": "Scene", "nodes": roots, "extras": { EXTRAS_KEY: scene_extras } })
}
