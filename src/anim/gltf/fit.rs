//! Keyframes from glTF curves: as few as reproduce them at every frame.
//!
//! Keys start at frame 0, the last frame, and every glTF key time that falls
//! on a frame. Then, span by span, the frame where our interpolation (in the
//! mode the file will be played in) strays furthest from the glTF curve gets
//! a key, while that error is above [`TOLERANCE`]; until no frame strays.
//! Linear glTF curves sampled on their own key frames need no extra keys
//! (slerp and lerp subdivide exactly); STEP and CUBICSPLINE get what they need.

use std::collections::BTreeSet;

use glam::{Quat, Vec3, Vec3A};

use super::curve::NodeCurves;
use crate::anim::curve::{Interpolation, Tangents};
use crate::anim::rotation::{euler_near, quat_to_euler};
use crate::anim::scene::{Scene, Transform};
use crate::anim::timeline::{Timeline, TimelineError};

/// Largest error allowed at any frame: translation and scale components in
/// their units, rotation as an angle in radians. Half the 1e-4, so
/// that another evaluator's float rounding stays inside 1e-4.
pub const TOLERANCE: f32 = 5e-5;

/// The angle between two rotations, accurate for tiny angles (where
/// acos of a dot product near 1 is not): 4·asin(|a − b|/2), b's sign matched.
pub fn angle_between(a: Quat, b: Quat) -> f32 {
    let d = (a - b).length().min((a + b).length());
    4.0 * (d * 0.5).min(1.0).asin()
}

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

/// Every node's transform at `frame`, rotation as Euler degrees.
fn transforms(curves: &[NodeCurves], frame: u32, fps: f32) -> Vec<Transform> {
    curves
        .iter()
        .map(|c| {
            let (translation, q, scale) = c.at(time(frame, fps));
            Transform {
                translation,
                rotation_deg: quat_to_euler(q) * (180.0 / std::f32::consts::PI),
                scale,
            }
        })
        .collect()
}

/// The worst error of `tl` at `frame` against the curves.
fn error_at(tl: &Timeline, curves: &[NodeCurves], frame: u32, p: &Playback) -> f32 {
    let t = time(frame, p.fps);
    let mut worst = 0f32;
    tl.for_each_local(frame, p.mode, |n, tr, r, s| {
        let (want_t, want_r, want_s) = curves[n].at(t);
        let e = (tr - Vec3A::from(want_t))
            .abs()
            .max_element()
            .max((s - Vec3A::from(want_s)).abs().max_element())
            .max(angle_between(r, want_r));
        worst = worst.max(e);
    });
    worst
}

/// A timeline of `scene` whose keyframes reproduce `curves` (one per node)
/// at every frame from 0 to `last` within [`TOLERANCE`], played as `p` says.
/// `candidates` are frames that should be keys anyway (glTF key times).
pub fn fit(
    scene: Scene,
    curves: &[NodeCurves],
    last: u32,
    candidates: impl IntoIterator<Item = u32>,
    p: &Playback,
) -> Result<Timeline, TimelineError> {
    let mut keys: BTreeSet<u32> = candidates.into_iter().filter(|&f| f <= last).collect();
    keys.insert(0);
    keys.insert(last);
    let mut tl = Timeline::new(scene.clone(), transforms(curves, 0, p.fps))?;
    tl.set_fps(p.fps)?;
    tl.set_tangents(p.tangents);
    for &f in keys.iter().skip(1) {
        tl.set_keyframe(f, transforms(curves, f, p.fps))?;
    }
    loop {
        let frames = tl.frames().to_vec();
        let mut added = Vec::new();
        for w in frames.windows(2) {
            let (mut worst, mut at) = (TOLERANCE, None);
            for f in w[0] + 1..w[1] {
                let e = error_at(&tl, curves, f, p);
                if e > worst {
                    (worst, at) = (e, Some(f));
                }
            }
            added.extend(at);
        }
        if added.is_empty() {
            break;
        }
        for f in added {
            keys.insert(f);
            tl.set_keyframe(f, transforms(curves, f, p.fps))?;
        }
    }
    // The final keys with Euler angles that run on from key to key (190°
    // after 170°, not −170°): the same rotations, easier to edit.
    let mut previous: Vec<Vec3> = vec![Vec3::ZERO; curves.len()];
    let mut out: Option<Timeline> = None;
    for &f in &keys {
        let mut key = transforms(curves, f, p.fps);
        for (t, prev) in key.iter_mut().zip(&mut previous) {
            let q = t.rotation();
            t.rotation_deg = euler_near(q, *prev);
            *prev = t.rotation_deg;
        }
        match &mut out {
            None => out = Some(Timeline::new(scene.clone(), key)?),
            Some(tl) => tl.set_keyframe(f, key)?,
        }
    }
    let mut out = out.expect("frame 0 is a key");
    out.set_fps(p.fps)?;
    out.set_tangents(p.tangents);
    Ok(out)
}
