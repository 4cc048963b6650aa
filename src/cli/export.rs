//! `inbetween export`: the animation as glTF 2.0 (`.gltf` or `.glb`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use super::{FileArg, InterpArg};
use crate::formats::gltf::{self, Format};

#[derive(Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub file: FileArg,
    /// Where to write: .gltf (JSON, buffer embedded) or .glb (binary).
    #[arg(long, value_name = "OUT.gltf|OUT.glb")]
    pub out: PathBuf,
    /// Translation and scale as LINEAR or as CUBICSPLINE reproducing the
    /// Catmull-Rom (rotation is LINEAR, glTF's slerp; a file's smooth
    /// rotations in cubic mode go out as enough LINEAR keys to stay within
    /// 2e-5 rad of them).
    #[arg(long, value_enum, default_value = "linear")]
    pub interp: InterpArg,
    /// A LINEAR key at every frame, sampled from this animation as --interp
    /// plays it: for importers that ignore CUBICSPLINE tangents or lerp
    /// quaternion components (Blender's glTF importer), where the exact
    /// export plays differently; exact at every frame, larger.
    #[arg(long)]
    pub bake: bool,
}

pub fn run(args: ExportArgs) -> Result<()> {
    if Format::of(&args.out).is_none() {
        bail!(
            "{}: the output must end in .gltf or .glb",
            args.out.display()
        );
    }
    let doc = args.file.load(args.interp.into())?;
    let curves = if args.bake {
        gltf::Curves::Baked
    } else {
        gltf::Curves::Exact
    };
    gltf::save_with(&doc, &args.out, args.interp.into(), curves)?;
    let tl = &doc.timeline;
    eprintln!(
        "wrote {} nodes, {} keyframes ({:?}{}) to {}",
        tl.scene().len(),
        tl.frames().len(),
        args.interp,
        if args.bake {
            format!(", baked to a key at each of {} frames", tl.last_frame() + 1)
        } else {
            String::new()
        },
        args.out.display()
    );
    Ok(())
}
