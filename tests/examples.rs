//! The shipped examples keep what the README says of them: every one loops
//! without a hold or a jump, linear and cubic differ where the README says
//! they do, the smooth twin differs from its slerp twin only in that, and
//! the balls and moons do not pass through each other.

use std::path::{Path, PathBuf};

use glam::Vec3;
use inbetween::anim::{Document, Interpolation, Pose, RotationCurve};
use inbetween::formats::keyframe;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn load(name: &str) -> Document {
    keyframe::load(&assets().join(format!("{name}.json"))).unwrap()
}

const LOOPS: &[&str] = &[
    "robot-arm",
    "pendulum-chain",
    "pendulum-chain-smooth",
    "orbits",
    "shader-gallery",
    "walk-cycle",
    "newtons-cradle",
    "crane",
    "waving-creature",
];

/// Where every mesh is at `frame` (a point off its centre, so that turning
/// in place counts), and the camera's eye if it is keyed.
fn points(doc: &Document, frame: u32, mode: Interpolation) -> Vec<Vec3> {
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, frame, mode);
    let mut out: Vec<Vec3> = pose
        .draws()
        .map(|(_, m, _)| m.transform_point3(Vec3::splat(0.7)))
        .collect();
    if let Some(c) = tl.camera_at(frame, mode) {
        out.push(Vec3::from(c.eye));
    }
    out
}

fn biggest_move(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (*p - *q).length())
        .fold(0.0, f32::max)
}

#[test]
fn every_example_is_listed_here() {
    let mut found: Vec<String> = std::fs::read_dir(assets())
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "json")
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    found.sort();
    let mut listed: Vec<String> = LOOPS.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(found, listed);
}

#[test]
fn loops_close_without_a_hold_or_a_jump() {
    for name in LOOPS {
        let doc = load(name);
        let len = doc.timeline.length();
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            let frames: Vec<Vec<Vec3>> = (0..=len).map(|f| points(&doc, f, mode)).collect();
            let mut steps: Vec<f32> = frames
                .windows(2)
                .take(len as usize - 1)
                .map(|w| biggest_move(&w[0], &w[1]))
                .collect();
            steps.sort_by(f32::total_cmp);
            let median = steps[steps.len() / 2];
            assert!(median > 1e-3, "{name}: nothing moves");
            // The frame after the last one played is frame 0 again...
            let closing = biggest_move(&frames[0], &frames[len as usize]);
            assert!(
                closing < median,
                "{name} {mode:?}: frame {len} is {closing} from frame 0 (median step {median})"
            );
            // ...so the wrap from the last frame to frame 0 is a step like the others.
            let wrap = biggest_move(&frames[len as usize - 1], &frames[0]);
            assert!(
                wrap > 0.1 * median && wrap < 4.0 * median,
                "{name} {mode:?}: the wrap moves {wrap} (median step {median})"
            );
        }
    }
}

/// What the README says: in these examples linear and cubic interpolation
/// part by at least this much (world units) on this node.
const CUBIC_SHOWS: &[(&str, &str, f32)] = &[
    ("orbits", "comet", 0.3),
    ("crane", "crate", 0.1),
    ("pendulum-chain-smooth", "bob", 0.05),
    ("newtons-cradle", "ball0", 0.01),
];

#[test]
fn linear_and_cubic_differ_where_the_readme_says() {
    for &(name, node, at_least) in CUBIC_SHOWS {
        let doc = load(name);
        let tl = &doc.timeline;
        let n = tl.scene().index_of(node).unwrap();
        let (mut lin, mut cub) = (Pose::new(tl.scene()), Pose::new(tl.scene()));
        let mut most = 0.0f32;
        for f in 0..tl.length() {
            lin.update(tl, f, Interpolation::Linear);
            cub.update(tl, f, Interpolation::Cubic);
            let d = lin.world(n).w_axis - cub.world(n).w_axis;
            most = most.max(d.truncate().length());
        }
        assert!(most >= at_least, "{name}: {node} parts by {most} only");
    }
}

#[test]
fn the_smooth_twin_differs_from_the_slerp_twin_only_in_its_rotations() {
    let slerp = load("pendulum-chain");
    let mut smooth = load("pendulum-chain-smooth");
    assert_eq!(slerp.timeline.rotation_curve(), RotationCurve::Slerp);
    assert_eq!(smooth.timeline.rotation_curve(), RotationCurve::Squad);
    smooth.timeline.set_rotation_curve(RotationCurve::Slerp);
    assert_eq!(smooth, slerp);
}

/// Smallest gap between two spheres (centre distance minus both radii) over
/// every frame in both modes; a sphere's radius is its world scale.
fn closest(doc: &Document, a: &str, b: &str) -> f32 {
    let tl = &doc.timeline;
    let (ia, ib) = (
        tl.scene().index_of(a).unwrap(),
        tl.scene().index_of(b).unwrap(),
    );
    let mut pose = Pose::new(tl.scene());
    let mut gap = f32::MAX;
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        for f in 0..=tl.length() {
            pose.update(tl, f, mode);
            let (wa, wb) = (pose.world(ia), pose.world(ib));
            let ra = wa.x_axis.truncate().length();
            let rb = wb.x_axis.truncate().length();
            let d = (wa.w_axis - wb.w_axis).truncate().length();
            gap = gap.min(d - ra - rb);
        }
    }
    gap
}

#[test]
fn balls_moons_and_comets_keep_apart() {
    let cradle = load("newtons-cradle");
    for i in 0..4 {
        let gap = closest(&cradle, &format!("ball{i}"), &format!("ball{}", i + 1));
        assert!(gap > -1e-3, "balls {i} and {}: {gap}", i + 1);
    }
    let orbits = load("orbits");
    for (a, b) in [
        ("moon", "planet"),
        ("comet", "sun"),
        ("comet", "planet"),
        ("comet", "giant"),
    ] {
        let gap = closest(&orbits, a, b);
        assert!(gap > 0.05, "{a} and {b}: {gap}");
    }
}
