//! Sampling a 10,000-node scene (depth >= 8, 16 keyframes) to world matrices,
//! linear and cubic, against a straightforward reference built on glam's
//! `Quat::slerp` and full 4x4 matrices.
//!
//! Also the smooth rotation mode (squad) beside slerp, and squad's cost on
//! the first frame of a segment, where it makes the control quaternions.
//!
//! And the strip track: two clips crossfading beside one clip alone.
//!
//! Run: `cargo bench --bench sample`. Figures are per sampled frame; divide by
//! 10,000 for the cost per node.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Mat4, Quat, Vec3};
use inbetween::anim::strips::{Sequence, parse_strips};
use inbetween::anim::{
    Document, FIRST_CLIP, Interpolation, Pose, RotationCurve, Scene, Timeline, Transform,
};

const NODES: usize = 10_000;
const KEYS: u32 = 16;
const MAX_DEPTH: usize = 12;

/// A small deterministic generator, so every run benchmarks the same scene.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

fn scene() -> Timeline {
    let mut rng = Lcg(42);
    let mut scene = Scene::new();
    let mut path: Vec<usize> = Vec::new(); // ancestors of the next node
    for i in 0..NODES {
        // go deeper, stay, or climb back up: a bushy tree that reaches MAX_DEPTH
        let r = rng.next();
        if r < 0.45 && path.len() < MAX_DEPTH {
            if i > 0 {
                path.push(i - 1);
            }
        } else if r > 0.75 {
            let up = 1 + (rng.next() * 3.0) as usize;
            path.truncate(path.len().saturating_sub(up));
        }
        scene
            .add(&format!("n{i}"), path.last().copied(), None)
            .unwrap();
    }
    let depth = (0..NODES).map(|i| scene.depth(i)).max().unwrap();
    assert!(depth >= 8, "depth {depth}");
    eprintln!("scene: {NODES} nodes, depth {depth}, {KEYS} keyframes");
    let key = |rng: &mut Lcg| -> Vec<Transform> {
        (0..NODES)
            .map(|_| Transform {
                translation: Vec3::new(
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                ),
                rotation_deg: Vec3::new(
                    rng.range(-80.0, 80.0),
                    rng.range(-80.0, 80.0),
                    rng.range(-80.0, 80.0),
                ),
                scale: Vec3::splat(rng.range(0.5, 1.5)),
            })
            .collect()
    };
    let mut tl = Timeline::new(scene, key(&mut rng)).unwrap();
    let mut frame = 0;
    for k in 1..KEYS {
        frame += 5 + (k * 7) % 11; // uneven spacing
        tl.set_keyframe(frame, key(&mut rng)).unwrap();
    }
    tl
}

/// The straightforward way: per node, look up the four keys, Catmull-Rom by the
/// matrix form, glam's slerp, Mat4 compose, parent * local.
fn reference(tl: &Timeline, frame: u32, cubic: bool, out: &mut Vec<Mat4>) {
    let frames = tl.frames();
    let i2 = frames.iter().position(|&f| f > frame).unwrap();
    let i1 = i2 - 1;
    let i0 = i1.saturating_sub(1);
    let i3 = (i2 + 1).min(frames.len() - 1);
    let t = (frame - frames[i1]) as f32 / (frames[i2] - frames[i1]) as f32;
    let keys = [i0, i1, i2, i3].map(|i| tl.keyframe(frames[i]).unwrap().transforms().unwrap());
    out.clear();
    for (n, node) in tl.scene().nodes().iter().enumerate() {
        let p = |f: fn(&Transform) -> Vec3| -> Vec3 {
            let [a, b, c, d] = keys.map(|k| f(&k[n]));
            if cubic {
                let (t2, t3) = (t * t, t * t * t);
                0.5 * ((2.0 * b)
                    + (-a + c) * t
                    + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2
                    + (-a + 3.0 * b - 3.0 * c + d) * t3)
            } else {
                b.lerp(c, t)
            }
        };
        let translation = p(|k| k.translation);
        let scale = p(|k| k.scale);
        let q: Quat = keys[1][n].rotation().slerp(keys[2][n].rotation(), t);
        let local = Mat4::from_scale_rotation_translation(scale, q, translation);
        let world = match node.parent {
            Some(p) => out[p] * local,
            None => local,
        };
        out.push(world);
    }
}

