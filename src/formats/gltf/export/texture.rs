//! Textures: each image once, however many textures and materials use it
//! (the PNG or JPEG bytes it was decoded from, as they came, with their
//! mimeType; an image made in memory as PNG), each sampler once (its
//! filters and wrapping as GL enums), and a glTF texture per image and
//! sampler pair.

use std::collections::HashMap;
use std::sync::Arc;

use serde_json::{Value, json};

use super::buffer::Builder;
use crate::common::geometry::{Filter, Sampler, Texture, Wrap};
use crate::formats::keyframe::meshes::encoded_of;

/// The textures, images and samplers written so far.
#[derive(Default)]
pub(super) struct Textures {
    /// The glTF texture of each of our textures written so far (by address).
    index_of: HashMap<*const Texture, usize>,
    /// The glTF image of each encoded image written so far, by its bytes.
    image_of: HashMap<Arc<[u8]>, usize>,
    /// The glTF sampler of each sampler written so far.
    sampler_of: HashMap<Sampler, usize>,
    /// The glTF texture of each (image, sampler) pair written so far.
    texture_of: HashMap<(usize, usize), usize>,
    pub(super) textures: Vec<Value>,
    pub(super) images: Vec<Value>,
    pub(super) samplers: Vec<Value>,
}

impl Textures {
    /// The glTF texture of `t`: its image and its sampler, each written
    /// once.
    pub(super) fn texture(&mut self, b: &mut Builder, t: &Arc<Texture>) -> usize {
        if let Some(&i) = self.index_of.get(&Arc::as_ptr(t)) {
            return i;
        }
        let image = self.image(b, t);
        let sampler = self.sampler(t.sampler);
        let next = self.textures.len();
        let index = *self.texture_of.entry((image, sampler)).or_insert(next);
        if index == next {
            self.textures
                .push(json!({ "source": image, "sampler": sampler }));
        }
        self.index_of.insert(Arc::as_ptr(t), index);
        index
    }

    /// The glTF image of `t`'s encoded bytes (its own, or its pixels as
    /// PNG), in the buffer once.
    fn image(&mut self, b: &mut Builder, t: &Texture) -> usize {
        let encoded = encoded_of(t);
        if let Some(&i) = self.image_of.get(&encoded.bytes) {
            return i;
        }
        let bytes = &encoded.bytes;
        let length = bytes.len();
        let words = bytes.chunks(4).map(|c| {
            let mut w = [0; 4];
            w[..c.len()].copy_from_slice(c);
            w
        });
        let view = b.view(words, None);
        b.views[view].byte_length = length;
        self.images.push(json!({
            "name": t.name, "bufferView": view, "mimeType": encoded.format.mime_type(),
        }));
        let index = self.images.len() - 1;
        self.image_of.insert(encoded.bytes, index);
        index
    }

    /// The glTF sampler of `s`, written once.
    fn sampler(&mut self, s: Sampler) -> usize {
        if let Some(&i) = self.sampler_of.get(&s) {
            return i;
        }
        self.samplers.push(sampler_json(s));
        let index = self.samplers.len() - 1;
        self.sampler_of.insert(s, index);
        index
    }
}

/// A sampler as glTF's GL enums (glTF 2.0 §5.26).
fn sampler_json(s: Sampler) -> Value {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    };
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
    json!({ "magFilter": mag, "minFilter": min, "wrapS": wrap(s.wrap_u), "wrapT": wrap(s.wrap_v) })
}
