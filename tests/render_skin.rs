//! GPU skinning on lavapipe (validation on) is the CPU's: Blender's rig
//! (tests/blender/rig.glb) drawn skinned by the vertex shaders gives the
//! pixels of its CPU-deformed mesh ([`Pose::deformed`]) drawn rigidly, in
//! the scene pass and in the shadow map.

mod support;

use std::path::Path;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};
use inbetween::anim::open;
use inbetween::anim::{Interpolation, Pose};
use inbetween::geometry::{CustomMesh, Geometry, Vertex};
use inbetween::material::ShapeRef;
use inbetween::render::{Draw, FrameParams};
use inbetween::view::framer;
use support::*;

const SIZE: u32 = 160;

/// The frame `support::frame` makes, looking at the rig from the front.
fn looking_at_the_rig<'a>(draws: &'a [Draw], joints: &'a [Mat4]) -> FrameParams<'a> {
    let eye = Vec3::new(0.6, 1.4, 6.5);
    FrameParams {
        view: glam::camera::rh::view::look_at_mat4(eye, Vec3::new(0.6, 1.4, 0.0), Vec3::Y),
        eye,
        joints,
        ..frame(draws, Vec3::new(3.0, 5.0, 6.0), 0.0, 1.0)
    }
}

/// The mesh of a skinned node as the CPU deforms it, in world space, with
/// normals skinned the same way (by the inverse transpose of each vertex's
/// blended matrix).
fn deformed_mesh(pose: &Pose, node: usize) -> CustomMesh {
    let ShapeRef::Custom(c) = pose.mesh(node).unwrap().shape else {
        panic!("a custom mesh")
    };
    let mesh = &pose.custom_meshes()[c as usize];
    let skin = mesh.skin.as_ref().unwrap();
    let first = pose.skin_of(node).unwrap() as usize;
    let joints = &pose.joints()[first..first + skin.joints.len()];
    let points = pose.deformed(node).unwrap();
    let vertices = mesh
        .geometry
        .vertices
        .iter()
        .zip(&skin.influences)
        .zip(&points)
        .map(|((v, inf), p)| {
            let m = inbetween::anim::pose::blend(joints, inf);
            let n = Mat3::from_mat4(m).inverse().transpose() * Vec3::from(v.normal);
            Vertex {
                position: p.to_array(),
                normal: n.normalize().to_array(),
            }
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

#[test]
fn a_skinned_mesh_draws_as_its_cpu_skinned_mesh_drawn_rigidly() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb");
    let doc = open::open(&path).unwrap().document;
    let tl = &doc.timeline;
    let tube = tl.scene().index_of("tube").unwrap();
    let mut pose = Pose::new(tl.scene());
    let mut gpu = gpu(SIZE, SIZE);
    let mut rest = None;
    for frame in [0, 40] {
        pose.update(tl, frame, Interpolation::Linear);
        let (mut draws, mut joints) = (Vec::new(), Vec::new());
        framer::draws(&pose, &mut draws, &mut joints);
        assert_eq!(draws.len(), 1);
        assert!(draws[0].skin.is_some() && !joints.is_empty());

        gpu.set_custom_meshes(tl.scene().meshes()).unwrap();
        let skinned = gpu.still(&looking_at_the_rig(&draws, &joints)).unwrap();

        let cpu = Arc::new(deformed_mesh(&pose, tube));
        let rigid = [Draw {
            model: cpu.placement,
            mesh: ShapeRef::Custom(0),
            skin: None,
            ..draws[0]
        }];
        gpu.set_custom_meshes(&[cpu]).unwrap();
        let reference = gpu.still(&looking_at_the_rig(&rigid, &[])).unwrap();

        let covered = mask(&skinned).iter().filter(|m| **m).count();
        assert!(
            covered > 1500,
            "frame {frame}: the tube is drawn ({covered} px)"
        );
        let differ = skinned
            .chunks(4)
            .zip(reference.chunks(4))
            .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 2))
            .count();
        assert!(
            differ * 200 < covered,
            "frame {frame}: {differ} of {covered} pixels differ from the CPU's"
        );
        match &rest {
            None => rest = Some(skinned),
            Some(r) => {
                let moved = r
                    .chunks(4)
                    .zip(skinned.chunks(4))
                    .filter(|(a, b)| a != b)
                    .count();
                assert!(
                    moved > 500,
                    "the tube bends between frames 0 and 40 ({moved} px)"
                );
            }
        }
    }
    let reports = gpu.reports();
    assert_eq!(reports.total(), 0, "{}", reports.summary());
}
