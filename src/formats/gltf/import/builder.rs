//! The state an import builds its scene in, declared once: the
//! [`SceneBuilder`] that the hierarchy, mesh, material, texture, skin and
//! morph rooms each add methods to, what it leaves ([`BuiltScene`]), and
//! the import's [`Warnings`].

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use crate::anim::scene::Scene;
use crate::common::geometry::{Influence, Texture};
use crate::common::material::{Material, ShapeRef};
use crate::formats::gltf::accessor::Reader;
use crate::formats::gltf::curve::NodeCurves;

use super::precheck::QUANTIZATION;

/// Warnings, each said once.
#[derive(Default)]
pub(super) struct Warnings {
    lines: Vec<String>,
}

impl Warnings {
    pub(super) fn add(&mut self, w: impl Into<String>) {
        let w = w.into();
        if !self.lines.contains(&w) {
            self.lines.push(w);
        }
    }

    /// One line each, in the order first said.
    pub(super) fn into_lines(self) -> Vec<String> {
        self.lines
    }
}

/// One material's part of a glTF mesh as it is drawn: the shape, the
/// material, and the material's name (for the child node that draws it).
#[derive(Clone)]
pub(super) struct DrawnPart {
    pub(super) shape: ShapeRef,
    pub(super) material: Material,
    pub(super) label: String,
}

/// One of our skinned meshes waiting for its glTF skin: the joints' names
/// are known once the whole hierarchy is.
pub(super) struct PendingSkin {
    /// Our mesh's index in the scene.
    pub(super) mesh: u32,
    /// The glTF skin's index.
    pub(super) skin: usize,
    /// Per vertex, its joints (indices into the skin's) and weights.
    pub(super) influences: Vec<Influence>,
}

/// The default scene of a glTF file as our scene, and how its nodes map
/// onto ours.
pub(super) struct BuiltScene {
    pub(super) scene: Scene,
    /// Each of our nodes' own values, where no animation drives them.
    pub(super) curves: Vec<NodeCurves>,
    /// Our node for each glTF node in the scene.
    pub(super) from_gltf: Vec<Option<usize>>,
    /// For each glTF node, our nodes that draw its mesh (the node, and a
    /// child per further material): what its morph target weights drive.
    pub(super) drawn_by: Vec<Vec<usize>>,
}

pub(super) struct SceneBuilder<'a> {
    pub(super) path: &'a Path,
    pub(super) reader: &'a Reader<'a>,
    pub(super) scene: Scene,
    pub(super) curves: Vec<NodeCurves>,
    /// Our node for each glTF node in the scene.
    pub(super) from_gltf: Vec<Option<usize>>,
    /// For each glTF node, our nodes that draw its mesh (the node, and a
    /// child per further material): what its morph target weights drive.
    pub(super) drawn_by: Vec<Vec<usize>>,
    /// What each glTF mesh draws (with the skin it is drawn with), a part
    /// per material.
    pub(super) meshes: HashMap<(usize, Option<usize>), Vec<DrawnPart>>,
    /// Our skinned meshes, each waiting for its glTF skin.
    pub(super) skinned: Vec<PendingSkin>,
    pub(super) materials: HashMap<Option<usize>, Material>,
    /// Each glTF texture, made once, or why its image gives none.
    pub(super) textures: HashMap<usize, Result<Arc<Texture>, String>>,
    /// Each glTF image, decoded once (the first texture made of it), or
    /// why it gives none.
    pub(super) images: HashMap<usize, Result<Arc<Texture>, String>>,
    pub(super) warnings: &'a mut Warnings,
    /// Nodes whose name was missing or taken, renamed.
    pub(super) renamed: usize,
    /// The file uses KHR_mesh_quantization: attributes may be integers.
    pub(super) quantized: bool,
}

impl<'a> SceneBuilder<'a> {
    /// An empty scene for `gltf`'s nodes, read through `reader`.
    pub(super) fn new(
        gltf: &gltf::Gltf,
        reader: &'a Reader<'a>,
        warnings: &'a mut Warnings,
    ) -> Self {
        SceneBuilder {
            path: reader.path,
            reader,
            scene: Scene::new(),
            curves: Vec::new(),
            from_gltf: vec![None; gltf.nodes().len()],
            drawn_by: vec![Vec::new(); gltf.nodes().len()],
            meshes: HashMap::new(),
            skinned: Vec::new(),
            materials: HashMap::new(),
            textures: HashMap::new(),
            images: HashMap::new(),
            warnings,
            renamed: 0,
            quantized: gltf.extensions_used().any(|e| e == QUANTIZATION),
        }
    }

    /// The scene built, and how the glTF nodes map onto it.
    pub(super) fn finish(self) -> BuiltScene {
        BuiltScene {
            scene: self.scene,
            curves: self.curves,
            from_gltf: self.from_gltf,
            drawn_by: self.drawn_by,
        }
    }
}
