//! Importing motion capture: a BVH file of 10,000 frames and 60 joints (a
//! root with six channels, 59 joints with three, every one moving at every
//! frame: 1.83 million values, 18 MiB of text), read, parsed and keyed, as
//! `inbetween walk.bvh` opens it. Target: at most 0.5 s.
//!
//! Run: `cargo bench --bench bvh`. The file is written into the target
//! folder first.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use inbetween::formats::gltf::Options;
use inbetween::formats::open;

const FRAMES: usize = 10_000;
const JOINTS: usize = 60;

/// Five limbs of twelve joints under the root's first: each joint one unit
/// from its parent, all with `Zrotation Xrotation Yrotation`.
fn bvh_text() -> String {
    let mut t = String::from("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n");
    t.push_str("  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    let mut depth = 0;
    for j in 1..JOINTS {
        if (j - 1) % 12 == 0 && j > 1 {
            for _ in 0..depth {
                t.push_str("}\n");
            }
            depth = 0;
        }
        writeln!(
            t,
            "JOINT limb{}_{}\n{{\n  OFFSET 0 1 0",
            (j - 1) / 12,
            (j - 1) % 12
        )
        .unwrap();
        t.push_str("  CHANNELS 3 Zrotation Xrotation Yrotation\n");
        depth += 1;
    }
    t.push_str("End Site\n{\n  OFFSET 0 1 0\n}\n");
    for _ in 0..=depth {
        t.push_str("}\n");
    }
    writeln!(t, "MOTION\nFrames: {FRAMES}\nFrame Time: 0.008333").unwrap();
    for f in 0..FRAMES {
        let s = f as f64 / 120.0;
        write!(t, "{:.6} {:.6} {:.6}", s, 0.1 * (3.0 * s).sin(), 0.0).unwrap();
        for j in 0..JOINTS {
            for axis in 0..3 {
                let a = 40.0 * (s * (1.0 + 0.1 * j as f64) + axis as f64).sin();
                write!(t, " {a:.6}").unwrap();
            }
        }
        t.push('\n');
    }
    t
}

fn import(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench-10000x60.bvh");
    let text = bvh_text();
    std::fs::write(&path, &text).unwrap();
    eprintln!(
        "{}: {:.1} MiB",
        path.display(),
        text.len() as f64 / (1 << 20) as f64
    );
    let mut g = c.benchmark_group("bvh import");
    g.throughput(Throughput::Elements((FRAMES * JOINTS) as u64));
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("10000 frames x 60 joints", |b| {
        b.iter(|| {
            let im = open::import(black_box(&path), &Options::default()).unwrap();
            assert_eq!(im.document.timeline.length() as usize, FRAMES);
            black_box(im)
        })
    });
    g.finish();
}

criterion_group!(benches, import);
criterion_main!(benches);
