//! The strip track, a simple NLA: a document's clips played in sequence,
//! each from its own start frame, looping as the clip does, and each
//! crossfading in from the strip before over its fade.
//!
//! Between two strips a node's translation and scale lerp and its rotation
//! slerps (shortest path), the weight of the new strip rising linearly from
//! 0 at its start to 1 at start + fade: three.js's
//! `AnimationAction.crossFadeTo(next, fade, false)` (its mixer accumulates
//! the two actions' values with weights 1 − w and w). Where a strip's fade
//! has not ended when the next one starts, the next fades in from the blend
//! of the two (each strip fades in from whatever played before it). Before
//! the first strip starts, its first frame holds, as Blender's NLA holds a
//! first strip and three.js's mixer shows an action scheduled for later.

use std::fmt;
use std::str::FromStr;

use glam::{Quat, Vec3A};

use super::clips::{ClipError, Clips};
use super::curve::Interpolation;
use super::rotation::{euler_continuing, quat_to_euler_deg, slerp};
use super::scene::Transform;
use super::timeline::sampling::SquadCache;
use super::timeline::{Sample, Timeline, TimelineError};

/// The clip a document's strips bake into (`Document::set_strips`).
pub const STRIPS_CLIP: &str = "Strips";

/// One strip: clip `clip` played from frame `start`, its weight rising
/// from 0 to 1 over the `fade` frames after its start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Strip {
    pub clip: String,
    pub start: u32,
    pub fade: u32,
}

/// Why strips cannot play.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StripError {
    #[error("no strips: give at least one, as CLIP@FRAME (Walk@0,Run@30+12)")]
    Empty,
    #[error("`{0}` is not a strip: write CLIP@FRAME or CLIP@FRAME+FADE (Run@30+12)")]
    Syntax(String),
    #[error(
        "strip `{clip}` starts at frame {start}, not after the strip before it (frame {before}): \
         strips go in the order they play"
    )]
    OutOfOrder {
        clip: String,
        start: u32,
        before: u32,
    },
    #[error("the first strip (`{0}`) has nothing to fade in from: its fade must be 0")]
    FirstFades(String),
    #[error(
        "clip `{clip}` plays at {fps} fps and `{first}` at {first_fps}: a track's clips share one frame rate"
    )]
    Fps {
        clip: String,
        fps: f32,
        first: String,
        first_fps: f32,
    },
    #[error("two strips start at frame {0}: one strip a frame")]
    SameStart(u32),
    #[error("`{STRIPS_CLIP}` is what the strips bake into: it cannot be a strip of its own")]
    OwnBake,
    #[error("no strip {0}: the track has {1}")]
    NoStrip(usize, usize),
    #[error(transparent)]
    Clip(#[from] ClipError),
    #[error("the strips' sequence cannot be keyed: {0}")]
    Timeline(#[from] TimelineError),
}

/// `Walk@0,Run@30+12`: Walk from frame 0, then Run from frame 30, fading in
/// over 12 frames. A clip's name is everything before its last `@`.
impl FromStr for Strip {
    type Err = StripError;

    fn from_str(s: &str) -> Result<Strip, StripError> {
        let bad = || StripError::Syntax(s.to_string());
        let (clip, at) = s.rsplit_once('@').ok_or_else(bad)?;
        let (start, fade) = at.split_once('+').unwrap_or((at, "0"));
        let number = |n: &str| {
            n.bytes()
                .all(|b| b.is_ascii_digit())
                .then(|| n.parse::<u32>().ok())
                .flatten()
                .ok_or_else(bad)
        };
        if clip.is_empty() {
            return Err(bad());
        }
        Ok(Strip {
            clip: clip.to_string(),
            start: number(start)?,
            fade: number(fade)?,
        })
    }
}

impl fmt::Display for Strip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}@{}", self.clip, self.start)?;
        if self.fade > 0 {
            write!(f, "+{}", self.fade)?;
        }
        Ok(())
    }
}

/// Strips as `--strips` writes them: comma-separated, in the order they play.
pub fn parse_strips(spec: &str) -> Result<Vec<Strip>, StripError> {
    spec.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse())
        .collect()
}

/// Whether `strips` can play, apart from their clips: at least one, in
/// the order they start (one a frame), the first without a fade, none of
/// [`STRIPS_CLIP`].
pub fn check(strips: &[Strip]) -> Result<(), StripError> {
    let first = strips.first().ok_or(StripError::Empty)?;
    if first.fade > 0 {
        return Err(StripError::FirstFades(first.clip.clone()));
    }
    if strips.iter().any(|s| s.clip == STRIPS_CLIP) {
        return Err(StripError::OwnBake);
    }
    for pair in strips.windows(2) {
        if pair[1].start <= pair[0].start {
            return Err(StripError::OutOfOrder {
                clip: pair[1].clip.clone(),
                start: pair[1].start,
                before: pair[0].start,
            });
        }
    }
    Ok(())
}

