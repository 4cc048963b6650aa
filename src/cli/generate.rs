//! `inbetween generate`: a big scene to try and measure scale with.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};

use crate::common::material::Shape;
use crate::formats::keyframe;
use crate::generate::character;
use crate::generate::{Spec, grid};

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeArg {
    Mixed,
    Cube,
    Sphere,
    Cylinder,
    Cone,
    Torus,
    Plane,
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Nodes in all.
    #[arg(long, default_value_t = 1000)]
    pub nodes: usize,
    /// Keyframes, unevenly spaced.
    #[arg(long, default_value_t = 16)]
    pub keys: u32,
    /// The shape of every mesh; mixed cycles through all six (and the shaders).
    #[arg(long, value_enum, default_value = "mixed")]
    pub shape: ShapeArg,
    /// Where to write the keyframe file.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Instead of a grid of arms: N waving creatures, each a skinned mesh
    /// of about 4,000 vertices on 21 joints (1 makes assets/waving-creature.json).
    #[arg(long, value_name = "N", conflicts_with_all = ["nodes", "keys", "shape"])]
    pub characters: Option<usize>,
}

pub fn run(args: GenerateArgs) -> Result<()> {
    if let Some(n) = args.characters {
        if n == 0 {
            anyhow::bail!("--characters must be at least 1");
        }
        let doc = character::crowd(n, character::Detail::default());
        keyframe::save(&doc, &args.out)?;
        eprintln!(
            "wrote {n} waving creatures ({} nodes) to {}",
            doc.timeline.scene().len(),
            args.out.display()
        );
        return Ok(());
    }
    if args.nodes == 0 || args.keys == 0 {
        anyhow::bail!("--nodes and --keys must be at least 1");
    }
    let shape = match args.shape {
        ShapeArg::Mixed => None,
        ShapeArg::Cube => Some(Shape::Cube),
        ShapeArg::Sphere => Some(Shape::Sphere),
        ShapeArg::Cylinder => Some(Shape::Cylinder),
        ShapeArg::Cone => Some(Shape::Cone),
        ShapeArg::Torus => Some(Shape::Torus),
        ShapeArg::Plane => Some(Shape::Plane),
    };
    let doc = grid(&Spec {
        nodes: args.nodes,
        keys: args.keys,
        shape,
        ..Spec::default()
    });
    keyframe::save(&doc, &args.out)?;
    eprintln!(
        "wrote {} nodes, {} keyframes to {}",
        args.nodes,
        args.keys,
        args.out.display()
    );
    Ok(())
}
