//! The keyframes of a file read into a [`Timeline`], each checked, and the
//! file's clips, each checked as the top-level keyframes are.

use std::collections::HashSet;

use super::checks::vec3;
use super::error::Problem;
use super::schema::{ClipV3, KeyframeV1};
use super::version::MAX_FRAME;
use crate::anim::curve::{KeyShape, RotationCurve, Tangents};
use crate::anim::document::{Clip, Clips};
use crate::anim::scene::{Scene, Transform};
use crate::anim::stage_spec::CameraSpec;
use crate::anim::timeline::{Timeline, TimelineError};

/// Each keyframe's camera, if it keys one.
pub(super) type KeyedCameras = Vec<(u32, Option<CameraSpec>)>;

/// Keyframes on `scene`, checked, as a timeline; and each keyframe's camera
/// (keyed into the timeline by the caller, who knows the still camera).
/// `partial`: a keyframe after frame 0 may hold some of the nodes.
pub(super) fn timeline_of(
    scene: Scene,
    partial: bool,
    keyframes: Vec<KeyframeV1>,
    fps: f32,
    length: Option<u64>,
    tangents: Tangents,
    rotation: RotationCurve,
) -> Result<(Timeline, KeyedCameras), Problem> {
    let mut keys: Vec<(u32, Vec<Option<Transform>>)> = Vec::with_capacity(keyframes.len());
    let mut shapes: Vec<(u32, usize, KeyShape)> = Vec::new();
    let mut weights: Vec<(u32, usize, Vec<f32>)> = Vec::new();
    let mut seen = HashSet::with_capacity(keyframes.len());
    let mut cameras: Vec<(u32, Option<CameraSpec>)> = Vec::with_capacity(keyframes.len());
    for key in keyframes {
        if key.frame < 0 {
            return Err(Problem::NegativeFrame(key.frame));
        }
        if key.frame as u64 > MAX_FRAME {
            return Err(Problem::FrameTooLate(key.frame));
        }
        let frame = key.frame as u32;
        if !seen.insert(frame) {
            return Err(Problem::TwoKeyframes(frame));
        }
        let mut slots: Vec<Option<Transform>> = vec![None; scene.len()];
        for (name, t) in key.nodes.0 {
            let Some(i) = scene.index_of(&name) else {
                return Err(Problem::UnknownNode { frame, node: name });
            };
            if slots[i].is_some() {
                return Err(Problem::NodeTwice { frame, node: name });
            }
            let at = |field: &str| format!("keyframe at frame {frame}, node `{name}`, {field}");
            if t.tcb.is_some() || t.hold {
                if !partial {
                    return Err(Problem::ShapeNeedsVersion4 { frame, node: name });
                }
                let [tension, continuity, bias] = t.tcb.unwrap_or_default();
                let shape = KeyShape {
                    tension,
                    continuity,
                    bias,
                    hold: t.hold,
                };
                if !shape.is_valid() {
                    let value = [tension, continuity, bias];
                    return Err(Problem::BadShape {
                        frame,
                        node: name,
                        value,
                    });
                }
                shapes.push((frame, i, shape));
            }
            if !t.weights.is_empty() {
                weights.push((frame, i, t.weights));
            }
            slots[i] = Some(Transform {
                translation: vec3(t.translation, || at("translation"))?,
                rotation_deg: vec3(t.rotation_deg, || at("rotation_deg"))?,
                scale: vec3(t.scale, || at("scale"))?,
            });
        }
        let missing = |i: usize| Problem::MissingNode {
            frame,
            node: scene.nodes()[i].name.clone(),
        };
        if frame == 0 || !partial {
            if let Some(i) = slots.iter().position(Option::is_none) {
                return Err(missing(i));
            }
        } else if slots.iter().all(Option::is_none) {
            return Err(Problem::EmptyKeyframe(frame));
        }
        keys.push((frame, slots));
        cameras.push((frame, key.camera));
    }
    // In frame order, each keyframe goes at the end of the timeline's list:
    // loading stays linear in the number of keyframes too.
    keys.sort_unstable_by_key(|(f, _)| *f);
    let mut keys = keys.into_iter();
    let first = match keys.next() {
        Some((0, first)) => first
            .into_iter()
            .map(|t| t.expect("frame 0 is full"))
            .collect(),
        _ => return Err(Problem::NoFrameZero),
    };
    let mut timeline = Timeline::new(scene, first)?;
    timeline.set_fps(fps)?;
    timeline.set_tangents(tangents);
    timeline.set_rotation_curve(rotation);
    for (frame, slots) in keys {
        if slots.iter().all(Option::is_some) {
            timeline.set_keyframe(frame, slots.into_iter().flatten().collect())?;
        } else {
            let held: Vec<(usize, Transform)> = slots
                .into_iter()
                .enumerate()
                .filter_map(|(i, t)| Some((i, t?)))
                .collect();
            timeline.key_nodes(frame, &held)?;
        }
    }
    for (frame, node, shape) in shapes {
        timeline.set_key_shape(frame, node, shape)?;
    }
    for (frame, node, w) in weights {
        timeline
            .key_weights(frame, node, &w)
            .map_err(|e| Problem::BadWeights {
                frame,
                node: timeline.scene().nodes()[node].name.clone(),
                why: match e {
                    TimelineError::WrongWeightCount { got, want: 0, .. } => {
                        format!("{got} given, but the node's mesh has no morph targets")
                    }
                    TimelineError::WrongWeightCount { got, want, .. } => {
                        format!("{got} given, one per morph target of the node's mesh: {want}")
                    }
                    TimelineError::WeightNotFinite { .. } => "must be finite numbers".into(),
                    e => e.to_string(),
                },
            })?;
    }
    if let Some(length) = length {
        if length < timeline.min_length() as u64 {
            return Err(Problem::LengthTooShort {
                length,
                last: timeline.last_frame(),
            });
        }
        timeline.set_length(length.min(MAX_FRAME + 1) as u32);
    }
    Ok((timeline, cameras))
}