/// `strips` with clip `clip` added from frame `start`, in its place by
/// start (a first strip's fade, if it gets one before it, is its own to
/// set: it gets none).
pub fn strip_added(strips: &[Strip], clip: &str, start: u32) -> Result<Vec<Strip>, StripError> {
    if strips.iter().any(|s| s.start == start) {
        return Err(StripError::SameStart(start));
    }
    let at = strips.partition_point(|s| s.start < start);
    let mut out = strips.to_vec();
    out.insert(
        at,
        Strip {
            clip: clip.to_string(),
            start,
            fade: 0,
        },
    );
    Ok(out)
}

/// `strips` with strip `i` starting at frame `start` instead, in its place
/// by start.
pub fn strip_moved(strips: &[Strip], i: usize, start: u32) -> Result<Vec<Strip>, StripError> {
    let mut out = strips.to_vec();
    if i >= out.len() {
        return Err(StripError::NoStrip(i, out.len()));
    }
    if out
        .iter()
        .enumerate()
        .any(|(k, s)| k != i && s.start == start)
    {
        return Err(StripError::SameStart(start));
    }
    out[i].start = start;
    out.sort_by_key(|s| s.start);
    Ok(out)
}

/// `strips` with strip `i` fading in over `fade` frames.
pub fn strip_faded(strips: &[Strip], i: usize, fade: u32) -> Result<Vec<Strip>, StripError> {
    let mut out = strips.to_vec();
    let n = out.len();
    out.get_mut(i).ok_or(StripError::NoStrip(i, n))?.fade = fade;
    Ok(out)
}

/// `strips` without strip `i` (the new first strip, if it had a fade,
/// cuts in).
pub fn strip_removed(strips: &[Strip], i: usize) -> Result<Vec<Strip>, StripError> {
    if i >= strips.len() {
        return Err(StripError::NoStrip(i, strips.len()));
    }
    let mut out = strips.to_vec();
    out.remove(i);
    if let Some(first) = out.first_mut() {
        first.fade = 0;
    }
    Ok(out)
}

/// Strips ready to play: each strip's clip as a timeline of the same scene.
#[derive(Clone, Debug)]
pub struct Sequence {
    strips: Vec<Strip>,
    /// Per strip, the timeline playing its clip.
    clips: Vec<Timeline>,
}

impl Sequence {
    /// `strips` of `clips` (the timeline plays one of them): at least one,
    /// starting at increasing frames, the first without a fade, every clip
    /// of one frame rate.
    pub fn new(
        timeline: &Timeline,
        clips_of: &Clips,
        strips: Vec<Strip>,
    ) -> Result<Sequence, StripError> {
        check(&strips)?;
        let first = &strips[0];
        let mut clips: Vec<Timeline> = Vec::with_capacity(strips.len());
        for strip in &strips {
            let tl = match strips.iter().position(|s| s.clip == strip.clip) {
                Some(i) if i < clips.len() => clips[i].clone(),
                _ => {
                    let (mut tl, mut others) = (timeline.clone(), clips_of.clone());
                    others.play(&mut tl, &strip.clip)?;
                    tl
                }
            };
            if tl.fps() != clips.first().unwrap_or(&tl).fps() {
                return Err(StripError::Fps {
                    clip: strip.clip.clone(),
                    fps: tl.fps(),
                    first: first.clip.clone(),
                    first_fps: clips[0].fps(),
                });
            }
            clips.push(tl);
        }
        Ok(Sequence { strips, clips })
    }

    pub fn strips(&self) -> &[Strip] {
        &self.strips
    }

    /// Frames per second: the clips'.
    pub fn fps(&self) -> f32 {
        self.clips[0].fps()
    }

    /// How long the sequence plays: to the end of the last strip's clip,
    /// played once.
    pub fn length(&self) -> u32 {
        let last = self.strips.len() - 1;
        self.strips[last].start + self.clips[last].length()
    }

    /// Strip `k`'s weight at `frame` (from its start on).
    fn weight(&self, k: usize, frame: u32) -> f32 {
        let s = &self.strips[k];
        if s.fade == 0 {
            return 1.0;
        }
        ((frame.saturating_sub(s.start)) as f32 / s.fade as f32).min(1.0)
    }

