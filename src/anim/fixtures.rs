//! Scenes the unit tests share (compiled for tests only): a triangle with
//! morph targets, a timeline of it beside a cube, a moved transform, and
//! two clips of that timeline.
//! The core's tests and those of the layers above it build on these.

use glam::Vec3;

use crate::anim::clips::{Clips, FIRST_CLIP};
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

/// The nodes of [`timeline`].
pub(crate) const SHEET: usize = 0;
pub(crate) const CUBE: usize = 1;

/// Clips `a` (the cube from x = 0 to 10 over 10 frames, the sheet's
/// weights 0, 0; 10 frames) and `b` (the cube at x = 100 turned 90° about
/// y, the sheet's weights 1, 0.5; 5 frames) of [`timeline`], `b` playing.
pub(crate) fn two_clips() -> (Timeline, Clips) {
    let mut tl = timeline();
    tl.key_nodes(10, &[(CUBE, moved(10.0))]).unwrap();
    tl.key_weights(0, SHEET, &[0.0, 0.0]).unwrap();
    tl.set_length(10);
    let mut clips = Clips::default();
    clips.make(&mut tl, "b", false).unwrap();
    clips.rename(FIRST_CLIP, "a").unwrap();
    let turned = Transform {
        rotation_deg: Vec3::new(0.0, 90.0, 0.0),
        ..moved(100.0)
    };
    tl.key_nodes(0, &[(CUBE, turned)]).unwrap();
    tl.key_weights(0, SHEET, &[1.0, 0.5]).unwrap();
    tl.set_length(5);
    (tl, clips)
}
