//! `inbetween render`: headless frame dumps to PNG.

use std::cell::RefCell;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context as _, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::{FileArg, FrameRange, InterpArg};
use crate::capture::{FrameWriter, frame_path};
use crate::framer::Framer;
use crate::render::headless::Headless;
use crate::render::{ContextOptions, Settings};
use crate::stage::Stage;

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
    pub out: PathBuf,
    /// Interpolation for translation and scale.
    #[arg(long, value_enum, default_value = "linear")]
    pub interp: InterpArg,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Render only, without encoding or writing PNGs (to measure the renderer).
    #[arg(long, hide = true)]
    pub no_write: bool,
    #[command(flatten)]
    pub quality: QualityArgs,
}

pub fn run(args: RenderArgs) -> Result<()> {
    let anim = args.file.load()?;
    let tl = &anim.timeline;
    let range = args.frames.unwrap_or(FrameRange {
        first: 0,
        last: tl.length() - 1,
    });
    let Size { width, height } = args.size;
    let writer = if args.no_write {
        None
    } else {
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        Some(FrameWriter::new(&args.out, threads).map_err(anyhow::Error::msg)?)
    };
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
    gpu.set_custom_meshes(tl.scene().meshes())?;
    let stage = Stage::for_document(&anim);
    let aspect = width as f32 / height as f32;
    let mut framer = Framer::new();
    let bar = ProgressBar::new(range.count()).with_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} frames {per_sec} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(gpu.ctx.device_name.clone());
    let write_error: RefCell<Option<String>> = RefCell::new(None);
    let mut done = |tag: u64, pixels: &[u8]| {
        if let Some(w) = &writer {
            let mut failed = write_error.borrow_mut();
            if failed.is_none() {
                *failed = w.write(tag as u32, width, height, pixels).err();
            }
        }
        bar.inc(1);
    };
    for frame in range.frames() {
        let params = framer.at(tl, &stage, frame, args.interp.into(), aspect);
        gpu.render(&params, frame as u64, &mut done)?;
        if write_error.borrow().is_some() {
            break;
        }
    }
    gpu.flush(&mut done)?;
    drop(gpu); // destroys everything; leak reports arrive here
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    if let Some(e) = write_error.into_inner() {
        bail!(e);
    }
    let written = match writer {
        Some(w) => w.finish().map_err(anyhow::Error::msg)?,
        None => 0,
    };
    if args.gpu.validate && reports.total() > 0 {
        bail!("validation: {}", reports.summary());
    }
    let secs = elapsed.as_secs_f64();
    if args.no_write {
        eprintln!(
            "rendered {} frames at {width}x{height} in {secs:.2} s ({:.1} frames/s), nothing written",
            range.count(),
            range.count() as f64 / secs
        );
    } else {
        eprintln!(
            "wrote {written} frames at {width}x{height} to {} ({} .. {}) in {secs:.2} s ({:.1} frames/s)",
            args.out.display(),
            frame_path(&args.out, range.first).display(),
            frame_path(&args.out, range.last)
                .file_name()
                .unwrap_or_default()
                .to_string_lossy(),
            written as f64 / secs
        );
    }
    let _ = std::io::Write::flush(&mut std::io::stderr()).context("stderr");
    Ok(())
}
