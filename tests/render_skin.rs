//! GPU skinning and morphing on lavapipe (validation on) are the CPU's:
//! Blender's rig and sheet (tests/blender/rig.glb, morph.glb), and the rig
//! with a morph target added, drawn deformed by the vertex shaders give the
//! pixels of their CPU-deformed meshes ([`Pose::deformed_with_normals`])
//! drawn rigidly, in the scene pass and in the shadow map.

mod support;

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use inbetween::anim::{Interpolation, Pose};
use inbetween::common::geometry::{CustomMesh, Geometry, Vertex};
use inbetween::common::material::ShapeRef;
use inbetween::formats::open;
use inbetween::render::{Draw, FrameParams, Shot};
use inbetween::view::framer;
use support::*;

const SIZE: u32 = 160;

/// The frame `support::frame` makes, looking at the rig from the front.
fn looking_at_the_rig<'a>(draws: &'a [Draw], joints: &'a [Mat4]) -> FrameParams<'a> {
    let eye = Vec3::new(0.6, 1.4, 6.5);
    FrameParams {
        shot: Shot {
            view: glam::camera::rh::view::look_at_mat4(eye, Vec3::new(0.6, 1.4, 0.0), Vec3::Y),
            eye,
            ..frame(draws, Vec3::new(3.0, 5.0, 6.0), 0.0, 1.0).shot
        },
        joints,
        ..frame(draws, Vec3::new(3.0, 5.0, 6.0), 0.0, 1.0)
    }
}

/// The mesh of a skinned or morphed node as the CPU deforms it, in world
/// space, with normals deformed the same way ([`Pose::deformed_with_normals`]).
fn deformed_mesh(pose: &Pose, node: usize) -> CustomMesh {
    let ShapeRef::Custom(c) = pose.mesh(node).unwrap().shape else {
        panic!("a custom mesh")
    };
    let mesh = &pose.custom_meshes()[c as usize];
    let (points, normals) = pose.deformed_with_normals(node).unwrap();
    let vertices = points
        .iter()
        .zip(&normals)
        .map(|(p, n)| Vertex {
            position: p.to_array(),
            normal: n.to_array(),
        })
        .collect();
    CustomMesh::normalized(
        "deformed",
        Geometry {
            vertices,
            indices: mesh.geometry.indices.clone(),
        },
        mesh.two_sided,
    )
}

/// Draws `node` of `tl` at each of `frames` deformed on the GPU and as the
/// CPU deforms it, drawn rigidly, seen as `look` says; the two agree but
/// for a few edge pixels, the mesh covers more than `least` pixels, and it
/// moves between the frames. Validation stays silent.
fn gpu_deforms_as_the_cpu(
    tl: &inbetween::anim::Timeline,
    node: usize,
    frames: &[u32],
    least: usize,
    look: impl for<'a> Fn(&'a [Draw], &'a [Mat4]) -> FrameParams<'a>,
) {
    let mut pose = Pose::new(tl.scene());
    let mut gpu = gpu(SIZE, SIZE);
    let mut first = None;
    for &frame in frames {
        pose.update(tl, frame, Interpolation::Linear);
        let (mut draws, mut joints) = (Vec::new(), Vec::new());
        framer::draws(&pose, &mut draws, &mut joints);
        assert_eq!(draws.len(), 1);
        assert!(draws[0].skin.is_some() && !joints.is_empty());

        gpu.set_custom_meshes(tl.scene().meshes()).unwrap();
        let deformed = gpu.still(&look(&draws, &joints)).unwrap();

        let cpu = Arc::new(deformed_mesh(&pose, node));
        let rigid = [Draw {
            model: cpu.placement,
            mesh: ShapeRef::Custom(0),
            skin: None,
            morph: None,
            ..draws[0]
        }];
        gpu.set_custom_meshes(&[cpu]).unwrap();
        let reference = gpu.still(&look(&rigid, &[])).unwrap();

        let covered = mask(&deformed).iter().filter(|m| **m).count();
        assert!(
            covered > least,
            "frame {frame}: the mesh is drawn ({covered} px)"
        );
        let differ = deformed
            .chunks(4)
            .zip(reference.chunks(4))
            .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 2))
            .count();
        assert!(
            differ * 200 < covered,
            "frame {frame}: {differ} of {covered} pixels differ from the CPU's"
        );
        match &first {
            None => first = Some(deformed),
            Some(r) => {
                let moved = r
                    .chunks(4)
                    .zip(deformed.chunks(4))
                    .filter(|(a, b)| a != b)
                    .count();
                assert!(moved > 500, "the mesh moves between frames ({moved} px)");
            }
        }
    }
    let reports = gpu.reports();
    assert_eq!(reports.total(), 0, "{}", reports.summary());
}

fn fixture(name: &str) -> inbetween::anim::Document {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/blender")
        .join(name);
    open::open(&path).unwrap().document
}

#[test]
fn a_skinned_mesh_draws_as_its_cpu_skinned_mesh_drawn_rigidly() {
    let doc = fixture("rig.glb");
    let tube = doc.timeline.scene().index_of("tube").unwrap();
    gpu_deforms_as_the_cpu(&doc.timeline, tube, &[0, 40], 1500, looking_at_the_rig);
}

/// Blender's sheet seen from above and in front.
fn looking_at_the_sheet<'a>(draws: &'a [Draw], joints: &'a [Mat4]) -> FrameParams<'a> {
    let eye = Vec3::new(0.0, 2.2, 2.6);
    FrameParams {
        shot: Shot {
            view: glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Y),
            eye,
            ..frame(draws, Vec3::new(1.0, 5.0, 3.0), 0.0, 1.0).shot
        },
        joints,
        ..frame(draws, Vec3::new(1.0, 5.0, 3.0), 0.0, 1.0)
    }
}

#[test]
fn a_morphed_mesh_draws_as_its_cpu_morphed_mesh_drawn_rigidly() {
    let doc = fixture("morph.glb");
    let tl = &doc.timeline;
    let sheet = tl.scene().index_of("sheet").unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 20, Interpolation::Linear);
    assert!(
        pose.weights_of(sheet).iter().any(|&w| w > 0.1),
        "{:?}",
        pose.weights_of(sheet)
    );
    gpu_deforms_as_the_cpu(tl, sheet, &[0, 20, 40], 3000, looking_at_the_sheet);
}

#[test]
fn a_skinned_mesh_with_a_morph_target_is_morphed_then_skinned() {
    let tl = swelling_rig();
    let tube = tl.scene().index_of("tube").unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 20, Interpolation::Linear);
    assert_eq!(pose.weights_of(tube), &[0.5]);
    gpu_deforms_as_the_cpu(&tl, tube, &[0, 40], 1500, looking_at_the_rig);
}
