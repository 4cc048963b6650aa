//! `inbetween retarget`: one skeleton's motion (a BVH file, another
//! character's clip) on another character's joints, as a new clip of it,
//! written as a keyframe file.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use super::FileArg;
use crate::anim::Interpolation;
use crate::anim::retarget::{match_joints, retarget};
use crate::formats::{keyframe, open};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Up {
    Y,
    Z,
}

#[derive(Args, Debug)]
pub struct RetargetArgs {
    /// The motion: a BVH file, or a character's file (--clip picks its clip).
    #[command(flatten)]
    pub source: FileArg,
    /// The character to put it on (a keyframe, glTF or BVH file).
    #[arg(long, value_name = "FILE")]
    pub onto: PathBuf,
    /// The new clip's name (default: the motion's file name).
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// Joints that are one joint though named apart, beyond the built-in
    /// table: `thigh_L=LeftUpLeg` (repeatable; a group may name several).
    #[arg(long, value_name = "A=B[=C..]")]
    pub alias: Vec<String>,
    /// The motion's up axis: y (BVH's own convention, CMU's, three.js's),
    /// or z (Blender's BVH exporter writes Blender's Z-up axes).
    #[arg(long, value_enum, default_value = "y")]
    pub up: Up,
    /// Where to write the character with its new clip.
    #[arg(long, value_name = "SCENE.json")]
    pub out: PathBuf,
}

pub fn run(args: RetargetArgs) -> Result<()> {
    let source = args.source.load(Interpolation::Linear)?;
    let Some(source_path) = &args.source.file else {
        bail!("give the motion to retarget: a BVH file or a character's file");
    };
    let opened = open::open(&args.onto)?;
    let mut target = opened.document;
    let extra: Vec<Vec<String>> = args
        .alias
        .iter()
        .map(|a| a.split('=').map(str::to_string).collect())
        .collect();
    let (s_scene, t_scene) = (source.timeline.scene(), target.timeline.scene());
    let matched = match_joints(s_scene, t_scene, &extra);
    let count = matched.iter().flatten().count();
    if count == 0 {
        bail!(
            "{}: no joint of {} matches one of its own by name (give --alias A=B)",
            args.onto.display(),
            source_path.display()
        );
    }
    let moved = retarget(
        &source.timeline,
        &target.timeline,
        &matched,
        Interpolation::Linear,
        match args.up {
            Up::Y => glam::Quat::IDENTITY,
            Up::Z => glam::Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        },
    )
    .with_context(|| args.onto.display().to_string())?;
    let name = args.name.clone().unwrap_or_else(|| {
        source_path
            .file_stem()
            .map_or("retargeted".into(), |s| s.to_string_lossy().into_owned())
    });
    target
        .new_clip(&name, false)
        .with_context(|| args.onto.display().to_string())?;
    target.timeline = moved;
    keyframe::save(&target, &args.out)?;
    let unmatched: Vec<&str> = t_scene_names(&target)
        .into_iter()
        .zip(&matched)
        .filter(|(_, m)| m.is_none())
        .map(|(n, _)| n)
        .collect();
    eprintln!(
        "matched {count} of {} joints of {}{}; wrote clip `{name}` ({} frames at {} fps) to {}",
        matched.len(),
        args.onto.display(),
        if unmatched.is_empty() {
            String::new()
        } else {
            format!(" (kept their pose: {})", unmatched.join(", "))
        },
        target.timeline.length(),
        target.timeline.fps(),
        args.out.display()
    );
    Ok(())
}

fn t_scene_names(doc: &crate::anim::Document) -> Vec<&str> {
    doc.timeline
        .scene()
        .nodes()
        .iter()
        .map(|n| n.name.as_str())
        .collect()
}
