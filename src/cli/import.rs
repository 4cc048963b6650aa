//! `inbetween import`: a glTF 2.0 (`.gltf`, `.glb`) or OBJ file as a
//! keyframe file.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::InterpArg;
use crate::formats::gltf::Options;
use crate::formats::{keyframe, open};

#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The file to import: .gltf, .glb or .obj.
    pub input: PathBuf,
    /// Where to write the keyframe file.
    #[arg(long, value_name = "SCENE.json")]
    pub out: PathBuf,
    /// Frames per second to sample the animation at (default: the file's,
    /// else the first of 30, 24, 25, 60, 50, 48, 120 its keys fall on).
    #[arg(long, value_name = "N")]
    pub fps: Option<f32>,
    /// Which animation to import, by name or index (default: every one, as
    /// one timeline when they drive different nodes, else as clips).
    #[arg(long, value_name = "NAME|INDEX")]
    pub animation: Option<String>,
    /// Fit the keyframes for this interpolation (default: the one the file
    /// was exported with by inbetween, else linear).
    #[arg(long, value_enum)]
    pub interp: Option<InterpArg>,
}

pub fn run(args: ImportArgs) -> Result<()> {
    let options = Options {
        fps: args.fps,
        animation: args.animation.clone(),
        mode: args.interp.map(Into::into),
    };
    let imported = open::import(&args.input, &options)?;
    for w in &imported.warnings {
        eprintln!("inbetween: warning: {}: {w}", args.input.display());
    }
    if imported.animations.len() > 1 {
        let chosen = match imported.imported.len() {
            0 => "none".to_string(),
            n if n == imported.animations.len() => "all of them (they play together)".to_string(),
            _ => imported
                .imported
                .iter()
                .filter_map(|&i| imported.animations.get(i))
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
        };
        eprintln!(
            "{} animations in {}:\n  {}\nimported {chosen} (choose another with --animation NAME|INDEX)",
            imported.animations.len(),
            args.input.display(),
            imported.animations.join("\n  ")
        );
    }
    let clips = imported.document.clip_names();
    if !clips.is_empty() {
        eprintln!(
            "{} clips (they drive the same nodes): {}; the file plays {} (pick another with --clip NAME \
             in sample, render, export and play, or the clip menu in the window)",
            clips.len(),
            clips.join(", "),
            clips[0]
        );
    }
    keyframe::save(&imported.document, &args.out)?;
    let tl = &imported.document.timeline;
    eprintln!(
        "wrote {} nodes, {} meshes of their own, {} keyframes at {} fps (for {} interpolation) to {}",
        tl.scene().len(),
        tl.scene().meshes().len(),
        tl.frames().len(),
        tl.fps(),
        match imported.mode {
            crate::anim::Interpolation::Linear => "linear",
            crate::anim::Interpolation::Cubic => "cubic",
        },
        args.out.display()
    );
    Ok(())
}
