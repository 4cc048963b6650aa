//! Motion capture in: a BVH file ([`parse`]) as a skeleton of nodes, one
//! per joint, keyed at every frame of its MOTION, with a skinned mesh of
//! octahedral bones ([`skeleton`]) that shows it.
//!
//! What each joint's values mean, as Blender's BVH importer reads them
//! (Blender 5.0's `import_bvh.py`: its answers are the tests' truth):
//! - A joint sits at its OFFSET in its parent's frame. Position channels,
//!   where it has them, say where it is instead, axis by axis (three.js's
//!   BVHLoader adds them to the OFFSET; the two agree on files whose
//!   position channels are those of a root at OFFSET 0, the CMU
//!   convention, and differ on files like Blender's own, whose every joint
//!   has position channels equal to its OFFSET).
//! - Its rotation is the product of its rotation channels in the order the
//!   file lists them, each about its own axis by its angle in degrees
//!   (`Zrotation Xrotation Yrotation` is Rz·Rx·Ry, applied to the joint's
//!   children).
//! - Axes are the file's own: nothing is turned to make Y or Z up.
//! - Frame `k` of the MOTION is frame `k` of the timeline, at 1 / Frame
//!   Time frames a second: a whole number when the frame time is that
//!   number's written to six places (0.041667 is 24).
//!
//! The keys are made from the frames as a glTF file's are from its curves
//! ([`crate::formats::gltf::fit::keyed_on_frames`]): every frame of a joint
//! that moves is a key, its Euler angles running on from frame to frame; a
//! joint whose channels never change is not keyed after frame 0.

pub mod parse;
mod skeleton;

use std::path::Path;

use glam::{DQuat, DVec3, Quat, Vec3, Vec4};

use super::gltf::GltfError;
use super::gltf::curve::{Channel as Curve, Interp, NodeCurves, Track};
use super::gltf::fit::{self, Playback};
use super::gltf::import::{Imported, read_limited};
use crate::anim::curve::{Interpolation, Tangents};
use crate::anim::document::Document;
use crate::anim::scene::{Mesh, Scene};
use crate::common::material::{Material, Shader, ShapeRef};
use parse::{Bvh, Channel, Joint};

/// The colour of the bones (linear RGB): Blender's bone grey, lightened.
const BONE_COLOR: [f32; 3] = [0.62, 0.62, 0.66];

/// Reads a `.bvh` file.
pub fn import(path: &Path) -> Result<Imported, GltfError> {
    let bytes = read_limited(path)?;
    import_text(&String::from_utf8_lossy(&bytes), path)
}

/// Imports a BVH file's text; `path` names it in errors, and its stem
/// names the skeleton's mesh and its one animation.
pub fn import_text(text: &str, path: &Path) -> Result<Imported, GltfError> {
    let bvh = parse::parse(text)
        .map_err(|e| GltfError::invalid(path, format!("line {}", e.line), e.detail))?;
    let stem = path
        .file_stem()
        .map_or("motion".into(), |s| s.to_string_lossy().into_owned());
    let (scene, renamed) = skeleton_scene(&bvh, &stem);
    let fps = frames_per_second(bvh.frame_time);
    let curves: Vec<NodeCurves> = bvh
        .joints
        .iter()
        .map(|j| joint_curves(&bvh, j, fps))
        .chain(
            (scene.len() > bvh.joints.len())
                .then(|| NodeCurves::fixed(Vec3::ZERO, Quat::IDENTITY, Vec3::ONE)),
        )
        .collect();
    let playback = Playback {
        fps,
        mode: Interpolation::Linear,
        tangents: Tangents::Uniform,
    };
    let frames = bvh.frames() as u32;
    let mut timeline = fit::keyed_on_frames(scene, &curves, frames.saturating_sub(1), &playback)
        .map_err(|e| GltfError::Unsupported {
            path: path.to_path_buf(),
            detail: format!("the motion cannot be keyed: {e}"),
        })?;
    timeline.set_length(frames.max(1));
    let mut warnings = Vec::new();
    if renamed > 0 {
        warnings.push(format!(
            "{renamed} repeated joint names were made unique (`name.001`, ...)"
        ));
    }
    Ok(Imported {
        document: Document::from(timeline),
        warnings,
        animations: vec![format!("0 \"{stem}\"")],
        imported: vec![0],
        mode: Interpolation::Linear,
        playing: Some(stem),
    })
}

/// Frames a second for a frame time: the whole number whose frame time,
/// written to six decimal places, this is (exporters write 1/24 as
/// 0.041667), else its exact reciprocal.
fn frames_per_second(frame_time: f64) -> f32 {
    let exact = 1.0 / frame_time;
    let whole = exact.round();
    if whole >= 1.0 && (frame_time - 1.0 / whole).abs() <= 5.000_001e-7 {
        whole as f32
    } else {
        exact as f32
    }
}

