//! `inbetween [FILE]` / `inbetween play [FILE]`: the playback window and editor.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use super::FileArg;
use super::render::{GpuArgs, Size};
use crate::anim::Interpolation;
use crate::app::adaptive::{DEFAULT_TARGET_FPS, Policy, Quality};
use crate::app::window::{self, PlayOptions};
use crate::formats::open;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum QualityArg {
    Adaptive,
    Full,
    Fast,
}

impl From<QualityArg> for Quality {
    fn from(q: QualityArg) -> Quality {
        match q {
            QualityArg::Adaptive => Quality::Adaptive,
            QualityArg::Full => Quality::Full,
            QualityArg::Fast => Quality::Fast,
        }
    }
}

#[derive(Args, Debug, Clone)]
pub struct PlayArgs {
    #[command(flatten)]
    pub file: FileArg,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Window size.
    #[arg(long, value_name = "WxH", default_value = "1280x720")]
    pub size: Size,
    /// How the viewport holds its frame rate (View > Quality): adaptive
    /// lowers the resolution while anything moves and draws the full picture
    /// once still; full always draws the full picture; fast always half
    /// resolution without bloom or shadows.
    #[arg(long, value_enum, default_value = "adaptive")]
    pub quality: QualityArg,
    /// The frame rate adaptive quality holds.
    #[arg(long, value_name = "FPS", default_value_t = DEFAULT_TARGET_FPS)]
    pub target_fps: f32,
    /// Start playing at once.
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub play: bool,
    /// Start with cubic interpolation.
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub cubic: bool,
    /// Quit after this many frames on screen.
    #[arg(
        long,
        value_name = "N",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub exit_after: Option<u64>,
    /// Resize the window to this size during the run (repeatable; needs --exit-after).
    #[arg(
        long,
        value_name = "WxH",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub resize: Vec<Size>,
    /// Save the last frame on screen, panel included, as this PNG (with --exit-after).
    #[arg(
        long,
        value_name = "PNG",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub screenshot: Option<PathBuf>,
    /// Turn "Capture to file" on when playing: PNG frames into this folder,
    /// or a video if it ends in .mp4, .webm or .gif.
    #[arg(
        long,
        value_name = "DIR|FILE",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub capture: Option<PathBuf>,
    /// Open this keyframe file through File > Open once the window is up.
    #[arg(
        long,
        value_name = "FILE",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub open: Option<PathBuf>,
    /// Save through File > Save As to this path before quitting (with --exit-after).
    #[arg(
        long,
        value_name = "FILE",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub save_as: Option<PathBuf>,
    /// Select this node in the scene tree.
    #[arg(
        long,
        value_name = "NODE",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub select: Option<String>,
    /// Open the graph editor (View > Graph editor).
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub graph: bool,
    /// Present without vertical sync (to measure frame rates).
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub no_vsync: bool,
    /// Hide the panel (to measure what it costs).
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub no_panel: bool,
    /// Print frame statistics when the window closes.
    #[arg(long, help_heading = "Scripting (tests, measurements)")]
    pub stats: bool,
    /// Write the editor's state (selection, transform, undo, the view's
    /// rectangle and camera) as JSON after the first frame and on exit.
    #[arg(
        long,
        value_name = "JSON",
        help_heading = "Scripting (tests, measurements)"
    )]
    pub report: Option<PathBuf>,
    /// Live shader editing: recompile a material shader (glsl/*.frag, or an
    /// include) when it is saved in DIR and swap it in; a compile error is
    /// shown and the old shader keeps drawing. DIR defaults to the glsl/
    /// folder of the source tree this program was built from.
    #[arg(long, value_name = "DIR", num_args = 0..=1,
          default_missing_value = concat!(env!("CARGO_MANIFEST_DIR"), "/glsl"))]
    pub watch_shaders: Option<PathBuf>,
}

pub fn run(args: PlayArgs) -> Result<()> {
    let doc = args.file.load(if args.cubic {
        Interpolation::Cubic
    } else {
        Interpolation::Linear
    })?;
    if (!args.resize.is_empty() || args.screenshot.is_some() || args.save_as.is_some())
        && args.exit_after.is_none()
    {
        bail!("--resize, --screenshot and --save-as need --exit-after N");
    }
    let opts = PlayOptions {
        gpu: args.gpu.options(),
        width: args.size.width,
        height: args.size.height,
        no_vsync: args.no_vsync,
        autoplay: args.play,
        cubic: args.cubic,
        exit_after: args.exit_after,
        resizes: args.resize.iter().map(|s| (s.width, s.height)).collect(),
        screenshot: args.screenshot.clone(),
        capture: args.capture.clone(),
        open: args.open.clone(),
        save_as: args.save_as.clone(),
        select: args.select.clone(),
        graph: args.graph,
        no_panel: args.no_panel,
        stats: args.stats,
        report: args.report.clone(),
        watch_shaders: args.watch_shaders.clone(),
        policy: Policy {
            quality: args.quality.into(),
            target_fps: args.target_fps,
        },
    };
    if !(args.target_fps.is_finite() && (1.0..=240.0).contains(&args.target_fps)) {
        bail!("--target-fps {} is outside 1 .. 240", args.target_fps);
    }
    // An imported file is never saved over: Save writes a keyframe file beside it.
    let save_path = args.file.file.as_deref().map(|p| {
        if open::is_importable(p) {
            open::keyframe_path(p)
        } else {
            p.to_path_buf()
        }
    });
    let (reports, stats) = window::run(doc, save_path, opts)?;
    if args.stats && stats.frames > 0 {
        let secs = stats.wall.as_secs_f64();
        eprintln!(
            "{} frames in {secs:.2} s: {:.1} frames/s; panel (egui run + tessellate) {:.2} ms/frame CPU",
            stats.frames,
            (stats.frames - 1) as f64 / secs.max(1e-9), // n frames span n - 1 intervals
            stats.ui_cpu.as_secs_f64() * 1e3 / stats.frames as f64
        );
        eprintln!("slowest frame {:.1} ms", stats.slowest.as_secs_f64() * 1e3);
        eprintln!(
            "{} of them lowered (drawn smaller while moving), {} the full picture \
             ({} of those showing it part-drawn, band by band)",
            stats.lowered,
            stats.frames - stats.lowered.min(stats.frames),
            stats.part_drawn
        );
        if let Some(t) = &stats.pass_times {
            eprint!("{}", t.report());
        }
    }
    if let Some(r) = reports
        && args.gpu.validate
        && r.total() > 0
    {
        bail!("validation: {}", r.summary());
    }
    Ok(())
}
