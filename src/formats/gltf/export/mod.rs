//! The document as glTF 2.0: hierarchy, meshes, materials and one animation
//! that a viewer plays exactly as `inbetween sample` samples it.
//!
//! - Every node keeps its frame-0 translation, rotation and scale.
//! - Geometry is shared: one set of accessors per shape (built-in or the
//!   scene's own); a glTF mesh per shape and material pair points at it.
//!   The scene's own meshes are written in their original coordinates (the
//!   `placement` folded back into the vertices), so a viewer, and our own
//!   import, see them where they were and the node hierarchy stays ours.
//! - Translation and scale: `LINEAR` in linear mode; in cubic mode
//!   `CUBICSPLINE`, whose Hermite tangents are our Catmull-Rom's: per key and
//!   segment, the unit-segment tangent divided by the segment's duration
//!   (glTF multiplies it back), so on uneven keys a key's in- and
//!   out-tangents differ. Rotation: `LINEAR` (slerp), the quaternions made
//!   sign-continuous so even a viewer that does not take the shorter arc
//!   takes ours. glTF holds the last key, as we do.

mod buffer;
mod material;
mod mesh;
mod scene;
mod schema;
mod skin;
mod texture;

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use glam::{Quat, Vec3};
use serde_json::json;

use super::{EXTRAS_KEY, GltfError};
use crate::anim::curve::{Interpolation, KeyShape, RotationCurve, Tangents, chord_scales};
use crate::anim::document::Document;
use crate::anim::rotation::{angle_between, slerp};
use crate::anim::scene::Transform;
use crate::anim::timeline::Timeline;
use buffer::{Builder, glb_file, gltf_file};
use mesh::Meshes;
use scene::{Hierarchy, scene_json};
use schema::{Animation, Channel, Root, Sampler, Target};
use skin::Skins;

/// Which container to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// JSON with the buffer embedded as a base64 data URI: one file.
    Gltf,
    /// Binary glTF: the JSON and the buffer in one container.
    Glb,
}

impl Format {
    /// By the file's extension (`.gltf` or `.glb`, any case).
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

/// The glTF of a document and its one binary buffer (not yet referenced by
/// a URI).
pub struct Exported {
    root: Root,
    bin: Vec<u8>,
}

impl Exported {
    /// The bytes of a `.gltf` or `.glb` file.
    pub fn to_bytes(self, format: Format) -> Vec<u8> {
        match format {
            Format::Gltf => gltf_file(self.root, &self.bin),
            Format::Glb => glb_file(&self.root, self.bin),
        }
    }
}

/// Writes `doc` to `path` as `.gltf` or `.glb` (by its extension),
/// atomically; `mode` picks LINEAR or CUBICSPLINE for translation and scale.
pub fn save(doc: &Document, path: &Path, mode: Interpolation) -> Result<(), GltfError> {
    save_with(doc, path, mode, Curves::Exact)
}

/// How the animation's curves go out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curves {
    /// As few keys as reproduce ours exactly: LINEAR, CUBICSPLINE with our
    /// tangents, slerp rotations (what the glTF spec's sampler plays).
    Exact,
    /// A LINEAR key at every frame, sampled from our curves: what plays the
    /// same in importers that ignore CUBICSPLINE tangents or lerp
    /// quaternion components (Blender's), exact at every frame.
    Baked,
}

