//! Keyframes from glTF curves: as few as reproduce them at every frame.
//!
//! Each node has its own keys (see [`fit`]). They start at frame 0, the
//! node's last key time, and every glTF key time of the node that falls on
//! a frame. Then, span by span, the frame where our interpolation (in the
//! mode the file will be played in) strays furthest from the glTF curve gets
//! a key, while that error is above [`TOLERANCE`]; until no frame strays.
//! Linear glTF curves sampled on their own key frames need no extra keys
//! (slerp and lerp subdivide exactly); STEP and CUBICSPLINE get what they need.

use std::collections::{BTreeMap, BTreeSet};

use glam::{Vec3, Vec3A};

use super::curve::NodeCurves;
use crate::anim::curve::{Interpolation, Tangents};
use crate::anim::rotation::{angle_between, euler_continuing, euler_of};
use crate::anim::scene::{Scene, Transform};
use crate::anim::timeline::{Timeline, TimelineError};

/// Largest error allowed at any frame: translation and scale components in
/// their units, rotation as an angle in radians. Half the 1e-4, so
/// that another evaluator's float rounding stays inside 1e-4.
pub const TOLERANCE: f32 = 5e-5;

const DEG: f32 = std::f32::consts::PI / 180.0;

/// How the fitted timeline will be played.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    pub fps: f32,
    pub mode: Interpolation,
    pub tangents: Tangents,
}

fn time(frame: u32, fps: f32) -> f32 {
    frame as f32 / fps
}

/// A node's transform at `frame`, rotation as Euler degrees.
fn transform(c: &NodeCurves, frame: u32, fps: f32) -> Transform {
    let (translation, q, scale) = c.at(time(frame, fps));
    Transform {
        translation,
        rotation_deg: euler_of(q) / DEG,
        scale,
    }
}

/// The error of node `n` of `tl` at `frame` against its curves (morph
/// target weights count as translation does).
fn error_at(tl: &Timeline, curves: &NodeCurves, n: usize, frame: u32, p: &Playback) -> f32 {
    let (tr, r, s) = tl.local_node(n, frame, p.mode);
    let (want_t, want_r, want_s) = curves.at(time(frame, p.fps));
    let weights = if curves.weights.is_empty() {
        0.0
    } else {
        let want = curves.weights_at(time(frame, p.fps));
        tl.node_weights(n, frame, p.mode)
            .iter()
            .zip(&want)
            .fold(0.0f32, |e, (a, b)| e.max((a - b).abs()))
    };
    (tr - Vec3A::from(want_t))
        .abs()
        .max_element()
        .max((s - Vec3A::from(want_s)).abs().max_element())
        .max(angle_between(r, want_r))
        .max(weights)
}

/// The frames a node is keyed at to begin with: 0, its glTF key times that
/// fall on a frame, and the first frame at or after its last key time
/// (from there its curve holds, as our timeline does after a node's last
/// key). A node whose curves never change has no key times: frame 0 only.
fn first_keys(c: &NodeCurves, last: u32, fps: f32) -> BTreeSet<u32> {
    let mut keys = BTreeSet::from([0]);
    let frame_of = |t: f32| t as f64 * fps as f64;
    let end = c.times().fold(0.0f32, f32::max);
    keys.insert(((frame_of(end) - 1e-3).ceil().max(0.0) as u32).min(last));
    keys.extend(c.times().filter_map(|t| {
        let f = frame_of(t);
        ((f - f.round()).abs() < 1e-3 && f.round() <= last as f64).then_some(f.round() as u32)
    }));
    keys
}

/// A node's key: its frame, the node, its transform and its morph target
/// weights (empty for a node without).
type Key = (u32, usize, Transform, Vec<f32>);

/// Keys every `(frame, node)` of `todo` into `tl`, a keyframe's nodes at once.
fn key_all(tl: &mut Timeline, todo: impl IntoIterator<Item = Key>) -> Result<(), TimelineError> {
    let mut by_frame: BTreeMap<u32, Vec<(usize, Transform, Vec<f32>)>> = BTreeMap::new();
    for (f, n, t, w) in todo {
        by_frame.entry(f).or_default().push((n, t, w));
    }
    for (f, keys) in by_frame {
        let transforms: Vec<(usize, Transform)> = keys.iter().map(|k| (k.0, k.1)).collect();
        tl.key_nodes(f, &transforms)?;
        for (n, _, w) in keys.iter().filter(|k| !k.2.is_empty()) {
            tl.key_weights(f, *n, w)?;
        }
    }
    Ok(())
}

/// Node `n`'s key at `frame` from its curves.
fn key_of(c: &NodeCurves, n: usize, frame: u32, fps: f32) -> Key {
    (
        frame,
        n,
        transform(c, frame, fps),
        c.weights_at(time(frame, fps)),
    )
}

