//! `inbetween export`: the animation as glTF 2.0 (`.gltf` or `.glb`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use super::{FileArg, InterpArg};
use crate::anim::gltf::{self, Format};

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
}

pub fn run(args: ExportArgs) -> Result<()> {
    if Format::of(&args.out).is_none() {
        bail!(
            "{}: the output must end in .gltf or .glb",
            args.out.display()
        );
    }
    let doc = args.file.load()?;
    gltf::save(&doc, &args.out, args.interp.into())?;
    let tl = &doc.timeline;
    eprintln!(
        "wrote {} nodes, {} keyframes ({:?}) to {}",
        tl.scene().len(),
        tl.frames().len(),
        args.interp,
        args.out.display()
    );
    Ok(())
}
