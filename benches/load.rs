//! Loading a keyframe file and posing one frame of it, as opening a file
//! does before its first picture: generated scenes (`inbetween generate`:
//! jointed arms five nodes deep, every shader, two keyframes) of 10,000,
//! 100,000 and 1,000,000 nodes; and one node with 100,000 keyframes, so that
//! the cost of the keyframe count shows too. Target: 100,000 nodes in 1 s.
//!
//! Run: `cargo bench --bench load`. The files are written (through
//! `keyframe::save`) into the target folder first; the 1,000,000-node one is
//! about 730 MiB, and loading it takes a few GiB of memory.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use inbetween::anim::{Document, Interpolation, Pose, Scene, Timeline, Transform};
use inbetween::formats::keyframe;
use inbetween::generate::{Spec, grid};

/// Writes `doc` to `name` under the target folder and returns the path.
fn written(name: &str, doc: Document) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    keyframe::save(&doc, &path).expect("write the benchmark file");
    let mib = std::fs::metadata(&path).unwrap().len() as f64 / (1 << 20) as f64;
    eprintln!("{name}: {mib:.1} MiB");
    path
}

/// Loads and poses a frame between the first two keyframes.
fn load_and_pose(path: &Path) -> Pose {
    let doc = keyframe::load(path).expect("load");
    let tl = &doc.timeline;
    let frame = tl.frames().get(1).map_or(0, |f| f / 2);
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, frame, Interpolation::Cubic);
    pose
}

fn load(c: &mut Criterion) {
    let mut g = c.benchmark_group("load and pose one frame");
    for nodes in [10_000, 100_000, 1_000_000] {
        let path = written(
            &format!("load-{nodes}.json"),
            grid(&Spec {
                nodes,
                keys: 2,
                ..Spec::default()
            }),
        );
        g.throughput(Throughput::Elements(nodes as u64));
        let (samples, secs) = if nodes >= 1_000_000 {
            (10, 60)
        } else {
            (10, 10)
        };
        g.sample_size(samples)
            .measurement_time(Duration::from_secs(secs));
        g.bench_function(format!("{nodes} nodes"), |b| {
            b.iter(|| black_box(load_and_pose(black_box(&path))))
        });
        let _ = std::fs::remove_file(&path);
    }

    // One node, many keyframes.
    let keys = 100_000;
    let mut scene = Scene::new();
    scene.add("n", None, None).unwrap();
    let mut tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
    for f in 1..keys {
        let t = Transform {
            translation: glam::Vec3::splat(f as f32),
            ..Transform::default()
        };
        tl.set_keyframe(f, vec![t]).unwrap();
    }
    let doc = Document::from(tl);
    let path = written("load-keys.json", doc);
    g.throughput(Throughput::Elements(keys as u64));
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function(format!("1 node, {keys} keyframes"), |b| {
        b.iter(|| black_box(load_and_pose(black_box(&path))))
    });
    let _ = std::fs::remove_file(&path);
    g.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
