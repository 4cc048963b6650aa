//! Reading a keyframe file: the text checked for what it is and its version,
//! then its scene built and every check made that the [`Timeline`] assumes.
//!
//! [`Timeline`]: crate::anim::timeline::Timeline

use std::path::Path;

use serde_json::Value;

use super::checks::check_stage;
use super::error::{FileError, Problem};
use super::keys::{KeyedCameras, clips_of, timeline_of};
use super::meshes::{ImageTable, MeshDataV2, MeshError, MeshFault};
use super::schema::{FileV1, Header, MeshV1, NodeV1, StripV8};
use super::version::{
    FORMAT, MAX_FRAME, VERSION, VERSION_1, VERSION_3, VERSION_4, VERSION_5, VERSION_6, VERSION_7,
};
use crate::anim::document::{Clips, Document};
use crate::anim::scene::{Mesh, Scene};
use crate::anim::strips::{Strip, check};
use crate::anim::timeline::Timeline;
use crate::common::material::{Alpha, Material, ShaderRegistry, ShapeRef};
use crate::formats::MAX_FILE_BYTES;

/// Loads a keyframe file, its materials checked against the built-in
/// parameter tables.
pub fn load(path: &Path) -> Result<Document, FileError> {
    load_in(path, ShaderRegistry::builtin())
}

/// Loads a keyframe file, its materials checked against `tables`.
pub fn load_in(path: &Path, tables: &ShaderRegistry) -> Result<Document, FileError> {
    let bytes = crate::common::atomic_file::read_limited(path, MAX_FILE_BYTES)
        .map_err(|e| FileError::new(path, Problem::Read(e)))?
        .map_err(|size| FileError::new(path, Problem::TooLarge(size)))?;
    let text = String::from_utf8(bytes).map_err(|_| FileError::new(path, Problem::NotUtf8))?;
    parse_in(&text, path, tables)
}

/// Parses keyframe-file text; `origin` names it in errors. A UTF-8 byte
/// order mark at the start (some Windows editors write one) is skipped.
/// Materials are checked against the built-in parameter tables.
pub fn parse(text: &str, origin: &Path) -> Result<Document, FileError> {
    parse_in(text, origin, ShaderRegistry::builtin())
}

/// [`parse`], materials checked against `tables`.
pub fn parse_in(text: &str, origin: &Path, tables: &ShaderRegistry) -> Result<Document, FileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(FileError::new(origin, Problem::Empty));
    }
    let header: Header = serde_json::from_str(text).map_err(|e| FileError::json(origin, e))?;
    let fail = |problem| Err(FileError::new(origin, problem));
    match header.format {
        Some(Value::String(f)) if f == FORMAT => {}
        Some(other) => return fail(Problem::WrongFormat(other.to_string())),
        None => return fail(Problem::NoFormat),
    }
    match header.version {
        Some(Value::Number(n)) if matches!(n.as_u64(), Some(VERSION_1..=VERSION)) => {}
        Some(v) => return fail(Problem::UnsupportedVersion(v.to_string())),
        None => return fail(Problem::NoVersion),
    }
    let file: FileV1 = serde_json::from_str(text).map_err(|e| FileError::json(origin, e))?;
    build(file, tables).map_err(|problem| FileError::new(origin, problem))
}

/// The document of a file, checked: what its version allows, its scene,
/// its clips, its keyframes and cameras, and its stage, in that order (the
/// first problem found is the one reported).
fn build(mut file: FileV1, tables: &ShaderRegistry) -> Result<Document, Problem> {
    check_version_allows(&file)?;
    let scene = scene_of(
        std::mem::take(&mut file.meshes),
        ImageTable::new(std::mem::take(&mut file.images)),
        std::mem::take(&mut file.nodes),
        tables,
    )?;
    if file.version < VERSION_3 && (!file.clips.is_empty() || file.clip.is_some()) {
        return Err(Problem::ClipsNeedVersion3(file.version));
    }
    let clips = clips_of(
        &scene,
        std::mem::take(&mut file.clips),
        file.clip.as_deref(),
        (file.fps, file.tangents, file.rotation),
        file.version >= VERSION_4,
    )?;
    let partial = file.version >= VERSION_4;
    let (mut timeline, cameras) = timeline_of(
        scene,
        partial,
        file.keyframes,
        file.fps,
        file.length,
        file.tangents,
        file.rotation,
    )?;
    key_cameras(&mut timeline, cameras, file.camera.is_some())?;
    check_stage(file.camera.as_ref(), file.light.as_ref(), file.sky.as_ref())?;
    let strips = strips_of(std::mem::take(&mut file.strips), &clips)?;
    Ok(Document {
        timeline,
        camera: file.camera,
        light: file.light,
        sky: file.sky,
        clips,
        strips,
    })
}

/// The strip track: each strip of a clip the file has, at a frame it
/// allows, in the order they play.
fn strips_of(file: Vec<StripV8>, clips: &Clips) -> Result<Vec<Strip>, Problem> {
    if file.is_empty() {
        return Ok(Vec::new());
    }
    let names = clips.names();
    let mut strips = Vec::with_capacity(file.len());
    for s in file {
        if !names.contains(&s.clip) {
            return Err(Problem::Strips(format!(
                "no clip `{}`; the file has {}",
                s.clip,
                if names.is_empty() {
                    "no clips".to_string()
                } else {
                    names.join(", ")
                }
            )));
        }
        if s.start > MAX_FRAME || s.fade > MAX_FRAME {
            return Err(Problem::Strips(format!(
                "strip `{}`: frames go up to {MAX_FRAME}",
                s.clip
            )));
        }
        strips.push(Strip {
            clip: s.clip,
            start: s.start as u32,
            fade: s.fade as u32,
        });
    }
    check(&strips).map_err(|e| Problem::Strips(e.to_string()))?;
    Ok(strips)
}

