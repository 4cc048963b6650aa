//! The generated scenes (`inbetween generate`, the benchmarks, the scale
//! tests): what their documentation promises, checked value by value, so
//! that a scene that only has the right number of nodes does not pass.

use glam::Vec3;
use inbetween::anim::{Interpolation, Pose};
use inbetween::common::material::{Shader, Shape};
use inbetween::generate::{Spec, grid, key_frames};
use inbetween::view::stage::Camera;

fn spec(nodes: usize) -> Spec {
    Spec {
        nodes,
        ..Spec::default()
    }
}

#[test]
fn another_spec_makes_another_scene() {
    assert_ne!(grid(&spec(300)).timeline, grid(&spec(301)).timeline);
}

#[test]
fn key_frames_start_at_zero_with_gaps_of_5_to_15() {
    assert_eq!(key_frames(1), [0]);
    assert_eq!(key_frames(0), [0], "at least one");
    let f = key_frames(40);
    assert_eq!(f.len(), 40);
    assert_eq!(f[0], 0);
    for w in f.windows(2) {
        assert!((5..=15).contains(&(w[1] - w[0])), "{w:?}");
    }
    // 5 + (k * 7) % 11 for k = 1, 2, 3: 12, 8, 15.
    assert_eq!(&f[..4], &[0, 12, 20, 35]);
}

/// Arms of a base and `links` links, each link on the one before; the
/// bases on a square grid 2.5 apart, centred on the origin.
#[test]
fn arms_stand_on_a_centred_grid_and_chain_their_links() {
    let d = grid(&spec(45)); // 9 arms on a 3x3 grid
    let tl = &d.timeline;
    let scene = tl.scene();
    let home = tl.keyframe(0).unwrap().transforms().unwrap();
    let mut bases = Vec::new();
    for (i, n) in scene.nodes().iter().enumerate() {
        let (arm, link) = (i / 5, i % 5);
        if link == 0 {
            assert_eq!(n.name, format!("arm{arm}"));
            assert_eq!(n.parent, None);
            bases.push(home[i].translation);
            assert_eq!(home[i].translation.y, 0.3);
            assert_eq!(home[i].scale, Vec3::splat(0.3));
            assert_eq!((home[i].rotation_deg.x, home[i].rotation_deg.z), (0.0, 0.0));
            assert!(home[i].rotation_deg.y.abs() <= 180.0);
        } else {
            assert_eq!(n.name, format!("arm{arm}.link{}", link - 1));
            assert_eq!(n.parent, Some(i - 1));
            assert_eq!(home[i].translation, Vec3::new(0.0, 2.2, 0.0));
            assert_eq!(home[i].scale, Vec3::splat(0.8));
            let r = home[i].rotation_deg;
            assert_eq!((r.x, r.y), (0.0, 0.0));
            assert!(r.z.abs() <= 30.0, "{r}");
        }
    }
    // The turns are spread over their ranges, not one value.
    let mut turns: Vec<f32> = (0..45)
        .map(|i| home[i].rotation_deg.y + home[i].rotation_deg.z)
        .collect();
    turns.sort_by(f32::total_cmp);
    turns.dedup();
    assert_eq!(turns.len(), 45, "{turns:?}");
    let mut xs: Vec<f32> = bases.iter().map(|b| b.x).collect();
    let mut zs: Vec<f32> = bases.iter().map(|b| b.z).collect();
    xs.sort_by(f32::total_cmp);
    zs.sort_by(f32::total_cmp);
    xs.dedup();
    zs.dedup();
    assert_eq!(xs, [-2.5, 0.0, 2.5]);
    assert_eq!(zs, [-2.5, 0.0, 2.5]);
    // The first row runs along x.
    assert_eq!(bases[0], Vec3::new(-2.5, 0.3, -2.5));
    assert_eq!(bases[1], Vec3::new(0.0, 0.3, -2.5));
    assert_eq!(bases[3], Vec3::new(-2.5, 0.3, 0.0));
}

