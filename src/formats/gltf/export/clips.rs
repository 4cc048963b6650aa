//! The document's animations: one glTF animation per clip, named after it
//! and the played one first (an importer plays the first), every clip
//! written, a still one too (its name must survive); without clips, one.

use glam::Quat;
use serde_json::json;

use super::buffer::Builder;
use super::keys::rotation_tracks;
use super::schema::{Animation, Channel, Sampler, Target};
use crate::anim::document::Document;
use crate::anim::timeline::Timeline;
use crate::formats::gltf::EXTRAS_KEY;

/// Every clip of `doc` as `write` writes a timeline's animation (given its
/// rotation tracks; `rotations` are the played timeline's).
pub(super) fn animations(
    b: &mut Builder,
    doc: &Document,
    rotations: &[Vec<Quat>],
    mut write: impl FnMut(&mut Builder, &Timeline, &[Vec<Quat>]) -> Option<Animation>,
) -> Vec<Animation> {
    let tl = &doc.timeline;
    let mut animations: Vec<Animation> = Vec::new();
    let names = doc.clip_names();
    if names.is_empty() {
        animations.extend(write(b, tl, rotations));
    }
    for (i, name) in names.iter().enumerate() {
        let other;
        let (clip_tl, clip_rotations) = if i == doc.clips.active {
            (tl, None)
        } else {
            let mut d = doc.clone();
            if d.play_clip(name).is_err() {
                continue; // a clip the timeline cannot hold (none in a loaded file)
            }
            other = d.timeline;
            (&other, Some(rotation_tracks(&other)))
        };
        let r = clip_rotations.as_deref().unwrap_or(rotations);
        // Every clip is written, a still one too: its name must survive.
        let mut a = write(b, clip_tl, r).unwrap_or_else(|| still_animation(b, clip_tl));
        // Marked as a clip: our import keeps it one even when it drives
        // other channels than the rest (which would merge them).
        a.extras[EXTRAS_KEY]["clip"] = json!(true);
        a.extras[EXTRAS_KEY]["length"] = json!(clip_tl.length());
        animations.push(Animation {
            name: name.clone(),
            ..a
        });
    }
    // The played clip first (an importer plays the first), the rest in order.
    if let Some(i) = animations
        .iter()
        .position(|a| Some(a.name.as_str()) == doc.active_clip())
    {
        animations[..=i].rotate_right(1);
    }
    animations
}

/// A clip that holds still: one STEP key of the first node's translation at
/// its frame 0 (glTF wants an animation to have a channel), so the clip and
/// its name survive export.
fn still_animation(b: &mut Builder, tl: &Timeline) -> Animation {
    let t = tl.rest()[0].translation;
    let input = b.floats(&[0.0], 1, None, true);
    let output = b.floats(&t.to_array(), 3, None, false);
    Animation {
        name: String::new(),
        samplers: vec![Sampler {
            input,
            output,
            interpolation: "STEP",
        }],
        channels: vec![Channel {
            sampler: 0,
            target: Target {
                node: 0,
                path: "translation",
            },
        }],
        extras: json!({}),
    }
}
