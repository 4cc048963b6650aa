//! The document as glTF 2.0: hierarchy, meshes, materials and one animation
//! that a viewer plays exactly as `inbetween sample` samples it.
//!
//! - Every node keeps its frame-0 translation, rotation and scale.
//! - Geometry is shared: one set of accessors per shape (built-in or the
//!   scene's own); a glTF mesh per shape and material pair points at it.
//!   The scene's own meshes are written in their original coordinates (the
//!   `placement` folded back into the vertices), so a viewer, and our own
//!   import, see them where they were and the node hierarchy stays ours.
//! - Translation and scale: `LINEAR` in linear mode; in cubic mode
//!   `CUBICSPLINE`, whose Hermite tangents are our Catmull-Rom's: per key and
//!   segment, the unit-segment tangent divided by the segment's duration
//!   (glTF multiplies it back), so on uneven keys a key's in- and
//!   out-tangents differ. Rotation: `LINEAR` (slerp), the quaternions made
//!   sign-continuous so even a viewer that does not take the shorter arc
//!   takes ours. glTF holds the last key, as we do.
//!
//! The rooms, in the order an export runs them: the [`scene`]'s nodes,
//! drawing the [`mesh`]es (with their [`material`]s and [`texture`]s) and
//! [`skin`]s; then the [`clips`], each written as the [`exact`] animation
//! (from each node's [`keys`], [`cubic`] tangents and [`squad`] rotations)
//! or the [`baked`] one, through [`channels`]. Everything lands in the
//! [`buffer`] being built, as the [`schema`]'s objects. This file only calls
//! them in order.

mod baked;
mod buffer;
mod channels;
mod clips;
mod cubic;
mod exact;
mod keys;
mod material;
mod mesh;
mod scene;
mod schema;
mod skin;
mod squad;
mod texture;

use std::io::Write;
use std::path::Path;

use glam::Quat;
use serde_json::json;

use crate::anim::curve::Interpolation;
use crate::anim::document::Document;
use crate::anim::timeline::Timeline;
use crate::formats::gltf::GltfError;
use baked::baked_animation;
use buffer::{Builder, glb_file, gltf_file};
use channels::WeightTargets;
use exact::exact_animation;
use keys::rotation_tracks;
use mesh::Meshes;
use scene::{Hierarchy, scene_json};
use schema::Root;
use skin::Skins;
pub use squad::SQUAD_TOLERANCE;

/// Which container to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// JSON with the buffer embedded as a base64 data URI: one file.
    Gltf,
    /// Binary glTF: the JSON and the buffer in one container.
    Glb,
}

impl Format {
    /// By the file's extension (`.gltf` or `.glb`, any case).
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

/// The glTF of a document and its one binary buffer (not yet referenced by
/// a URI).
pub struct Exported {
    root: Root,
    bin: Vec<u8>,
}

impl Exported {
    /// The bytes of a `.gltf` or `.glb` file.
    pub fn to_bytes(self, format: Format) -> Vec<u8> {
        match format {
            Format::Gltf => gltf_file(self.root, &self.bin),
            Format::Glb => glb_file(&self.root, self.bin),
        }
    }
}

/// Writes `doc` to `path` as `.gltf` or `.glb` (by its extension),
/// atomically; `mode` picks LINEAR or CUBICSPLINE for translation and scale.
pub fn save(doc: &Document, path: &Path, mode: Interpolation) -> Result<(), GltfError> {
    save_with(doc, path, mode, Curves::Exact)
}

/// How the animation's curves go out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curves {
    /// As few keys as reproduce ours exactly: LINEAR, CUBICSPLINE with our
    /// tangents, slerp rotations (what the glTF spec's sampler plays).
    Exact,
    /// A LINEAR key at every frame, sampled from our curves: what plays the
    /// same in importers that ignore CUBICSPLINE tangents or lerp
    /// quaternion components (Blender's), exact at every frame.
    Baked,
}

/// [`save`], with the curves written as `curves` says.
pub fn save_with(
    doc: &Document,
    path: &Path,
    mode: Interpolation,
    curves: Curves,
) -> Result<(), GltfError> {
    let format = Format::of(path).ok_or_else(|| GltfError::Unsupported {
        path: path.to_path_buf(),
        detail: "the output must end in .gltf or .glb".into(),
    })?;
    let bytes = export_with(doc, mode, curves).to_bytes(format);
    crate::common::atomic_file::write_atomically(path, |f| f.write_all(&bytes)).map_err(|source| {
        GltfError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// The glTF of a document; `mode` picks how translation and scale are
/// interpolated (rotation is always LINEAR, i.e. slerp).
pub fn export(doc: &Document, mode: Interpolation) -> Exported {
    export_with(doc, mode, Curves::Exact)
}

/// [`export`], with the curves written as `curves` says.
pub fn export_with(doc: &Document, mode: Interpolation, curves: Curves) -> Exported {
    let tl = &doc.timeline;
    let mut b = Builder::default();
    let mut meshes = Meshes::default();
    let mut skins = Skins::default();
    let rotations = rotation_tracks(tl);
    let hierarchy = Hierarchy::new(&mut b, &mut meshes, &mut skins, doc, &rotations);

    // A channel that never changes is left to the node's own value, the
    // played clip's frame 0; another clip's is written unless it is that.
    let first = tl.rest();
    let write = |b: &mut Builder, clip: &Timeline, rotations: &[Vec<Quat>]| {
        let base = (!std::ptr::eq(clip, tl)).then_some(first);
        let targets = WeightTargets {
            draws_at: &hierarchy.draws_at,
            own: base.map(|_| tl),
        };
        match curves {
            Curves::Exact => exact_animation(b, clip, mode, rotations, base, &targets),
            Curves::Baked => baked_animation(b, clip, mode, base, &targets),
        }
    };
    let animations = clips::animations(&mut b, doc, &rotations, write);

    let root = Root {
        asset: json!({ "version": "2.0", "generator": concat!("inbetween ", env!("CARGO_PKG_VERSION")) }),
        extensions_used: meshes.materials.extensions.iter().copied().collect(),
        scene: 0,
        scenes: vec![scene_json(doc, &hierarchy.roots)],
        nodes: hierarchy.nodes,
        meshes: meshes.json,
        materials: meshes.materials.json,
        textures: meshes.textures.textures,
        images: meshes.textures.images,
        samplers: meshes.textures.samplers,
        skins: skins.json,
        animations,
        buffers: b.buffers(),
        buffer_views: b.views,
        accessors: b.accessors,
    };
    Exported { root, bin: b.bin }
}