/// Every key after the first wobbles each node about its home: up to 0.2
/// up or down, 25° about x and z, 40° about y; the scale stays.
#[test]
fn keys_wobble_each_node_about_its_home() {
    let d = grid(&spec(200));
    let tl = &d.timeline;
    assert_eq!(tl.frames(), &key_frames(16)[..]);
    let home = tl.keyframe(0).unwrap().transforms().unwrap();
    let mut moved = 0;
    for &f in &tl.frames()[1..] {
        for (h, t) in home
            .iter()
            .zip(tl.keyframe(f).unwrap().transforms().unwrap())
        {
            let d = t.translation - h.translation;
            assert_eq!((d.x, d.z), (0.0, 0.0));
            assert!(d.y.abs() <= 0.2, "{d}");
            let r = t.rotation_deg - h.rotation_deg;
            assert!(
                r.x.abs() <= 25.0 && r.y.abs() <= 40.0 && r.z.abs() <= 25.0,
                "{r}"
            );
            assert_eq!(t.scale, h.scale);
            moved += (r.abs().max_element() > 1.0) as usize;
        }
    }
    assert!(moved > 200 * 15 * 9 / 10, "they do move: {moved}");
    // ...each its own way, across the whole range.
    let last = tl
        .keyframe(*tl.frames().last().unwrap())
        .unwrap()
        .transforms()
        .unwrap();
    let bob: Vec<f32> = home
        .iter()
        .zip(last)
        .map(|(h, t)| t.translation.y - h.translation.y)
        .collect();
    let (lo, hi) = bob
        .iter()
        .fold((0.0f32, 0.0f32), |(lo, hi), b| (lo.min(*b), hi.max(*b)));
    assert!(lo < -0.15 && hi > 0.15, "{lo} {hi}");
}

/// A mixed grid cycles through the six shapes, and through the shaders once
/// per round of shapes: the first 36 meshes hold every pair once.
#[test]
fn a_mixed_grid_has_every_shape_with_every_shader() {
    let d = grid(&spec(36));
    let meshes: Vec<_> = d
        .timeline
        .scene()
        .nodes()
        .iter()
        .map(|n| n.mesh.unwrap())
        .collect();
    for (i, m) in meshes.iter().enumerate() {
        assert_eq!(m.shape, Shape::ALL[i % 6].into(), "{i}");
        assert_eq!(m.material.shader, Shader::ALL[i / 6], "{i}");
    }
    let one = grid(&Spec {
        nodes: 20,
        shape: Some(Shape::Cone),
        ..Spec::default()
    });
    for n in one.timeline.scene().nodes() {
        let m = n.mesh.unwrap();
        assert_eq!(
            (m.shape, m.material.shader),
            (Shape::Cone.into(), Shader::Lambert)
        );
    }
}

/// "With a camera that sees all of it": every node's origin, at every
/// keyframe, projects inside the picture at 16:9, and the light is above.
#[test]
fn the_camera_sees_the_whole_grid() {
    for nodes in [5, 1000] {
        let d = grid(&spec(nodes));
        let c = d.camera.unwrap();
        let camera = Camera {
            eye: c.eye.into(),
            target: c.target.into(),
            fov_y_deg: c.fov_deg,
        };
        let aspect = 16.0 / 9.0;
        let clip = camera.proj(aspect) * camera.view();
        let tl = &d.timeline;
        let mut pose = Pose::new(tl.scene());
        let mut widest = 0.0f32;
        for &f in tl.frames() {
            pose.update(tl, f, Interpolation::Linear);
            for n in 0..tl.scene().len() {
                let p = clip.project_point3(pose.world(n).w_axis.truncate());
                assert!(
                    p.x.abs() < 1.0 && p.y.abs() < 1.0,
                    "{nodes}: node {n} at {p}"
                );
                widest = widest.max(p.x.abs()).max(p.y.abs());
            }
        }
        // ...and fills a good part of it.
        assert!(widest > 0.3, "{nodes}: {widest}");
        let light = Vec3::from(d.light.unwrap().position);
        assert!(light.y > Vec3::from(c.eye).y, "{light}");
    }
}
