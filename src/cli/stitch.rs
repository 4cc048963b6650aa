//! `inbetween stitch DIR --video OUT`: the PNG frames of a render, from all
//! its shards, joined into one video or GIF. Fails with the list of frames
//! that are missing, before encoding anything.
//!
//! `render --out DIR` leaves `DIR/frames.json` (the whole range, the size,
//! the fps), so stitch knows which frames to expect even when the last
//! shards never ran.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, Result, bail};
use clap::{Args, ValueEnum};
use serde::{Deserialize, Serialize};

use super::{FrameRange, InterpArg, progress_bar};
use crate::sink::{Spec, Target, frame_path, png};

#[derive(Args, Debug)]
pub struct StitchArgs {
    /// The folder of frame_NNNNN.png files (the --out of render).
    pub dir: PathBuf,
    /// The video to write: .mp4 (H.264), .webm (VP9) or .gif.
    #[arg(long, value_name = "FILE")]
    pub video: PathBuf,
    /// Frames to join (default: the range DIR/frames.json names, else every frame there).
    #[arg(long, value_name = "A..B")]
    pub frames: Option<FrameRange>,
    /// Frames per second (default: from DIR/frames.json).
    #[arg(long, value_name = "FPS")]
    pub fps: Option<f32>,
}

/// `DIR/frames.json`: what a folder of frames is a render of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub first: u32,
    pub last: u32,
    pub width: u32,
    pub height: u32,
    pub fps: f32,
    pub interp: String,
}

impl Manifest {
    pub fn new(whole: FrameRange, spec: Spec, interp: InterpArg) -> Manifest {
        let interp = interp
            .to_possible_value()
            .map_or_else(String::new, |v| v.get_name().to_string());
        Manifest {
            first: whole.first,
            last: whole.last,
            width: spec.width,
            height: spec.height,
            fps: spec.fps,
            interp,
        }
    }

    pub fn path(dir: &Path) -> PathBuf {
        dir.join("frames.json")
    }

    pub fn load(dir: &Path) -> Result<Option<Manifest>> {
        let path = Manifest::path(dir);
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .with_context(|| format!("{} is not a frames manifest", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }

    fn describe(&self) -> String {
        format!(
            "frames {}..{} at {}x{}, {} fps, {}",
            self.first, self.last, self.width, self.height, self.fps, self.interp
        )
    }

    /// Writes the manifest into `dir`. With `resume`, a different one there
    /// is an error: the frames there are of another render. Every shard of
    /// a render writes the same bytes, so shards racing is harmless.
    pub fn record(&self, dir: &Path, resume: bool) -> Result<()> {
        let there = Manifest::load(dir)?;
        if there.as_ref() == Some(self) {
            return Ok(());
        }
        if let (true, Some(old)) = (resume, &there) {
            bail!(
                "--resume: {} holds {}, but this render is {}; use another folder, or render \
                 without --resume to replace them",
                dir.display(),
                old.describe(),
                self.describe()
            );
        }
        let text = serde_json::to_string_pretty(self).expect("JSON") + "\n";
        let path = Manifest::path(dir);
        let written = crate::common::atomic_file::write_atomically(&path, |f| {
            std::io::Write::write_all(f, text.as_bytes())
        });
        match written {
            Ok(()) => Ok(()),
            // Another shard wrote the same at the same moment.
            Err(_) if Manifest::load(dir).ok().flatten().as_ref() == Some(self) => Ok(()),
            Err(e) => Err(e).with_context(|| format!("writing {}", path.display())),
        }
    }
}

pub fn run(args: StitchArgs) -> Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        bail!("{} is not a folder of frames", dir.display());
    }
    let manifest = Manifest::load(dir)?;
    let target = Target::video(&args.video)?;
    let range = match (args.frames, &manifest) {
        (Some(r), _) => r,
        (None, Some(m)) => FrameRange {
            first: m.first,
            last: m.last,
        },
        (None, None) => {
            let present = frames_in(dir)?;
            match (present.first(), present.last()) {
                (Some(&first), Some(&last)) => FrameRange { first, last },
                _ => bail!("{} holds no frame_NNNNN.png files", dir.display()),
            }
        }
    };
    let Some(fps) = args.fps.or(manifest.as_ref().map(|m| m.fps)) else {
        bail!(
            "{} has no frames.json (which `inbetween render --out` writes): pass --fps",
            Manifest::path(dir).display()
        );
    };
    if !(fps.is_finite() && fps > 0.0) {
        bail!("--fps {fps}: frames per second must be above 0");
    }
    let missing: Vec<u32> = range
        .frames()
        .filter(|&f| !frame_path(dir, f).exists())
        .collect();
    if !missing.is_empty() {
        bail!(
            "{} is missing {} of the {} frames {}..{}: {}",
            dir.display(),
            missing.len(),
            range.count(),
            range.first,
            range.last,
            runs(&missing)
        );
    }
    let first = frame_path(dir, range.first);
    let (width, height) =
        image::image_dimensions(&first).with_context(|| format!("reading {}", first.display()))?;
    let started = Instant::now();
    let mut sink = target.open(Spec { width, height, fps })?;
    let bar = progress_bar(range.count(), "stitching".into());
    for f in range.frames() {
        let path = frame_path(dir, f);
        let img = image::open(&path)
            .with_context(|| format!("reading {}", path.display()))?
            .into_rgba8();
        let (w, h) = img.dimensions();
        sink.write(f, w, h, img.as_raw())
            .with_context(|| format!("joining {}", path.display()))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let written = sink.finish()?;
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "wrote {written} at {fps} fps in {secs:.2} s ({:.1} frames/s)",
        range.count() as f64 / secs
    );
    Ok(())
}

/// Frame numbers of the frame_NNNNN.png files in `dir`, sorted.
pub fn frames_in(dir: &Path) -> Result<Vec<u32>> {
    let mut frames: Vec<u32> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .flatten()
        .filter_map(|e| png::frame_number(&e.file_name().to_string_lossy()))
        .collect();
    frames.sort_unstable();
    Ok(frames)
}

/// Sorted frame numbers as runs: `3, 7..9, 12`.
pub fn runs(frames: &[u32]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let start = frames[i];
        let mut end = start;
        while i + 1 < frames.len() && frames[i + 1] == end + 1 {
            i += 1;
            end += 1;
        }
        out.push(if end == start {
            start.to_string()
        } else {
            format!("{start}..{end}")
        });
        i += 1;
    }
    out.join(", ")
}
