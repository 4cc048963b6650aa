//! `inbetween clip`: a file's clips listed, or one made (empty or a copy of
//! the one playing), renamed, deleted or given a length, or strips baked
//! (`--strips`), and the keyframe file written: what the timeline's Clip
//! menu and strip track do, for scripts.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use super::{FileArg, counted};
use crate::anim::strips::STRIPS_CLIP;
use crate::anim::{Document, Interpolation};
use crate::formats::{keyframe, open};

#[derive(Args, Debug)]
pub struct ClipArgs {
    #[command(flatten)]
    pub file: FileArg,
    /// Make a clip of this name and play it: empty (the pose of frame 0 of
    /// the clip playing, keyed there only), or with --copy a copy of it.
    #[arg(long, value_name = "NAME", group = "action")]
    pub new: Option<String>,
    /// With --new: a copy of the clip playing, not an empty one.
    #[arg(long, requires = "new")]
    pub copy: bool,
    /// Rename a clip: OLD=NEW.
    #[arg(long, value_name = "OLD=NEW", group = "action")]
    pub rename: Option<String>,
    /// Delete a clip (not the file's last); where it plays, its neighbour plays.
    #[arg(long, value_name = "NAME", group = "action")]
    pub delete: Option<String>,
    /// Set the length, in frames, of the clip playing (--clip picks it).
    #[arg(long, value_name = "FRAMES", group = "action")]
    pub length: Option<u32>,
    /// The keyframe file to write (default: FILE itself for a keyframe
    /// file, FILE.json beside an imported one).
    #[arg(long, value_name = "SCENE.json")]
    pub out: Option<PathBuf>,
}

pub fn run(args: ClipArgs) -> Result<()> {
    let mut doc = args.file.load(Interpolation::Linear)?;
    let name = args
        .file
        .file
        .as_ref()
        .map_or("the demo".to_string(), |p| p.display().to_string());
    let Some(did) = act(&args, &mut doc).with_context(|| name.clone())? else {
        println!("{}", listing(&doc));
        return Ok(());
    };
    let out = match (&args.out, &args.file.file) {
        (Some(out), _) => out.clone(),
        (None, Some(file)) if open::is_importable(file) => open::keyframe_path(file),
        (None, Some(file)) => file.clone(),
        (None, None) => bail!("the demo is built in: give --out SCENE.json"),
    };
    keyframe::save(&doc, &out).with_context(|| name.clone())?;
    eprintln!("{name}: {did}; wrote {}", out.display());
    println!("{}", listing(&doc));
    Ok(())
}

/// What `args` asks of `doc`, done, in words; None for nothing (a listing).
fn act(args: &ClipArgs, doc: &mut Document) -> Result<Option<String>> {
    Ok(Some(if let Some(new) = &args.new {
        doc.new_clip(new, args.copy)?;
        format!(
            "made clip `{new}`{}",
            if args.copy { ", a copy" } else { ", empty" }
        )
    } else if let Some(rename) = &args.rename {
        let Some((from, to)) = rename.split_once('=') else {
            bail!("--rename {rename}: give OLD=NEW");
        };
        doc.rename_clip(from, to)?;
        format!("renamed clip `{from}` to `{to}`")
    } else if let Some(gone) = &args.delete {
        doc.delete_clip(gone)?;
        format!("deleted clip `{gone}`")
    } else if let Some(length) = args.length {
        let min = doc.timeline.min_length();
        if length < min {
            bail!(
                "--length {length}: the clip has a keyframe at frame {}, so it lasts at least {min} frames",
                doc.timeline.last_frame()
            );
        }
        doc.timeline.set_length(length);
        format!("set the length to {}", counted(length as usize, "frame"))
    } else if let Some(spec) = &args.file.strips {
        // Loading baked them; saving keeps the track and its bake.
        format!("baked the strips {spec} into clip `{STRIPS_CLIP}`")
    } else {
        return Ok(None);
    }))
}

/// One line per clip, the one playing marked; a document of one animation
/// says so.
fn listing(doc: &Document) -> String {
    let names = doc.clip_names();
    if names.is_empty() {
        return format!(
            "one animation, no clips ({} at {} fps)",
            counted(doc.timeline.length() as usize, "frame"),
            doc.timeline.fps()
        );
    }
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if i == doc.clips.active {
                format!(
                    "{n} (playing, {})",
                    counted(doc.timeline.length() as usize, "frame")
                )
            } else {
                format!(
                    "{n} ({})",
                    counted(doc.clips.all[i].length as usize, "frame")
                )
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}
