//! The renderer on whatever Vulkan device is there (lavapipe on the build
//! machine), without validation. `cargo bench --bench render`.
//!
//! - demo at 1280x720: frames per second of rendering (three frames in flight);
//! - the same geometry with every mesh on fire, and on the default shader;
//! - frame dumps at 640x360 and 1280x720: render + PNG against render only;
//! - 1,000 nodes: CPU time to record and submit one frame's draws;
//! - start-up: instance, device, meshes, noise volume, pipelines, first frame;
//!   and the noise volume on its own.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use inbetween::anim::Document;
use inbetween::anim::{Interpolation, Mesh, Scene, Timeline, Transform};
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::render::ContextOptions;
use inbetween::render::headless::Headless;
use inbetween::sink::{Spec, Target};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;

const IN_FLIGHT: usize = 3;

fn demo() -> Document {
    inbetween::anim::Document::demo()
}

fn gpu(width: u32, height: u32) -> Headless {
    Headless::new(&ContextOptions::default(), width, height, IN_FLIGHT).expect("a Vulkan device")
}

/// The demo with every mesh's shader replaced.
fn all(shader: Shader) -> Document {
    let mut a = demo();
    let meshes: Vec<(usize, Mesh)> = a
        .timeline
        .scene()
        .nodes()
        .iter()
        .enumerate()
        .filter_map(|(i, n)| n.mesh.map(|m| (i, m)))
        .collect();
    for (i, m) in meshes {
        a.timeline.set_mesh(
            i,
            Some(Mesh {
                shape: m.shape,
                material: Material::new(shader),
            }),
        );
    }
    a
}

/// Renders frames of `anim` round and round; `on_frame` sees each finished one.
fn bench_frames(
    c: &mut Criterion,
    group: &str,
    name: &str,
    anim: &Document,
    size: (u32, u32),
    mut on_frame: impl FnMut(u64, &[u8]),
) {
    let mut g = c.benchmark_group(group);
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    let mut gpu = gpu(size.0, size.1);
    let stage = Stage::for_document(anim);
    let aspect = size.0 as f32 / size.1 as f32;
    let mut framer = Framer::new();
    let tl = &anim.timeline;
    let mut frame = 0u32;
    g.bench_function(name, |b| {
        b.iter(|| {
            frame = (frame + 1) % tl.length();
            let params = framer.at(tl, &stage, frame, Interpolation::Cubic, aspect);
            gpu.render(&params, frame as u64, &mut on_frame).unwrap();
        })
    });
    gpu.flush(&mut on_frame).unwrap();
    g.finish();
}

fn rendering(c: &mut Criterion) {
    bench_frames(
        c,
        "render 1280x720",
        "demo",
        &demo(),
        (1280, 720),
        |_, _| {},
    );
    bench_frames(
        c,
        "render 1280x720",
        "demo geometry, all lambert",
        &all(Shader::Lambert),
        (1280, 720),
        |_, _| {},
    );
    // glTF's metallic-roughness material against lambert on the same
    // geometry: issue 29 asks for at most 1.2x.
    bench_frames(
        c,
        "render 1280x720",
        "demo geometry, all pbr",
        &all(Shader::Pbr),
        (1280, 720),
        |_, _| {},
    );
    bench_frames(
        c,
        "render 1280x720",
        "demo geometry, all fire",
        &all(Shader::Fire),
        (1280, 720),
        |_, _| {},
    );
}

fn dumps(c: &mut Criterion) {
    let anim = demo();
    for (w, h) in [(640, 360), (1280, 720)] {
        let group = format!("dump {w}x{h}");
        bench_frames(c, &group, "render only", &anim, (w, h), |_, _| {});
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bench-dump-{w}x{h}"));
        let spec = Spec {
            width: w,
            height: h,
            fps: anim.timeline.fps(),
        };
        let mut sink = Target::Frames(dir).open(spec).unwrap();
        bench_frames(c, &group, "render + PNG", &anim, (w, h), |tag, px| {
            sink.write(tag as u32, w, h, px).unwrap();
        });
        sink.finish().unwrap();
    }
}

/// 1,000 cubes on a grid, every one its own node with its own push constant.
fn thousand_nodes() -> Document {
    let mut scene = Scene::new();
    let mesh = Mesh {
        shape: Shape::Cube.into(),
        material: Material::new(Shader::Lambert),
    };
    let root = scene.add("grid", None, None).unwrap();
    let mut keys = vec![Transform::default()];
    for i in 0..999 {
        scene
            .add(&format!("cube {i}"), Some(root), Some(mesh))
            .unwrap();
        keys.push(Transform {
            translation: Vec3::new((i % 10) as f32, ((i / 10) % 10) as f32, (i / 100) as f32) * 2.5,
            scale: Vec3::splat(0.8),
            ..Transform::default()
        });
    }
    let mut tl = Timeline::new(scene, keys.clone()).unwrap();
    keys[0].rotation_deg = Vec3::new(0.0, 90.0, 0.0);
    tl.set_keyframe(60, keys).unwrap();
    Document::from(tl)
}

fn record(c: &mut Criterion) {
    let anim = thousand_nodes();
    let tl = &anim.timeline;
    let mut gpu = gpu(320, 180);
    let stage = Stage::for_document(&anim);
    let mut framer = Framer::new();
    let mut g = c.benchmark_group("record 1000 nodes");
    g.sample_size(30);
    let mut frame = 0u32;
    g.bench_function("pose, record and submit (CPU)", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                gpu.make_room(&mut |_, _| {}).unwrap(); // waiting for the GPU: not counted
                frame = (frame + 1) % 60;
                let start = Instant::now();
                let params = framer.at(tl, &stage, frame, Interpolation::Linear, 320.0 / 180.0);
                gpu.submit(&params, frame as u64).unwrap();
                spent += start.elapsed();
            }
            spent
        })
    });
    gpu.flush(&mut |_, _| {}).unwrap();
    g.finish();
}

fn startup(c: &mut Criterion) {
    let anim = demo();
    let mut g = c.benchmark_group("start-up");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let ctx =
        inbetween::render::Context::new(&ContextOptions::default(), None).expect("a Vulkan device");
    g.bench_function("noise volume 128^3 (compute shader)", |b| {
        b.iter(|| {
            let volume = inbetween::render::noise::volume(&ctx).unwrap();
            // SAFETY: `new` waited for its fill; nothing else ever used the volume.
            unsafe { volume.destroy(&ctx) }
        })
    });
    drop(ctx);
    g.bench_function("context, noise, pipelines, first 1280x720 frame", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                let start = Instant::now();
                let mut gpu = gpu(1280, 720);
                let stage = Stage::for_document(&anim);
                let mut framer = Framer::new();
                let px = gpu
                    .still(&framer.at(&anim.timeline, &stage, 0, Interpolation::Linear, 16.0 / 9.0))
                    .unwrap();
                spent += start.elapsed();
                black_box(px);
            }
            spent
        })
    });
    g.finish();
}

criterion_group!(benches, startup, record, rendering, dumps);
criterion_main!(benches);