/// A node per joint, in the file's order (unique names), and after them a
/// root named `stem` drawing the bones; and how many joints were renamed.
fn skeleton_scene(bvh: &Bvh, stem: &str) -> (Scene, usize) {
    let mut scene = Scene::new();
    let mut renamed = 0;
    let mut heads: Vec<Vec3> = Vec::with_capacity(bvh.joints.len());
    for j in &bvh.joints {
        let name = scene.unique_name(&j.name, &[]);
        renamed += usize::from(name != j.name);
        scene
            .add(&name, j.parent, None)
            .expect("BVH joints nest depth first, with names made unique");
        let offset = j.offset.as_vec3();
        heads.push(j.parent.map_or(offset, |p| heads[p] + offset));
    }
    let names: Vec<String> = scene.nodes().iter().map(|n| n.name.clone()).collect();
    let parents: Vec<Option<usize>> = bvh.joints.iter().map(|j| j.parent).collect();
    let ends: Vec<Vec<Vec3>> = bvh
        .joints
        .iter()
        .map(|j| j.ends.iter().map(|e| e.as_vec3()).collect())
        .collect();
    let mesh_name = scene.unique_name(stem, &[]);
    if let Some(mesh) = skeleton::bone_mesh(&mesh_name, &names, &heads, &parents, &ends) {
        let shape = ShapeRef::Custom(scene.add_mesh(mesh));
        let mut material = Material::new(Shader::Lambert);
        material
            .set("color", &BONE_COLOR)
            .expect("lambert has a colour");
        scene
            .add(&mesh_name, None, Some(Mesh { shape, material }))
            .expect("a unique name at the root");
    }
    (scene, renamed)
}

/// A joint's translation and rotation at every frame, as linear curves
/// keyed on the frames (or its rest value, where a channel never changes).
fn joint_curves(bvh: &Bvh, joint: &Joint, fps: f32) -> NodeCurves {
    let frames = bvh.frames();
    let at = |f: usize| -> (DVec3, DQuat) { local(joint, &bvh.frame(f)[joint.first..]) };
    let rest = (joint.offset, DQuat::IDENTITY);
    let (first_t, first_r) = if frames > 0 { at(0) } else { rest };
    let mut translations = Vec::with_capacity(frames);
    let mut rotations = Vec::with_capacity(frames);
    for f in 0..frames {
        let (t, r) = at(f);
        translations.push(t.as_vec3().extend(0.0));
        rotations.push(Vec4::from(r.as_quat()));
    }
    let times: Vec<f32> = (0..frames).map(|f| f as f32 / fps).collect();
    let has = |pos: bool| {
        joint
            .channels
            .iter()
            .any(|c| matches!(c, Channel::Position(_)) == pos)
    };
    let track = |values: Vec<Vec4>, rotation: bool, fixed: Vec4| {
        if values.iter().all(|v| *v == fixed) {
            Curve::Fixed(fixed)
        } else {
            Curve::Track(Track {
                times: times.clone(),
                values,
                interp: Interp::Linear,
                rotation,
            })
        }
    };
    NodeCurves {
        translation: if has(true) {
            track(translations, false, first_t.as_vec3().extend(0.0))
        } else {
            Curve::Fixed(joint.offset.as_vec3().extend(0.0))
        },
        rotation: if has(false) {
            track(rotations, true, Vec4::from(first_r.as_quat()))
        } else {
            Curve::Fixed(Vec4::from(Quat::IDENTITY))
        },
        scale: Curve::Fixed(Vec3::ONE.extend(0.0)),
        weights: Vec::new(),
    }
}

