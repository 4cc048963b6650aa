//! glTF 2.0 in: the default scene's hierarchy, its meshes as the scene's own
//! meshes, and its animations fitted into keyframes (see [`super::fit`]).
//!
//! - Names: a node without one is `node<index>`; a name already taken gets
//!   `.001`, `.002`, ... as Blender names copies
//!   ([`Scene::unique_name`](crate::anim::scene::Scene::unique_name)).
//! - Meshes: the primitives of a glTF mesh that share a material become one
//!   mesh of ours; a mesh with several materials draws the first on the node
//!   and each further one on a child node `<node>.<material>`. Every mesh
//!   is normalised into [-1, 1]^3 with a `placement` back to its own
//!   coordinates
//!   ([`CustomMesh::normalized`](crate::common::geometry::CustomMesh::normalized)),
//!   so shaders see model space as they expect and the world pose is
//!   unchanged. A mesh we exported from a built-in shape (extras) comes back
//!   as that shape.
//! - Also imported: materials (base colour, roughness; our shader from
//!   extras), base-colour textures and normal maps, skins, morph targets
//!   and their weights, every animation (merged or as clips), the first
//!   camera, the first KHR_lights_punctual light. Warned once each and
//!   skipped: emissive, occlusion and metal/roughness maps, morph
//!   targets' TANGENT offsets, orthographic cameras, points and lines.
//!
//! The rooms, in the order an import runs them: [`precheck`] (size,
//! required extensions, the indices the `gltf` crate would unwrap on
//! ([`references`]), parse), [`buffers`] (buffers and URIs, [`meshopt`]'s
//! compressed views decoded), [`draco`] (Draco primitives decoded into a
//! buffer of their own), the scene
//! ([`builder`]'s state, filled by [`hierarchy`], [`mesh`], [`primitive`],
//! [`material`], [`texture`], [`skin`] and [`morph`]), the animation
//! ([`channels`] read into curves, [`animation`] fitted into timelines and
//! clips) and the [`stage`]; [`extras`] reads our own data. This file only
//! calls them in order.

mod animation;
mod buffers;
mod builder;
mod channels;
mod draco;
mod extras;
mod hierarchy;
mod material;
mod mesh;
mod meshopt;
mod morph;
mod precheck;
mod primitive;
mod references;
mod skin;
mod stage;
mod texture;

use std::path::Path;

use super::GltfError;
use super::accessor::Reader;
use crate::anim::curve::Interpolation;
use crate::anim::document::Document;
pub use animation::MAX_FRAMES;
use builder::{BuiltScene, SceneBuilder, Warnings};
use extras::{our_extras, our_scene_extras};
pub(crate) use precheck::read_limited;
pub(crate) use primitive::{geometry_of, smooth_normals};

/// Choices for an import.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Frames per second to sample at; default: the file's (our extras), or
    /// the first of 30, 24, 25, 60, 50, 48, 120 on which the keys fall on frames.
    pub fps: Option<f32>,
    /// Which animation, by name or index; default: all of them when no two
    /// drive the same channel (they play together), else the first.
    pub animation: Option<String>,
    /// The interpolation the keys are fitted for; default: the one the file
    /// was exported with (our extras), else linear.
    pub mode: Option<Interpolation>,
}

/// An imported document, and what the import has to say about it.
#[derive(Debug)]
pub struct Imported {
    pub document: Document,
    /// One line each for what was skipped or changed.
    pub warnings: Vec<String>,
    /// The file's animations as `0 "walk"`, in order.
    pub animations: Vec<String>,
    /// The animations imported, by index: the one asked for, or else every
    /// one (played together when they drive disjoint channels, Blender's
    /// one action per object; else as clips, the first played).
    pub imported: Vec<usize>,
    /// The name of the one animation the document plays when it has no
    /// clips (the file's only animation, or the one asked for): `--clip`
    /// accepts it.
    pub playing: Option<String>,
    /// The interpolation the keyframes are fitted for: play them so.
    pub mode: Interpolation,
}

/// Reads a `.gltf` or `.glb` file (`formats::open::import` also takes `.obj`).
pub fn import(path: &Path, options: &Options) -> Result<Imported, GltfError> {
    let bytes = read_limited(path)?;
    import_bytes(&bytes, path, options)
}

/// Imports glTF or GLB bytes; `path` names the file in errors and is where
/// relative buffer URIs are looked up.
pub fn import_bytes(bytes: &[u8], path: &Path, options: &Options) -> Result<Imported, GltfError> {
    let gltf = precheck::read_gltf(bytes, path)?;
    let mut buffers = buffers::load_buffers(&gltf, path)?;
    let gltf = draco::inflate(gltf, &mut buffers, path)?;
    let reader = Reader {
        path,
        buffers: &buffers,
    };
    let mut warnings = Warnings::default();
    let built = build_scene(&gltf, &reader, &mut warnings)?;

    let animations = animation::animation_list(&gltf);
    let groups =
        animation::groups_to_import(&gltf, options.animation.as_deref(), &animations, path)?;
    let scene_extras = our_scene_extras(&gltf);
    let anim_extras = groups
        .first()
        .and_then(|g| g.first())
        .and_then(|a| our_extras(a.extras()));
    let read = channels::read_groups(&groups, &built, &reader, &mut warnings)?;
    let playback = animation::playback(
        options.fps,
        options.mode,
        &read,
        scene_extras.as_ref(),
        anim_extras.as_ref(),
        path,
    )?;
    let mut timelines =
        animation::fit_timelines(&built.scene, &groups, &read.groups, &playback, path)?;
    let mut timeline = timelines.remove(0);
    animation::set_scene_length(&mut timeline, scene_extras.as_ref());
    let clips = animation::clips(&groups, &timelines, playback.fps);

    let mut document = Document {
        timeline,
        camera: None,
        light: None,
        sky: None,
        clips,
        strips: Vec::new(),
    };
    stage::stage_from(
        &gltf,
        &built.from_gltf,
        &mut document,
        scene_extras.as_ref(),
    );
    Ok(Imported {
        document,
        warnings: warnings.into_lines(),
        animations,
        imported: groups.iter().flatten().map(|a| a.index()).collect(),
        playing: match groups.as_slice() {
            [one] if one.len() == 1 => one[0].name().map(str::to_string),
            _ => None,
        },
        mode: playback.mode,
    })
}

/// The default scene's nodes as our scene, with their meshes, skins and
/// morph targets.
fn build_scene(
    gltf: &gltf::Gltf,
    reader: &Reader,
    warnings: &mut Warnings,
) -> Result<BuiltScene, GltfError> {
    let path = reader.path;
    let mut builder = SceneBuilder::new(gltf, reader, warnings);
    let roots = hierarchy::scene_roots(gltf, path)?;
    builder.hierarchy(gltf, &roots)?;
    builder.bind_skins(gltf)?;
    if builder.scene.is_empty() {
        return Err(GltfError::invalid(path, "scene", "has no nodes"));
    }
    if builder.renamed > 0 {
        let n = builder.renamed;
        builder.warnings.add(format!(
            "{n} repeated or missing node names were made unique (`name.001`, ...)"
        ));
    }
    Ok(builder.finish())
}
