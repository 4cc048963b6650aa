//! `render --video` of the demo at 1280x720 against render only, on
//! whatever Vulkan device is there (lavapipe here). `cargo bench --bench video`.
//!
//! Each measurement is end to end, as the command runs: a fresh sink (for
//! MP4 and WebM an ffmpeg process) takes the frames and is finished, so
//! ffmpeg's start and its last frames count. Criterion's figures are
//! frames per second. Then, because the load of a shared machine changes
//! from second to second, rounds of render only and render + MP4 alternate
//! and the ratio is taken per pair of rounds; their median is printed.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use inbetween::anim::{Document, Interpolation};
use inbetween::render::ContextOptions;
use inbetween::render::headless::Headless;
use inbetween::sink::{FrameSink, Spec, Target};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;

const SIZE: (u32, u32) = (1280, 720);

struct Run {
    anim: Document,
    gpu: Headless,
    stage: Stage,
    framer: Framer,
    next: u32,
}

impl Run {
    fn new() -> Run {
        let anim = inbetween::anim::Document::demo();
        let gpu =
            Headless::new(&ContextOptions::default(), SIZE.0, SIZE.1, 3).expect("a Vulkan device");
        let stage = Stage::for_document(&anim);
        Run {
            anim,
            gpu,
            stage,
            framer: Framer::new(),
            next: 0,
        }
    }

    /// Renders `n` frames into `out` (None: render only) and finishes it:
    /// the time `render` would take for them.
    fn frames(&mut self, n: u64, out: Option<&Path>) -> Duration {
        let (w, h) = SIZE;
        let tl = &self.anim.timeline;
        let spec = Spec {
            width: w,
            height: h,
            fps: tl.fps(),
        };
        let start = Instant::now();
        let mut sink: Option<Box<dyn FrameSink>> =
            out.map(|p| Target::video(p).unwrap().open(spec).unwrap());
        let mut done = |tag: u64, px: &[u8]| {
            if let Some(s) = sink.as_mut() {
                s.write(tag as u32, w, h, px).unwrap();
            }
        };
        for _ in 0..n {
            let frame = self.next;
            self.next = (self.next + 1) % tl.length();
            let params = self.framer.at(
                tl,
                &self.stage,
                frame,
                Interpolation::Linear,
                w as f32 / h as f32,
            );
            self.gpu.render(&params, frame as u64, &mut done).unwrap();
        }
        self.gpu.flush(&mut done).unwrap();
        if let Some(s) = sink {
            s.finish().unwrap();
        }
        start.elapsed()
    }
}

fn out(ext: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bench-video.{ext}"))
}

fn video(c: &mut Criterion) {
    let mut run = Run::new();
    let mut g = c.benchmark_group("render --video 1280x720");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(20))
        .throughput(Throughput::Elements(1)); // frames/s
    g.bench_function("render only", |b| b.iter_custom(|n| run.frames(n, None)));
    for ext in ["mp4", "webm"] {
        let path = out(ext);
        g.bench_function(ext, |b| b.iter_custom(|n| run.frames(n, Some(&path))));
    }
    g.finish();

    // Interleaved: render only, then MP4, five times.
    let n = 90;
    let mut ratios = Vec::new();
    for round in 1..=5 {
        let only = n as f64 / run.frames(n, None).as_secs_f64();
        let mp4 = n as f64 / run.frames(n, Some(&out("mp4"))).as_secs_f64();
        eprintln!(
            "round {round}: render only {only:.1} frames/s, render + mp4 {mp4:.1} frames/s, ratio {:.2}",
            mp4 / only
        );
        ratios.push(mp4 / only);
    }
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "render --video mp4 / render only, median of 5 interleaved rounds of {n} frames: {:.2} \
         (range {:.2} .. {:.2})",
        ratios[2], ratios[0], ratios[4]
    );
}

criterion_group!(benches, video);
criterion_main!(benches);
