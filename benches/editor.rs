//! The editor's costs: picking under the cursor in a 1,000-node scene, and
//! what an undo step holds, for the demo and a 10,000-node document.
//! `cargo bench --bench editor`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use inbetween::anim::generate::{Spec, grid};
use inbetween::anim::{Document, Interpolation, Pose, Transform, file};
use inbetween::app::editor::{Command, Edit, Editor};
use inbetween::pick::{Ray, pick};
use inbetween::stage::Stage;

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
                shader: inbetween::material::Shader::Plasma,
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
    let demo = file::parse(inbetween::cli::DEMO, Path::new("demo")).unwrap();
    undo_memory("demo", demo);
    undo_memory(
        "generated",
        grid(&Spec {
            nodes: 10_000,
            ..Spec::default()
        }),
    );
}

criterion_group!(benches, picking, history);
criterion_main!(benches);