    /// Strip `k`'s clip at `frame`: its own frame, counted from its start
    /// and wrapping at its length.
    fn local(&self, k: usize, frame: u32) -> u32 {
        frame.saturating_sub(self.strips[k].start) % self.clips[k].length()
    }

    /// The strips that make frame `frame`: the last started (or the first,
    /// before any has) and those before it it is still fading in from.
    fn blended(&self, frame: u32) -> std::ops::RangeInclusive<usize> {
        let last = self
            .strips
            .iter()
            .rposition(|s| s.start <= frame)
            .unwrap_or(0);
        let first = (1..=last)
            .rev()
            .find(|&k| self.weight(k, frame) >= 1.0)
            .unwrap_or(0);
        first..=last
    }

    /// Every node's local transform at `frame`: the strip playing there,
    /// blended with the ones it fades in from. Outside a fade, the clip's
    /// own sample, bit for bit; in one, each clip's local transforms
    /// (without Euler angles), blended, then one set of angles.
    pub fn sample(&self, frame: u32, mode: Interpolation) -> Vec<Sample> {
        let strips = self.blended(frame);
        let (first, last) = (*strips.start(), *strips.end());
        if first == last {
            return self.clips[first].sample(self.local(first, frame), mode);
        }
        let mut cache = SquadCache::default();
        let mut locals: Vec<(Vec3A, Quat, Vec3A)> = Vec::with_capacity(self.nodes());
        self.clips[first].for_each_local(
            self.local(first, frame),
            mode,
            &mut cache,
            |_, t, r, s| locals.push((t, r, s)),
        );
        for k in first + 1..=last {
            let w = self.weight(k, frame);
            let mut cache = SquadCache::default();
            self.clips[k].for_each_local(self.local(k, frame), mode, &mut cache, |n, t, r, s| {
                let a = &mut locals[n];
                *a = (a.0.lerp(t, w), slerp(a.1, r, w), a.2.lerp(s, w));
            });
        }
        locals
            .into_iter()
            .map(|(translation, rotation, scale)| Sample {
                translation: translation.into(),
                rotation,
                rotation_deg: quat_to_euler_deg(rotation),
                scale: scale.into(),
            })
            .collect()
    }

    fn nodes(&self) -> usize {
        self.clips[0].scene().len()
    }

    /// Node `node`'s morph target weights at `frame`, blended as
    /// [`Self::sample`] blends transforms (linearly, as three.js mixes
    /// morph target influences); empty for a node without targets.
    pub fn node_weights(&self, node: usize, frame: u32, mode: Interpolation) -> Vec<f32> {
        let strips = self.blended(frame);
        let first = *strips.start();
        let mut out = self.clips[first].node_weights(node, self.local(first, frame), mode);
        for k in first + 1..=*strips.end() {
            let w = self.weight(k, frame);
            let next = self.clips[k].node_weights(node, self.local(k, frame), mode);
            for (a, b) in out.iter_mut().zip(next) {
                *a += (b - *a) * w;
            }
        }
        out
    }

    /// The sequence keyed at every frame from 0 to [`Self::length`] − 1 and
    /// as long: a clip that plays as the strips do, for what plays, renders,
    /// samples and exports clips. Euler angles run on from frame to frame.
    pub fn bake(&self, mode: Interpolation) -> Result<Timeline, StripError> {
        let length = self.length();
        let template = &self.clips[0];
        let n = self.nodes();
        let mut previous = vec![glam::Vec3::ZERO; n];
        let mut keyed: Option<Timeline> = None;
        for frame in 0..length {
            let transforms: Vec<Transform> = self
                .sample(frame, mode)
                .into_iter()
                .zip(&mut previous)
                .map(|(s, prev)| {
                    *prev = euler_continuing(s.rotation, *prev);
                    Transform {
                        translation: s.translation,
                        rotation_deg: *prev,
                        scale: s.scale,
                    }
                })
                .collect();
            let tl = match keyed.as_mut() {
                Some(tl) => {
                    tl.set_keyframe(frame, transforms)?;
                    tl
                }
                None => {
                    let mut tl = Timeline::new(template.scene().clone(), transforms)?;
                    tl.set_fps(template.fps())?;
                    tl.set_tangents(template.tangents());
                    tl.set_rotation_curve(template.rotation_curve());
                    keyed.insert(tl)
                }
            };
            for node in 0..n {
                let w = self.node_weights(node, frame, mode);
                if !w.is_empty() {
                    tl.key_weights(frame, node, &w)?;
                }
            }
        }
        let mut tl = keyed.expect("a sequence plays at least one frame");
        tl.set_length(length);
        Ok(tl)
    }
}

