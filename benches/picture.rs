//! What the picture costs, on whatever Vulkan device is there (lavapipe on
//! the build machine), without validation. `cargo bench --bench picture`.
//!
//! - the demo at 1280x720 with the first renderer's pipeline
//!   (Settings::PLAIN), with everything on, and with each feature alone;
//! - a volumetric flame filling a quarter of a 720p frame against the solid
//!   fire shader on the same box;
//! - a shader reload: compiling an edited fire.frag and swapping its pipeline.

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use inbetween::anim::{CameraSpec, Document, Interpolation, Mesh, Scene, Timeline, Transform};
use inbetween::common::frame::Fidelity;
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::render::headless::Headless;
use inbetween::render::{ContextOptions, Settings};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;

const IN_FLIGHT: usize = 3;

fn gpu(width: u32, height: u32, settings: Settings) -> Headless {
    Headless::with_settings(
        &ContextOptions::default(),
        width,
        height,
        IN_FLIGHT,
        settings,
    )
    .expect("a Vulkan device")
}

/// Renders frames of `doc` round and round.
fn bench_doc(
    c: &mut Criterion,
    group: &str,
    name: &str,
    doc: &Document,
    size: (u32, u32),
    settings: Settings,
) {
    bench_at(c, group, name, doc, size, settings, Fidelity::FULL);
}

/// [`bench_doc`] at a fidelity below the full picture (the window's
/// lowered frames).
fn bench_at(
    c: &mut Criterion,
    group: &str,
    name: &str,
    doc: &Document,
    size: (u32, u32),
    settings: Settings,
    fidelity: Fidelity,
) {
    let mut g = c.benchmark_group(group);
    g.sample_size(15).measurement_time(Duration::from_secs(8));
    let mut gpu = gpu(size.0, size.1, settings);
    gpu.set_fidelity(fidelity);
    let stage = Stage::for_document(doc);
    let aspect = size.0 as f32 / size.1 as f32;
    let mut framer = Framer::new();
    let tl = &doc.timeline;
    let mut frame = 0u32;
    // A picture drawn in bands stays for as many frames (then the next).
    let (per, mut drawn) = (fidelity.bands.max(1), 0u32);
    g.bench_function(name, |b| {
        b.iter(|| {
            if drawn % per == 0 {
                frame = (frame + 1) % tl.length();
            }
            drawn += 1;
            let params = framer.at(tl, &stage, frame, Interpolation::Cubic, aspect);
            gpu.render(&params, frame as u64, &mut |_, _| {}).unwrap();
        })
    });
    gpu.flush(&mut |_, _| {}).unwrap();
    g.finish();
}

fn features(c: &mut Criterion) {
    let demo = inbetween::anim::Document::demo();
    let plain = Settings::PLAIN;
    let cases = [
        ("first renderer (PLAIN)", plain),
        ("everything on (default)", Settings::default()),
        (
            "PLAIN + 4x MSAA",
            Settings {
                samples: 4,
                ..plain
            },
        ),
        (
            "PLAIN + HDR and tone mapping",
            Settings {
                hdr: true,
                dither: true,
                ..plain
            },
        ),
        (
            "PLAIN + shadows",
            Settings {
                shadows: true,
                ..plain
            },
        ),
        ("PLAIN + sky", Settings { sky: true, ..plain }),
        (
            "PLAIN + HDR + bloom",
            Settings {
                hdr: true,
                bloom: true,
                bloom_strength: Settings::default().bloom_strength,
                dither: true,
                ..plain
            },
        ),
    ];
    for (name, settings) in cases {
        bench_doc(c, "demo 1280x720", name, &demo, (1280, 720), settings);
    }
    // What the window's Adaptive quality draws while the picture moves.
    for scale in [0.5, 0.25] {
        let lowered = Fidelity {
            scale,
            bloom: false,
            shadows: true,
            bands: 1,
        };
        let name = format!("lowered to {scale} (no bloom)");
        let demo_size = (1280, 720);
        bench_at(
            c,
            "demo 1280x720",
            &name,
            &demo,
            demo_size,
            Settings::default(),
            lowered,
        );
    }
    // What it draws once still: the full picture in 16 bands, a band a
    // frame (the mean over the bands: 15 shown part-drawn, the last with
    // bloom and the whole tone map).
    bench_at(
        c,
        "demo 1280x720",
        "still, in 16 bands (a band a frame)",
        &demo,
        (1280, 720),
        Settings::default(),
        Fidelity::in_bands(16),
    );
}

/// One box in front of the camera, covering about a quarter of the frame.
fn one_box(shader: Shader) -> Document {
    let mut scene = Scene::new();
    scene
        .add(
            "flame",
            None,
            Some(Mesh {
                shape: Shape::Cube.into(),
                material: Material::new(shader),
            }),
        )
        .unwrap();
    let t = Transform {
        scale: Vec3::new(0.9, 1.0, 0.9),
        ..Transform::default()
    };
    let mut timeline = Timeline::new(scene, vec![t]).unwrap();
    timeline.set_length(60);
    Document {
        timeline,
        camera: Some(CameraSpec {
            eye: [0.0, 0.3, 5.6],
            target: [0.0, 0.0, 0.0],
            fov_deg: 40.0,
        }),
        light: None,
        sky: None,
        clips: Default::default(),
        strips: Vec::new(),
    }
}

fn flame(c: &mut Criterion) {
    // How much of the frame the box covers, said once.
    {
        let doc = one_box(Shader::Lambert);
        let mut g = gpu(
            1280,
            720,
            Settings {
                sky: false,
                bloom: false,
                ..Settings::default()
            },
        );
        let mut f = Framer::new();
        let px = g
            .still(&f.at(
                &doc.timeline,
                &Stage::for_document(&doc),
                0,
                Interpolation::Linear,
                16.0 / 9.0,
            ))
            .unwrap();
        let lit = px
            .chunks(4)
            .filter(|p| p[0] > 12 || p[1] > 12 || p[2] > 12)
            .count();
        eprintln!(
            "the box covers {:.1}% of the 1280x720 frame",
            lit as f32 * 100.0 / (1280.0 * 720.0)
        );
    }
    for (name, shader) in [
        ("solid fire", Shader::Fire),
        ("volumetric flame", Shader::Flame),
    ] {
        bench_doc(
            c,
            "a quarter of 1280x720",
            name,
            &one_box(shader),
            (1280, 720),
            Settings::default(),
        );
    }
}

fn reload(c: &mut Criterion) {
    let glsl = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    let file = glsl.join("fire.frag");
    let compiler = shaderc::Compiler::new().unwrap();
    let mut gpu = gpu(320, 180, Settings::default());
    let mut g = c.benchmark_group("shader reload");
    g.sample_size(10);
    g.bench_function("compile fire.frag and swap its pipeline", |b| {
        b.iter(|| {
            let (spirv, _) = inbetween::common::shader_source::compile_keeping(
                &compiler,
                &glsl,
                &file,
                "glsl/fire.frag",
                &inbetween::common::material::ShaderRegistry::builtin().declarations(Shader::Fire),
            )
            .unwrap();
            gpu.replace_material(Shader::Fire, &spirv).unwrap();
        })
    });
    g.finish();
}

criterion_group!(benches, features, flame, reload);
criterion_main!(benches);