/// Frame 0's morph target weights from the curves, keyed into `tl`.
fn key_first_weights(tl: &mut Timeline, curves: &[NodeCurves]) -> Result<(), TimelineError> {
    for (n, c) in curves.iter().enumerate() {
        if !c.weights.is_empty() {
            tl.key_weights(0, n, &c.weights_at(0.0))?;
        }
    }
    Ok(())
}

/// A timeline of `scene` whose keys reproduce `curves` (one per node) at
/// every frame from 0 to `last` within [`TOLERANCE`], played as `p` says.
/// Each node has its own keys (glTF's key times are per channel): a node
/// that never moves is keyed at frame 0 only.
pub fn fit(
    scene: Scene,
    curves: &[NodeCurves],
    last: u32,
    p: &Playback,
) -> Result<Timeline, TimelineError> {
    let mut keys: Vec<BTreeSet<u32>> = curves.iter().map(|c| first_keys(c, last, p.fps)).collect();
    let first: Vec<Transform> = curves.iter().map(|c| transform(c, 0, p.fps)).collect();
    let mut tl = Timeline::new(scene.clone(), first)?;
    tl.set_fps(p.fps)?;
    tl.set_tangents(p.tangents);
    key_first_weights(&mut tl, curves)?;
    let later = |keys: &[BTreeSet<u32>]| -> Vec<Key> {
        keys.iter()
            .enumerate()
            .flat_map(|(n, k)| {
                k.iter()
                    .skip(1)
                    .map(move |&f| key_of(&curves[n], n, f, p.fps))
            })
            .collect()
    };
    key_all(&mut tl, later(&keys))?;
    loop {
        // Node by node, so that one node's curves and keys stay in cache
        // while all its frames are checked: the worst frame of each span
        // between its keys gets a key.
        let mut added: Vec<Key> = Vec::new();
        for (n, c) in curves.iter().enumerate() {
            let frames: Vec<u32> = keys[n].iter().copied().collect();
            for w in frames.windows(2) {
                let mut worst = (TOLERANCE, None);
                for f in w[0] + 1..w[1] {
                    let e = error_at(&tl, c, n, f, p);
                    if e > worst.0 {
                        worst = (e, Some(f));
                    }
                }
                if let Some(f) = worst.1 {
                    added.push(key_of(c, n, f, p.fps));
                }
            }
        }
        if added.is_empty() {
            break;
        }
        for &(f, n, ..) in &added {
            keys[n].insert(f);
        }
        key_all(&mut tl, added)?;
    }
    keyed_at(scene, curves, &keys, p)
}

/// A timeline of `scene` keyed from `curves` at every frame that is one of
/// their key times, and at frame 0 (a node that never moves is keyed at
/// frame 0 only). It reproduces them at every frame from 0 to `last` when
/// each track has a key on every one of those frames (a BVH file's
/// motion); [`fit`] adds the keys other curves need.
pub fn keyed_on_frames(
    scene: Scene,
    curves: &[NodeCurves],
    last: u32,
    p: &Playback,
) -> Result<Timeline, TimelineError> {
    let keys: Vec<BTreeSet<u32>> = curves.iter().map(|c| first_keys(c, last, p.fps)).collect();
    keyed_at(scene, curves, &keys, p)
}

/// The timeline of `scene` with node `n` keyed from its curves at the
/// frames `keys[n]`, its Euler angles running on from key to key (190°
/// after 170°, not −170°): the same rotations, easier to edit.
fn keyed_at(
    scene: Scene,
    curves: &[NodeCurves],
    keys: &[BTreeSet<u32>],
    p: &Playback,
) -> Result<Timeline, TimelineError> {
    let mut out: Vec<Key> = Vec::new();
    for (n, (c, frames)) in curves.iter().zip(keys).enumerate() {
        let mut previous = Vec3::ZERO;
        for &f in frames {
            let t = time(f, p.fps);
            let (translation, q, scale) = c.at(t);
            let rotation_deg = euler_continuing(q, previous);
            previous = rotation_deg;
            let transform = Transform {
                translation,
                rotation_deg,
                scale,
            };
            out.push((f, n, transform, c.weights_at(t)));
        }
    }
    let first: Vec<Transform> = out.iter().filter(|k| k.0 == 0).map(|k| k.2).collect();
    let mut tl = Timeline::new(scene, first)?;
    key_first_weights(&mut tl, curves)?;
    key_all(&mut tl, out.into_iter().filter(|k| k.0 > 0))?;
    tl.set_fps(p.fps)?;
    tl.set_tangents(p.tangents);
    Ok(tl)
}
