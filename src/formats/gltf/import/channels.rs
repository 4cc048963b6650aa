//! An animation's channels read into curves: each sampler's key times and
//! values, checked, as a [`Track`] on the node (or the nodes drawing its
//! mesh, for morph target weights) that the channel drives.

use glam::{Vec3, Vec4};
use gltf::accessor::Dimensions;
use gltf::animation::{Interpolation as GInterp, Property};

use super::builder::{BuiltScene, Warnings};
use crate::formats::gltf::GltfError;
use crate::formats::gltf::accessor::{Ints, Reader};
use crate::formats::gltf::curve::{Channel, Interp, NodeCurves, Track};

/// A group of animations (one timeline) read: every node's curves, the
/// channels' tracks where they drive it and its own values elsewhere, and
/// the time of the last key.
pub(super) struct GroupCurves {
    pub(super) curves: Vec<NodeCurves>,
    pub(super) max_time: f32,
}

/// Every group's curves, and the key times of the channels not imported
/// (weights of a node without morph targets): the file's clock all the
/// same, for the fps.
pub(super) struct ReadChannels {
    pub(super) groups: Vec<GroupCurves>,
    pub(super) skipped_times: Vec<f32>,
}

impl ReadChannels {
    /// Every key time read, skipped channels' included.
    pub(super) fn key_times(&self) -> Vec<f32> {
        self.groups
            .iter()
            .flat_map(|g| g.curves.iter().flat_map(|c| c.times()))
            .chain(self.skipped_times.iter().copied())
            .collect()
    }
}

/// Each group's curves: the nodes' own values where no channel drives
/// them. No group at all still reads as one, of the nodes' own values.
pub(super) fn read_groups(
    groups: &[Vec<gltf::Animation>],
    built: &BuiltScene,
    reader: &Reader,
    warnings: &mut Warnings,
) -> Result<ReadChannels, GltfError> {
    let mut read = ReadChannels {
        groups: Vec::with_capacity(groups.len().max(1)),
        skipped_times: Vec::new(),
    };
    for group in groups
        .iter()
        .chain(groups.is_empty().then_some(&Vec::new()))
    {
        let mut into = GroupCurves {
            curves: built.curves.clone(),
            max_time: 0f32,
        };
        for anim in group {
            for ch in anim.channels() {
                read_channel(
                    &ch,
                    built,
                    reader,
                    warnings,
                    &mut read.skipped_times,
                    &mut into,
                )?;
            }
        }
        read.groups.push(into);
    }
    Ok(read)
}

/// One channel into the curves of the node it drives (`into`), or, for a
/// weights channel, of the nodes that draw its node's mesh.
fn read_channel(
    ch: &gltf::animation::Channel,
    built: &BuiltScene,
    reader: &Reader,
    warnings: &mut Warnings,
    skipped_times: &mut Vec<f32>,
    into: &mut GroupCurves,
) -> Result<(), GltfError> {
    let node = ch.target().node().index();
    let property = ch.target().property();
    // Weights drive the nodes that draw the glTF node's mesh, which for
    // our export's root node of a skinned mesh is the node it folded back
    // onto (not in `from_gltf`).
    if property == Property::MorphTargetWeights
        && (built.from_gltf[node].is_some() || !built.drawn_by[node].is_empty())
    {
        let drives: Vec<(usize, usize)> = built.drawn_by[node]
            .iter()
            .filter_map(|&n| Some((n, built.scene.morph_of(n)?.targets.len())))
            .collect();
        if drives.is_empty() {
            warnings
                .add("morph target weights of a node whose mesh has no morph targets were skipped");
            // Read leniently: a channel not imported does not fail the import.
            let input = ch.sampler().input();
            if let Ok(t) = reader.floats(&input, "weights input", Dimensions::Scalar, Ints::NONE) {
                skipped_times.extend(t);
            }
            return Ok(());
        }
        for (n, targets) in drives {
            let tracks = read_weight_tracks(reader, ch, targets)?;
            into.max_time = tracks.iter().fold(into.max_time, |m, t| m.max(t.end()));
            into.curves[n].weights = tracks.into_iter().map(Channel::Track).collect();
        }
        return Ok(());
    }
    let Some(our_node) = built.from_gltf[node] else {
        return Ok(()); // not in the scene we import
    };
    let track = read_track(reader, ch, property)?;
    into.max_time = into.max_time.max(track.end());
    let c = &mut into.curves[our_node];
    let slot = match property {
        Property::Translation => &mut c.translation,
        Property::Rotation => &mut c.rotation,
        _ => &mut c.scale,
    };
    *slot = Channel::Track(track);
    Ok(())
}

