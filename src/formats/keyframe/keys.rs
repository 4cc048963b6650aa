//! The keyframes of a file read into a [`Timeline`], each checked, and the
//! file's clips, each checked as the top-level keyframes are.

use std::collections::HashSet;

use super::checks::finite_vec3;
use super::error::Problem;
use super::schema::{ClipV3, Entries, KeyframeV1, TransformV1};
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
    let read = read_keyframes(&scene, partial, keyframes)?;
    let mut timeline = timeline_from(scene, read.keys, fps, tangents, rotation)?;
    for (frame, node, shape) in read.shapes {
        timeline.set_key_shape(frame, node, shape)?;
    }
    for (frame, node, w) in read.weights {
        key_weights(&mut timeline, frame, node, &w)?;
    }
    if let Some(length) = length {
        set_length(&mut timeline, length)?;
    }
    Ok((timeline, read.cameras))
}

/// What the keyframes of a file hold, each keyframe checked on its own,
/// before they go into a timeline.
struct KeysRead {
    /// Each keyframe's frame and transforms, a slot per node of the scene.
    keys: Vec<(u32, Vec<Option<Transform>>)>,
    /// The keys with a shape of their own: frame, node, shape.
    shapes: Vec<(u32, usize, KeyShape)>,
    /// The keys that give morph weights: frame, node, weights.
    weights: Vec<(u32, usize, Vec<f32>)>,
    cameras: KeyedCameras,
}

/// Each keyframe checked, in file order: its frame, every transform, and
/// that it holds the nodes it must.
fn read_keyframes(
    scene: &Scene,
    partial: bool,
    keyframes: Vec<KeyframeV1>,
) -> Result<KeysRead, Problem> {
    let mut read = KeysRead {
        keys: Vec::with_capacity(keyframes.len()),
        shapes: Vec::new(),
        weights: Vec::new(),
        cameras: Vec::with_capacity(keyframes.len()),
    };
    let mut seen = HashSet::with_capacity(keyframes.len());
    for key in keyframes {
        let frame = frame_of(key.frame)?;
        if !seen.insert(frame) {
            return Err(Problem::TwoKeyframes(frame));
        }
        let slots = read_transforms(scene, partial, frame, key.nodes, &mut read)?;
        check_holds_its_nodes(scene, partial, frame, &slots)?;
        read.keys.push((frame, slots));
        read.cameras.push((frame, key.camera));
    }
    Ok(read)
}

/// A keyframe's frame, within 0 to [`MAX_FRAME`].
fn frame_of(frame: i64) -> Result<u32, Problem> {
    if frame < 0 {
        return Err(Problem::NegativeFrame(frame));
    }
    if frame as u64 > MAX_FRAME {
        return Err(Problem::FrameTooLate(frame));
    }
    Ok(frame as u32)
}

/// The transforms of one keyframe by node, each checked; the shapes and
/// weights its keys give go to `read`.
fn read_transforms(
    scene: &Scene,
    partial: bool,
    frame: u32,
    nodes: Entries<TransformV1>,
    read: &mut KeysRead,
) -> Result<Vec<Option<Transform>>, Problem> {
    let mut slots: Vec<Option<Transform>> = vec![None; scene.len()];
    for (name, t) in nodes.0 {
        let Some(i) = scene.index_of(&name) else {
            return Err(Problem::UnknownNode { frame, node: name });
        };
        if slots[i].is_some() {
            return Err(Problem::NodeTwice { frame, node: name });
        }
        let at = |field: &str| format!("keyframe at frame {frame}, node `{name}`, {field}");
        if let Some(shape) = key_shape(partial, frame, &name, &t)? {
            read.shapes.push((frame, i, shape));
        }
        if !t.weights.is_empty() {
            read.weights.push((frame, i, t.weights));
        }
        slots[i] = Some(Transform {
            translation: finite_vec3(t.translation, || at("translation"))?,
            rotation_deg: finite_vec3(t.rotation_deg, || at("rotation_deg"))?,
            scale: finite_vec3(t.scale, || at("scale"))?,
        });
    }
    Ok(slots)
}

/// The shape a key gives (tension, continuity, bias; hold), checked; none
/// where it gives neither.
fn key_shape(
    partial: bool,
    frame: u32,
    node: &str,
    t: &TransformV1,
) -> Result<Option<KeyShape>, Problem> {
    if !(t.tcb.is_some() || t.hold) {
        return Ok(None);
    }
    if !partial {
        return Err(Problem::ShapeNeedsVersion4 {
            frame,
            node: node.to_string(),
        });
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
            node: node.to_string(),
            value,
        });
    }
    Ok(Some(shape))
}

/// Frame 0 (and, below version 4, every keyframe) holds every node; a
/// later keyframe holds at least one.
fn check_holds_its_nodes(
    scene: &Scene,
    partial: bool,
    frame: u32,
    slots: &[Option<Transform>],
) -> Result<(), Problem> {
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
    Ok(())
}

/// The timeline of the keys, which start at frame 0, with its playback
/// settings.
fn timeline_from(
    scene: Scene,
    mut keys: Vec<(u32, Vec<Option<Transform>>)>,
    fps: f32,
    tangents: Tangents,
    rotation: RotationCurve,
) -> Result<Timeline, Problem> {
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
    Ok(timeline)
}

/// A key's morph weights, set; what the timeline refuses said in the
/// file's words.
fn key_weights(timeline: &mut Timeline, frame: u32, node: usize, w: &[f32]) -> Result<(), Problem> {
    timeline
        .key_weights(frame, node, w)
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
        })
}

/// The file's length: not before the last keyframe, at most one past
/// [`MAX_FRAME`].
fn set_length(timeline: &mut Timeline, length: u64) -> Result<(), Problem> {
    if length < timeline.min_length() as u64 {
        return Err(Problem::LengthTooShort {
            length,
            last: timeline.last_frame(),
        });
    }
    timeline.set_length(length.min(MAX_FRAME + 1) as u32);
    Ok(())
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
