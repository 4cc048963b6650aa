//! `inbetween sample`: the interpolated scene as JSON on stdout.

use std::collections::BTreeMap;
use std::io::Write;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;

use super::{FileArg, FrameRange, InterpArg, stdout_context};
use crate::anim::{Interpolation, Pose, Timeline};

#[derive(Args, Debug)]
pub struct SampleArgs {
    #[command(flatten)]
    pub file: FileArg,
    /// A frame to sample; repeat for more.
    #[arg(long = "frame", value_name = "N", conflicts_with = "frames")]
    pub frame: Vec<u32>,
    /// An inclusive range of frames, A..B.
    #[arg(long, value_name = "A..B")]
    pub frames: Option<FrameRange>,
    /// Interpolation for translation and scale (rotation: slerp, or squad in
    /// cubic mode where the file asks for "rotation": "squad").
    #[arg(long, value_enum, default_value = "linear")]
    pub interp: InterpArg,
    /// Also print the world positions of the vertices of every skinned or
    /// morphed mesh, deformed as they are drawn (by node, in the mesh's
    /// vertex order).
    #[arg(long)]
    pub vertices: bool,
}

#[derive(Serialize)]
struct Output {
    frames: Vec<FrameOut>,
}

#[derive(Serialize)]
struct FrameOut {
    frame: u32,
    nodes: Vec<NodeOut>,
    /// With --vertices: node name -> deformed world positions.
    #[serde(skip_serializing_if = "Option::is_none")]
    vertices: Option<BTreeMap<String, Vec<[f32; 3]>>>,
}

#[derive(Serialize)]
struct NodeOut {
    name: String,
    translation: [f32; 3],
    rotation_deg: [f32; 3],
    /// [w, x, y, z]
    rotation_quat: [f32; 4],
    scale: [f32; 3],
    /// Column-major 4x4.
    world: [f32; 16],
    /// Whether the node has a key of its own at this frame (a keyframe may
    /// key some of the nodes; the others run on their own curves).
    keyed: bool,
}

/// Sampling more frames than this in one call is refused (the output would
/// be gigabytes).
const MAX_FRAMES: u64 = 100_000;

fn frame(
    tl: &Timeline,
    pose: &mut Pose,
    frame: u32,
    mode: Interpolation,
    vertices: bool,
) -> FrameOut {
    pose.update(tl, frame, mode);
    let nodes = tl
        .sample(frame, mode)
        .into_iter()
        .zip(tl.scene().nodes())
        .enumerate()
        .map(|(i, (s, node))| NodeOut {
            name: node.name.clone(),
            translation: s.translation.into(),
            rotation_deg: s.rotation_deg.into(),
            rotation_quat: [s.rotation.w, s.rotation.x, s.rotation.y, s.rotation.z],
            scale: s.scale.into(),
            world: pose.world(i).to_cols_array(),
            keyed: tl.keyframe(frame).is_some_and(|k| k.holds(i)),
        })
        .collect();
    let vertices = vertices.then(|| {
        tl.scene()
            .nodes()
            .iter()
            .enumerate()
            .filter_map(|(i, node)| {
                let points = pose.deformed(i)?;
                Some((
                    node.name.clone(),
                    points.iter().map(|p| p.to_array()).collect(),
                ))
            })
            .collect()
    });
    FrameOut {
        frame,
        nodes,
        vertices,
    }
}

pub fn run(args: SampleArgs) -> Result<()> {
    let frames: Vec<u32> = match (args.frames, args.frame.is_empty()) {
        (Some(range), _) => {
            if range.count() > MAX_FRAMES {
                bail!(
                    "{} frames requested; sample at most {MAX_FRAMES} at a time",
                    range.count()
                );
            }
            range.frames().collect()
        }
        (None, false) => args.frame.clone(),
        (None, true) => bail!("say which frames: --frame N (repeatable) or --frames A..B"),
    };
    let anim = args.file.load(args.interp.into())?;
    let tl = &anim.timeline;
    let mode = args.interp.into();
    let mut pose = Pose::new(tl.scene());
    let out = Output {
        frames: frames
            .into_iter()
            .map(|f| frame(tl, &mut pose, f, mode, args.vertices))
            .collect(),
    };
    // Buffered past stdout's 1 KiB: `--vertices` of a character is megabytes.
    let mut lock = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    stdout_context(serde_json::to_writer(&mut lock, &out))?;
    stdout_context(writeln!(lock))?;
    stdout_context(lock.flush())?;
    Ok(())
}
