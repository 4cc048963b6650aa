//! `inbetween import`: a glTF 2.0 (`.gltf`, `.glb`), OBJ or BVH file as a
//! keyframe file.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::{InterpArg, counted};
use crate::formats::gltf::{Imported, Options};
use crate::formats::{keyframe, open};

#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The file to import: .gltf, .glb, .obj or .bvh.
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
    if let Some(line) = animation_report(&imported, &args.input.display().to_string()) {
        eprintln!("{line}");
    }
    keyframe::save(&imported.document, &args.out)?;
    let tl = &imported.document.timeline;
    eprintln!(
        "wrote {}, {} of their own, {} at {} fps (for {} interpolation) to {}",
        counted(tl.scene().len(), "node"),
        counted(tl.scene().meshes().len(), "mesh"),
        counted(tl.frames().len(), "keyframe"),
        tl.fps(),
        match imported.mode {
            crate::anim::Interpolation::Linear => "linear",
            crate::anim::Interpolation::Cubic => "cubic",
        },
        args.out.display()
    );
    Ok(())
}

/// What became of a file's animations, in one statement (none for a file
/// without): its one, every one played together, every one a clip (and
/// which plays), or the one asked for.
fn animation_report(imported: &Imported, file: &str) -> Option<String> {
    let all = &imported.animations;
    match all.as_slice() {
        [] => return None,
        [one] => return Some(format!("imported the one animation in {file}: {one}")),
        _ => {}
    }
    let listed = format!(
        "{} animations in {file}:\n  {}",
        all.len(),
        all.join("\n  ")
    );
    let clips = imported.document.clip_names();
    Some(if !clips.is_empty() {
        format!(
            "{listed}\nimported all {} as clips, because they drive the same nodes; the file plays \
             `{}` (pick another with --clip NAME in sample, render, export and play, or the clip menu \
             in the window)",
            clips.len(),
            clips[0]
        )
    } else if imported.imported.len() == all.len() {
        format!(
            "{listed}\nimported all {} as one animation: they drive different nodes",
            all.len()
        )
    } else {
        let chosen: Vec<&str> = imported
            .imported
            .iter()
            .filter_map(|&i| all.get(i).map(String::as_str))
            .collect();
        format!(
            "{listed}\nimported {} (choose another with --animation NAME|INDEX)",
            chosen.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(file: &str, animation: Option<&str>) -> Option<String> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let options = Options {
            animation: animation.map(str::to_string),
            ..Options::default()
        };
        animation_report(&open::import(&path, &options).unwrap(), "F")
    }

    #[test]
    fn the_report_says_one_thing_about_the_animations() {
        assert_eq!(
            report("tests/blender/rig.glb", None).unwrap(),
            "imported the one animation in F: 0 \"rigAction\""
        );
        let listed = "2 animations in F:\n  0 \"bob\"\n  1 \"spin\"\n";
        assert_eq!(
            report("tests/gltf/nested.gltf", None).unwrap(),
            format!(
                "{listed}imported all 2 as clips, because they drive the same nodes; the file \
                 plays `bob` (pick another with --clip NAME in sample, render, export and play, \
                 or the clip menu in the window)"
            )
        );
        assert_eq!(
            report("tests/gltf/nested.gltf", Some("spin")).unwrap(),
            format!("{listed}imported 1 \"spin\" (choose another with --animation NAME|INDEX)")
        );
        assert!(
            report("tests/blender/actions.glb", None)
                .unwrap()
                .ends_with("\nimported all 3 as one animation: they drive different nodes")
        );
        let mut none = open::import(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb"),
            &Options::default(),
        )
        .unwrap();
        none.animations.clear();
        assert_eq!(animation_report(&none, "F"), None);
    }
}
