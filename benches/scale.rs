//! Big scenes at 1280x720 on whatever Vulkan device is there (lavapipe on
//! the build machine), without validation: `cargo bench --bench scale`.
//!
//! - the demo (as in benches/render.rs), the yardstick for the rest;
//! - 5,000 spheres and 5,000 cubes spread over the view (`inbetween
//!   generate`'s grid), with culling and level of detail on and off;
//! - 100 to 20,000 nodes of every shape and shader, the camera's field of
//!   view narrowed so part of the grid is outside it: cost per node;
//! - instanced draws against a draw per node with its push constants, and
//!   the 5,000 cubes merged into one mesh drawn once (the most batching
//!   could give).
//!
//! Before the measurements it prints, per scene, how many draws are
//! outside the view and how many triangles the levels of detail leave.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use inbetween::anim::{Document, Interpolation, Mesh, Scene, Timeline, Transform};
use inbetween::common::geometry;
use inbetween::common::material::{Material, Shader, Shape, ShapeRef};
use inbetween::generate::{Spec, grid};
use inbetween::render::cull::{Frustum, world_sphere};
use inbetween::render::headless::Headless;
use inbetween::render::lod::{LOD_SEGMENTS, LodView};
use inbetween::render::{ContextOptions, FrameParams, Settings};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;

const IN_FLIGHT: usize = 3;
const SIZE: (u32, u32) = (1280, 720);

fn demo() -> Document {
    inbetween::anim::Document::demo()
}

fn nodes(n: usize, shape: Option<Shape>, narrow: bool) -> Document {
    let mut doc = grid(&Spec {
        nodes: n,
        shape,
        ..Spec::default()
    });
    if narrow && let Some(c) = doc.camera.as_mut() {
        c.fov_deg = 20.0;
    }
    doc
}

/// Draws outside the view, and triangles drawn (with and without the levels
/// of detail), in frame 0: what the renderer's culling and LOD decide.
fn census(name: &str, doc: &Document, frame: &FrameParams) {
    let (w, h) = (SIZE.0 as f32, SIZE.1 as f32);
    let f = Frustum::new(frame.shot.proj * frame.shot.view);
    let lod = LodView::new(frame.shot.view, frame.shot.proj, w, h);
    let (mut outside, mut full, mut drawn) = (0, 0usize, 0usize);
    for d in frame.draws {
        let shape = match d.mesh {
            _ if d.material.shader == Shader::Flame => Shape::Cube,
            ShapeRef::Builtin(s) => s,
            ShapeRef::Custom(c) => {
                // The scene's own mesh: drawn whole (not culled here).
                let tris = doc.timeline.scene().meshes()[c as usize]
                    .geometry
                    .indices
                    .len()
                    / 3;
                (full, drawn) = (full + tris, drawn + tris);
                continue;
            }
        };
        let g = geometry::shape(shape);
        let radius = g
            .vertices
            .iter()
            .map(|v| Vec3::from(v.position).length())
            .fold(0.0, f32::max);
        let tris = g.indices.len() / 3;
        full += tris;
        let (c, r) = world_sphere(&d.model, Vec3::ZERO, radius);
        if !f.sees(c, r) {
            outside += 1;
            continue;
        }
        let level = lod.level(c, r, d.material.shader.lod_error_px(), d.mesh);
        drawn += if geometry::is_curved(shape) && level > 0 && shape != Shape::Cube {
            geometry::generate_with(shape, LOD_SEGMENTS[level])
                .indices
                .len()
                / 3
        } else {
            tris
        };
    }
    eprintln!(
        "{name}: {} draws, {outside} outside the view; {full} triangles without culling or LOD, \
         {drawn} with",
        frame.draws.len()
    );
}

/// The cubes of `doc` at frame 0 merged into one mesh of the scene, drawn by
/// one node: the same triangles and shading (lambert) in a single draw.
fn merged(doc: &Document) -> Document {
    let stage = Stage::for_document(doc);
    let mut framer = Framer::new();
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let params = framer.at(&doc.timeline, &stage, 0, Interpolation::Cubic, aspect);
    let cube = geometry::shape(Shape::Cube);
    let mut all = geometry::Geometry::default();
    for d in params.draws {
        let normal = d.model.inverse().transpose();
        let base = all.vertices.len() as u32;
        for v in &cube.vertices {
            let p = d.model.transform_point3(Vec3::from(v.position));
            let n = normal.transform_vector3(Vec3::from(v.normal)).normalize();
            all.vertex(p, n);
        }
        all.indices.extend(cube.indices.iter().map(|i| base + i));
    }
    let mut scene = Scene::new();
    let mesh = scene.add_mesh(geometry::CustomMesh::normalized("cubes", all, false));
    let lambert = Mesh {
        shape: ShapeRef::Custom(mesh),
        material: Material::new(Shader::Lambert),
    };
    scene.add("cubes", None, Some(lambert)).unwrap();
    Document {
        timeline: Timeline::new(scene, vec![Transform::default()]).unwrap(),
        camera: doc.camera,
        light: doc.light,
        sky: doc.sky,
        clips: Default::default(),
        strips: Vec::new(),
    }
}

fn bench(c: &mut Criterion, name: &str, doc: &Document, settings: Settings) {
    let mut g = c.benchmark_group("scale 1280x720");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut gpu = Headless::with_settings(
        &ContextOptions::default(),
        SIZE.0,
        SIZE.1,
        IN_FLIGHT,
        settings,
    )
    .expect("a Vulkan device");
    let stage = Stage::for_document(doc);
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let mut framer = Framer::new();
    let tl = &doc.timeline;
    census(
        name,
        doc,
        &framer.at(tl, &stage, 0, Interpolation::Cubic, aspect),
    );
    let mut frame = 0u32;
    g.bench_function(name, |b| {
        b.iter(|| {
            frame = (frame + 1) % tl.length();
            let params = framer.at(tl, &stage, frame, Interpolation::Cubic, aspect);
            gpu.render(&params, frame as u64, &mut |_, _| {}).unwrap();
        })
    });
    gpu.flush(&mut |_, _| {}).unwrap();
    g.finish();
}

fn scale(c: &mut Criterion) {
    let on = Settings::default();
    let off = Settings {
        cull: false,
        lod: false,
        instancing: false,
        ..on
    };
    bench(c, "demo", &demo(), on);
    let spheres = nodes(5000, Some(Shape::Sphere), false);
    bench(c, "5000 spheres", &spheres, on);
    bench(
        c,
        "5000 spheres, no culling, LOD or instancing",
        &spheres,
        off,
    );
    let single = Settings {
        instancing: false,
        ..on
    };
    bench(c, "5000 spheres, a draw each", &spheres, single);
    let cubes = nodes(5000, Some(Shape::Cube), false);
    bench(c, "5000 cubes", &cubes, on);
    bench(c, "5000 cubes, no culling or instancing", &cubes, off);
    bench(c, "5000 cubes, a draw each", &cubes, single);
    bench(c, "5000 cubes merged into one draw", &merged(&cubes), on);
    for n in [100, 1000, 5000, 20000] {
        bench(
            c,
            &format!("{n} nodes, part outside"),
            &nodes(n, None, true),
            on,
        );
    }
    bench(
        c,
        "20000 nodes, part outside, no culling, LOD or instancing",
        &nodes(20000, None, true),
        off,
    );
}

criterion_group!(benches, scale);
criterion_main!(benches);