/// A channel's sampler, read: its key times (checked), its output values
/// (flattened), its interpolation, and where it is (for errors).
struct SamplerData {
    times: Vec<f32>,
    outputs: Vec<f32>,
    interp: Interp,
    at: String,
}

/// A weights channel's sampler as one scalar track per morph target (of
/// `targets`): glTF stores each key's weights together (with CUBICSPLINE,
/// all in-tangents, then all values, then all out-tangents).
fn read_weight_tracks(
    r: &Reader,
    ch: &gltf::animation::Channel,
    targets: usize,
) -> Result<Vec<Track>, GltfError> {
    let SamplerData {
        times,
        outputs: out,
        interp,
        at,
    } = read_sampler(r, ch, Dimensions::Scalar, Ints::NORMALIZED)?;
    let per_key = if interp == Interp::CubicSpline { 3 } else { 1 };
    if out.len() != times.len() * per_key * targets {
        return Err(GltfError::invalid(
            r.path,
            &at,
            format!(
                "{} output values for {} key times of {targets} morph targets; {} expected",
                out.len(),
                times.len(),
                times.len() * per_key * targets
            ),
        ));
    }
    Ok((0..targets)
        .map(|t| Track {
            times: times.clone(),
            values: (0..times.len() * per_key)
                .map(|k| Vec4::new(out[k * targets + t], 0.0, 0.0, 0.0))
                .collect(),
            interp,
            rotation: false,
        })
        .collect())
}

/// A channel's sampler: its key times (checked), its output values
/// (flattened, of type `dims`), its interpolation, and where it is.
fn read_sampler(
    r: &Reader,
    ch: &gltf::animation::Channel,
    dims: Dimensions,
    ints: Ints,
) -> Result<SamplerData, GltfError> {
    let s = ch.sampler();
    let at = format!(
        "animations[{}].samplers[{}]",
        ch.animation().index(),
        s.index()
    );
    let times = r.floats(
        &s.input(),
        &format!("input of {at}"),
        Dimensions::Scalar,
        Ints::NONE,
    )?;
    if times.is_empty() {
        return Err(GltfError::invalid(r.path, &at, "has no key times"));
    }
    if times[0] < 0.0 || times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(GltfError::invalid(
            r.path,
            &at,
            "key times must be zero or more and strictly increasing",
        ));
    }
    let outputs = r.floats(&s.output(), &format!("output of {at}"), dims, ints)?;
    let interp = match s.interpolation() {
        GInterp::Step => Interp::Step,
        GInterp::Linear => Interp::Linear,
        GInterp::CubicSpline => Interp::CubicSpline,
    };
    Ok(SamplerData {
        times,
        outputs,
        interp,
        at,
    })
}

/// A translation, rotation or scale channel's sampler as a track.
fn read_track(
    r: &Reader,
    ch: &gltf::animation::Channel,
    property: Property,
) -> Result<Track, GltfError> {
    let rotation = property == Property::Rotation;
    let dims = if rotation {
        Dimensions::Vec4
    } else {
        Dimensions::Vec3
    };
    let width = dims.multiplicity();
    let ints = if rotation {
        Ints::NORMALIZED
    } else {
        Ints::NONE
    };
    let SamplerData {
        times,
        outputs: out,
        interp,
        at,
    } = read_sampler(r, ch, dims, ints)?;
    let per_key = if interp == Interp::CubicSpline { 3 } else { 1 };
    if out.len() / width != times.len() * per_key {
        return Err(GltfError::invalid(
            r.path,
            &at,
            format!(
                "{} output values for {} key times; {} expected",
                out.len() / width,
                times.len(),
                times.len() * per_key
            ),
        ));
    }
    let values = out
        .chunks(width)
        .map(|c| {
            if rotation {
                Vec4::from_slice(c)
            } else {
                Vec3::from_slice(c).extend(0.0)
            }
        })
        .collect();
    Ok(Track {
        times,
        values,
        interp,
        rotation,
    })
}
