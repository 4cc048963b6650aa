//! Scenes the unit tests share (compiled for tests only): a triangle with
//! morph targets, a timeline of it beside a cube, and a moved transform.
//! The core's tests and those of the layers above it build on these.

use glam::Vec3;

use crate::anim::scene::{Mesh, Scene, Transform};
use crate::anim::timeline::Timeline;
use crate::common::geometry::{CustomMesh, Geometry, Morph, MorphTarget, Vertex};
use crate::common::material::{Material, Shader, Shape, ShapeRef};

/// A triangle (in its own units: x from 0 to 4) with two targets: the
/// first lifts every vertex by 2 in z, the second moves vertex 2 by 4
/// in x and tilts its normal; its own weights 0.25, 0.
pub(crate) fn triangle() -> CustomMesh {
    let v = |p: [f32; 3]| Vertex {
        position: p,
        normal: [0.0, 0.0, 1.0],
    };
    let g = Geometry {
        vertices: vec![v([0.0, 0.0, 0.0]), v([4.0, 0.0, 0.0]), v([0.0, 4.0, 0.0])],
        indices: vec![0, 1, 2],
    };
    CustomMesh::normalized("tri", g, true).morphed(Morph {
        targets: vec![
            MorphTarget {
                name: "lift".into(),
                positions: vec![[0.0, 0.0, 2.0]; 3],
                normals: Vec::new(),
            },
            MorphTarget {
                name: "pull".into(),
                positions: vec![[0.0; 3], [0.0; 3], [4.0, 0.0, 0.0]],
                normals: vec![[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
            },
        ],
        weights: vec![0.25, 0.0],
    })
}

/// `sheet` draws the triangle (at x = 10), `cube` a built-in shape.
pub(crate) fn timeline() -> Timeline {
    let mut scene = Scene::new();
    let c = scene.add_mesh(triangle());
    let mesh = |shape| Mesh {
        shape,
        material: Material::new(Shader::Lambert),
    };
    scene
        .add("sheet", None, Some(mesh(ShapeRef::Custom(c))))
        .unwrap();
    scene
        .add("cube", None, Some(mesh(Shape::Cube.into())))
        .unwrap();
    let at = Transform {
        translation: Vec3::new(10.0, 0.0, 0.0),
        ..Transform::default()
    };
    Timeline::new(scene, vec![at, Transform::default()]).unwrap()
}

pub(crate) fn moved(x: f32) -> Transform {
    Transform {
        translation: Vec3::new(x, 0.0, 0.0),
        ..Transform::default()
    }
}