fn bench(c: &mut Criterion) {
    let tl = scene();
    let frames = tl.frames();
    let frame = (frames[7] + frames[8]) / 2; // between keyframes
    let mut g = c.benchmark_group("sample 10k nodes");
    g.throughput(Throughput::Elements(NODES as u64));
    let mut pose = Pose::new(tl.scene());
    let mut squad = tl.clone();
    squad.set_rotation_curve(RotationCurve::Squad);
    for (name, tl, mode) in [
        ("linear", &tl, Interpolation::Linear),
        ("cubic", &tl, Interpolation::Cubic),
        (
            "cubic, smooth rotations (squad)",
            &squad,
            Interpolation::Cubic,
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                pose.update(tl, black_box(frame), mode);
                black_box(pose.world(NODES - 1))
            })
        });
    }
    // Keys per node: the same keys with every node keyed at its own frames
    // (each keyframe after 0 drops every other node, in turn), sampled
    // node by node among its own keys.
    let mut sparse = tl.clone();
    for (k, &f) in frames.iter().enumerate().skip(1) {
        let drop: Vec<usize> = (0..NODES).filter(|n| (n + k) % 2 == 0).collect();
        sparse.unkey_nodes(f, &drop).unwrap();
    }
    assert!(sparse.has_partial_keys());
    let sframes = sparse.frames().to_vec();
    let sframe = (sframes[7] + sframes[8]) / 2;
    for (name, mode) in [
        ("keys per node, linear", Interpolation::Linear),
        ("keys per node, cubic", Interpolation::Cubic),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                pose.update(&sparse, black_box(sframe), mode);
                black_box(pose.world(NODES - 1))
            })
        });
    }
    // A new segment: squad's controls for all 10,000 nodes, then the frame.
    g.bench_function("cubic, squad, first frame of a segment", |b| {
        let next = (frames[8] + frames[9]) / 2;
        let mut at = 0;
        b.iter(|| {
            at ^= 1;
            pose.update(&squad, black_box([frame, next][at]), Interpolation::Cubic);
            black_box(pose.world(NODES - 1))
        })
    });
    let mut out = Vec::with_capacity(NODES);
    for (name, cubic) in [
        ("reference linear (glam slerp)", false),
        ("reference cubic (glam slerp)", true),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                reference(&tl, black_box(frame), cubic, &mut out);
                black_box(*out.last().unwrap())
            })
        });
    }
    g.finish();
    strips(&tl);
}

/// The strip track: two clips of the 10,000 nodes crossfading (the second
/// a copy of the first, played 25 frames behind), sampled mid-fade, beside
/// one clip sampled alone at the same frame; both between keys.
fn strips(tl: &Timeline) {
    let mut c = Criterion::default().configure_from_args();
    let mut doc = Document::from(tl.clone());
    doc.new_clip("b", true).unwrap();
    let frame = (tl.frames()[7] + tl.frames()[8]) / 2;
    let spec = format!("{FIRST_CLIP}@0,b@{}+50", frame - 25);
    let seq = Sequence::new(&doc.timeline, &doc.clips, parse_strips(&spec).unwrap()).unwrap();
    let mut g = c.benchmark_group("strips 10k nodes");
    g.throughput(Throughput::Elements(NODES as u64));
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        g.bench_function(format!("one clip, {mode:?}"), |b| {
            b.iter(|| black_box(tl.sample(black_box(frame), mode)))
        });
        g.bench_function(format!("two clips crossfading, {mode:?}"), |b| {
            b.iter(|| black_box(seq.sample(black_box(frame), mode)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
