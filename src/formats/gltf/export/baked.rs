//! The baked animation: every channel sampled from our curves at every
//! frame, as LINEAR keys, for importers that ignore CUBICSPLINE tangents or
//! lerp quaternion components (Blender's).

use glam::Vec3;
use serde_json::json;

use super::buffer::Builder;
use super::channels::{Channels, WeightTargets, weights_output};
use super::keys::sign_matched;
use super::schema::{Animation, Target};
use crate::anim::Sample;
use crate::anim::curve::Interpolation;
use crate::anim::scene::Transform;
use crate::anim::timeline::Timeline;
use crate::formats::gltf::EXTRAS_KEY;

/// One baked channel's output: the glTF node and property it drives, the
/// values at every frame (`width` floats each), and whether they never
/// change from the node's own (then it is left out).
struct BakedOutput {
    node: usize,
    path: &'static str,
    values: Vec<f32>,
    width: usize,
    constant: bool,
}

/// Every node's channels sampled at every frame from 0 to the last
/// keyframe, as LINEAR keys (quaternions sign-matched frame to frame, so a
/// component lerp between two keys takes the short way); a channel that
/// never changes is left to the node's own value.
pub(super) fn baked_animation(
    b: &mut Builder,
    tl: &Timeline,
    mode: Interpolation,
    base: Option<&[Transform]>,
    targets: &WeightTargets,
) -> Option<Animation> {
    let last = tl.last_frame();
    if last == 0 {
        return None;
    }
    let fps = tl.fps();
    let samples: Vec<Vec<Sample>> = (0..=last).map(|f| tl.sample(f, mode)).collect();
    let times: Vec<f32> = (0..=last).map(|f| f as f32 / fps).collect();
    let input = b.floats(&times, 1, None, true);
    let mut channels = Channels::new(fps);
    for node in 0..tl.scene().len() {
        // Left out: a channel that never changes and is the node's own value.
        let own = base.map(|b| b[node]);
        let mut outputs = transform_outputs(&samples, node, own);
        if tl.scene().morph_of(node).is_some() {
            let w: Vec<Vec<f32>> = (0..=last).map(|f| tl.node_weights(node, f, mode)).collect();
            let constant = w.iter().all(|v| v[..] == *targets.own(node, &w[0]));
            outputs.push(BakedOutput {
                node: targets.draws_at[node],
                path: "weights",
                values: weights_output(&[w]),
                width: 1,
                constant,
            });
        }
        for BakedOutput {
            node,
            path,
            values,
            width,
            constant,
        } in outputs
        {
            if constant {
                continue;
            }
            let output = b.floats(&values, width, None, false);
            channels.push(input, output, "LINEAR", Target { node, path });
        }
    }
    channels.animation(json!({ EXTRAS_KEY: { "interpolation": "linear", "baked": true } }))
}

/// Node `node`'s translation, rotation and scale at every frame of
/// `samples`, each constant where it never changes and is the node's own:
/// `own`, the played clip's frame 0, for another clip (whose rotation is
/// always written); for the played clip (`own` None) any value.
fn transform_outputs(
    samples: &[Vec<Sample>],
    node: usize,
    own: Option<Transform>,
) -> Vec<BakedOutput> {
    let t: Vec<Vec3> = samples.iter().map(|s| s[node].translation).collect();
    let sc: Vec<Vec3> = samples.iter().map(|s| s[node].scale).collect();
    let q = sign_matched(samples.iter().map(|s| s[node].rotation));
    vec![
        BakedOutput {
            node,
            path: "translation",
            values: t.iter().flat_map(|v| v.to_array()).collect(),
            width: 3,
            constant: t.iter().all(|v| *v == t[0]) && own.is_none_or(|o| o.translation == t[0]),
        },
        BakedOutput {
            node,
            path: "rotation",
            values: q.iter().flat_map(|v| v.to_array()).collect(),
            width: 4,
            constant: q.iter().all(|v| *v == q[0]) && own.is_none(),
        },
        BakedOutput {
            node,
            path: "scale",
            values: sc.iter().flat_map(|v| v.to_array()).collect(),
            width: 3,
            constant: sc.iter().all(|v| *v == sc[0]) && own.is_none_or(|o| o.scale == sc[0]),
        },
    ]
}

#[cfg(test)]
mod tests {
    use base64::Engine;
    use glam::{Quat, Vec3};
    use serde_json::Value;

    use crate::anim::curve::Interpolation;
    use crate::anim::document::Document;
    use crate::anim::rotation::angle_between;
    use crate::anim::scene::Transform;
    use crate::formats::gltf::export::{Curves, Format, export_with};

    /// A baked rotation's quaternions each take the sign nearer the one
    /// before: a spin past half a turn, whose key is stored the other way
    /// round, never jumps to −q (where importers lerp components, that
    /// would swing the long way through the identity).
    #[test]
    fn baked_rotations_never_flip_sign() {
        let mut doc = Document::new_scene();
        doc.timeline.set_length(10);
        let spun = Transform {
            rotation_deg: Vec3::new(0.0, 350.0, 0.0),
            ..Transform::default()
        };
        doc.timeline.key_nodes(10, &[(0, spun)]).unwrap();
        let text = export_with(&doc, Interpolation::Linear, Curves::Baked).to_bytes(Format::Gltf);
        let json: Value = serde_json::from_slice(&text).unwrap();
        let uri = json["buffers"][0]["uri"].as_str().unwrap();
        let bin = base64::engine::general_purpose::STANDARD
            .decode(uri.split_once(",").unwrap().1)
            .unwrap();
        let anim = &json["animations"][0];
        let channel = anim["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["target"]["path"] == "rotation")
            .expect("a rotation channel");
        let sampler = &anim["samplers"][channel["sampler"].as_u64().unwrap() as usize];
        let acc = &json["accessors"][sampler["output"].as_u64().unwrap() as usize];
        let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
        let count = acc["count"].as_u64().unwrap() as usize;
        assert_eq!(count, 11, "a key every frame");
        let q: Vec<Quat> = (0..count)
            .map(|i| {
                let f = |k: usize| {
                    let at = start + (i * 4 + k) * 4;
                    f32::from_le_bytes(bin[at..at + 4].try_into().unwrap())
                };
                Quat::from_xyzw(f(0), f(1), f(2), f(3))
            })
            .collect();
        for w in q.windows(2) {
            assert!(w[0].dot(w[1]) > 0.9, "{} then {}", w[0], w[1]);
        }
        // Each is the rotation the timeline plays there.
        for (f, q) in q.iter().enumerate() {
            let ours = doc
                .timeline
                .sample_node(0, f as u32, Interpolation::Linear)
                .rotation;
            assert!(angle_between(*q, ours) < 1e-5, "frame {f}");
        }
    }
}
