//! Retargeting: one skeleton's motion put on another's joints. Joints are
//! matched by name ([`match_joints`]: the same name, the same once case,
//! separators and a `mixamorig:`-style prefix are set aside, or names of
//! one group of [`ALIASES`]); each matched joint's rotation is carried
//! over relative to both rest poses: the source's change from its rest, in
//! world space, applied to the target's rest
//! (`Wₜ' = G·Wₛ'·Wₛ⁻¹·G⁻¹·Wₜ`, rotations only, `G` the turn from the
//! source's up axis to the target's), then taken back into the
//! target's parent; the root joint's travel is scaled by the ratio of the
//! two skeletons' hip heights (the legs' lengths). Unmatched joints keep
//! their pose. The rest poses are [`rest_world`]'s.

use glam::{Mat4, Quat, Vec3};

use super::Interpolation;
use super::pose::rest_world;
use super::rotation::euler_continuing;
use super::scene::{Scene, Transform};
use super::timeline::{Timeline, TimelineError};

/// Names of one joint in the rigs people bring, each group one joint
/// (compared as [`key`] makes them): Mixamo, CMU / Truebones BVH, Blender's
/// Rigify-style `.L`/`.R`, Unreal's mannequin.
pub const ALIASES: &[&[&str]] = &[
    &["hips", "pelvis", "hip"],
    &["spine", "lowerback", "spine01"],
    &["spine1", "spine02", "chest"],
    &["spine2", "spine03", "upperchest"],
    &["neck", "neck01"],
    &["head"],
    &["leftshoulder", "lclavicle", "claviclel", "shoulderl"],
    &["leftarm", "lhumerus", "upperarml", "arml"],
    &["leftforearm", "lradius", "lowerarml", "forearml"],
    &["lefthand", "lwrist", "handl"],
    &["rightshoulder", "rclavicle", "clavicler", "shoulderr"],
    &["rightarm", "rhumerus", "upperarmr", "armr"],
    &["rightforearm", "rradius", "lowerarmr", "forearmr"],
    &["righthand", "rwrist", "handr"],
    &["leftupleg", "lfemur", "thighl", "leftthigh", "upperlegl"],
    &[
        "leftleg",
        "ltibia",
        "calfl",
        "shinl",
        "leftshin",
        "lowerlegl",
    ],
    &["leftfoot", "lfoot", "footl"],
    &["lefttoebase", "ltoes", "toel", "balll", "lefttoe"],
    &["rightupleg", "rfemur", "thighr", "rightthigh", "upperlegr"],
    &[
        "rightleg",
        "rtibia",
        "calfr",
        "shinr",
        "rightshin",
        "lowerlegr",
    ],
    &["rightfoot", "rfoot", "footr"],
    &["righttoebase", "rtoes", "toer", "ballr", "righttoe"],
];

/// A joint name as names are compared: lower case, without a namespace
/// (`mixamorig:`), separators or a trailing `_jnt`.
pub fn key(name: &str) -> String {
    let name = name.rsplit(':').next().unwrap_or(name);
    let k: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
        .collect();
    k.strip_suffix("jnt").map(str::to_string).unwrap_or(k)
}

/// For each target node, the source node that drives it: the same name,
/// else the same [`key`], else a name of the same [`ALIASES`] group (or of
/// `extra`'s, the user's own table, tried first).
pub fn match_joints(source: &Scene, target: &Scene, extra: &[Vec<String>]) -> Vec<Option<usize>> {
    let keys: Vec<String> = source.nodes().iter().map(|n| key(&n.name)).collect();
    let group_of = |k: &str| -> Option<Vec<String>> {
        extra
            .iter()
            .find(|g| g.iter().any(|n| key(n) == k))
            .map(|g| g.iter().map(|n| key(n)).collect())
            .or_else(|| {
                ALIASES
                    .iter()
                    .find(|g| g.contains(&k))
                    .map(|g| g.iter().map(|n| n.to_string()).collect())
            })
    };
    target
        .nodes()
        .iter()
        .map(|t| {
            if let Some(i) = source.index_of(&t.name) {
                return Some(i);
            }
            let k = key(&t.name);
            if let Some(i) = keys.iter().position(|s| *s == k) {
                return Some(i);
            }
            let group = group_of(&k)?;
            keys.iter().position(|s| group.contains(s))
        })
        .collect()
}

fn rotation(m: &Mat4) -> Quat {
    m.to_scale_rotation_translation().1
}

