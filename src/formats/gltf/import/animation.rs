//! A glTF file's animations as our timelines: which to import and how they
//! group into timelines ([`clip_groups`]), how the keyframes will be played
//! (fps, interpolation, tangents), the keyframes fitted to the curves
//! read ([`super::fit`]), and the clips.

use std::collections::HashMap;
use std::path::Path;

use gltf::animation::Property;
use serde_json::Value;

use super::channels::{GroupCurves, ReadChannels};
use super::extras::our_extras;
use crate::anim::curve::{Interpolation, Tangents};
use crate::anim::document::{Clip, Clips};
use crate::anim::scene::Scene;
use crate::anim::timeline::{DEFAULT_FPS, Timeline};
use crate::formats::gltf::GltfError;
use crate::formats::gltf::curve::NodeCurves;
use crate::formats::gltf::fit::{self, Playback};

/// Frames above this in an imported animation are refused (over 9 hours at 30 fps).
pub const MAX_FRAMES: u32 = 1_000_000;

/// Frame rates tried, in order, for a file that does not say its own: the
/// first on which every key time falls on a frame.
const LIKELY_FPS: [f32; 7] = [30.0, 24.0, 25.0, 60.0, 50.0, 48.0, 120.0];

/// The file's animations as `0 "walk"` (or `1 (unnamed)`), in order.
pub(super) fn animation_list(gltf: &gltf::Gltf) -> Vec<String> {
    gltf.animations()
        .map(|a| match a.name() {
            Some(n) => format!("{} \"{n}\"", a.index()),
            None => format!("{} (unnamed)", a.index()),
        })
        .collect()
}

/// Groups of animations, one timeline each: the one asked for (`wanted`,
/// by name or index; `available` lists the file's for the error); or all
/// together when they drive disjoint channels; or one clip each.
pub(super) fn groups_to_import<'a>(
    gltf: &'a gltf::Gltf,
    wanted: Option<&str>,
    available: &[String],
    path: &Path,
) -> Result<Vec<Vec<gltf::Animation<'a>>>, GltfError> {
    let Some(want) = wanted else {
        return Ok(clip_groups(gltf));
    };
    Ok(vec![vec![
        gltf.animations()
            .find(|a| a.name() == Some(want))
            .or_else(|| {
                want.parse::<usize>()
                    .ok()
                    .and_then(|i| gltf.animations().nth(i))
            })
            .ok_or_else(|| GltfError::NoAnimation {
                path: path.to_path_buf(),
                wanted: want.to_string(),
                available: available.to_vec(),
            })?,
    ]])
}

/// The animations to import when the user names none, as timelines: all
/// in one when no two drive the same channel of the same node (Blender
/// exports one animation per object, meant to play together); otherwise
/// one clip each (an "Idle" and a "Walk" of one character).
fn clip_groups(gltf: &gltf::Gltf) -> Vec<Vec<gltf::Animation<'_>>> {
    let all: Vec<gltf::Animation> = gltf.animations().collect();
    let mut driven: HashMap<(usize, u8), usize> = HashMap::new();
    let mut overlap = false;
    for a in &all {
        for ch in a.channels() {
            let key = (
                ch.target().node().index(),
                match ch.target().property() {
                    Property::Translation => 0,
                    Property::Rotation => 1,
                    Property::Scale => 2,
                    Property::MorphTargetWeights => 3,
                },
            );
            if driven
                .insert(key, a.index())
                .is_some_and(|o| o != a.index())
            {
                overlap = true;
            }
        }
    }
    // Our own export marks its clips: they stay clips, disjoint or not.
    let marked = all
        .iter()
        .any(|a| our_extras(a.extras()).is_some_and(|v| v["clip"] == true));
    if overlap || marked {
        all.into_iter().map(|a| vec![a]).collect()
    } else if all.is_empty() {
        Vec::new()
    } else {
        vec![all]
    }
}

