//! Posing a chain by its end (inverse kinematics): the joints of a chain
//! turn so that its end reaches a target, their lengths kept. Two joints:
//! the analytic two-bone solution (the law of cosines at the middle joint,
//! in the plane the chain bends in now); more: cyclic coordinate descent
//! (each joint, from the end up, turns the end toward the target). A target
//! out of reach gets the chain pointing at it. A posing tool: what comes out
//! are local rotations, keyed like any pose.

use glam::{Affine3A, Mat3A, Quat, Vec3, Vec3A};

use super::scene::Transform;

/// The most CCD sweeps one solve makes.
pub const MAX_SWEEPS: usize = 64;
/// A solve stops once the end is this close to the target.
pub const TOLERANCE: f32 = 1e-5;

/// A chain to solve: the world matrix of the first joint's parent, each
/// joint's local transform (root first), and the end's local transform
/// under the last joint.
#[derive(Clone, Debug)]
pub struct Chain {
    pub parent_world: Affine3A,
    pub joints: Vec<Transform>,
    pub end: Transform,
}

fn affine(t: &Transform, rotation: Quat) -> Affine3A {
    Affine3A::from_scale_rotation_translation(t.scale, rotation, t.translation)
}

/// The rotation of a matrix's linear part, its scale divided out (exact for
/// uniform scales; with a non-uniform one, the nearest turn of its axes).
fn rotation_of(m: &Mat3A) -> Quat {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let basis = glam::Mat3::from_cols(
        x.normalize_or_zero().into(),
        y.normalize_or_zero().into(),
        z.normalize_or_zero().into(),
    );
    Quat::from_mat3(&basis).normalize()
}

/// The chain being solved: each joint's local rotation, and the world
/// matrices of the joints and the end, kept up to date.
struct Solver<'a> {
    chain: &'a Chain,
    rotations: Vec<Quat>,
    world: Vec<Affine3A>,
}

impl<'a> Solver<'a> {
    fn new(chain: &'a Chain) -> Self {
        let rotations = chain.joints.iter().map(Transform::rotation).collect();
        let mut s = Solver {
            chain,
            rotations,
            world: Vec::with_capacity(chain.joints.len() + 1),
        };
        s.forward(0);
        s
    }

    /// World matrices from joint `from` down to the end.
    fn forward(&mut self, from: usize) {
        self.world.truncate(from);
        let mut m = match from {
            0 => self.chain.parent_world,
            _ => self.world[from - 1],
        };
        for (t, q) in self.chain.joints[from..]
            .iter()
            .zip(&self.rotations[from..])
        {
            m *= affine(t, *q);
            self.world.push(m);
        }
        let end = &self.chain.end;
        self.world.push(m * affine(end, end.rotation()));
    }

    fn position(&self, i: usize) -> Vec3A {
        self.world[i].translation
    }

    fn end(&self) -> Vec3A {
        *self.world.last().map(|m| &m.translation).expect("the end")
    }

    /// Turns joint `j` by `turn`, a rotation in world space about its origin.
    fn turn(&mut self, j: usize, turn: Quat) {
        let parent = match j {
            0 => self.chain.parent_world.matrix3,
            _ => self.world[j - 1].matrix3,
        };
        let p = rotation_of(&parent);
        self.rotations[j] = (p.inverse() * turn * p * self.rotations[j]).normalize();
        self.forward(j);
    }

    /// Turns joint `j` so that the direction from it to `from` points to `to`.
    fn aim(&mut self, j: usize, from: Vec3A, to: Vec3A) {
        let at = self.position(j);
        let (a, b) = (
            (from - at).normalize_or_zero(),
            (to - at).normalize_or_zero(),
        );
        // The turn from a to b, accurate for tiny angles too (glam's
        // from_rotation_arc gives none below about 7e-4 rad, where the
        // descent would stall).
        let axis = a.cross(b);
        let sin = axis.length();
        if sin < 1e-9 {
            return;
        }
        let angle = sin.atan2(a.dot(b));
        self.turn(j, Quat::from_axis_angle((axis / sin).into(), angle));
    }
}

/// The chain's joints' new local rotations (as quaternions, root first)
/// that bring its end to `target`, or point it there when out of reach.
pub fn solve(chain: &Chain, target: Vec3) -> Vec<Quat> {
    let target = Vec3A::from(target);
    let mut s = Solver::new(chain);
    let n = chain.joints.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 2 {
        two_bone(&mut s, target);
        return s.rotations;
    }
    for _ in 0..MAX_SWEEPS {
        if s.end().distance(target) <= TOLERANCE {
            break;
        }
        for j in (0..n).rev() {
            let end = s.end();
            s.aim(j, end, target);
        }
    }
    s.rotations
}

