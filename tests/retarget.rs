//! Retargeting (`inbetween retarget`, `anim::retarget`): a motion put on
//! its own skeleton is itself; on a copy twice the size its rotations are
//! the same and its root travels twice as far; on a copy whose joints are
//! named another rig's way (Rigify's `thigh.L`, `pelvis`) the aliases
//! match them and the result is the same. The skeleton is a CMU-style BVH
//! file (tests/bvh/cmu_style.bvh), posed at every frame.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{Quat, Vec3};
use inbetween::anim::retarget::{match_joints, retarget};
use inbetween::anim::{Interpolation, Pose, Timeline};
use inbetween::formats::{bvh, keyframe};

fn cmu_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bvh/cmu_style.bvh"))
        .unwrap()
}

fn imported(text: &str, name: &str) -> Timeline {
    bvh::import_text(text, Path::new(name))
        .unwrap()
        .document
        .timeline
}

/// The file with every OFFSET and the root's positions times `k`.
fn scaled(text: &str, k: f64) -> String {
    let mut motion = false;
    let times = |w: &str| format!("{:.6}", w.parse::<f64>().unwrap() * k);
    text.lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("OFFSET") {
                let indent = &l[..l.len() - t.len()];
                let v: Vec<String> = t.split_whitespace().skip(1).map(times).collect();
                format!("{indent}OFFSET {}", v.join(" "))
            } else if t.starts_with("Frame Time") {
                motion = true;
                l.to_string()
            } else if motion && !t.is_empty() {
                let mut v: Vec<String> = t.split_whitespace().map(str::to_string).collect();
                for x in v.iter_mut().take(3) {
                    *x = times(x);
                }
                v.join(" ")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every node's world position at every frame, by node name.
fn positions(tl: &Timeline, names: &[&str]) -> Vec<Vec<Vec3>> {
    let mut pose = Pose::new(tl.scene());
    (0..tl.length())
        .map(|f| {
            pose.update(tl, f, Interpolation::Linear);
            names
                .iter()
                .map(|n| {
                    pose.world(tl.scene().index_of(n).unwrap())
                        .w_axis
                        .truncate()
                })
                .collect()
        })
        .collect()
}

fn worst(a: &[Vec<Vec3>], b: &[Vec<Vec3>]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| p.distance(*q)))
        .fold(0.0, f32::max)
}

const JOINTS: [&str; 8] = [
    "Hips",
    "LeftUpLeg",
    "LeftFoot",
    "RightFoot",
    "Head",
    "LeftHand",
    "RightHand",
    "RThumb",
];

#[test]
fn a_motion_on_its_own_skeleton_is_itself() {
    let source = imported(&cmu_text(), "walk.bvh");
    let matched = match_joints(source.scene(), source.scene(), &[]);
    assert!(matched.iter().enumerate().all(|(i, m)| *m == Some(i)));
    let out = retarget(
        &source,
        &source,
        &matched,
        Interpolation::Linear,
        Quat::IDENTITY,
    )
    .unwrap();
    assert_eq!((out.fps(), out.length()), (source.fps(), source.length()));
    let miss = worst(&positions(&out, &JOINTS), &positions(&source, &JOINTS));
    // 30 units tall: f32 rounding through the Euler angles of every key,
    // within a millionth of that.
    eprintln!("onto itself: {miss:.2e} at most");
    assert!(miss < 1e-6 * 30.0, "{miss}");
}

#[test]
fn on_a_copy_twice_the_size_the_root_travels_twice_as_far() {
    let text = cmu_text();
    let source = imported(&text, "walk.bvh");
    let big = imported(&scaled(&text, 2.0), "big.bvh");
    let matched = match_joints(source.scene(), big.scene(), &[]);
    let out = retarget(
        &source,
        &big,
        &matched,
        Interpolation::Linear,
        Quat::IDENTITY,
    )
    .unwrap();
    // The big file moves as the small one does, twice the size: the
    // retargeted motion is the big file's own.
    let miss = worst(&positions(&out, &JOINTS), &positions(&big, &JOINTS));
    eprintln!("onto the copy twice the size: {miss:.2e} at most");
    assert!(miss < 1e-6 * 60.0, "{miss}");
    let (a, b) = (
        out.sample(50, Interpolation::Linear),
        source.sample(50, Interpolation::Linear),
    );
    for (i, name) in source.scene().nodes().iter().enumerate().skip(1).take(30) {
        assert!(
            inbetween::anim::rotation::angle_between(a[i].rotation, b[i].rotation) < 1e-4,
            "{}",
            name.name
        );
    }
}

/// CMU's names as another rig has them.
fn renamed(text: &str) -> String {
    let mut t = text.to_string();
    for (from, to) in [
        ("ROOT Hips", "ROOT pelvis"),
        ("JOINT LeftUpLeg", "JOINT thigh.L"),
        ("JOINT LeftLeg", "JOINT calf.L"),
        ("JOINT LeftFoot", "JOINT foot.L"),
        ("JOINT RightUpLeg", "JOINT thigh.R"),
        ("JOINT RightLeg", "JOINT calf.R"),
        ("JOINT RightFoot", "JOINT foot.R"),
        ("JOINT LeftHand", "JOINT mixamorig:LeftHand"),
        ("JOINT Head", "JOINT head_jnt"),
    ] {
        assert!(t.contains(from), "{from}");
        t = t.replacen(from, to, 1);
    }
    t
}