/// How the keyframes will be played (one fps for every clip): the fps and
/// interpolation asked for, else our extras' (the scene's fps, the first
/// animation's interpolation and tangents), else the fps the key times of
/// `read` fall on and linear.
pub(super) fn playback(
    fps: Option<f32>,
    mode: Option<Interpolation>,
    read: &ReadChannels,
    scene_extras: Option<&Value>,
    anim_extras: Option<&Value>,
    path: &Path,
) -> Result<Playback, GltfError> {
    let extras_f32 = |v: Option<&Value>, key: &str| {
        v.and_then(|v| v.get(key))
            .and_then(Value::as_f64)
            .map(|f| f as f32)
    };
    let times = read.key_times();
    let fps = match fps.or_else(|| extras_f32(scene_extras, "fps")) {
        Some(f) if f.is_finite() && f > 0.0 => f,
        Some(f) => {
            return Err(GltfError::Unsupported {
                path: path.to_path_buf(),
                detail: format!("fps must be a positive number, not {f}"),
            });
        }
        None => infer_fps(&times),
    };
    let exported_mode = anim_extras
        .and_then(|v| v.get("interpolation"))
        .and_then(|v| serde_json::from_value::<Interpolation>(v.clone()).ok());
    let mode = mode.or(exported_mode).unwrap_or_default();
    let tangents = anim_extras
        .and_then(|v| v.get("tangents"))
        .and_then(|v| serde_json::from_value::<Tangents>(v.clone()).ok())
        .unwrap_or(match mode {
            Interpolation::Linear => Tangents::Uniform,
            // A foreign cubic curve on uneven keys: time-aware tangents fit it
            // with fewer keys.
            Interpolation::Cubic => Tangents::TimeAware,
        });
    Ok(Playback {
        fps,
        mode,
        tangents,
    })
}

fn infer_fps(times: &[f32]) -> f32 {
    LIKELY_FPS
        .into_iter()
        .find(|&fps| {
            times.iter().all(|&t| {
                let f = t as f64 * fps as f64;
                (f - f.round()).abs() < 1e-3
            })
        })
        .unwrap_or(DEFAULT_FPS)
}

/// Each group's keyframes on `scene`, fitted to its curves (`read`, one per
/// group, or one for no group); a clip of our own export plays as long as
/// its extras say.
pub(super) fn fit_timelines(
    scene: &Scene,
    groups: &[Vec<gltf::Animation>],
    read: &[GroupCurves],
    playback: &Playback,
    path: &Path,
) -> Result<Vec<Timeline>, GltfError> {
    let mut timelines = Vec::with_capacity(read.len());
    for (i, group) in read.iter().enumerate() {
        let mut tl = fit_timeline(scene.clone(), &group.curves, group.max_time, playback, path)?;
        // A clip of our own export says how long it plays.
        if let Some(length) = groups
            .get(i)
            .and_then(|g| g.first())
            .and_then(|a| our_extras(a.extras()))
            .and_then(|v| v.get("length").and_then(Value::as_u64))
        {
            tl.set_length(length.min(MAX_FRAMES as u64) as u32);
        }
        timelines.push(tl);
    }
    Ok(timelines)
}

/// Keyframes reproducing `curves` (lasting `max_time` seconds) as they
/// will be played.
fn fit_timeline(
    scene: Scene,
    curves: &[NodeCurves],
    max_time: f32,
    playback: &Playback,
    path: &Path,
) -> Result<Timeline, GltfError> {
    let fps = playback.fps;
    let last_f = (max_time as f64 * fps as f64 - 1e-3).ceil().max(0.0);
    if last_f > MAX_FRAMES as f64 {
        return Err(GltfError::Unsupported {
            path: path.to_path_buf(),
            detail: format!(
                "the animation lasts {max_time} s, {last_f} frames at {fps} fps; \
                 inbetween imports at most {MAX_FRAMES} frames"
            ),
        });
    }
    fit::fit(scene, curves, last_f as u32, playback).map_err(|e| GltfError::Unsupported {
        path: path.to_path_buf(),
        detail: format!("the animation cannot be keyed: {e}"),
    })
}

/// `timeline` as long as our scene extras say, where they do.
pub(super) fn set_scene_length(timeline: &mut Timeline, scene_extras: Option<&Value>) {
    if let Some(length) = scene_extras
        .and_then(|v| v.get("length"))
        .and_then(Value::as_u64)
    {
        timeline.set_length(length.min(MAX_FRAMES as u64) as u32);
    }
}

/// The clips where there are several groups: one each, named after its
/// first animation (`animation<index>` without a name; a name taken gets
/// `.001`, ...). The first clip is the document's timeline (kept empty
/// here); `rest` are the other groups' timelines.
pub(super) fn clips(groups: &[Vec<gltf::Animation>], rest: &[Timeline], fps: f32) -> Clips {
    if groups.len() <= 1 {
        return Clips::default();
    }
    let mut names: Vec<String> = Vec::new();
    for g in groups {
        let a = &g[0];
        let base = a
            .name()
            .filter(|n| !n.is_empty())
            .map_or_else(|| format!("animation{}", a.index()), str::to_string);
        let mut name = base.clone();
        let mut k = 1;
        while names.contains(&name) {
            name = format!("{base}.{k:03}");
            k += 1;
        }
        names.push(name);
    }
    let mut all = vec![Clip {
        name: names[0].clone(),
        fps,
        length: 0,
        keys: Vec::new(),
        shapes: Vec::new(),
        weights: Vec::new(),
    }];
    all.extend(names[1..].iter().zip(rest).map(|(n, tl)| Clip::of(n, tl)));
    Clips { active: 0, all }
}