/// How high the skeleton's first joint stands above its lowest at rest:
/// the legs' length, for scaling the root's travel.
fn hip_height(rest: &[Mat4], joints: &[usize]) -> f32 {
    let y = |i: usize| rest[i].w_axis.y;
    let lowest = joints.iter().map(|&i| y(i)).fold(f32::MAX, f32::min);
    joints.first().map_or(0.0, |&h| y(h) - lowest)
}

/// `source`'s motion (every frame of it, played as `mode`) on `target`'s
/// joints: a timeline of `target`'s scene keyed at each of those frames on
/// the nodes matched (`matched`, from [`match_joints`]), the others at
/// their frame-0 pose. `turn` takes the source's world axes onto the
/// target's (a Z-up file onto a Y-up character: −90° about x; else the
/// identity): its changes from rest are turned with it.
pub fn retarget(
    source: &Timeline,
    target: &Timeline,
    matched: &[Option<usize>],
    mode: Interpolation,
    turn: Quat,
) -> Result<Timeline, TimelineError> {
    let scene = target.scene();
    let (s_rest, t_rest) = (rest_world(source), rest_world(target));
    let s_rot: Vec<Quat> = s_rest.iter().map(rotation).collect();
    let t_rot: Vec<Quat> = t_rest.iter().map(rotation).collect();
    let driven: Vec<usize> = (0..scene.len()).filter(|&i| matched[i].is_some()).collect();
    // The root: the first matched node in tree order (a parent before its
    // children), its travel scaled by the legs' lengths.
    let root = driven.first().copied();
    let sources: Vec<usize> = driven.iter().filter_map(|&i| matched[i]).collect();
    let scale = match (hip_height(&s_rest, &sources), hip_height(&t_rest, &driven)) {
        (s, t) if s > 1e-6 && t > 1e-6 => t / s,
        _ => 1.0,
    };
    let first = target.sample(0, Interpolation::Linear);
    let mut out = Timeline::new(scene.clone(), first_transforms(&first))?;
    out.set_fps(source.fps())?;
    out.set_length(source.length());
    let mut s_pose = super::Pose::new(source.scene());
    let mut previous: Vec<Vec3> = first.iter().map(|s| s.rotation_deg).collect();
    for frame in 0..=source.last_frame().max(source.length().saturating_sub(1)) {
        s_pose.update(source, frame, mode);
        let mut world_rot: Vec<Quat> = Vec::with_capacity(scene.len());
        let mut keys: Vec<(usize, Transform)> = Vec::with_capacity(driven.len());
        for (i, node) in scene.nodes().iter().enumerate() {
            let parent_rot = node.parent.map_or(Quat::IDENTITY, |p| world_rot[p]);
            let Some(s) = matched[i] else {
                world_rot.push(parent_rot * first[i].rotation);
                continue;
            };
            let s_now = rotation(&s_pose.world(s));
            let change = turn * s_now * s_rot[s].inverse() * turn.inverse();
            let w = (change * t_rot[i]).normalize();
            world_rot.push(w);
            let local = (parent_rot.inverse() * w).normalize();
            let translation = if Some(i) == root {
                // Where it stands at rest, moved as far as the source's
                // root has moved from its own rest, scaled.
                let moved =
                    turn * (s_pose.world(s).w_axis.truncate() - s_rest[s].w_axis.truncate());
                let parent = node.parent.map_or(Mat4::IDENTITY, |p| t_rest[p]).inverse();
                parent.transform_point3(t_rest[i].w_axis.truncate() + moved * scale)
            } else {
                first[i].translation
            };
            let rotation_deg = euler_continuing(local, previous[i]);
            previous[i] = rotation_deg;
            keys.push((
                i,
                Transform {
                    translation,
                    rotation_deg,
                    scale: first[i].scale,
                },
            ));
        }
        if frame == 0 {
            let mut at0 = first_transforms(&first);
            for (i, t) in &keys {
                at0[*i] = *t;
            }
            out = Timeline::new(scene.clone(), at0)?;
            out.set_fps(source.fps())?;
            out.set_length(source.length());
        } else {
            out.key_nodes(frame, &keys)?;
        }
    }
    Ok(out)
}

fn first_transforms(first: &[super::Sample]) -> Vec<Transform> {
    first
        .iter()
        .map(|s| Transform {
            translation: s.translation,
            rotation_deg: s.rotation_deg,
            scale: s.scale,
        })
        .collect()
}
