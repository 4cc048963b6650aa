//! Left and right: each node's partner on the other side, by name
//! ([`mirror_name`]), and a pose carried across the character's own mirror
//! plane onto the partners ([`Mirror`]).
//!
//! The plane is fitted to the rest pose: square to the lines between the
//! partners' rest positions. A pose is mirrored as a change from the rest,
//! in each joint's own frame (so a root is reflected about where it rests,
//! and a mirrored rest is the rest), as
//! Blender's Paste Pose Flipped does, so rigs whose left and right frames
//! are not reflections of each other axis for axis (Mixamo's, Blender's
//! rolled bones) mirror right too: with `Wᵢ` the rest world rotation of
//! node `i`, `M` the reflection and `p` the partner of `n`, the map
//! `C = Wₙᵀ·M·Wₚ` (a reflection, determinant −1) takes `n`'s frame onto
//! `p`'s, and `n`'s change from rest `Δ` becomes `p`'s `Cᵀ·Δ·C`; a
//! translation's change goes through the same map of the parents' frames
//! (`M` itself for a root).

use glam::{Mat3, Mat4, Quat, Vec3};

use super::rotation::euler_continuing;
use super::scene::{Scene, Transform};

/// The name of `name`'s partner on the other side, if `name` says a side:
/// a last `.L`, `_L`, `-L` or ` L` (`.R`, ...; either case), a first `L_`
/// or `L.`, a CMU-style `L` before a capital (`LHipJoint`), or the first
/// `Left` / `Right` in any case (`mixamorig:LeftArm`, `hand_left`).
pub fn mirror_name(name: &str) -> Option<String> {
    let swap = |c: char| match c {
        'L' => Some('R'),
        'R' => Some('L'),
        'l' => Some('r'),
        'r' => Some('l'),
        _ => None,
    };
    let chars: Vec<char> = name.chars().collect();
    let n = chars.len();
    // A side letter at the end after a separator: `hand.L`, `foot_r`.
    if n >= 3
        && ['.', '_', '-', ' '].contains(&chars[n - 2])
        && let Some(other) = swap(chars[n - 1])
    {
        return Some(chars[..n - 1].iter().chain([&other]).collect());
    }
    // At the start before a separator: `L_hand`, `r.foot`.
    if n >= 3
        && ['.', '_', '-', ' '].contains(&chars[1])
        && let Some(other) = swap(chars[0])
    {
        return Some([&other].into_iter().chain(&chars[1..]).collect());
    }
    // A whole word, in any case: `LeftArm`, `mixamorig:RightHand`, `arm_left`.
    for (from, to) in [("left", "right"), ("right", "left")] {
        if let Some(at) = name.to_ascii_lowercase().find(from) {
            let found = &name[at..at + from.len()];
            let cased: String = if found.chars().all(|c| c.is_ascii_uppercase()) {
                to.to_ascii_uppercase()
            } else if found.starts_with(|c: char| c.is_ascii_uppercase()) {
                let mut t = to.to_string();
                t[..1].make_ascii_uppercase();
                t
            } else {
                to.to_string()
            };
            return Some(format!(
                "{}{cased}{}",
                &name[..at],
                &name[at + from.len()..]
            ));
        }
    }
    // CMU: `LHipJoint`, `RThumb`.
    if n >= 2
        && (chars[0] == 'L' || chars[0] == 'R')
        && chars[1].is_ascii_uppercase()
        && let Some(other) = swap(chars[0])
    {
        return Some([&other].into_iter().chain(&chars[1..]).collect());
    }
    None
}

/// How a scene's nodes mirror onto each other.
#[derive(Clone, Debug)]
pub struct Mirror {
    /// Per node: its partner (itself where its name says no side, or the
    /// other side's name is not in the scene).
    partner: Vec<usize>,
    /// Per node: its rest transform in its parent.
    rest: Vec<(Vec3, Quat, Vec3)>,
    /// Per node: the map of its frame onto its partner's (`C` above).
    frame: Vec<Mat3>,
    /// Per node: the map of its parent's frame onto its partner's parent's.
    parent_frame: Vec<Mat3>,
}

/// A world matrix's rotation, without its scale.
fn rotation_of(m: &Mat4) -> Mat3 {
    Mat3::from_quat(m.to_scale_rotation_translation().1)
}