/// [`save`], with the curves written as `curves` says.
pub fn save_with(
    doc: &Document,
    path: &Path,
    mode: Interpolation,
    curves: Curves,
) -> Result<(), GltfError> {
    let format = Format::of(path).ok_or_else(|| GltfError::Unsupported {
        path: path.to_path_buf(),
        detail: "the output must end in .gltf or .glb".into(),
    })?;
    let bytes = export_with(doc, mode, curves).to_bytes(format);
    crate::common::atomic_file::write_atomically(path, |f| f.write_all(&bytes)).map_err(|source| {
        GltfError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// The glTF of a document; `mode` picks how translation and scale are
/// interpolated (rotation is always LINEAR, i.e. slerp).
pub fn export(doc: &Document, mode: Interpolation) -> Exported {
    export_with(doc, mode, Curves::Exact)
}

/// [`export`], with the curves written as `curves` says.
pub fn export_with(doc: &Document, mode: Interpolation, curves: Curves) -> Exported {
    let tl = &doc.timeline;
    let mut b = Builder::default();
    let mut meshes = Meshes::default();
    let mut skins = Skins::default();
    let first = tl.rest();
    let rotations = rotation_tracks(tl);
    let hierarchy = Hierarchy::new(&mut b, &mut meshes, &mut skins, doc, &rotations);

    // A channel that never changes is left to the node's own value, the
    // played clip's frame 0; another clip's is written unless it is that.
    let write = |b: &mut Builder, clip: &Timeline, rotations: &[Vec<Quat>]| {
        let base = (!std::ptr::eq(clip, tl)).then_some(first);
        let targets = WeightTargets {
            draws_at: &hierarchy.draws_at,
            own: base.map(|_| tl),
        };
        match curves {
            Curves::Exact => animation(b, clip, mode, rotations, base, &targets),
            Curves::Baked => baked_animation(b, clip, mode, base, &targets),
        }
    };
    // One glTF animation per clip, named after it (the clip the timeline
    // plays first); without clips, one.
    let mut animations: Vec<Animation> = Vec::new();
    let names = doc.clip_names();
    if names.is_empty() {
        animations.extend(write(&mut b, tl, &rotations));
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
        let r = clip_rotations.as_deref().unwrap_or(&rotations);
        // Every clip is written, a still one too: its name must survive.
        let mut a = write(&mut b, clip_tl, r).unwrap_or_else(|| still_animation(&mut b, clip_tl));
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

    let root = Root {
        asset: json!({ "version": "2.0", "generator": concat!("inbetween ", env!("CARGO_PKG_VERSION")) }),
        scene: 0,
        scenes: vec![scene_json(doc, &hierarchy.roots)],
        nodes: hierarchy.nodes,
        meshes: meshes.json,
        materials: meshes.materials.json,
        textures: meshes.textures.textures,
        images: meshes.textures.images,
        samplers: meshes.textures.samplers,
        skins: skins.json,
        animations,
        buffers: b.buffers(),
        buffer_views: b.views,
        accessors: b.accessors,
    };
    Exported { root, bin: b.bin }
}

// ---- the animation --------------------------------------------------------

/// Every node's rotation at each of its keys, as quaternions from our Euler
/// conversion, each the sign nearer the one before (q and −q are the same
/// rotation), so consecutive keys are never more than a half turn apart
/// in 4D and a plain slerp between them takes the shorter arc, as ours does.
fn rotation_tracks(tl: &Timeline) -> Vec<Vec<Quat>> {
    (0..tl.scene().len())
        .map(|node| {
            let mut track: Vec<Quat> = Vec::with_capacity(tl.node_frames(node).len());
            for t in node_keys(tl, node) {
                let mut q = t.rotation();
                if let Some(prev) = track.last()
                    && prev.dot(q) < 0.0
                {
                    q = -q;
                }
                track.push(q);
            }
            track
        })
        .collect()
}

/// Node `node`'s transforms at its own keys, in frame order.
fn node_keys(tl: &Timeline, node: usize) -> impl Iterator<Item = Transform> + '_ {
    tl.node_frames(node).iter().map(move |&f| {
        *tl.keyframe(f)
            .and_then(|k| k.transform(node))
            .expect("a node's own key holds it")
    })
}

/// Largest angle (radians) between our squad and the slerp through the
/// frames [`dense_rotations`] keeps, at any frame.
pub const SQUAD_TOLERANCE: f32 = 2e-5;

/// A node's rotation under squad (cubic mode) as frames and quaternions for
/// glTF's LINEAR: every keyframe, and in each segment between keys the
/// fewest evenly spread frames (1, 2, 4, … parts, up to every frame) with
/// which slerp between them stays within [`SQUAD_TOLERANCE`] of our squad at
/// every frame. Signs follow each other, as in [`rotation_tracks`].
fn dense_rotations(tl: &Timeline, node: usize) -> (Vec<u32>, Vec<Quat>) {
    let at = |f: u32| tl.sample_node(node, f, Interpolation::Cubic).rotation;
    let keys = tl.node_frames(node);
    let mut frames = vec![0];
    for pair in keys.windows(2) {
        let (f0, f1) = (pair[0], pair[1]);
        let ours: Vec<Quat> = (f0..=f1).map(at).collect();
        let gap = f1 - f0;
        let mut parts = 1;
        let pick = |parts: u32| -> Vec<u32> {
            let mut v: Vec<u32> = (0..=parts).map(|j| f0 + (j * gap) / parts).collect();
            v.dedup();
            v
        };
        let fits = |kept: &[u32]| {
            kept.windows(2).all(|w| {
                let (a, b) = (ours[(w[0] - f0) as usize], ours[(w[1] - f0) as usize]);
                (w[0]..=w[1]).all(|f| {
                    let t = (f - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(slerp(a, b, t), ours[(f - f0) as usize]) <= SQUAD_TOLERANCE
                })
            })
        };
        while parts < gap && !fits(&pick(parts)) {
            parts = (parts * 2).min(gap);
        }
        frames.extend(pick(parts).into_iter().skip(1));
    }
    let mut track: Vec<Quat> = Vec::with_capacity(frames.len());
    for &f in &frames {
        let mut q = at(f);
        if let Some(prev) = track.last()
            && prev.dot(q) < 0.0
        {
            q = -q;
        }
        track.push(q);
    }
    (frames, track)
}

/// Hermite tangents that make glTF's CUBICSPLINE our Catmull-Rom: for each
/// key, (in-tangent, out-tangent) in value per second.
///
/// For the segment from key k to k+1 our curve is the cubic Hermite with
/// unit-segment tangents M1 = −a·P0 + (a − ½)·P1 + ½·P2 and
/// M2 = −½·P1 + (½ − b)·P2 + b·P3 on the control keys (k−1, k, k+1, k+2;
/// the spec repeats an end key where there is none), with a and b half of
/// [`chord_scales`]: ½ for the spec's uniform tangents, h/(2·h0) and
/// h/(2·h3) for time-aware ones (see
/// [`crate::anim::curve::time_aware_weights`]). glTF evaluates
/// p(s) = h00·v_k + h10·td·b_k + h01·v_{k+1} + h11·td·a_{k+1}, with td the
/// segment's duration in seconds, so b_k = M1 / td and a_{k+1} = M2 / td.
fn cubic_tangents(
    values: &[Vec3],
    frames: &[u32],
    times: &[f32],
    tangents: Tangents,
    shapes: &[KeyShape],
) -> Vec<(Vec3, Vec3)> {
    let n = values.len();
    let mut out = vec![(Vec3::ZERO, Vec3::ZERO); n];
    for k in 0..n.saturating_sub(1) {
        let (i0, i1, i2, i3) = (k.saturating_sub(1), k, k + 1, (k + 2).min(n - 1));
        let (from, to) = (&shapes[i1], &shapes[i2]);
        let (r0, r3) = chord_scales(
            [i0, i1, i2, i3].map(|i| frames[i]),
            tangents == Tangents::TimeAware,
        );
        if !(from.is_smooth() && to.is_smooth()) {
            // Kochanek-Bartels: each chord's share as the keys' shapes say
            // (crate::anim::curve::tcb_weights), time-aware chords as slopes.
            let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
            let (a, b) = from.outgoing();
            let (c, d) = to.incoming();
            let m1 = (p1 - p0) * (a * r0) + (p2 - p1) * b;
            let m2 = (p2 - p1) * c + (p3 - p2) * (d * r3);
            let td = times[k + 1] - times[k];
            out[k].1 = m1 / td;
            out[k + 1].0 = m2 / td;
            continue;
        }
        // Catmull-Rom: half of each end chord (exactly ½ for uniform tangents).
        let (a, b) = (0.5 * r0, 0.5 * r3);
        let [p0, p1, p2, p3] = [i0, i1, i2, i3].map(|i| values[i]);
        let m1 = -a * p0 + (a - 0.5) * p1 + 0.5 * p2;
        let m2 = -0.5 * p1 + (0.5 - b) * p2 + b * p3;
        let td = times[k + 1] - times[k];
        out[k].1 = m1 / td;
        out[k + 1].0 = m2 / td;
    }
    out
}

/// A node's keys for glTF with its holds made exact: after each held key
/// that is more than a frame before the next, one more key at the frame
/// before the next, with the held value (no frame falls between it and the
/// next key, so what glTF does there is never seen).
struct KeysWithHoldEnds {
    frames: Vec<u32>,
    /// Per key of `frames`: the key of the node it stands for, and whether
    /// it is the added end of a hold.
    from: Vec<(usize, bool)>,
}

impl KeysWithHoldEnds {
    fn new(frames: &[u32], shapes: &[KeyShape]) -> KeysWithHoldEnds {
        let mut out = KeysWithHoldEnds {
            frames: Vec::with_capacity(frames.len()),
            from: Vec::with_capacity(frames.len()),
        };
        for (k, &f) in frames.iter().enumerate() {
            out.frames.push(f);
            out.from.push((k, false));
            if shapes[k].hold
                && let Some(&next) = frames.get(k + 1)
                && next > f + 1
            {
                out.frames.push(next - 1);
                out.from.push((k, true));
            }
        }
        out
    }

    /// Values per key of `frames` from the node's values per key.
    fn values<T: Clone>(&self, values: &[T]) -> Vec<T> {
        self.from.iter().map(|&(k, _)| values[k].clone()).collect()
    }

    /// CUBICSPLINE (in-tangent, value, out-tangent) per key from the node's
    /// values and tangents: flat across a hold, then a straight line to the
    /// next key in the frame before it.
    fn tangents(
        &self,
        values: &[Vec3],
        tangents: &[(Vec3, Vec3)],
        fps: f32,
    ) -> Vec<(Vec3, Vec3, Vec3)> {
        let mut out: Vec<(Vec3, Vec3, Vec3)> = self
            .from
            .iter()
            .map(|&(k, added)| match added {
                false => (tangents[k].0, values[k], tangents[k].1),
                true => (Vec3::ZERO, values[k], (values[k + 1] - values[k]) * fps),
            })
            .collect();
        for i in 0..out.len() {
            if self.from[i].1 {
                out[i - 1].2 = Vec3::ZERO;
                out[i + 1].0 = out[i].2;
            }
        }
        out
    }
}

/// Where morph target weights go in an export: per node, the glTF node
/// that draws its mesh; and for a clip other than the played one, the
/// played timeline, whose frame-0 weights the nodes hold (a clip's channel
/// that never leaves them is left out).
struct WeightTargets<'a> {
    draws_at: &'a [usize],
    own: Option<&'a Timeline>,
}

impl WeightTargets<'_> {
    /// Node `node`'s weights where no channel drives them, given the
    /// clip's own first ones.
    fn own<'a>(&'a self, node: usize, first: &'a [f32]) -> &'a [f32] {
        match self.own {
            Some(tl) => tl.keyframe(0).expect("frame 0").weights(node),
            None => first,
        }
    }
}

/// glTF's layout of a weights output: per key all the targets' values
/// (with CUBICSPLINE: all in-tangents, all values, all out-tangents).
fn weights_output(per_key: &[Vec<Vec<f32>>]) -> Vec<f32> {
    per_key.iter().flatten().flatten().copied().collect()
}

/// A node's weights as CUBICSPLINE (in-tangents, values, out-tangents per
/// key), our Catmull-Rom or Kochanek-Bartels curve exactly: the targets
/// three at a time through [`cubic_tangents`] and [`KeysWithHoldEnds::tangents`], whose
/// arithmetic is per component.
fn cubic_weights(
    values: &[Vec<f32>],
    gltf_keys: &KeysWithHoldEnds,
    frames: &[u32],
    times: &[f32],
    tl: &Timeline,
    shapes: &[KeyShape],
) -> Vec<Vec<Vec<f32>>> {
    let targets = values.first().map_or(0, Vec::len);
    let mut out = vec![vec![vec![0.0; targets]; 3]; gltf_keys.frames.len()];
    for start in (0..targets).step_by(3) {
        let lane = |v: &Vec<f32>| {
            Vec3::from_array([0, 1, 2].map(|k| v.get(start + k).copied().unwrap_or(0.0)))
        };
        let packed: Vec<Vec3> = values.iter().map(lane).collect();
        let tangents = cubic_tangents(&packed, frames, times, tl.tangents(), shapes);
        for (key, (a, v, o)) in gltf_keys
            .tangents(&packed, &tangents, tl.fps())
            .into_iter()
            .enumerate()
        {
            for k in 0..3.min(targets - start) {
                out[key][0][start + k] = a[k];
                out[key][1][start + k] = v[k];
                out[key][2][start + k] = o[k];
            }
        }
    }
    out
}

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
fn baked_animation(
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
    let samples: Vec<Vec<crate::anim::Sample>> = (0..=last).map(|f| tl.sample(f, mode)).collect();
    let times: Vec<f32> = (0..=last).map(|f| f as f32 / fps).collect();
    let input = b.floats(&times, 1, None, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for node in 0..tl.scene().len() {
        let t: Vec<Vec3> = samples.iter().map(|s| s[node].translation).collect();
        let sc: Vec<Vec3> = samples.iter().map(|s| s[node].scale).collect();
        let mut q: Vec<Quat> = samples.iter().map(|s| s[node].rotation).collect();
        for i in 1..q.len() {
            if q[i].dot(q[i - 1]) < 0.0 {
                q[i] = -q[i];
            }
        }
        // Left out: a channel that never changes and is the node's own value.
        let own = base.map(|b| b[node]);
        let mut outputs = vec![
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
        ];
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
            samplers.push(Sampler {
                input,
                output,
                interpolation: "LINEAR",
            });
            channels.push(Channel {
                sampler: samplers.len() - 1,
                target: Target { node, path },
            });
        }
    }
    if channels.is_empty() {
        return None;
    }
    Some(Animation {
        name: "animation".into(),
        samplers,
        channels,
        extras: json!({ EXTRAS_KEY: { "interpolation": "linear", "baked": true } }),
    })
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

fn animation(
    b: &mut Builder,
    tl: &Timeline,
    mode: Interpolation,
    rotations: &[Vec<Quat>],
    base: Option<&[Transform]>,
    targets: &WeightTargets,
) -> Option<Animation> {
    if tl.frames().len() < 2 {
        return None; // one keyframe: a still scene, all in the nodes
    }
    let fps = tl.fps();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    // Key times are shared by the channels of the nodes keyed at the same
    // frames (every node, where every keyframe holds every node).
    let mut inputs: HashMap<Vec<u32>, usize> = HashMap::new();
    let mut channel =
        |b: &mut Builder, node, path, output: Vec<f32>, width, interpolation, frames: &[u32]| {
            let input = *inputs.entry(frames.to_vec()).or_insert_with(|| {
                let times: Vec<f32> = frames.iter().map(|&f| f as f32 / fps).collect();
                b.floats(&times, 1, None, true)
            });
            let output = b.floats(&output, width, None, false);
            samplers.push(Sampler {
                input,
                output,
                interpolation,
            });
            channels.push(Channel {
                sampler: samplers.len() - 1,
                target: Target { node, path },
            });
        };
    for node in 0..tl.scene().len() {
        let frames = tl.node_frames(node);
        let times: Vec<f32> = frames.iter().map(|&f| f as f32 / fps).collect();
        let keys: Vec<Transform> = node_keys(tl, node).collect();
        let shapes: Vec<KeyShape> = frames
            .iter()
            .map(|&f| tl.keyframe(f).expect("its own key").shape(node))
            .collect();
        // A held key keeps its value up to the frame before the next key:
        // one more key there makes that exact at every frame.
        let gltf_keys = KeysWithHoldEnds::new(frames, &shapes);
        for (path, get) in [
            ("translation", (|t| t.translation) as fn(&Transform) -> Vec3),
            ("scale", |t| t.scale),
        ] {
            let values: Vec<Vec3> = keys.iter().map(get).collect();
            let own = base.map_or(values[0], |b| get(&b[node]));
            if values.iter().all(|v| *v == own) {
                continue; // constant: the node's own value says it
            }
            let (output, how) = match mode {
                Interpolation::Linear => (
                    gltf_keys
                        .values(&values)
                        .iter()
                        .flat_map(|v| v.to_array())
                        .collect(),
                    "LINEAR",
                ),
                Interpolation::Cubic => {
                    let tangents = cubic_tangents(&values, frames, &times, tl.tangents(), &shapes);
                    (
                        gltf_keys
                            .tangents(&values, &tangents, fps)
                            .iter()
                            .flat_map(|&(a, v, o)| [a, v, o])
                            .flat_map(|v| v.to_array())
                            .collect(),
                        "CUBICSPLINE",
                    )
                }
            };
            channel(b, node, path, output, 3, how, &gltf_keys.frames);
        }
        let track = &gltf_keys.values(&rotations[node]);
        let own = base.map_or(keys[0].rotation_deg, |b| b[node].rotation_deg);
        if keys.iter().any(|k| k.rotation_deg != own) {
            if mode == Interpolation::Cubic && tl.rotation_curve() == RotationCurve::Squad {
                // glTF has no squad: its LINEAR slerp through enough of our frames.
                let (frames, track) = dense_rotations(tl, node);
                let output = track.iter().flat_map(|q| q.to_array()).collect();
                channel(b, node, "rotation", output, 4, "LINEAR", &frames);
            } else {
                let output = track.iter().flat_map(|q| q.to_array()).collect();
                channel(b, node, "rotation", output, 4, "LINEAR", &gltf_keys.frames);
            }
        }
        if tl.scene().morph_of(node).is_some() {
            let values: Vec<Vec<f32>> = frames
                .iter()
                .map(|&f| tl.keyframe(f).expect("its own key").weights(node).to_vec())
                .collect();
            if values
                .iter()
                .any(|v| v[..] != *targets.own(node, &values[0]))
            {
                let (output, how) = match mode {
                    Interpolation::Linear => {
                        (weights_output(&[gltf_keys.values(&values)]), "LINEAR")
                    }
                    Interpolation::Cubic => (
                        weights_output(&cubic_weights(
                            &values, &gltf_keys, frames, &times, tl, &shapes,
                        )),
                        "CUBICSPLINE",
                    ),
                };
                let at = targets.draws_at[node];
                channel(b, at, "weights", output, 1, how, &gltf_keys.frames);
            }
        }
    }
    if channels.is_empty() {
        return None;
    }
    let how = match mode {
        Interpolation::Linear => "linear",
        Interpolation::Cubic => "cubic",
    };
    Some(Animation {
        name: "animation".into(),
        samplers,
        channels,
        extras: json!({ EXTRAS_KEY: {
            "interpolation": how,
            "tangents": tl.tangents(),
            "rotation": tl.rotation_curve(),
        } }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine;
    use serde_json::Value;

    /// Squad through two keys is a slerp: the export keeps only the keys;
    /// through three uneven ones it needs frames between, but not all.
    #[test]
    fn squad_is_written_with_the_fewest_frames_that_keep_it() {
        use crate::anim::scene::Scene;
        let mut scene = Scene::new();
        scene.add("spun", None, None).unwrap();
        let turned = |deg: [f32; 3]| Transform {
            rotation_deg: Vec3::from(deg),
            ..Transform::default()
        };
        let mut tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
        tl.set_length(80);
        tl.set_rotation_curve(RotationCurve::Squad);
        tl.key_nodes(40, &[(0, turned([0.0, 40.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert_eq!(frames, [0, 40]);
        assert_eq!(track.len(), 2);
        // Turning a little faster after frame 40.
        tl.key_nodes(80, &[(0, turned([0.0, 82.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert!(frames.len() > 3 && frames.len() < 81, "{frames:?}");
        assert!(frames.contains(&40) && frames.contains(&80));
        // What was kept plays within the tolerance at every frame.
        for (f, q) in frames.windows(2).zip(track.windows(2)) {
            for g in f[0]..=f[1] {
                let t = (g - f[0]) as f32 / (f[1] - f[0]) as f32;
                let ours = tl.sample_node(0, g, Interpolation::Cubic).rotation;
                assert!(angle_between(slerp(q[0], q[1], t), ours) <= SQUAD_TOLERANCE * 1.01);
            }
        }
        // The second segment evenly in a power of two of parts, and the
        // fewest: half as many would leave a frame beyond the tolerance.
        let parts = frames.iter().filter(|&&f| f > 40).count() as u32;
        assert!(parts.is_power_of_two() && parts > 1, "{frames:?}");
        let spread = |parts: u32| (0..=parts).map(move |j| 40 + j * 40 / parts);
        assert!(spread(parts).eq(frames.iter().copied().filter(|&f| f >= 40)));
        let half: Vec<u32> = spread(parts / 2).collect();
        let worst = half
            .windows(2)
            .flat_map(|w| {
                let (a, b) = (
                    tl.sample_node(0, w[0], Interpolation::Cubic).rotation,
                    tl.sample_node(0, w[1], Interpolation::Cubic).rotation,
                );
                let tl = &tl;
                (w[0]..=w[1]).map(move |g| {
                    let t = (g - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(
                        slerp(a, b, t),
                        tl.sample_node(0, g, Interpolation::Cubic).rotation,
                    )
                })
            })
            .fold(0.0f32, f32::max);
        assert!(worst > SQUAD_TOLERANCE, "{parts} parts: {worst}");
    }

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
