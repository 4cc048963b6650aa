//! `inbetween generate`: a big scene to try and measure scale with.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser as _};

use crate::common::material::Shape;
use crate::formats::keyframe;
use crate::generate::character;
use crate::generate::{Spec, grid};

/// `--shape`: a built-in shape by its name, or `mixed` (None).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShapeChoice(pub Option<Shape>);

/// `mixed` or any of the shapes' own names.
fn shape_choice() -> impl clap::builder::TypedValueParser<Value = ShapeChoice> {
    let names = std::iter::once("mixed").chain(Shape::ALL.map(Shape::name));
    PossibleValuesParser::new(names)
        .map(|name| ShapeChoice(Shape::ALL.into_iter().find(|s| s.name() == name)))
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
    #[arg(long, value_parser = shape_choice(), default_value = "mixed")]
    pub shape: ShapeChoice,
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
    let doc = grid(&Spec {
        nodes: args.nodes,
        keys: args.keys,
        shape: args.shape.0,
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
