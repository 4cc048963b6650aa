//! A skinned character made from numbers: the example in
//! `assets/waving-creature.json` (`inbetween generate --character`), and
//! crowds of it for the skinning benchmark and tests.
//!
//! The creature is one mesh of five tubes (a trunk with a head on top, two
//! arms, two legs), bound to a skeleton of 21 joints: each ring of a tube
//! follows the two joints it lies between, weighted by where it lies
//! (smoothstep), so the skin bends smoothly at every joint. It stands and
//! waves its right arm, swaying as it does.

use std::f32::consts::TAU;

use glam::{Mat4, Vec3};

use super::framing::framed;
use crate::anim::document::Document;
use crate::anim::scene::{Mesh, Scene, Transform};
use crate::anim::stage_spec::CameraSpec;
use crate::anim::timeline::Timeline;
use crate::common::geometry::{CustomMesh, Geometry, Influence, Skin, Vertex};
use crate::common::material::{Material, Shader, ShapeRef};

/// How finely the tubes are made: rings between two joints, and vertices
/// around each ring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detail {
    pub rings: u32,
    pub sides: u32,
}

impl Default for Detail {
    /// About 4,000 vertices.
    fn default() -> Self {
        Detail {
            rings: 10,
            sides: 24,
        }
    }
}

/// A chain of joints: its name, the joint it hangs from (None: the hips),
/// the offsets of its joints from one to the next, the tube's radius at each
/// joint it runs through, and per segment how much it bulges in the middle.
struct Limb {
    name: &'static str,
    from: Option<&'static str>,
    offsets: &'static [[f32; 3]],
    radii: &'static [f32],
    bulges: &'static [f32],
}

/// The creature's limbs, in the order their joints are made. The hips are
/// the root joint at (0, 1.6, 0); the trunk runs from them through the
/// waist, chest and neck to the top of the head.
const LIMBS: [Limb; 5] = [
    Limb {
        name: "spine",
        from: None,
        offsets: &[
            [0.0, 0.45, 0.0],
            [0.0, 0.45, 0.0],
            [0.0, 0.2, 0.0],
            [0.0, 0.55, 0.0],
        ],
        radii: &[0.33, 0.29, 0.34, 0.12, 0.03],
        bulges: &[0.02, 0.04, 0.0, 0.24],
    },
    Limb {
        name: "arm_l",
        from: Some("spine1"),
        offsets: &[
            [0.38, 0.02, 0.0],
            [0.5, 0.0, 0.0],
            [0.45, 0.0, 0.0],
            [0.22, 0.0, 0.0],
        ],
        radii: &[0.12, 0.095, 0.075, 0.05],
        bulges: &[0.01, 0.0, 0.03],
    },
    Limb {
        name: "arm_r",
        from: Some("spine1"),
        offsets: &[
            [-0.38, 0.02, 0.0],
            [-0.5, 0.0, 0.0],
            [-0.45, 0.0, 0.0],
            [-0.22, 0.0, 0.0],
        ],
        radii: &[0.12, 0.095, 0.075, 0.05],
        bulges: &[0.01, 0.0, 0.03],
    },
    Limb {
        name: "leg_l",
        from: None,
        offsets: &[
            [0.18, -0.1, 0.0],
            [0.0, -0.7, 0.0],
            [0.0, -0.7, 0.02],
            [0.0, -0.02, 0.25],
        ],
        radii: &[0.16, 0.12, 0.09, 0.07],
        bulges: &[0.02, 0.01, 0.02],
    },
    Limb {
        name: "leg_r",
        from: None,
        offsets: &[
            [-0.18, -0.1, 0.0],
            [0.0, -0.7, 0.0],
            [0.0, -0.7, 0.02],
            [0.0, -0.02, 0.25],
        ],
        radii: &[0.16, 0.12, 0.09, 0.07],
        bulges: &[0.02, 0.01, 0.02],
    },
];

/// A joint's name: the limb's, and its place along it.
fn joint_name(prefix: &str, limb: &str, k: usize) -> String {
    format!("{prefix}{limb}{k}")
}

