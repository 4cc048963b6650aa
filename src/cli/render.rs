//! `inbetween render`: headless frames to PNG files or to one video, a slice
//! of them on a render farm, resumable.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, Result, bail};
use clap::Args;

use super::shard::{self, Shard};
use super::stitch::Manifest;
use super::{FileArg, FrameRange, InterpArg, progress_bar};
use crate::anim::Document;
use crate::render::headless::Headless;
use crate::render::{ContextOptions, Settings};
use crate::sink::{FrameSink, SinkError, Spec, Target, frame_path, png};
use crate::view::framer::Framer;
use crate::view::stage::Stage;

/// Frames in flight: rendering frame n while n-1 and n-2 are read back.
pub const FRAMES_IN_FLIGHT: usize = 3;

#[derive(Args, Debug, Clone)]
pub struct GpuArgs {
    /// Enable the Khronos validation layer (with synchronization validation);
    /// any warning or error fails the command.
    #[arg(long)]
    pub validate: bool,
    /// Use the Vulkan device whose name contains this (also INBETWEEN_DEVICE).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

impl GpuArgs {
    pub fn options(&self) -> ContextOptions {
        ContextOptions {
            validate: self.validate,
            device: self.device.clone(),
        }
    }
}

/// WIDTHxHEIGHT.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: u32,
    pub height: u32,
}

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not a size like 1280x720");
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
        let (width, height) = (
            w.trim().parse::<u32>().map_err(|_| bad())?,
            h.trim().parse::<u32>().map_err(|_| bad())?,
        );
        if !(1..=8192).contains(&width) || !(1..=8192).contains(&height) {
            return Err(format!("size {width}x{height} is outside 1x1 .. 8192x8192"));
        }
        Ok(Size { width, height })
    }
}

/// How the picture is made: every feature is on by default.
#[derive(Args, Debug, Clone)]
pub struct QualityArgs {
    /// Multisample anti-aliasing samples (1 turns it off; the device's best
    /// at or below this is used).
    #[arg(long, value_name = "N", default_value_t = 4, help_heading = "Quality")]
    pub samples: u32,
    /// No shadows.
    #[arg(long, help_heading = "Quality")]
    pub no_shadows: bool,
    /// No bloom around emissive shaders.
    #[arg(long, help_heading = "Quality")]
    pub no_bloom: bool,
    /// No sky (a flat background).
    #[arg(long, help_heading = "Quality")]
    pub no_sky: bool,
    /// Render straight into 8-bit sRGB, without HDR and tone mapping (and so
    /// without bloom).
    #[arg(long, help_heading = "Quality")]
    pub no_hdr: bool,
    /// Exposure before tone mapping (2 is one stop brighter).
    #[arg(
        long,
        value_name = "X",
        default_value_t = 1.0,
        help_heading = "Quality"
    )]
    pub exposure: f32,
}