/// A joint's translation and rotation from its channels' values (`values`
/// starts at its first channel).
fn local(joint: &Joint, values: &[f64]) -> (DVec3, DQuat) {
    let mut t = joint.offset;
    let mut r = DQuat::IDENTITY;
    for (c, &v) in joint.channels.iter().zip(values) {
        match *c {
            Channel::Position(axis) => t[axis] = v,
            Channel::Rotation(axis) => {
                r *= DQuat::from_axis_angle(DVec3::AXES[axis], v.to_radians());
            }
        }
    }
    (t, r.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_times_written_to_six_places_are_whole_frame_rates() {
        for (t, fps) in [
            (0.041667, 24.0),
            (0.033333, 30.0),
            (0.0333333333, 30.0),
            (0.008333, 120.0),
            (0.016667, 60.0),
            (1.0, 1.0),
            (0.04, 25.0),
        ] {
            assert_eq!(frames_per_second(t), fps, "{t}");
        }
        for (t, fps) in [(0.0417, 1.0 / 0.0417), (0.03, 1.0 / 0.03), (2.0, 0.5)] {
            assert_eq!(frames_per_second(t), fps as f32, "{t}");
        }
    }

    fn imported(text: &str) -> Imported {
        import_text(text, Path::new("walk.bvh")).unwrap_or_else(|e| panic!("{e}"))
    }

    const ARM: &str = "HIERARCHY\nROOT hips\n{\n OFFSET 0 1 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT arm\n {\n  OFFSET 0 2 0\n  CHANNELS 1 Zrotation\n  JOINT hand\n  {\n   OFFSET 0 3 0\n   CHANNELS 1 Xrotation\n   End Site\n   {\n    OFFSET 0 1 0\n   }\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n0 1 0 0 5\n0 1 0 90 5\n0 1 0 45 5\n";

    #[test]
    fn a_joint_that_never_moves_is_keyed_at_frame_0_only() {
        let im = imported(ARM);
        let tl = &im.document.timeline;
        assert_eq!(tl.fps(), 2.0);
        assert_eq!(tl.length(), 3);
        // hips: positions that stay; arm: a rotation that moves; hand: one
        // that stays at 5°, kept from frame 0 on.
        assert_eq!(tl.node_frames(0), [0]);
        assert_eq!(tl.node_frames(1), [0, 1, 2]);
        assert_eq!(tl.node_frames(2), [0]);
        assert!((tl.sample(2, Interpolation::Linear)[2].rotation_deg.x - 5.0).abs() < 1e-4);
        assert_eq!(im.playing.as_deref(), Some("walk"));
        assert!(im.warnings.is_empty());
    }

    #[test]
    fn the_bones_are_drawn_from_each_joint_to_the_next_at_rest() {
        let im = imported(ARM);
        let scene = im.document.timeline.scene();
        assert_eq!(scene.nodes()[3].name, "walk");
        let mesh = &scene.meshes()[0];
        let skin = mesh.skin.as_ref().unwrap();
        // Heads at rest: the OFFSETs summed down the chain.
        let heads: Vec<Vec3> = skin
            .inverse_bind
            .iter()
            .map(|m| -m.w_axis.truncate())
            .collect();
        assert_eq!(
            heads,
            [Vec3::Y, Vec3::new(0.0, 3.0, 0.0), Vec3::new(0.0, 6.0, 0.0)]
        );
        let top = mesh
            .geometry
            .vertices
            .iter()
            .map(|v| mesh.placement.transform_point3(Vec3::from(v.position)).y)
            .fold(f32::MIN, f32::max);
        // The hand's bone ends at its End Site, 7 up.
        assert!((top - 7.0).abs() < 1e-5, "{top}");
    }

    #[test]
    fn a_file_without_frames_or_bones_or_with_repeated_names_imports() {
        // No frames: the rest pose.
        let still = imported(&ARM.replace("Frames: 3", "Frames: 0"));
        assert_eq!(still.document.timeline.frames(), [0]);
        assert_eq!(still.document.timeline.length(), 1);
        assert_eq!(
            still.document.timeline.sample(0, Interpolation::Linear)[1].translation,
            Vec3::new(0.0, 2.0, 0.0)
        );
        // One joint, no bone to draw: no mesh, no node for one.
        let one = imported(
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\n}\nMOTION\nFrames: 2\nFrame Time: 1\n0\n10\n",
        );
        assert_eq!(one.document.timeline.scene().len(), 1);
        assert!(one.document.timeline.scene().meshes().is_empty());
        // Names said twice and three times: made unique, and said so.
        let twice = imported(
            &ARM.replace("JOINT arm", "JOINT hips")
                .replace("JOINT hand", "JOINT hips"),
        );
        let names: Vec<&str> = twice
            .document
            .timeline
            .scene()
            .nodes()
            .iter()
            .map(|n| n.name.as_str())
            .collect();
        assert_eq!(names, ["hips", "hips.001", "hips.002", "walk"]);
        assert_eq!(
            twice.warnings,
            ["2 repeated joint names were made unique (`name.001`, ...)"]
        );
    }

    fn joint(channels: &[Channel]) -> Joint {
        Joint {
            name: "j".into(),
            parent: None,
            offset: DVec3::new(1.0, 2.0, 3.0),
            channels: channels.to_vec(),
            first: 0,
            ends: Vec::new(),
            line: 1,
        }
    }

    #[test]
    fn rotations_compose_in_the_files_order_and_positions_replace_the_offset() {
        use Channel::*;
        let deg = |a: f64| a.to_radians();
        let zxy = joint(&[Rotation(2), Rotation(0), Rotation(1), Position(1)]);
        let (t, r) = local(&zxy, &[30.0, 40.0, 50.0, -7.0]);
        let want = DQuat::from_rotation_z(deg(30.0))
            * DQuat::from_rotation_x(deg(40.0))
            * DQuat::from_rotation_y(deg(50.0));
        assert!(r.abs_diff_eq(want, 1e-12), "{r} {want}");
        // Only y has a channel: x and z stay at the OFFSET.
        assert_eq!(t, DVec3::new(1.0, -7.0, 3.0));
        let xyz = joint(&[Rotation(0), Rotation(1), Rotation(2)]);
        let (t, r) = local(&xyz, &[30.0, 40.0, 50.0]);
        let want = DQuat::from_rotation_x(deg(30.0))
            * DQuat::from_rotation_y(deg(40.0))
            * DQuat::from_rotation_z(deg(50.0));
        assert!(r.abs_diff_eq(want, 1e-12));
        assert_eq!(t, DVec3::new(1.0, 2.0, 3.0));
    }
}
