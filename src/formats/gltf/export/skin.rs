//! Skins: each skinned mesh's joints (our nodes keep their indices in the
//! export) and inverse bind matrices, written once per mesh.

use std::collections::HashMap;

use glam::Mat4;
use serde_json::{Value, json};

use super::buffer::Builder;
use crate::anim::document::Document;
use crate::common::material::ShapeRef;

/// The glTF skins written so far.
#[derive(Default)]
pub(super) struct Skins {
    /// The glTF skin of each skinned mesh written so far.
    index_of: HashMap<u32, usize>,
    pub(super) json: Vec<Value>,
}

impl Skins {
    /// The glTF skin of a node drawing `shape`, if the shape is a skinned
    /// mesh: its joints (our nodes keep their indices in the export) and
    /// inverse bind matrices, written once per mesh.
    pub(super) fn skin(
        &mut self,
        b: &mut Builder,
        doc: &Document,
        shape: ShapeRef,
    ) -> Option<usize> {
        let ShapeRef::Custom(c) = shape else {
            return None;
        };
        if let Some(&s) = self.index_of.get(&c) {
            return Some(s);
        }
        let scene = doc.timeline.scene();
        let skin = scene.meshes()[c as usize].skin.as_ref()?;
        let joints: Vec<usize> = skin
            .joints
            .iter()
            .map(|j| scene.index_of(j))
            .collect::<Option<_>>()?;
        let matrices: Vec<f32> = skin
            .inverse_bind
            .iter()
            .flat_map(Mat4::to_cols_array)
            .collect();
        let ibm = b.floats(&matrices, 16, None, false);
        self.json
            .push(json!({ "joints": joints, "inverseBindMatrices": ibm }));
        let index = self.json.len() - 1;
        self.index_of.insert(c, index);
        Some(index)
    }
}