impl QualityArgs {
    pub fn settings(&self) -> Settings {
        Settings {
            samples: self.samples.max(1),
            hdr: !self.no_hdr,
            shadows: !self.no_shadows,
            bloom: !self.no_bloom && !self.no_hdr,
            sky: !self.no_sky,
            exposure: self.exposure,
            ..Settings::default()
        }
    }
}

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("output").required(true).args(["out", "video", "no_write"]))]
#[command(after_long_help = "\
Render farm: --shard K/N renders the K-th (from 0) of N contiguous slices of the \
frame range, balanced to within one frame (slice k of C frames starts at \
floor(k*C/N)). Without --shard, a Slurm array task takes its slice from \
SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (or SLURM_ARRAY_TASK_MIN/MAX), and \
a Kubernetes Indexed Job from JOB_COMPLETION_INDEX with --shards N. Every shard \
writes into the same --out folder; `inbetween stitch DIR --video OUT.mp4` joins \
them. Examples: deploy/slurm/render-array.sh, deploy/k8s/render-indexed-job.yaml.")]
pub struct RenderArgs {
    #[command(flatten)]
    pub file: FileArg,
    /// Frames to render, A..B with both ends included (default: the whole animation).
    #[arg(long, value_name = "A..B")]
    pub frames: Option<FrameRange>,
    /// Image size.
    #[arg(long, value_name = "WxH", default_value = "1280x720")]
    pub size: Size,
    /// Folder for frame_NNNNN.png files (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// One video file instead: .mp4 (H.264, through ffmpeg), .webm (VP9,
    /// through ffmpeg) or .gif (no ffmpeg), at the animation's fps.
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Interpolation for translation and scale.
    #[arg(long, value_enum, default_value = "linear")]
    pub interp: InterpArg,
    /// Render only slice K of N of the frames (K from 0, contiguous, balanced).
    #[arg(long, value_name = "K/N", conflicts_with = "shards")]
    pub shard: Option<Shard>,
    /// The number of slices when the slice index comes from the environment
    /// (JOB_COMPLETION_INDEX of a Kubernetes Indexed Job).
    #[arg(long, value_name = "N")]
    pub shards: Option<u32>,
    /// Skip frames whose frame_NNNNN.png is already there (a present frame is
    /// complete: frames are written under a temporary name and renamed).
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Render only, without encoding or writing anything (to measure the renderer).
    #[arg(long, hide = true)]
    pub no_write: bool,
    /// Print the GPU time of each pass (shadow, scene, volume, bloom, tone
    /// map), the mean over the frames rendered, from GPU timestamps.
    #[arg(long)]
    pub profile: bool,
    #[command(flatten)]
    pub quality: QualityArgs,
}

pub fn run(args: RenderArgs) -> Result<()> {
    let anim = args.file.load(args.interp.into())?;
    let tl = &anim.timeline;
    let whole = args.frames.unwrap_or(FrameRange {
        first: 0,
        last: tl.length() - 1,
    });
    let Size { width, height } = args.size;
    let spec = Spec {
        width,
        height,
        fps: tl.fps(),
    };
    if args.resume && args.out.is_none() {
        bail!("--resume skips the frames already in --out DIR: it needs --out");
    }
    let target = match (&args.out, &args.video) {
        (Some(dir), _) => Some(Target::Frames(dir.clone())),
        (None, Some(file)) => Some(Target::video(file)?),
        (None, None) => None, // --no-write
    };
    let range = frames_of_this_shard(&args, whole, target.as_ref())?;
    let sink: Option<Box<dyn FrameSink>> = match &target {
        Some(t) => Some(t.open(spec)?),
        None => None,
    };
    let todo = frames_to_render(&args, whole, spec, range, target.as_ref())?;
    if todo.is_empty() && target.is_some() {
        if let Some(s) = sink {
            s.finish()?;
        }
        eprintln!("nothing to render");
        return Ok(());
    }
    render_frames(&args, &anim, &todo, sink)
}

/// The frames this run renders of `whole`: a slice of them where `--shard`
/// (or a farm's environment) asks for one, None where the slice is empty.
fn frames_of_this_shard(
    args: &RenderArgs,
    whole: FrameRange,
    target: Option<&Target>,
) -> Result<Option<FrameRange>> {
    let choice = shard::choose(args.shard, args.shards, |k| std::env::var(k).ok())?;
    let Some(c) = &choice else {
        return Ok(Some(whole));
    };
    if let Some(Target::Video(..)) = target {
        let unset = if c.from == "--shard" {
            ""
        } else {
            " (or unset those variables to render it all here)"
        };
        bail!(
            "{} asks for a slice of the frames, but --video writes one file of them all: \
             render the slices as PNG frames with --out DIR, then join them with \
             `inbetween stitch DIR --video FILE`{unset}",
            c.from
        );
    }
    let slice = c.shard.slice(whole.first, whole.last);
    let said = match slice {
        Some((a, b)) => format!("frames {a}..{b}"),
        None => "no frames (there are more slices than frames)".into(),
    };
    eprintln!(
        "shard {} ({}): {said} of {}..{}",
        c.shard, c.from, whole.first, whole.last
    );
    Ok(slice.map(|(first, last)| FrameRange { first, last }))
}

