//! Textures: each of our textures once, as a PNG image in the buffer, a
//! sampler (its filters and wrapping as GL enums) and the glTF texture
//! that joins them.

use std::collections::HashMap;
use std::sync::Arc;

use serde_json::{Value, json};

use super::buffer::Builder;
use crate::common::geometry::{Filter, Texture, Wrap};

/// The textures, images and samplers written so far.
#[derive(Default)]
pub(super) struct Textures {
    /// The glTF texture of each of our textures written so far (by address).
    index_of: HashMap<*const Texture, usize>,
    pub(super) textures: Vec<Value>,
    pub(super) images: Vec<Value>,
    pub(super) samplers: Vec<Value>,
}

impl Textures {
    /// The glTF texture of `t` (its image as PNG in the buffer, its
    /// sampler), written once.
    pub(super) fn texture(&mut self, b: &mut Builder, t: &Arc<Texture>) -> usize {
        if let Some(&i) = self.index_of.get(&Arc::as_ptr(t)) {
            return i;
        }
        let mut png = crate::formats::keyframe::meshes::png_of(t);
        let length = png.len();
        png.resize(length.div_ceil(4) * 4, 0);
        let view = b.view(png.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]), None);
        b.views[view].byte_length = length;
        self.images
            .push(json!({ "name": t.name, "bufferView": view, "mimeType": "image/png" }));
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => 10497,
            Wrap::MirroredRepeat => 33648,
            Wrap::ClampToEdge => 33071,
        };
        let s = t.sampler;
        let mag = match s.magnify {
            Filter::Nearest => 9728,
            Filter::Linear => 9729,
        };
        let min = match (s.minify, s.mipmaps) {
            (Filter::Nearest, false) => 9728,
            (Filter::Linear, false) => 9729,
            (Filter::Nearest, true) => 9986,
            (Filter::Linear, true) => 9987,
        };
        self.samplers.push(json!({
            "magFilter": mag, "minFilter": min, "wrapS": wrap(s.wrap_u), "wrapT": wrap(s.wrap_v),
        }));
        self.textures.push(json!({
            "source": self.images.len() - 1, "sampler": self.samplers.len() - 1,
        }));
        let index = self.textures.len() - 1;
        self.index_of.insert(Arc::as_ptr(t), index);
        index
    }
}