#[test]
fn named_another_way_the_aliases_match_and_the_motion_is_the_same() {
    let text = cmu_text();
    let source = imported(&text, "walk.bvh");
    let other = imported(&renamed(&text), "other.bvh");
    let matched = match_joints(source.scene(), other.scene(), &[]);
    let name = |i: usize| &other.scene().nodes()[i].name;
    let unmatched: Vec<&String> = (0..other.scene().len())
        .filter(|&i| matched[i].is_none())
        .map(name)
        .collect();
    // Only the skeleton's mesh node, named after its file.
    assert_eq!(unmatched, ["other"]);
    let out = retarget(
        &source,
        &other,
        &matched,
        Interpolation::Linear,
        Quat::IDENTITY,
    )
    .unwrap();
    let theirs = [
        "pelvis",
        "thigh.L",
        "foot.L",
        "foot.R",
        "head_jnt",
        "mixamorig:LeftHand",
    ];
    let ours = [
        "Hips",
        "LeftUpLeg",
        "LeftFoot",
        "RightFoot",
        "Head",
        "LeftHand",
    ];
    let miss = worst(&positions(&out, &theirs), &positions(&source, &ours));
    eprintln!("onto the renamed copy: {miss:.2e} at most");
    assert!(miss < 1e-6 * 30.0, "{miss}");
    // Without the table, a name it lacks is matched by the user's alias.
    let odd = imported(&text.replacen("JOINT LeftFoot", "JOINT Zeh", 1), "odd.bvh");
    let plain = match_joints(source.scene(), odd.scene(), &[]);
    let zeh = odd.scene().index_of("Zeh").unwrap();
    assert_eq!(plain[zeh], None);
    let aliased = match_joints(
        source.scene(),
        odd.scene(),
        &[vec!["Zeh".into(), "LeftFoot".into()]],
    );
    assert_eq!(aliased[zeh], source.scene().index_of("LeftFoot"));
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("retarget");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_cli_adds_the_motion_as_a_clip_of_the_character() {
    let text = cmu_text();
    let target = scratch("other.bvh");
    std::fs::write(&target, renamed(&text)).unwrap();
    let out = scratch("other.json");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bvh/cmu_style.bvh");
    let run = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg("retarget")
        .arg(&source)
        .arg("--onto")
        .arg(&target)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("matched 31 of 32 joints") && stderr.contains("kept their pose: other"),
        "{stderr}"
    );
    let doc = keyframe::load(&out).unwrap();
    assert_eq!(doc.clip_names(), ["Action", "cmu_style"]);
    assert_eq!(doc.active_clip(), Some("cmu_style"));
    let miss = worst(
        &positions(&doc.timeline, &["pelvis", "foot.R"]),
        &positions(&imported(&text, "walk.bvh"), &["Hips", "RightFoot"]),
    );
    assert!(miss < 1e-6 * 30.0, "{miss}");
}

/// Blender's own BVH exporter's file of an armature's action
/// (tests/bvh/rig_walk.bvh, Z up as Blender writes it) put on the glTF
/// Blender exported of the same armature and action (tests/blender/rig.glb,
/// Y up): every joint where the glTF's own animation has it, relative to the
/// skeleton's root (the BVH carries the bones, not the armature object's
/// own travel), at every frame the two share (the BVH at 24 fps, the glTF
/// read at 30: every fourth BVH frame is every fifth glTF frame).
#[test]
fn blenders_bvh_on_blenders_gltf_of_the_same_armature_moves_as_the_gltf() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bvh = inbetween::formats::open::open(&root.join("tests/bvh/rig_walk.bvh"))
        .unwrap()
        .document
        .timeline;
    let glb = inbetween::formats::open::open(&root.join("tests/blender/rig.glb"))
        .unwrap()
        .document
        .timeline;
    let matched = match_joints(bvh.scene(), glb.scene(), &[]);
    let named = |i: usize| glb.scene().nodes()[i].name.as_str();
    let driven: Vec<&str> = (0..glb.scene().len())
        .filter(|&i| matched[i].is_some())
        .map(named)
        .collect();
    assert_eq!(driven, ["lower", "middle", "upper"]);
    let z_up = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let out = retarget(&bvh, &glb, &matched, Interpolation::Linear, z_up).unwrap();
    let joints = ["lower", "middle", "upper"];
    let (mut ours, mut theirs) = (Pose::new(out.scene()), Pose::new(glb.scene()));
    let mut worst = 0.0f32;
    for k in (0..49).step_by(4) {
        ours.update(&out, k, Interpolation::Linear);
        theirs.update(&glb, k * 5 / 4, Interpolation::Linear);
        let at = |p: &Pose, j: &str| {
            let i = glb.scene().index_of(j).unwrap();
            let root = glb.scene().index_of("lower").unwrap();
            (p.world(i).w_axis - p.world(root).w_axis).truncate()
        };
        for j in joints {
            let miss = at(&ours, j).distance(at(&theirs, j));
            assert!(miss < 1e-4, "frame {k} `{j}`: {miss}");
            worst = worst.max(miss);
        }
        // The root stays on the floor.
        assert!(
            ours.world(glb.scene().index_of("lower").unwrap())
                .w_axis
                .y
                .abs()
                < 1e-6
        );
    }
    eprintln!("Blender's BVH on Blender's glTF: {worst:.2e} at most");
}