/// Which frames of `range` to render: into a folder, the manifest is
/// recorded first, and on --resume the frames already there are skipped.
fn frames_to_render(
    args: &RenderArgs,
    whole: FrameRange,
    spec: Spec,
    range: Option<FrameRange>,
    target: Option<&Target>,
) -> Result<Vec<u32>> {
    let mut todo: Vec<u32> = range.map(|r| r.frames().collect()).unwrap_or_default();
    if let Some(Target::Frames(dir)) = target {
        Manifest::new(whole, spec, args.interp).record(dir, args.resume)?;
        if args.resume {
            let before = todo.len();
            todo = remove_leftovers_and_keep_missing(dir, &todo)?;
            eprintln!(
                "resuming: {} of {} frames are there already, {} to render",
                before - todo.len(),
                before,
                todo.len()
            );
        }
    }
    Ok(todo)
}

/// Renders `todo` into `sink` (or nowhere, for --no-write), and says how
/// fast and, with --profile, what each pass cost.
fn render_frames(
    args: &RenderArgs,
    anim: &Document,
    todo: &[u32],
    mut sink: Option<Box<dyn FrameSink>>,
) -> Result<()> {
    let tl = &anim.timeline;
    let Size { width, height } = args.size;
    let started = Instant::now();
    let settings = args.quality.settings();
    let mut gpu = Headless::with_settings(
        &args.gpu.options(),
        width,
        height,
        FRAMES_IN_FLIGHT,
        settings,
    )?;
    let reports = gpu.reports();
    if args.profile {
        gpu.enable_profiling()?;
    }
    gpu.set_custom_meshes(tl.scene().meshes())?;
    let stage = Stage::for_document(anim);
    let aspect = width as f32 / height as f32;
    let mut framer = Framer::new();
    let bar = progress_bar(todo.len() as u64, gpu.ctx.device_name.clone());
    let write_error: RefCell<Option<SinkError>> = RefCell::new(None);
    let mut done = |tag: u64, pixels: &[u8]| {
        let mut failed = write_error.borrow_mut();
        if let (Some(s), None) = (sink.as_mut(), &*failed) {
            *failed = s.write(tag as u32, width, height, pixels).err();
        }
        bar.inc(1);
    };
    for &frame in todo {
        let params = framer.at(tl, &stage, frame, args.interp.into(), aspect);
        gpu.render(&params, frame as u64, &mut done)?;
        if write_error.borrow().is_some() {
            break;
        }
    }
    gpu.flush(&mut done)?;
    let times = gpu.pass_times();
    drop(gpu); // destroys everything; leak reports arrive here
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner() {
        return Err(e.into()); // dropping the sink removes what it started
    }
    let written = sink.map(|s| s.finish()).transpose()?;
    let elapsed = started.elapsed();
    if args.gpu.validate && reports.total() > 0 {
        bail!("validation: {}", reports.summary());
    }
    let secs = elapsed.as_secs_f64();
    let rate = todo.len() as f64 / secs;
    match written {
        None => eprintln!(
            "rendered {} frames at {width}x{height} in {secs:.2} s ({rate:.1} frames/s), nothing written",
            todo.len(),
        ),
        Some(w) => eprintln!("wrote {w} in {secs:.2} s ({rate:.1} frames/s)"),
    }
    if let Some(t) = times {
        eprint!("{}", t.report());
    }
    let _ = std::io::Write::flush(&mut std::io::stderr()).context("stderr");
    Ok(())
}

/// For --resume: the frames of `todo` without a `frame_NNNNN.png` in `dir`.
/// Also removes the temporary files a killed run left for those frames
/// (only those: other shards may be writing theirs into the same folder).
fn remove_leftovers_and_keep_missing(dir: &Path, todo: &[u32]) -> Result<Vec<u32>> {
    let (Some(&lo), Some(&hi)) = (todo.first(), todo.last()) else {
        return Ok(Vec::new());
    };
    let entries = std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        // `.frame_00042.png.tmp-PID`, as atomic_file::write_atomically names them.
        let leftover = name
            .strip_prefix('.')
            .and_then(|n| n.split_once(".tmp-"))
            .and_then(|(frame, _)| png::frame_number(frame));
        if let Some(f) = leftover
            && (lo..=hi).contains(&f)
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    Ok(todo
        .iter()
        .copied()
        .filter(|&f| !frame_path(dir, f).exists())
        .collect())
}
