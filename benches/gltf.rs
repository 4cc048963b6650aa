//! glTF export and import of generated scenes (`generate::grid`: jointed
//! arms, every shape and shader, 16 unevenly spaced keyframes) of 1,000,
//! 3,000 and 10,000 nodes, to see how each grows with the node count. The
//! target is 10,000 nodes in at most 1 s each way.
//!
//! Run: `cargo bench --bench gltf`. Export is the document to GLB bytes
//! (cubic: CUBICSPLINE tangents, the most data); import is GLB bytes to a
//! document, keyframes fitted (the glTF's own keys suffice, so this measures
//! parsing, checking and one pass of the fit over every frame).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use inbetween::anim::Interpolation;
use inbetween::formats::gltf::{self, Format, Options};
use inbetween::generate::{Spec, grid};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("gltf");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    for nodes in [1_000, 3_000, 10_000] {
        let doc = grid(&Spec {
            nodes,
            keys: 16,
            ..Spec::default()
        });
        let glb = gltf::export(&doc, Interpolation::Cubic).to_bytes(Format::Glb);
        eprintln!("{nodes} nodes: {} KiB of GLB", glb.len() >> 10);
        group.throughput(Throughput::Elements(nodes as u64));
        group.bench_with_input(BenchmarkId::new("export", nodes), &doc, |b, doc| {
            b.iter(|| black_box(gltf::export(doc, Interpolation::Cubic).to_bytes(Format::Glb)))
        });
        group.bench_with_input(BenchmarkId::new("import", nodes), &glb, |b, glb| {
            b.iter(|| {
                black_box(
                    gltf::import_bytes(glb, Path::new("bench.glb"), &Options::default())
                        .expect("imports"),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