/// A file has nodes, and its meshes hold only what its version knows.
fn check_version_allows(file: &FileV1) -> Result<(), Problem> {
    if file.nodes.is_empty() {
        return Err(Problem::NoNodes);
    }
    if file.version == VERSION_1 && !file.meshes.is_empty() {
        return Err(Problem::MeshesNeedVersion2);
    }
    if file.version < VERSION_3 && file.meshes.iter().any(MeshDataV2::has_skin) {
        return Err(Problem::SkinsNeedVersion3(file.version));
    }
    if file.version < VERSION_5 && file.meshes.iter().any(MeshDataV2::has_texture) {
        return Err(Problem::TexturesNeedVersion5(file.version));
    }
    if file.version < VERSION_6 && file.meshes.iter().any(MeshDataV2::needs_version_6) {
        return Err(Problem::MorphsNeedVersion6(file.version));
    }
    if file.version < VERSION_7
        && (!file.images.is_empty() || file.meshes.iter().any(MeshDataV2::needs_version_7))
    {
        return Err(Problem::MapsNeedVersion7(file.version));
    }
    if file.version < VERSION_7
        && let Some(node) = first_with_alpha(&file.nodes)
    {
        return Err(Problem::AlphaNeedsVersion7 {
            node: node.to_string(),
            version: file.version,
        });
    }
    if file.version < VERSION && !file.strips.is_empty() {
        return Err(Problem::StripsNeedVersion8(file.version));
    }
    Ok(())
}

/// The first node, depth first, whose mesh says how its alpha counts.
fn first_with_alpha(nodes: &[NodeV1]) -> Option<&str> {
    nodes.iter().find_map(|n| {
        if n.mesh.as_ref().is_some_and(|m| m.alpha != Alpha::Opaque) {
            Some(n.name.as_str())
        } else {
            first_with_alpha(&n.children)
        }
    })
}

/// The scene: the file's own meshes, checked, then the hierarchy of nodes,
/// then that every joint of a skin is a node.
fn scene_of(
    meshes: Vec<MeshDataV2>,
    mut images: ImageTable,
    nodes: Vec<NodeV1>,
    tables: &ShaderRegistry,
) -> Result<Scene, Problem> {
    let mut scene = Scene::new();
    let mut joints: Vec<(String, String)> = Vec::new();
    for (i, m) in meshes.into_iter().enumerate() {
        let at = format!("mesh {i} `{}`", m.name());
        joints.extend(m.joints().iter().map(|j| (at.clone(), j.clone())));
        scene.add_mesh(
            m.build(&at, &mut images)
                .map_err(|e| Problem::Mesh(Box::new(e)))?,
        );
    }
    fn add(
        scene: &mut Scene,
        node: NodeV1,
        parent: Option<usize>,
        tables: &ShaderRegistry,
    ) -> Result<(), Problem> {
        let mesh = node
            .mesh
            .map(|m| mesh_of(&node.name, m, tables))
            .transpose()?;
        let index = scene.add(&node.name, parent, mesh)?;
        for child in node.children {
            add(scene, child, Some(index), tables)?;
        }
        Ok(())
    }
    for node in nodes {
        add(&mut scene, node, None, tables)?;
    }
    if let Some((at, joint)) = joints
        .into_iter()
        .find(|(_, j)| scene.index_of(j).is_none())
    {
        return Err(Problem::Mesh(Box::new(MeshError {
            mesh: at,
            fault: MeshFault::JointNotANode(joint),
        })));
    }
    Ok(scene)
}

/// An animated camera, keyed into the timeline: in every keyframe, each
/// one checked, and no still camera beside it (`still`: the file has one).
fn key_cameras(
    timeline: &mut Timeline,
    mut cameras: KeyedCameras,
    still: bool,
) -> Result<(), Problem> {
    if !cameras.iter().any(|(_, c)| c.is_some()) {
        return Ok(());
    }
    if still {
        return Err(Problem::CameraKeyedAndFixed);
    }
    cameras.sort_by_key(|(f, _)| *f);
    let first = cameras[0].1;
    for (frame, camera) in &cameras {
        let camera = camera.ok_or(Problem::CameraNotKeyed(*frame))?;
        camera
            .check()
            .map_err(|why| Problem::BadKeyedCamera { frame: *frame, why })?;
        timeline.key_camera(*frame, camera, first.expect("checked above"))?;
    }
    Ok(())
}

fn mesh_of(node: &str, m: MeshV1, tables: &ShaderRegistry) -> Result<Mesh, Problem> {
    let mut material = Material {
        alpha: m.alpha,
        ..Material::new_in(tables, m.shader)
    };
    material
        .set_params_json_in(tables, m.params.0.iter().map(|(k, v)| (k.as_str(), v)))
        .map_err(|source| Problem::Param {
            node: node.to_string(),
            source,
        })?;
    let shape = match (m.shape, m.custom) {
        (Some(s), None) => s.into(),
        (None, Some(c)) => ShapeRef::Custom(c),
        (Some(_), Some(_)) => return Err(Problem::ShapeAndCustom(node.to_string())),
        (None, None) => return Err(Problem::NoShape(node.to_string())),
    };
    Ok(Mesh { shape, material })
}
