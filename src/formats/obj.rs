//! Wavefront OBJ in (through `tobj`): each object a root node drawing one
//! of the scene's own meshes (normalised into [-1, 1]^3 like glTF's), its
//! MTL diffuse colour as a Lambert colour, and one keyframe: OBJ has no
//! animation.

use std::io::BufReader;
use std::path::Path;

use glam::Vec3;

use super::gltf::GltfError;
use super::gltf::import::{Imported, geometry_of, read_limited, smooth_normals};
use crate::anim::curve::Interpolation;
use crate::anim::document::Document;
use crate::anim::scene::{Mesh, Scene, Transform};
use crate::anim::timeline::Timeline;
use crate::common::geometry::CustomMesh;
use crate::common::material::{Material, Shader, ShapeRef};

/// Reads an OBJ file (and the MTL files it names, beside it).
pub fn import(path: &Path) -> Result<Imported, GltfError> {
    let bytes = read_limited(path)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) =
        tobj::load_obj_buf(&mut BufReader::new(&bytes[..]), &options, |mtl| {
            tobj::load_mtl(dir.join(mtl))
        })
        .map_err(|e| GltfError::Parse {
            path: path.to_path_buf(),
            detail: format!("not a readable OBJ file: {e}"),
        })?;
    let mut warnings = Vec::new();
    let materials = materials.unwrap_or_else(|e| {
        warnings.push(format!("materials not loaded ({e}): meshes are grey"));
        Vec::new()
    });
    let stem = path
        .file_stem()
        .map_or("mesh".into(), |s| s.to_string_lossy().into_owned());
    let mut scene = Scene::new();
    for model in &models {
        let m = &model.mesh;
        if m.indices.len() < 3 {
            continue;
        }
        let points: Vec<Vec3> = m.positions.chunks_exact(3).map(Vec3::from_slice).collect();
        if let Some(&bad) = m.indices.iter().find(|&&i| i as usize >= points.len()) {
            return Err(GltfError::Parse {
                path: path.to_path_buf(),
                detail: format!("object `{}`: vertex {bad} does not exist", model.name),
            });
        }
        if points.iter().any(|p| !p.is_finite()) {
            return Err(GltfError::Parse {
                path: path.to_path_buf(),
                detail: format!("object `{}`: a vertex is not a finite number", model.name),
            });
        }
        let normals: Vec<Vec3> = if m.normals.len() == m.positions.len() {
            m.normals.chunks_exact(3).map(Vec3::from_slice).collect()
        } else {
            smooth_normals(&points, &m.indices)
        };
        let base = if model.name.is_empty() {
            stem.clone()
        } else {
            model.name.clone()
        };
        let name = scene.unique_name(&base, &[]);
        let g = geometry_of(&points, &normals, m.indices.clone());
        let shape = ShapeRef::Custom(scene.add_mesh(CustomMesh::normalized(&name, g, false)));
        let mut material = Material::new(Shader::Lambert);
        if let Some(diffuse) = m
            .material_id
            .and_then(|i| materials.get(i))
            .and_then(|mat| mat.diffuse)
        {
            let _ = material.set("color", &diffuse.map(|c| c.clamp(0.0, 1.0)));
        }
        scene
            .add(&name, None, Some(Mesh { shape, material }))
            .expect("a unique name at the root");
    }
    if scene.is_empty() {
        return Err(GltfError::Parse {
            path: path.to_path_buf(),
            detail: "no triangles in the file".into(),
        });
    }
    let n = scene.len();
    let timeline =
        Timeline::new(scene, vec![Transform::default(); n]).expect("one transform per node");
    Ok(Imported {
        document: Document::from(timeline),
        warnings,
        animations: Vec::new(),
        imported: Vec::new(),
        playing: None,
        mode: Interpolation::Linear,
    })
}