/// One creature's skeleton added to `scene` under `parent`, with its
/// skinned mesh on a node `{prefix}body`; the nodes' rest transforms are
/// pushed to `rest`. Returns the names of its joints.
fn add_creature(
    scene: &mut Scene,
    parent: Option<usize>,
    prefix: &str,
    detail: Detail,
    rest: &mut Vec<Transform>,
) -> Vec<String> {
    let hips_at = Vec3::new(0.0, 1.6, 0.0);
    let hips_name = format!("{prefix}hips");
    scene
        .add(&hips_name, parent, None)
        .expect("fresh names in depth-first order");
    rest.push(Transform {
        translation: hips_at,
        ..Transform::default()
    });
    let mut joints = vec![hips_name.clone()];
    let mut world = vec![hips_at];
    // Limbs hang from the hips or from a joint made earlier, which is still
    // an ancestor of the last node added: the depth-first order holds.
    let mut chains: Vec<(usize, Vec<usize>)> = Vec::new(); // (limb, joint indices)
    for (l, limb) in LIMBS.iter().enumerate() {
        let start = match limb.from {
            None => 0,
            Some(from) => joints
                .iter()
                .position(|j| *j == format!("{prefix}{from}"))
                .expect("a limb hangs from an earlier joint"),
        };
        let mut at = world[start];
        let mut parent_node = scene.index_of(&joints[start]).expect("made above");
        let mut chain = vec![start];
        for (k, off) in limb.offsets.iter().enumerate() {
            let name = joint_name(prefix, limb.name, k);
            // Depth-first: the parent must be on the path from the last node.
            let node = scene
                .add(&name, Some(parent_node), None)
                .expect("limbs hang from an ancestor of the last node");
            let offset = Vec3::from(*off);
            rest.push(Transform {
                translation: offset,
                ..Transform::default()
            });
            at += offset;
            joints.push(name);
            world.push(at);
            chain.push(joints.len() - 1);
            parent_node = node;
        }
        chains.push((l, chain));
    }

    // The mesh: one tube per limb, along its joints.
    let mut g = Geometry::default();
    let mut influences = Vec::new();
    for (l, chain) in &chains {
        let limb = &LIMBS[*l];
        // The trunk runs from the hips; a limb from its first joint (the
        // shoulder or hip), not through the body.
        let chain: &[usize] = if *l == 0 { chain } else { &chain[1..] };
        tube(&mut g, &mut influences, &world, chain, limb, detail);
    }
    let inverse_bind = world.iter().map(|p| Mat4::from_translation(-*p)).collect();
    let mut mesh = CustomMesh::normalized(&format!("{prefix}body"), g, false);
    mesh.skin = Some(Skin {
        joints: joints.clone(),
        inverse_bind,
        influences,
    });
    let index = scene.add_mesh(mesh);
    let mut skin_color = Material::new(Shader::Lambert);
    let _ = skin_color.set("color", &[0.35, 0.62, 0.38]);
    let _ = skin_color.set("shininess", &[24.0]);
    scene
        .add(
            &format!("{prefix}body"),
            parent,
            Some(Mesh {
                shape: ShapeRef::Custom(index),
                material: skin_color,
            }),
        )
        .expect("fresh names in depth-first order");
    rest.push(Transform::default());
    joints
}

