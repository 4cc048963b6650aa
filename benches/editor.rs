//! The editor's costs: picking under the cursor in a 1,000-node scene, the
//! panel's CPU time a frame with the demo and with a 5,000-node tree, and
//! what an undo step holds, for the demo and a 10,000-node document.
//! `cargo bench --bench editor`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use inbetween::anim::{Document, Interpolation, Pose, Transform};
use inbetween::app::editor::{Command, Edit, Editor};
use inbetween::app::ui::{PanelState, panel as ui_panel};
use inbetween::generate::{Spec, grid};
use inbetween::view::pick::{Ray, pick};
use inbetween::view::stage::Stage;

fn picking(c: &mut Criterion) {
    let doc = grid(&Spec::default());
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 30, Interpolation::Cubic);
    let aspect = 16.0 / 9.0;
    let camera = Stage::for_document(&doc).still_camera(aspect);
    // The cursor over the centres of 16 meshes spread through the scene:
    // every ray hits, the costly case (box tests, then triangles).
    let clip = camera.proj(aspect) * camera.view();
    let rays: Vec<Ray> = (0..16)
        .map(|i| {
            let node = i * (tl.scene().len() / 16) + 1;
            let ndc = clip.project_point3(pose.world(node).w_axis.truncate());
            Ray::through(&camera, aspect, Vec2::new(ndc.x, ndc.y))
        })
        .collect();
    let hits = rays.iter().filter(|r| pick(&pose, r).is_some()).count();
    eprintln!(
        "picking: 1,000 nodes, {hits} of {} rays hit a mesh",
        rays.len()
    );
    let mut i = 0;
    c.bench_function("pick under the cursor, 1,000 nodes", |b| {
        b.iter(|| {
            i = (i + 1) % rays.len();
            black_box(pick(&pose, &rays[i]))
        })
    });
}

/// One frame of the panel as the window runs it (egui's layout of every
/// panel, then tessellation), at 1600x900, a node in the middle of the tree
/// selected: the CPU the window spends on its UI, without the renderer.
fn panel(c: &mut Criterion) {
    let demo = inbetween::anim::Document::demo();
    let big = grid(&Spec {
        nodes: 5_000,
        ..Spec::default()
    });
    let mut g = c.benchmark_group("panel, one frame at 1600x900");
    for (name, doc) in [("demo", demo), ("5,000-node tree", big)] {
        let nodes = doc.timeline.scene().len();
        let mut editor = Editor::new(doc, None, 16.0 / 9.0);
        editor.apply(Command::Select(Some(nodes / 2)));
        let ctx = egui::Context::default();
        let mut state = PanelState::default();
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1600.0, 900.0),
            )),
            ..Default::default()
        };
        // The first frames lay out fonts and settle the panels' sizes.
        let mut triangles = 0;
        for _ in 0..3 {
            let full = ctx.run_ui(input(), |ui| {
                ui_panel(ui, &editor, &mut state);
            });
            let meshes = ctx.tessellate(full.shapes, full.pixels_per_point);
            triangles = meshes
                .iter()
                .map(|m| match &m.primitive {
                    egui::epaint::Primitive::Mesh(m) => m.indices.len() / 3,
                    egui::epaint::Primitive::Callback(_) => 0,
                })
                .sum::<usize>();
        }
        eprintln!("panel, {name} ({nodes} nodes): {triangles} triangles a frame");
        g.bench_function(name, |b| {
            b.iter(|| {
                let full = ctx.run_ui(input(), |ui| {
                    black_box(ui_panel(ui, &editor, &mut state));
                });
                black_box(ctx.tessellate(full.shapes, full.pixels_per_point))
            })
        });
    }
    g.finish();
}