#[cfg(test)]
mod tests {
    use glam::Quat;

    use super::*;
    use crate::anim::fixtures::{CUBE, SHEET, two_clips};
    use crate::anim::rotation::angle_between;

    fn strips(spec: &str) -> Vec<Strip> {
        parse_strips(spec).unwrap()
    }

    fn sequence(spec: &str) -> Sequence {
        let (tl, clips) = two_clips();
        Sequence::new(&tl, &clips, strips(spec)).unwrap()
    }

    fn cube_x(seq: &Sequence, frame: u32) -> f32 {
        seq.sample(frame, Interpolation::Linear)[CUBE].translation.x
    }

    #[test]
    fn strips_are_read_and_written_as_the_command_line_has_them() {
        let s = strips("Walk@0, Run@30+12,Armature|Take 001@40,a@b@7+0");
        let want = [
            ("Walk", 0, 0),
            ("Run", 30, 12),
            ("Armature|Take 001", 40, 0),
        ];
        for (s, (clip, start, fade)) in s.iter().zip(want) {
            assert_eq!((s.clip.as_str(), s.start, s.fade), (clip, start, fade));
        }
        assert_eq!(s[3].clip, "a@b", "a name is all before the last @");
        let written: Vec<String> = s.iter().map(Strip::to_string).collect();
        assert_eq!(
            written,
            ["Walk@0", "Run@30+12", "Armature|Take 001@40", "a@b@7"]
        );
        for bad in [
            "Walk", "Walk@", "@3", "Walk@x", "Walk@3+", "Walk@-1", "Walk@+3", "W@1+2+3",
        ] {
            assert_eq!(
                bad.parse::<Strip>(),
                Err(StripError::Syntax(bad.to_string())),
                "{bad}"
            );
        }
        assert_eq!(parse_strips(" , "), Ok(Vec::new()));
    }

    #[test]
    fn strips_that_cannot_play_say_why() {
        let (tl, clips) = two_clips();
        let new = |spec: &str| Sequence::new(&tl, &clips, strips(spec)).unwrap_err();
        assert_eq!(new(""), StripError::Empty);
        assert_eq!(new("a@0+5"), StripError::FirstFades("a".into()));
        assert_eq!(
            new("a@0,b@10,a@10"),
            StripError::OutOfOrder {
                clip: "a".into(),
                start: 10,
                before: 10
            }
        );
        assert!(matches!(
            new("a@0,c@4"),
            StripError::Clip(ClipError::NoClip { .. })
        ));
        let mut faster = tl.clone();
        faster.set_fps(60.0).unwrap();
        let err = Sequence::new(&faster, &clips, strips("a@0,b@4")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "clip `b` plays at 60 fps and `a` at 30: a track's clips share one frame rate"
        );
    }

    #[test]
    fn each_strip_loops_from_its_start_and_the_next_fades_in_linearly() {
        let seq = sequence("a@0,b@20+10");
        assert_eq!(seq.length(), 25, "the last strip's clip plays once");
        assert_eq!(seq.fps(), 30.0);
        assert_eq!(cube_x(&seq, 5), 5.0);
        assert_eq!(cube_x(&seq, 15), 5.0, "a loops at its length, 10");
        assert_eq!(cube_x(&seq, 20), 0.0, "b's weight is 0 at its start");
        let mid = seq.sample(25, Interpolation::Linear)[CUBE];
        assert!((mid.translation.x - 52.5).abs() < 1e-4, "{mid:?}");
        let half = Quat::from_rotation_y(std::f32::consts::FRAC_PI_4);
        assert!(angle_between(mid.rotation, half) < 1e-5, "{mid:?}");
        assert!((mid.rotation_deg.y - 45.0).abs() < 1e-3);
        assert!((cube_x(&seq, 28) - (8.0 + (100.0 - 8.0) * 0.8)).abs() < 1e-4);
        assert_eq!(cube_x(&seq, 30), 100.0, "faded in: b alone");
        assert_eq!(cube_x(&seq, 47), 100.0);
        let weights = |f| seq.node_weights(SHEET, f, Interpolation::Linear);
        assert_eq!(weights(10), [0.0, 0.0]);
        assert_eq!(weights(25), [0.5, 0.25]);
        assert_eq!(weights(31), [1.0, 0.5]);
        assert!(seq.node_weights(CUBE, 25, Interpolation::Linear).is_empty());
        // Fading from weights that are not 0: half way from b's to a's.
        let back = sequence("b@0,a@5+10");
        assert_eq!(
            back.node_weights(SHEET, 10, Interpolation::Linear),
            [0.5, 0.25]
        );
    }

