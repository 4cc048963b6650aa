//! The command line: argument parsing and the `sample` command. Other commands
//! live beside it, one file each.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::anim::Document;
use crate::anim::Interpolation;
use crate::anim::strips::parse_strips;
use crate::formats::open;

mod clip;
mod export;
mod generate;
mod import;
mod play;
mod reel;
pub mod render;
mod retarget;
mod sample;
pub mod shard;
pub mod stitch;

use crate::formats::keyframe::DEMO_NAME;

#[derive(Parser, Debug)]
#[command(
    name = "inbetween",
    version,
    about = "Keyframe animation player and editor with its own Vulkan renderer",
    long_about = "Keyframe animation player and editor with its own Vulkan renderer.\n\n\
                  Without a command, opens FILE (or the embedded demo) in the playback window.",
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub play: play::PlayArgs,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open the playback window and editor (the default).
    Play(play::PlayArgs),
    /// Print the interpolated scene at some frames as JSON.
    Sample(sample::SampleArgs),
    /// Render frames headless (no window) to PNG files or a video.
    Render(render::RenderArgs),
    /// Join a folder of rendered frames (of all shards) into a video.
    Stitch(stitch::StitchArgs),
    /// Write a big generated scene (a grid of jointed arms) to try scale with.
    Generate(generate::GenerateArgs),
    /// Write the animation as glTF 2.0 (.gltf or .glb).
    Export(export::ExportArgs),
    /// Read a glTF 2.0 (.gltf, .glb), OBJ or BVH file into a keyframe file.
    Import(import::ImportArgs),
    /// List a file's clips, or make, rename or delete one, or set its length.
    Clip(clip::ClipArgs),
    /// Put one skeleton's motion (a BVH file, a clip) on another character's joints.
    Retarget(retarget::RetargetArgs),
    /// Make the README's gallery from the current code: a contact sheet of
    /// every example, the demo as a GIF, before/after pictures of each feature.
    Reel(reel::ReelArgs),
}

/// A keyframe file argument; none means the embedded demo.
#[derive(Args, Debug, Clone)]
pub struct FileArg {
    /// Keyframe file (JSON), or a glTF (.gltf, .glb), OBJ or BVH file
    /// imported on the fly. Without one, the embedded demo.
    pub file: Option<PathBuf>,
    /// Play this clip of the file (a character's "Walk", "Idle", ...; or
    /// the name of a glTF file's only animation; default: the one the file
    /// plays).
    #[arg(long, value_name = "NAME")]
    pub clip: Option<String>,
    /// Play clips in sequence instead, crossfading: `Walk@0,Run@30+12`
    /// plays Walk from frame 0, then Run from frame 30, fading in over 12
    /// frames (each strip loops as its clip does until the next starts).
    /// The sequence is baked into a clip named "Strips", which plays.
    #[arg(long, value_name = "SPEC", conflicts_with = "clip")]
    pub strips: Option<String>,
}

impl FileArg {
    /// The document, playing `--clip` or `--strips` (baked as `mode`
    /// plays the clips) if given; an import's warnings go to stderr.
    pub fn load(&self, mode: Interpolation) -> Result<Document> {
        let (mut doc, name, playing) = match &self.file {
            Some(path) => {
                let opened = open::open(path)?;
                for w in &opened.warnings {
                    eprintln!("inbetween: warning: {}: {w}", path.display());
                }
                (opened.document, path.display().to_string(), opened.playing)
            }
            None => (Document::demo(), DEMO_NAME.to_string(), None),
        };
        match (&self.clip, playing) {
            (None, _) => {}
            // A file of one animation has no clips: its name is the one
            // it plays.
            (Some(clip), Some(only)) if doc.clips.all.is_empty() => {
                if *clip != only {
                    anyhow::bail!("{name}: no clip `{clip}`; the file's one animation is `{only}`");
                }
            }
            (Some(clip), _) => doc.play_clip(clip).with_context(|| name.clone())?,
        }
        if let Some(spec) = &self.strips {
            let strips = parse_strips(spec).with_context(|| format!("--strips {spec}"))?;
            doc.set_strips(strips, mode)
                .with_context(|| format!("{name}: --strips {spec}"))?;
        }
        Ok(doc)
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterpArg {
    Linear,
    Cubic,
}

impl From<InterpArg> for Interpolation {
    fn from(i: InterpArg) -> Self {
        match i {
            InterpArg::Linear => Interpolation::Linear,
            InterpArg::Cubic => Interpolation::Cubic,
        }
    }
}

/// Inclusive frame range "A..B" (both ends included, as in animation tools), or "N".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u32,
    pub last: u32,
}

impl FrameRange {
    pub fn frames(self) -> impl Iterator<Item = u32> {
        self.first..=self.last
    }

    pub fn count(self) -> u64 {
        (self.last - self.first) as u64 + 1
    }
}

impl std::str::FromStr for FrameRange {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let num = |t: &str| {
            t.trim()
                .parse::<u32>()
                .map_err(|_| format!("`{t}` is not a frame number (a whole number >= 0)"))
        };
        let (first, last) = match s.split_once("..") {
            Some((a, b)) => (num(a)?, num(b.strip_prefix('=').unwrap_or(b))?),
            None => {
                let n = num(s)?;
                (n, n)
            }
        };
        if last < first {
            return Err(format!("range {s} ends before it starts"));
        }
        Ok(FrameRange { first, last })
    }
}

/// `1 node`, `2 nodes`, `3 meshes`.
pub(crate) fn counted(n: usize, noun: &str) -> String {
    match (n, noun.ends_with('h')) {
        (1, _) => format!("1 {noun}"),
        (_, true) => format!("{n} {noun}es"),
        _ => format!("{n} {noun}s"),
    }
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Sample(args)) => sample::run(args),
        Some(Command::Render(args)) => render::run(args),
        Some(Command::Stitch(args)) => stitch::run(args),
        Some(Command::Reel(args)) => reel::run(args),
        Some(Command::Play(args)) => play::run(args),
        Some(Command::Generate(args)) => generate::run(args),
        Some(Command::Export(args)) => export::run(args),
        Some(Command::Import(args)) => import::run(args),
        Some(Command::Clip(args)) => clip::run(args),
        Some(Command::Retarget(args)) => retarget::run(args),
        None => play::run(cli.play),
    }
}

/// Parses the command line and runs it; errors go to stderr as one message.
pub fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("inbetween: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Context helper for writing to stdout (a closed pipe is an error, not a panic).
pub(crate) fn stdout_context<T, E: std::error::Error + Send + Sync + 'static>(
    r: Result<T, E>,
) -> Result<T> {
    r.context("writing to standard output")
}

/// The progress bar of `render` and `stitch`.
fn progress_bar(len: u64, message: String) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressStyle};
    let bar = ProgressBar::new(len).with_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} frames {per_sec} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(message);
    bar
}

#[cfg(test)]
mod tests {
    use super::counted;

    #[test]
    fn counts_say_one_or_the_plural() {
        assert_eq!(counted(1, "node"), "1 node");
        assert_eq!(counted(0, "node"), "0 nodes");
        assert_eq!(counted(2, "mesh"), "2 meshes");
        assert_eq!(counted(1, "mesh"), "1 mesh");
    }
}
