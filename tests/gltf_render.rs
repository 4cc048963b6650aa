//! An imported glTF mesh draws on lavapipe (validation on), where its own
//! coordinates put it: the same pixels as the built-in cube moved there;
//! and a file without a camera is framed, as `render` draws it, with the
//! whole animation in view.

mod support;

use std::path::Path;

use glam::{Mat4, Vec3};
use inbetween::anim::{Interpolation, Pose};
use inbetween::common::material::{Shader, Shape};
use inbetween::formats::gltf::{self, Options};
use inbetween::formats::open;
use inbetween::render::Draw;
use inbetween::view::framer::{self, Framer};
use inbetween::view::stage::Stage;
use support::*;

const SIZE: u32 = 128;

#[test]
fn an_imported_mesh_draws_where_the_file_puts_it() {
    // external.gltf: a bar from (0, -0.5, -0.5) to (2, 0.5, 0.5), its node
    // moved by (0, 0, -1); red Lambert.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/external.gltf");
    let im = gltf::import(&path, &Options::default()).unwrap();
    let tl = &im.document.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    let mut draws = Vec::new();
    framer::draws(&pose, &mut draws, &mut Vec::new());
    assert_eq!(draws.len(), 1);

    let mut gpu = gpu(SIZE, SIZE);
    gpu.set_custom_meshes(tl.scene().meshes()).unwrap();
    let light = Vec3::new(2.0, 3.0, 5.0);
    let imported = still(&mut gpu, &draws, light, 0.0);
    let drawn = mask(&imported);
    assert!(
        drawn.iter().filter(|m| **m).count() > 300,
        "the mesh is drawn"
    );
    // It lies right of centre: x from 0 to 2.
    let (cx, _) = centroid(SIZE, &drawn);
    assert!(cx > SIZE as f32 * 0.6, "{cx}");
    // Red, as the file's material says.
    let px = imported
        .chunks(4)
        .zip(&drawn)
        .filter(|(_, m)| **m)
        .fold([0u64; 3], |acc, (p, _)| {
            [
                acc[0] + p[0] as u64,
                acc[1] + p[1] as u64,
                acc[2] + p[2] as u64,
            ]
        });
    assert!(2 * px[0] > 3 * px[1] && 2 * px[0] > 3 * px[2], "{px:?}");

    // The built-in cube scaled and moved onto the bar, in the material the
    // import made (pbr, the file's red), draws the same pixels.
    let material = draws[0].material;
    assert_eq!(material.shader, Shader::Pbr);
    assert_eq!(material.get("color"), Some(&[0.8f32, 0.1, 0.1][..]));
    let cube = Draw {
        model: Mat4::from_translation(Vec3::new(1.0, 0.0, -1.0))
            * Mat4::from_scale(Vec3::new(1.0, 0.5, 0.5)),
        mesh: Shape::Cube.into(),
        material,
        mark: Default::default(),
        skin: None,
        morph: None,
    };
    let builtin = still(&mut gpu, &[cube], light, 0.0);
    // Edge pixels may round differently (the triangles differ); the
    // silhouettes and shading agree.
    let differ = mean_abs_diff(&imported, &builtin);
    assert!(differ < 0.5, "{differ}");
    let same = drawn
        .iter()
        .zip(mask(&builtin))
        .filter(|(a, b)| **a == *b)
        .count();
    assert!(same as f32 > 0.995 * drawn.len() as f32, "{same}");
    assert_clean(gpu);
}

/// `render` of a file without a camera frames the whole animation: at
/// every frame it plays, in both interpolations and at wide, square and
/// tall pictures, every drawn node's box (the one the renderer culls by:
/// a skinned mesh's from its joints) lies inside the stage's bounds and
/// projects inside the frame the framer hands the renderer. Keyed poses
/// alone do not hold them: between keys the robot arm leaves its keyed
/// box by 0.45 (a slerp's arc), the orbits by 0.30.
#[test]
fn a_file_without_a_camera_keeps_every_pose_of_its_animation_in_the_frame() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in [
        "assets/robot-arm.json",
        "assets/orbits.json",
        "assets/shader-gallery.json",
        "assets/walk-cycle.json",
        "assets/waving-creature.json",
        "tests/blender/rig.glb",
        "tests/blender/actions.glb",
        "tests/blender/morph.glb",
        "tests/gltf/nested.gltf",
    ] {
        let mut doc = open::open(&root.join(file)).unwrap().document;
        doc.camera = None;
        let tl = &doc.timeline;
        assert!(!tl.camera_keyed(), "{file}");
        let stage = Stage::for_document(&doc);
        let (lo, hi) = stage.bounds;
        let mut framer = Framer::new();
        let mut worst = 0f32;
        for aspect in [16.0 / 9.0, 1.0, 0.5] {
            for mode in [Interpolation::Linear, Interpolation::Cubic] {
                for frame in 0..=tl.length() {
                    let shot = framer.at(tl, &stage, frame, mode, aspect).shot;
                    let clip = shot.proj * shot.view;
                    for (_, model, _) in framer.current_pose().draws() {
                        for i in 0..8 {
                            let corner = Vec3::new(
                                if i & 1 == 0 { -1.0 } else { 1.0 },
                                if i & 2 == 0 { -1.0 } else { 1.0 },
                                if i & 4 == 0 { -1.0 } else { 1.0 },
                            );
                            let p = model.transform_point3(corner);
                            let out = (lo - p).max(p - hi).max_element();
                            assert!(
                                out < 1e-4 * (hi - lo).length(),
                                "{file} frame {frame} {mode:?}: {p} is {out} outside {lo}..{hi}"
                            );
                            let q = clip.project_point3(p);
                            worst = worst.max(q.x.abs()).max(q.y.abs());
                            assert!(
                                q.x.abs() <= 1.0 && q.y.abs() <= 1.0 && (0.0..=1.0).contains(&q.z),
                                "{file} frame {frame} {mode:?} at {aspect}: {p} projects to {q}"
                            );
                        }
                    }
                }
            }
        }
        assert!(
            worst > 0.3,
            "{file}: framed, not lost in the middle ({worst})"
        );
    }
}