    #[test]
    fn a_cut_has_no_fade_and_the_first_strip_holds_before_its_start() {
        let seq = sequence("a@4,b@8");
        assert_eq!(cube_x(&seq, 0), 0.0, "a's first frame holds");
        assert_eq!(cube_x(&seq, 7), 3.0);
        assert_eq!(cube_x(&seq, 8), 100.0);
        assert_eq!(seq.length(), 13);
    }

    #[test]
    fn a_fade_that_starts_in_another_fades_from_the_blend() {
        // a@0, b from 10 over 10, a again from 15 over 10: at 17, b has
        // weight 0.7 on a (at 7) and a (at 2) 0.2 on that.
        let seq = sequence("a@0,b@10+10,a@15+10");
        let ab = 7.0 + (100.0 - 7.0) * 0.7;
        let want = ab + (2.0 - ab) * 0.2;
        assert!(
            (cube_x(&seq, 17) - want).abs() < 1e-3,
            "{}",
            cube_x(&seq, 17)
        );
        // Once the third has faded in, the second no longer counts.
        assert_eq!(cube_x(&seq, 25), 0.0);
        // At 24, b has faded in: the third fades from b (at 4) alone.
        let want = 100.0 + (9.0 - 100.0) * 0.9;
        assert!(
            (cube_x(&seq, 24) - want).abs() < 1e-3,
            "{}",
            cube_x(&seq, 24)
        );
    }

    #[test]
    fn the_bake_keys_every_frame_as_the_strips_play() {
        let (tl, clips) = two_clips();
        let seq = Sequence::new(&tl, &clips, strips("a@0,b@20+10")).unwrap();
        let baked = seq.bake(Interpolation::Linear).unwrap();
        assert_eq!(baked.length(), 25);
        assert_eq!(baked.frames().len(), 25);
        assert_eq!(baked.fps(), 30.0);
        for f in 0..25 {
            let want = seq.sample(f, Interpolation::Linear);
            let got = baked.sample(f, Interpolation::Linear);
            for (w, g) in want.iter().zip(&got) {
                assert!(w.translation.distance(g.translation) < 1e-5, "frame {f}");
                assert!(angle_between(w.rotation, g.rotation) < 1e-5, "frame {f}");
                assert!(w.scale.distance(g.scale) < 1e-6, "frame {f}");
            }
            assert_eq!(
                baked.node_weights(SHEET, f, Interpolation::Linear),
                seq.node_weights(SHEET, f, Interpolation::Linear),
                "frame {f}"
            );
        }
    }

    #[test]
    fn strips_are_added_moved_faded_and_removed_in_the_order_they_play() {
        let track = strips("a@0,b@20+10");
        let names = |t: &[Strip]| t.iter().map(Strip::to_string).collect::<Vec<_>>();
        assert_eq!(
            names(&strip_added(&track, "b", 5).unwrap()),
            ["a@0", "b@5", "b@20+10"]
        );
        assert_eq!(
            names(&strip_added(&track, "a", 30).unwrap()),
            ["a@0", "b@20+10", "a@30"]
        );
        assert_eq!(strip_added(&track, "a", 20), Err(StripError::SameStart(20)));
        assert_eq!(
            names(&strip_moved(&track, 0, 25).unwrap()),
            ["b@20+10", "a@25"]
        );
        assert_eq!(
            names(&strip_moved(&track, 1, 20).unwrap()),
            ["a@0", "b@20+10"]
        );
        assert_eq!(strip_moved(&track, 1, 0), Err(StripError::SameStart(0)));
        assert_eq!(strip_moved(&track, 2, 4), Err(StripError::NoStrip(2, 2)));
        assert_eq!(
            names(&strip_faded(&track, 1, 3).unwrap()),
            ["a@0", "b@20+3"]
        );
        assert_eq!(strip_faded(&track, 2, 3), Err(StripError::NoStrip(2, 2)));
        assert_eq!(
            names(&strip_removed(&track, 0).unwrap()),
            ["b@20"],
            "the new first cuts in"
        );
        assert_eq!(names(&strip_removed(&track, 1).unwrap()), ["a@0"]);
        assert_eq!(strip_removed(&track, 2), Err(StripError::NoStrip(2, 2)));
        assert_eq!(check(&strips("Strips@0")), Err(StripError::OwnBake));
        assert_eq!(check(&track), Ok(()));
    }
}