/// The file's clips, checked: unique names, the top-level keyframes' clip
/// among them without keyframes of its own, every other one with its own
/// (each checked as the top-level ones are) and no camera.
pub(super) fn clips_of(
    scene: &Scene,
    clips: Vec<ClipV3>,
    active: Option<&str>,
    (fps, tangents, rotation): (f32, Tangents, RotationCurve),
    partial: bool,
) -> Result<Clips, Problem> {
    if clips.is_empty() {
        return match active {
            Some(name) => Err(Problem::Clip {
                clip: name.to_string(),
                why: "is named by \"clip\" but \"clips\" does not list it".into(),
            }),
            None => Ok(Clips::default()),
        };
    }
    let Some(active) = active else {
        return Err(Problem::Clip {
            clip: clips[0].name.clone(),
            why: "\"clips\" needs \"clip\": the name of the clip the top-level keyframes hold"
                .into(),
        });
    };
    let mut out = Clips::default();
    for (i, c) in clips.into_iter().enumerate() {
        let fail = |why: String| Problem::Clip {
            clip: c.name.clone(),
            why,
        };
        if c.name.is_empty() || out.all.iter().any(|o| o.name == c.name) {
            return Err(fail("a clip's name must be new and not empty".into()));
        }
        if c.name == active {
            if !c.keyframes.is_empty() || c.fps.is_some() || c.length.is_some() {
                return Err(fail(
                    "is the clip the top-level keyframes hold: it has no keyframes, fps or length of its own"
                        .into(),
                ));
            }
            out.active = i;
            out.all.push(Clip {
                name: c.name,
                fps,
                length: 0,
                keys: Vec::new(),
                shapes: Vec::new(),
                weights: Vec::new(),
            });
            continue;
        }
        let (tl, cameras) = timeline_of(
            scene.clone(),
            partial,
            c.keyframes,
            c.fps.unwrap_or(fps),
            c.length,
            tangents,
            rotation,
        )
        .map_err(|p| fail(p.to_string()))?;
        if cameras.iter().any(|(_, cam)| cam.is_some()) {
            return Err(fail("keys a camera; clips key nodes only".into()));
        }
        out.all.push(Clip::of(&c.name, &tl));
    }
    if !out.all.iter().any(|c| c.name == active) {
        return Err(Problem::Clip {
            clip: active.to_string(),
            why: "is named by \"clip\" but \"clips\" does not list it".into(),
        });
    }
    Ok(out)
}