/// Appends a closed tube through the joints `chain` (indices into
/// `world`), each ring weighted between the two joints it lies between.
fn tube(
    g: &mut Geometry,
    influences: &mut Vec<Influence>,
    world: &[Vec3],
    chain: &[usize],
    limb: &Limb,
    detail: Detail,
) {
    let segments = chain.len() - 1;
    let rings = segments as u32 * detail.rings + 1;
    let sides = detail.sides;
    let base = g.vertices.len() as u32;
    let along = |r: u32| -> (usize, f32) {
        let s = ((r / detail.rings) as usize).min(segments - 1);
        (
            s,
            (r - s as u32 * detail.rings) as f32 / detail.rings as f32,
        )
    };
    for r in 0..rings {
        let (s, u) = along(r);
        let (a, b) = (world[chain[s]], world[chain[s + 1]]);
        let axis = (b - a).normalize();
        let side = if axis.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
        let n1 = axis.cross(side).normalize();
        let n2 = axis.cross(n1);
        let rad = limb.radii[s]
            + (limb.radii[s + 1] - limb.radii[s]) * u
            + limb.bulges[s] * (std::f32::consts::PI * u).sin();
        let center = a + (b - a) * u;
        let w = u * u * (3.0 - 2.0 * u); // smoothstep: the bend spreads over the ring
        let inf = Influence::strongest([(chain[s] as u16, 1.0 - w), (chain[s + 1] as u16, w)])
            .expect("weights add up to 1");
        for k in 0..sides {
            let angle = k as f32 / sides as f32 * TAU;
            let n = n1 * angle.cos() + n2 * angle.sin();
            g.vertices.push(Vertex {
                position: (center + n * rad).to_array(),
                normal: n.to_array(),
            });
            influences.push(inf);
        }
    }
    for r in 0..rings - 1 {
        for k in 0..sides {
            let a = base + r * sides + k;
            let b = base + r * sides + (k + 1) % sides;
            let (c, d) = (a + sides, b + sides);
            g.indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    // Caps: a fan at each end, following its end joint.
    for (end, ring) in [(0usize, 0u32), (chain.len() - 1, rings - 1)] {
        let (s, _) = along(ring);
        let axis = (world[chain[s + 1]] - world[chain[s]]).normalize();
        let out = if ring == 0 { -axis } else { axis };
        let center = g.vertices.len() as u32;
        g.vertices.push(Vertex {
            position: world[chain[end]].to_array(),
            normal: out.to_array(),
        });
        influences.push(Influence {
            joints: [chain[end] as u16, 0, 0, 0],
            weights: [1.0, 0.0, 0.0, 0.0],
        });
        for k in 0..sides {
            let a = base + ring * sides + k;
            let b = base + ring * sides + (k + 1) % sides;
            if ring == 0 {
                g.indices.extend_from_slice(&[center, b, a]);
            } else {
                g.indices.extend_from_slice(&[center, a, b]);
            }
        }
    }
}

/// The right arm's wave and the body's sway at `frame` (of a 60-frame
/// loop): (joint, Euler degrees) for the joints that move.
fn wave(frame: u32) -> [(&'static str, Vec3); 6] {
    let phase = frame as f32 / 60.0 * TAU;
    [
        ("arm_l0", Vec3::new(0.0, 0.0, -72.0 + 3.0 * phase.sin())),
        ("arm_r0", Vec3::new(0.0, 0.0, -70.0)),
        (
            "arm_r1",
            Vec3::new(0.0, 0.0, -35.0 + 30.0 * (2.0 * phase).sin()),
        ),
        (
            "arm_r2",
            Vec3::new(0.0, 0.0, 20.0 * (2.0 * phase + 0.6).sin()),
        ),
        ("spine0", Vec3::new(0.0, 0.0, 4.0 * phase.sin())),
        (
            "spine2",
            Vec3::new(6.0 * (phase + 1.0).sin(), 0.0, -5.0 * phase.sin()),
        ),
    ]
}

/// Keys over a 60-frame loop, unevenly spaced (where the wave turns
/// round, closer), of every creature in `tl` (their joint names start with
/// the `prefixes`).
fn key_waves(tl: &mut Timeline, rest: &[Transform], prefixes: &[String]) {
    for frame in [8, 15, 23, 30, 38, 45, 53, 60] {
        let mut key = rest.to_vec();
        for prefix in prefixes {
            // The loop's end is its start: 60 keys what 0 does.
            for (joint, deg) in wave(frame % 60) {
                let i = tl
                    .scene()
                    .index_of(&format!("{prefix}{joint}"))
                    .expect("the creature's joint");
                key[i].rotation_deg = deg;
            }
        }
        tl.set_keyframe(frame, key).expect("one transform per node");
    }
    let mut first = rest.to_vec();
    for prefix in prefixes {
        for (joint, deg) in wave(0) {
            let i = tl
                .scene()
                .index_of(&format!("{prefix}{joint}"))
                .expect("a joint");
            first[i].rotation_deg = deg;
        }
    }
    tl.set_keyframe(0, first).expect("one transform per node");
}

/// The waving creature: a skinned mesh of about 4,000 vertices (at the
/// default detail) on 21 joints, waving over a 60-frame loop at 30 fps.
pub fn creature(detail: Detail) -> Document {
    crowd(1, detail)
}

/// `count` creatures in a grid 2.5 units apart, each with its own skeleton
/// and skinned mesh (joints named `c{i}.hips`, ...; one creature's are
/// plain `hips`, ...), all waving.
pub fn crowd(count: usize, detail: Detail) -> Document {
    let count = count.max(1);
    let side = (count as f32).sqrt().ceil() as usize;
    let mut scene = Scene::new();
    let mut rest = Vec::new();
    let mut prefixes = Vec::new();
    for c in 0..count {
        let (prefix, parent) = if count == 1 {
            (String::new(), None)
        } else {
            let root = scene
                .add(&format!("c{c}"), None, None)
                .expect("fresh names in depth-first order");
            let center = (side as f32 - 1.0) * 0.5;
            rest.push(Transform {
                translation: Vec3::new(
                    ((c % side) as f32 - center) * 2.5,
                    0.0,
                    ((c / side) as f32 - center) * 2.5,
                ),
                ..Transform::default()
            });
            (format!("c{c}."), Some(root))
        };
        add_creature(&mut scene, parent, &prefix, detail, &mut rest);
        prefixes.push(prefix);
    }
    let mut timeline = Timeline::new(scene, rest.clone()).expect("one transform per node");
    key_waves(&mut timeline, &rest, &prefixes);
    // Frame 60 keys what frame 0 does: the loop plays 0 to 59.
    timeline.set_length(60);
    let extent = side as f32 * 1.25 + 2.5;
    let camera = CameraSpec {
        eye: [extent * 0.3, 1.6 + extent * 0.3, extent * 2.0],
        target: [0.0, 1.7, 0.0],
        fov_deg: 40.0,
    };
    framed(
        timeline,
        camera,
        [extent * 0.8, extent * 1.5 + 4.0, extent * 1.2],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::{Interpolation, Pose};

    #[test]
    fn the_creature_has_21_joints_about_4000_vertices_and_waves() {
        let doc = creature(Detail::default());
        let tl = &doc.timeline;
        let scene = tl.scene();
        let body = scene.index_of("body").unwrap();
        let mesh = &scene.meshes()[0];
        let skin = mesh.skin.as_ref().unwrap();
        assert_eq!(skin.joints.len(), 21);
        let n = mesh.geometry.vertices.len();
        assert!((3500..=4500).contains(&n), "{n}");
        assert_eq!(skin.influences.len(), n);
        for i in &skin.influences {
            let sum: f32 = i.weights.iter().sum();
            assert!((sum - 1.0).abs() < 1e-6 && i.joints.iter().all(|&j| (j as usize) < 21));
        }
        let mut pose = Pose::new(scene);
        pose.update(tl, 0, Interpolation::Linear);
        let a = pose.deformed(body).unwrap();
        pose.update(tl, 15, Interpolation::Linear);
        let b = pose.deformed(body).unwrap();
        let moved = a
            .iter()
            .zip(&b)
            .filter(|(p, q)| p.distance(**q) > 0.05)
            .count();
        assert!(moved > 100, "{moved} vertices moved");
        // The hand is raised above the head when waving.
        let hand = pose.world(scene.index_of("arm_r3").unwrap()).w_axis;
        let head = pose.world(scene.index_of("spine3").unwrap()).w_axis;
        assert!(hand.y > head.y - 0.3, "{hand} vs {head}");
        // A loop: frame 60 is frame 0.
        pose.update(tl, 60, Interpolation::Linear);
        assert_eq!(pose.deformed(body).unwrap(), a);
    }

    #[test]
    fn the_example_asset_is_what_the_generator_makes() {
        // `inbetween generate --characters 1 --out assets/waving-creature.json`
        let text = include_str!("../../assets/waving-creature.json");
        let asset =
            crate::formats::keyframe::parse(text, std::path::Path::new("waving-creature.json"))
                .unwrap();
        assert_eq!(asset, creature(Detail::default()));
    }

    #[test]
    fn a_crowd_has_a_skeleton_and_mesh_per_creature() {
        let doc = crowd(4, Detail { rings: 2, sides: 6 });
        let scene = doc.timeline.scene();
        assert_eq!(scene.meshes().len(), 4);
        assert_eq!(scene.len(), 4 * (1 + 21 + 1));
        for c in 0..4 {
            assert!(scene.index_of(&format!("c{c}.arm_r3")).is_some());
        }
        // A 2 x 2 grid 2.5 apart about the origin, in row order.
        let at = |c: usize| doc.timeline.rest()[c * 23].translation;
        assert_eq!(at(0), Vec3::new(-1.25, 0.0, -1.25));
        assert_eq!(at(1), Vec3::new(1.25, 0.0, -1.25));
        assert_eq!(at(2), Vec3::new(-1.25, 0.0, 1.25));
        assert_eq!(at(3), Vec3::new(1.25, 0.0, 1.25));
    }

    #[test]
    fn the_camera_sees_every_creature_of_a_crowd_whole() {
        for count in [1, 4, 50] {
            let doc = crowd(count, Detail { rings: 2, sides: 6 });
            let cam = doc.camera.unwrap();
            let view = glam::camera::rh::view::look_at_mat4(
                Vec3::from(cam.eye),
                Vec3::from(cam.target),
                Vec3::Y,
            );
            let proj = glam::camera::rh::proj::vulkan::perspective(
                cam.fov_deg.to_radians(),
                16.0 / 9.0,
                0.1,
                500.0,
            );
            let tl = &doc.timeline;
            let mut pose = Pose::new(tl.scene());
            pose.update(tl, 0, Interpolation::Linear);
            let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
            for (_, model, _) in pose.draws() {
                for corner in [Vec3::splat(-1.0), Vec3::splat(1.0)] {
                    let p = (proj * view).project_point3(model.transform_point3(corner));
                    lo = lo.min(p.truncate());
                    hi = hi.max(p.truncate());
                }
            }
            // Inside the picture, and filling a good part of it.
            assert!(
                lo.min_element() > -1.0 && hi.max_element() < 1.0,
                "{count}: {lo} {hi}"
            );
            assert!((hi - lo).max_element() > 0.6, "{count}: {lo} {hi}");
        }
    }
}
