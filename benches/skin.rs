//! What skinning costs (`cargo bench --bench skin`), on whatever Vulkan
//! device is there (lavapipe on the build machine), without validation:
//!
//! - 50 waving creatures (each ~4,000 vertices on 21 joints, 198,500
//!   vertices in all) at 1280x720 with everything on: skinned by their
//!   joints, against the same meshes drawn rigidly in their bind pose;
//! - the CPU's side of a frame: posing the 50 skeletons (joint matrices
//!   and deformed boxes), and skinning every vertex on the CPU
//!   (`Pose::deformed`, what `sample --vertices` and picking use);
//! - importing a skinned glTF file of 25 creatures (99,250 vertices).

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Mat4;
use inbetween::anim::{Interpolation, Pose};
use inbetween::formats::gltf;
use inbetween::generate::character::{Detail, crowd};
use inbetween::render::headless::Headless;
use inbetween::render::{ContextOptions, Draw, Settings};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;

const SIZE: (u32, u32) = (1280, 720);

fn gpu() -> Headless {
    Headless::with_settings(
        &ContextOptions::default(),
        SIZE.0,
        SIZE.1,
        3,
        Settings::default(),
    )
    .expect("a Vulkan device")
}

fn frames(c: &mut Criterion) {
    let doc = crowd(50, Detail::default());
    let tl = &doc.timeline;
    let stage = Stage::for_document(&doc);
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let mut g = c.benchmark_group("skin");
    g.sample_size(15).measurement_time(Duration::from_secs(10));

    let mut gpu = gpu();
    gpu.set_custom_meshes(tl.scene().meshes()).unwrap();
    let mut framer = Framer::new();
    let mut frame = 0u32;
    g.bench_function("50 creatures, skinned, 1280x720", |b| {
        b.iter(|| {
            frame = (frame + 1) % tl.length();
            let params = framer.at(tl, &stage, frame, Interpolation::Cubic, aspect);
            gpu.render(&params, frame as u64, &mut |_, _| {}).unwrap();
        })
    });
    // The same meshes in their bind pose, each where its creature stands,
    // drawn by model matrices alone.
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Cubic);
    let skinned: Vec<Draw> = framer
        .at(tl, &stage, 0, Interpolation::Cubic, aspect)
        .draws
        .to_vec();
    let bodies: Vec<usize> = (0..tl.scene().len())
        .filter(|&n| pose.skin_of(n).is_some())
        .collect();
    let rigid: Vec<Draw> = skinned
        .iter()
        .zip(&bodies)
        .map(|(d, &n)| {
            let inbetween::common::material::ShapeRef::Custom(c) = d.mesh else {
                unreachable!("every draw is a creature's body")
            };
            let stands = pose.world(tl.scene().nodes()[n].parent.unwrap());
            Draw {
                model: stands * tl.scene().meshes()[c as usize].placement,
                skin: None,
                ..*d
            }
        })
        .collect();
    g.bench_function("50 creatures, rigid, 1280x720", |b| {
        b.iter(|| {
            frame = (frame + 1) % tl.length();
            let params = framer.at(tl, &stage, frame, Interpolation::Cubic, aspect);
            // Moved by a hair each frame, so that the shadow map is drawn
            // anew every frame, as it is for the skinned creatures.
            let nudge = Mat4::from_translation(glam::Vec3::splat(frame as f32 * 1e-5));
            let moved: Vec<Draw> = rigid
                .iter()
                .map(|d| Draw {
                    model: nudge * d.model,
                    ..*d
                })
                .collect();
            let rigid = inbetween::render::FrameParams {
                draws: &moved,
                joints: &[] as &[Mat4],
                ..params
            };
            gpu.render(&rigid, frame as u64, &mut |_, _| {}).unwrap();
        })
    });
    gpu.flush(&mut |_, _| {}).unwrap();

    g.bench_function("pose 50 skeletons (joints, boxes)", |b| {
        b.iter(|| {
            frame = (frame + 1) % tl.length();
            pose.update(tl, frame, Interpolation::Cubic);
        })
    });
    g.bench_function("CPU skinning of 198,500 vertices", |b| {
        b.iter(|| {
            bodies
                .iter()
                .map(|&n| pose.deformed(n).unwrap().len())
                .sum::<usize>()
        })
    });
    g.finish();
}

fn import(c: &mut Criterion) {
    let doc = crowd(25, Detail::default());
    let dir = std::env::temp_dir().join("inbetween-bench-skin");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("crowd.glb");
    gltf::save(&doc, &path, Interpolation::Linear).unwrap();
    let vertices: usize = doc
        .timeline
        .scene()
        .meshes()
        .iter()
        .map(|m| m.geometry.vertices.len())
        .sum();
    let mut g = c.benchmark_group("skin");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function(
        format!("import a skinned .glb of {vertices} vertices"),
        |b| b.iter(|| gltf::import(&path, &gltf::Options::default()).unwrap()),
    );
    g.finish();
}

criterion_group!(benches, frames, import);
criterion_main!(benches);