/// One frame of the graph editor alone (its layout, painting and
/// tessellation) at 1600x260, showing a node with 1,000 keys over 10,000
/// frames: nine channels, each curve sampled once a point and 1,000 key
/// points (of which the framed view shows all).
fn graph(c: &mut Criterion) {
    use inbetween::anim::{Scene, Timeline};
    use inbetween::app::ui::graph::{GraphState, graph_editor};
    let mut scene = Scene::new();
    scene.add("n", None, None).unwrap();
    let key = |k: u32| {
        let x = k as f32;
        Transform {
            translation: Vec3::new((x * 0.37).sin(), (x * 0.11).cos() * 2.0, x * 0.001),
            rotation_deg: Vec3::new((x * 7.0) % 360.0, (x * 0.13).sin() * 80.0, x * 0.5),
            scale: Vec3::splat(1.0 + 0.3 * (x * 0.05).sin()),
        }
    };
    let mut tl = Timeline::new(scene, vec![key(0)]).unwrap();
    for k in 1..1000 {
        tl.set_keyframe(k * 10, vec![key(k)]).unwrap();
    }
    let mut doc = Document::new_scene();
    doc.timeline = tl;
    let mut editor = Editor::new(doc, None, 16.0 / 9.0);
    editor.apply(Command::Select(Some(0)));
    editor.apply(Command::SetInterpolation(Interpolation::Cubic));
    let ctx = egui::Context::default();
    let mut state = GraphState::default();
    let input = || egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1600.0, 260.0),
        )),
        ..Default::default()
    };
    let mut frame = || {
        let full = ctx.run_ui(input(), |ui| {
            let mut out = Vec::new();
            graph_editor(ui, &editor, &mut state, &mut out);
            black_box(out);
        });
        ctx.tessellate(full.shapes, full.pixels_per_point)
    };
    for _ in 0..3 {
        frame();
    }
    let triangles: usize = frame()
        .iter()
        .map(|m| match &m.primitive {
            egui::epaint::Primitive::Mesh(m) => m.indices.len() / 3,
            egui::epaint::Primitive::Callback(_) => 0,
        })
        .sum();
    eprintln!("graph editor, 1,000 keys: {triangles} triangles a frame");
    c.bench_function("graph editor, one frame, 9 channels x 1,000 keys", |b| {
        b.iter(|| black_box(frame()))
    });
}

/// One IK solve of a 10-joint chain (CCD), a link a unit long each, bent,
/// toward a reachable target off to the side; and the analytic two-bone.
fn ik(c: &mut Criterion) {
    use inbetween::anim::ik::{Chain, solve};
    let link = |y: f32, z: f32| Transform {
        translation: Vec3::new(0.0, y, 0.0),
        rotation_deg: Vec3::new(8.0, 3.0, z),
        scale: Vec3::ONE,
    };
    let chain = |n: usize| Chain {
        parent_world: glam::Affine3A::IDENTITY,
        joints: (0..n)
            .map(|i| link(if i == 0 { 0.0 } else { 1.0 }, 6.0))
            .collect(),
        end: link(1.0, 0.0),
    };
    let (ten, two) = (chain(10), chain(2));
    let far = Vec3::new(4.0, 6.0, 2.0);
    let near = Vec3::new(0.6, 1.2, 0.5);
    c.bench_function("ik solve, 10-joint chain (CCD)", |b| {
        b.iter(|| black_box(solve(&ten, black_box(far))))
    });
    c.bench_function("ik solve, two-bone (analytic)", |b| {
        b.iter(|| black_box(solve(&two, black_box(near))))
    });
}

/// Bytes the history holds after one edit of each kind, one at a time.
fn undo_memory(name: &str, doc: Document) {
    let nodes = doc.timeline.scene().len();
    let mid = doc.timeline.frames()[1];
    let cases: Vec<(&str, Vec<Command>)> = vec![
        (
            "drag a node (unkeyed)",
            vec![Command::Edit(Edit::SetTransform {
                node: nodes / 2,
                transform: Transform {
                    translation: Vec3::ONE,
                    ..Transform::default()
                },
            })],
        ),
        (
            "Keyframe it",
            vec![
                Command::JumpTo(mid),
                Command::Edit(Edit::SetTransform {
                    node: nodes / 2,
                    transform: Transform::default(),
                }),
                Command::Edit(Edit::KeyframeIt),
            ],
        ),
        (
            "change a shader parameter",
            vec![Command::Edit(Edit::SetShader {
                node: 0,
                shader: inbetween::common::material::Shader::Plasma,
            })],
        ),
        (
            "rename a node",
            vec![Command::Edit(Edit::RenameNode {
                node: 0,
                name: "renamed".into(),
            })],
        ),
        (
            "delete a leaf node",
            vec![Command::Edit(Edit::DeleteNode(nodes - 1))],
        ),
    ];
    for (what, commands) in cases {
        let mut e = Editor::new(doc.clone(), None, 16.0 / 9.0);
        for c in commands {
            e.apply(c);
            e.apply(Command::EndGesture);
        }
        let (steps, _, bytes) = e.history().usage();
        let per = bytes / steps.max(1);
        eprintln!(
            "undo memory, {name} ({nodes} nodes): {what}: {steps} step(s), {per} bytes per step"
        );
    }
}

fn history(_c: &mut Criterion) {
    let demo = inbetween::anim::Document::demo();
    undo_memory("demo", demo);
    undo_memory(
        "generated",
        grid(&Spec {
            nodes: 10_000,
            ..Spec::default()
        }),
    );
}

criterion_group!(benches, picking, panel, graph, ik, history);
criterion_main!(benches);