/// Two joints, A (the root) and B, and the end E: B bends so that |AE| is
/// the target's distance (the law of cosines), about the axis the chain
/// bends on now (or, straight, one across it), then A turns E onto the target.
fn two_bone(s: &mut Solver, target: Vec3A) {
    let (a, b, e) = (s.position(0), s.position(1), s.end());
    let (upper, lower) = (a.distance(b), b.distance(e));
    let reach = target.distance(a);
    if upper > 0.0 && lower > 0.0 {
        let d = reach.clamp((upper - lower).abs(), upper + lower);
        let cos =
            ((upper * upper + lower * lower - d * d) / (2.0 * upper * lower)).clamp(-1.0, 1.0);
        let want = cos.acos();
        let (ba, be) = ((a - b).normalize(), (e - b).normalize());
        let now = ba.dot(be).clamp(-1.0, 1.0).acos();
        let mut axis = ba.cross(be);
        if axis.length_squared() < 1e-12 {
            // Straight or folded: bend across the chain, toward the target.
            axis = ba.cross(target - a);
            if axis.length_squared() < 1e-12 {
                axis = ba.any_orthonormal_vector();
            }
        }
        let axis = Vec3::from(axis.normalize());
        // Turning E about B by +angle about `axis` opens the angle at B.
        s.turn(1, Quat::from_axis_angle(axis, want - now));
    }
    let end = s.end();
    s.aim(0, end, target);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(x: f32, y: f32, z: f32, turn: Vec3) -> Transform {
        Transform {
            translation: Vec3::new(x, y, z),
            rotation_deg: turn,
            scale: Vec3::ONE,
        }
    }

    fn end_of(chain: &Chain, rotations: &[Quat]) -> Vec3 {
        let mut m = chain.parent_world;
        for (t, q) in chain.joints.iter().zip(rotations) {
            m *= affine(t, *q);
        }
        (m * affine(&chain.end, chain.end.rotation()))
            .translation
            .into()
    }

    fn arm(joints: usize) -> Chain {
        Chain {
            parent_world: Affine3A::from_translation(Vec3::new(0.5, 1.0, 0.0)),
            joints: (0..joints)
                .map(|i| {
                    link(
                        0.0,
                        if i == 0 { 0.0 } else { 1.0 },
                        0.0,
                        Vec3::new(10.0, 0.0, 5.0 * i as f32),
                    )
                })
                .collect(),
            end: link(0.0, 1.0, 0.0, Vec3::ZERO),
        }
    }

    #[test]
    fn a_reachable_target_is_reached_and_lengths_stay() {
        for joints in [2, 3, 5, 10] {
            let chain = arm(joints);
            let target = Vec3::new(1.2, 2.1, 0.7);
            let r = solve(&chain, target);
            let end = end_of(&chain, &r);
            assert!(
                end.distance(target) < 1e-3,
                "{joints} joints: {end} vs {target}"
            );
            // Only rotations change: the links keep their lengths.
            for q in &r {
                assert!((q.length() - 1.0).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn an_unreachable_target_is_pointed_at() {
        for joints in [2, 4] {
            let chain = arm(joints);
            let root = Vec3::new(0.5, 1.0, 0.0);
            let target = root + Vec3::new(10.0, 10.0, 0.0);
            let end = end_of(&chain, &solve(&chain, target));
            let (to_end, to_target) = ((end - root).normalize(), (target - root).normalize());
            assert!(to_end.dot(to_target) > 0.9999, "{joints} joints: {end}");
            // Stretched straight: the end is as far out as the links allow.
            assert!(
                ((end - root).length() - joints as f32).abs() < 1e-3,
                "{end}"
            );
        }
    }

    #[test]
    fn a_straight_two_bone_chain_bends_toward_the_target() {
        let chain = Chain {
            parent_world: Affine3A::IDENTITY,
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::ZERO),
                link(0.0, 1.0, 0.0, Vec3::ZERO),
            ],
            end: link(0.0, 1.0, 0.0, Vec3::ZERO),
        };
        let target = Vec3::new(0.8, 1.0, 0.0);
        let end = end_of(&chain, &solve(&chain, target));
        assert!(end.distance(target) < 1e-4, "{end}");
    }

    #[test]
    fn the_rotation_of_a_scaled_matrix_is_its_turn() {
        let q = Quat::from_euler(glam::EulerRot::ZYX, 0.3, -0.2, 1.1);
        let m = Mat3A::from_quat(q) * Mat3A::from_diagonal(Vec3::splat(2.5));
        let r = rotation_of(&m);
        assert!((r - q).length().min((r + q).length()) < 1e-5);
    }

    /// Turning a joint turns everything under it rigidly about the joint's
    /// origin by that world rotation, whatever the turns of the joints above.
    #[test]
    fn a_turn_is_a_rigid_world_rotation_of_the_joints_below() {
        let chain = Chain {
            parent_world: Affine3A::from_rotation_translation(
                Quat::from_euler(glam::EulerRot::ZYX, 0.7, -0.4, 1.2),
                Vec3::new(0.3, -1.0, 2.0),
            ),
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::new(40.0, -25.0, 60.0)),
                link(0.2, 1.0, -0.3, Vec3::new(-70.0, 35.0, 15.0)),
                link(0.0, 1.2, 0.4, Vec3::new(20.0, 80.0, -45.0)),
            ],
            end: link(0.5, 0.9, 0.0, Vec3::new(10.0, 0.0, 0.0)),
        };
        let r = Quat::from_axis_angle(Vec3::new(0.3, 0.9, -0.2).normalize(), 0.8);
        for j in 0..3 {
            let mut s = Solver::new(&chain);
            let before: Vec<Vec3A> = (0..=3).map(|k| s.position(k)).collect();
            s.turn(j, r);
            let pivot = before[j];
            for (k, &was) in before.iter().enumerate() {
                if k < j {
                    assert_eq!(s.position(k), was, "above joint {j}");
                } else {
                    let want = pivot + Vec3A::from(r * Vec3::from(was - pivot));
                    assert!(s.position(k).distance(want) < 1e-5, "joint {j}, point {k}");
                }
            }
        }
    }

    /// The two-bone solution on a chain turned every way: exact, in one go.
    #[test]
    fn two_bones_reach_exactly_on_a_turned_chain() {
        let chain = Chain {
            parent_world: Affine3A::from_rotation_translation(
                Quat::from_euler(glam::EulerRot::ZYX, -0.5, 0.9, 0.3),
                Vec3::new(1.0, 2.0, 3.0),
            ),
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::new(50.0, 20.0, -30.0)),
                link(0.0, 1.5, 0.0, Vec3::new(-40.0, 60.0, 25.0)),
            ],
            end: link(0.0, 0.7, 0.0, Vec3::ZERO),
        };
        let root = Vec3::new(1.0, 2.0, 3.0);
        for target in [
            root + Vec3::new(0.9, 1.2, -0.4),
            root + Vec3::new(-1.0, 0.3, 1.4),
        ] {
            let end = end_of(&chain, &solve(&chain, target));
            assert!(end.distance(target) < 1e-4, "{end} vs {target}");
        }
    }

    /// A link of no length: nothing to bend, the rest still aims; no NaN.
    #[test]
    fn a_link_of_no_length_does_not_break_the_solve() {
        let chain = Chain {
            parent_world: Affine3A::IDENTITY,
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::ZERO),
                link(0.0, 0.0, 0.0, Vec3::ZERO),
            ],
            end: link(0.0, 1.0, 0.0, Vec3::ZERO),
        };
        let target = Vec3::new(1.0, 1.0, 0.0);
        let r = solve(&chain, target);
        assert!(r.iter().all(|q| q.is_finite()));
        let end = end_of(&chain, &r);
        assert!(end.normalize().dot(target.normalize()) > 0.9999, "{end}");
    }

    /// A straight chain (no bend plane yet) bends toward the target, with
    /// its root anywhere; a target straight along it still gets a bend.
    #[test]
    fn a_straight_chain_bends_wherever_it_is() {
        let root = Vec3::new(2.0, -1.0, 0.5);
        let chain = Chain {
            parent_world: Affine3A::from_translation(root),
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::ZERO),
                link(0.0, 1.5, 0.0, Vec3::ZERO),
            ],
            end: link(0.0, 1.0, 0.0, Vec3::ZERO),
        };
        for target in [
            root + Vec3::new(0.9, 1.1, 0.3),
            root + Vec3::new(0.0, 1.8, 0.0),
        ] {
            let end = end_of(&chain, &solve(&chain, target));
            assert!(end.distance(target) < 1e-4, "{end} vs {target}");
        }
        // It bends in the plane of the chain and the target, nothing turns
        // out of it: the middle joint stays in that plane.
        let target = root + Vec3::new(0.9, 1.1, 0.3);
        let r = solve(&chain, target);
        let mid = (chain.parent_world * affine(&chain.joints[0], r[0]))
            .transform_point3(Vec3::new(0.0, 1.5, 0.0));
        let normal = Vec3::Y.cross(target - root).normalize();
        assert!((mid - root).dot(normal).abs() < 1e-4, "{mid}");
    }

    /// An end on its joint (a link of no length at the end): no NaN.
    #[test]
    fn an_end_on_its_joint_does_not_break_the_solve() {
        let chain = Chain {
            parent_world: Affine3A::IDENTITY,
            joints: vec![
                link(0.0, 0.0, 0.0, Vec3::ZERO),
                link(0.0, 1.0, 0.0, Vec3::ZERO),
            ],
            end: link(0.0, 0.0, 0.0, Vec3::ZERO),
        };
        let r = solve(&chain, Vec3::new(0.5, 0.5, 0.0));
        assert!(r.iter().all(|q| q.is_finite()), "{r:?}");
    }
}