impl Mirror {
    /// The mirror of `scene` with each node's world matrix at rest `rest`.
    pub fn new(scene: &Scene, rest: &[Mat4]) -> Mirror {
        let nodes = scene.nodes();
        let partner: Vec<usize> = nodes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                mirror_name(&n.name)
                    .and_then(|m| scene.index_of(&m))
                    .unwrap_or(i)
            })
            .collect();
        // The plane's normal: along the partners' offsets at rest. Where
        // the plane lies does not matter: each joint's change from its own
        // rest is reflected.
        let at = |i: usize| rest[i].w_axis.truncate();
        let mut normal = Vec3::ZERO;
        for (i, &p) in partner.iter().enumerate().filter(|(i, p)| *i < **p) {
            let d = at(i) - at(p);
            normal += if d.dot(normal) < 0.0 { -d } else { d };
        }
        let normal = normal.try_normalize().unwrap_or(Vec3::X);
        let m = Mat3::IDENTITY
            - 2.0 * Mat3::from_cols(normal * normal.x, normal * normal.y, normal * normal.z);
        let world_rot: Vec<Mat3> = rest.iter().map(rotation_of).collect();
        let parent_rot = |i: usize| nodes[i].parent.map_or(Mat3::IDENTITY, |q| world_rot[q]);
        let rest_local: Vec<(Vec3, Quat, Vec3)> = nodes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let local = n.parent.map_or(rest[i], |q| rest[q].inverse() * rest[i]);
                let (s, r, t) = local.to_scale_rotation_translation();
                (t, r, s)
            })
            .collect();
        Mirror {
            frame: (0..nodes.len())
                .map(|i| world_rot[i].transpose() * m * world_rot[partner[i]])
                .collect(),
            parent_frame: (0..nodes.len())
                .map(|i| parent_rot(i).transpose() * m * parent_rot(partner[i]))
                .collect(),
            rest: rest_local,
            partner,
        }
    }

    /// Node `n`'s partner on the other side (itself for a node of neither).
    pub fn partner(&self, n: usize) -> usize {
        self.partner[n]
    }

    /// Node `n`'s rest transform, its Euler angles near `near`.
    pub fn rest(&self, n: usize, near: Vec3) -> Transform {
        let (translation, r, scale) = self.rest[n];
        Transform {
            translation,
            rotation_deg: euler_continuing(r, near),
            scale,
        }
    }

    /// Node `n`'s transform `t` carried onto its partner: the partner's
    /// transform, its Euler angles near `near` (the partner's now).
    pub fn mirrored(&self, n: usize, t: &Transform, near: Vec3) -> Transform {
        let p = self.partner[n];
        let (rest_t, rest_r, _) = self.rest[n];
        let (p_rest_t, p_rest_r, _) = self.rest[p];
        let c = self.frame[n];
        let change = Mat3::from_quat(rest_r.inverse() * t.rotation());
        let turned = Quat::from_mat3(&(c.transpose() * change * c));
        let rotation = (p_rest_r * turned).normalize();
        let cp = self.parent_frame[n];
        let translation = p_rest_t + cp.transpose() * (t.translation - rest_t);
        Transform {
            translation,
            rotation_deg: euler_continuing(rotation, near),
            scale: t.scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::rotation::angle_between;

    #[test]
    fn sides_are_read_from_the_usual_names() {
        for (a, b) in [
            ("hand.L", "hand.R"),
            ("foot_r", "foot_l"),
            ("arm-L", "arm-R"),
            ("leg R", "leg L"),
            ("L_hand", "R_hand"),
            ("r.foot", "l.foot"),
            ("mixamorig:LeftArm", "mixamorig:RightArm"),
            ("mixamorig:RightHandIndex1", "mixamorig:LeftHandIndex1"),
            ("hand_left", "hand_right"),
            ("LEFT_EYE", "RIGHT_EYE"),
            ("LHipJoint", "RHipJoint"),
            ("RThumb", "LThumb"),
        ] {
            assert_eq!(mirror_name(a).as_deref(), Some(b), "{a}");
            assert_eq!(mirror_name(b).as_deref(), Some(a), "{b}");
        }
        for none in [
            "Hips",
            "Spine1",
            "LowerBack",
            "Root",
            "head",
            "L",
            "ball",
            "arm.X",
        ] {
            assert_eq!(mirror_name(none), None, "{none}");
        }
    }

    /// Hips at (0, 1, 0) with a leg on each side hanging from it, their
    /// rest frames turned differently (a rig whose left and right frames
    /// are not mirror images axis for axis), and a foot under each.
    fn legs() -> (Scene, Vec<Mat4>) {
        let mut scene = Scene::new();
        scene.add("hips", None, None).unwrap();
        scene.add("leg.L", Some(0), None).unwrap();
        scene.add("foot.L", Some(1), None).unwrap();
        scene.add("leg.R", Some(0), None).unwrap();
        scene.add("foot.R", Some(3), None).unwrap();
        let hips = Mat4::from_translation(Vec3::new(0.3, 1.0, 0.0));
        let leg_l = hips
            * Mat4::from_rotation_translation(Quat::from_rotation_z(0.4), Vec3::new(0.2, 0.0, 0.0));
        let leg_r = hips
            * Mat4::from_rotation_translation(
                Quat::from_rotation_y(2.0),
                Vec3::new(-0.2, 0.0, 0.0),
            );
        let down = |leg: Mat4| {
            let at = leg.w_axis.truncate() - Vec3::Y;
            leg * Mat4::from_translation(leg.inverse().transform_point3(at))
        };
        let rest = vec![hips, leg_l, down(leg_l), leg_r, down(leg_r)];
        (scene, rest)
    }

    fn world(scene: &Scene, locals: &[Transform]) -> Vec<Mat4> {
        let mut w: Vec<Mat4> = Vec::new();
        for (i, n) in scene.nodes().iter().enumerate() {
            let m = locals[i].matrix();
            w.push(n.parent.map_or(m, |p| w[p] * m));
        }
        w
    }

    fn local_rest(scene: &Scene, rest: &[Mat4]) -> Vec<Transform> {
        scene
            .nodes()
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let m = n.parent.map_or(rest[i], |p| rest[p].inverse() * rest[i]);
                Transform::from_matrix(m).unwrap()
            })
            .collect()
    }

    #[test]
    fn a_mirrored_pose_puts_each_joint_where_its_partner_was_reflected() {
        let (scene, rest) = legs();
        let mirror = Mirror::new(&scene, &rest);
        assert_eq!(
            (0..5).map(|i| mirror.partner(i)).collect::<Vec<_>>(),
            [0, 3, 4, 1, 2]
        );
        // A pose: the left leg kicked forward and twisted, the hips moved
        // to the side and turned.
        let mut pose = local_rest(&scene, &rest);
        pose[0].translation += Vec3::new(0.25, 0.1, 0.05);
        pose[0].rotation_deg += Vec3::new(10.0, 30.0, -5.0);
        pose[1].rotation_deg += Vec3::new(-40.0, 15.0, 20.0);
        pose[2].rotation_deg += Vec3::new(25.0, 0.0, 0.0);
        let mirrored: Vec<Transform> = (0..5)
            .map(|i| {
                let p = mirror.partner(i);
                (p, mirror.mirrored(i, &pose[i], Vec3::ZERO))
            })
            .fold(pose.clone(), |mut out, (p, t)| {
                out[p] = t;
                out
            });
        let before = world(&scene, &pose);
        let after = world(&scene, &mirrored);
        // The plane: x = 0.3 (the legs sit at 0.3 ± 0.2).
        let reflect = |p: Vec3| Vec3::new(0.6 - p.x, p.y, p.z);
        for (i, was) in before.iter().enumerate() {
            let p = mirror.partner(i);
            let want = reflect(was.w_axis.truncate());
            let got = after[p].w_axis.truncate();
            assert!(
                got.abs_diff_eq(want, 1e-5),
                "node {i} -> {p}: {got} against {want}"
            );
        }
        // Where the left foot points, the right foot points mirrored.
        let dir = |w: &[Mat4], i: usize| (w[i].w_axis - w[i - 1].w_axis).truncate();
        let m = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
        assert!(dir(&after, 4).abs_diff_eq(m(dir(&before, 2)), 1e-5));
        // Twice mirrored is the pose again.
        let twice: Vec<Transform> = (0..5)
            .map(|i| {
                let p = mirror.partner(i);
                (p, mirror.mirrored(i, &mirrored[i], pose[p].rotation_deg))
            })
            .fold(mirrored.clone(), |mut out, (p, t)| {
                out[p] = t;
                out
            });
        for i in 0..5 {
            assert!(
                twice[i].translation.abs_diff_eq(pose[i].translation, 1e-5),
                "{i}"
            );
            assert!(
                angle_between(twice[i].rotation(), pose[i].rotation()) < 1e-5,
                "{i}"
            );
        }
        // At rest, a mirrored rest is the rest.
        let r = local_rest(&scene, &rest);
        for i in 0..5 {
            let p = mirror.partner(i);
            let t = mirror.mirrored(i, &r[i], r[p].rotation_deg);
            assert!(t.translation.abs_diff_eq(r[p].translation, 1e-5), "{i}");
            assert!(angle_between(t.rotation(), r[p].rotation()) < 1e-5, "{i}");
        }
    }
}
