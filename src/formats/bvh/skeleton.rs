//! What a BVH skeleton looks like: a skinned mesh of octahedral bones, as
//! Blender draws an armature, each bone from a joint's head to the head of
//! each joint below it (or to each of its End Sites), held by that joint
//! alone. So a motion file is seen in the window, in `render` and in a
//! video as the figure it moves, and View > Bones shows its joints.

use glam::{Mat4, Vec3};

use crate::common::geometry::{CustomMesh, Geometry, Influence, Skin};

/// The widest part of a bone, as a fraction of its length, this far along
/// it from the head (Blender's octahedral bone: 0.1 and 0.1).
const WAIST: f32 = 0.1;

/// The skinned mesh of octahedral bones for joints with these rest heads
/// (in the skeleton's space), parents (before their children) and End
/// Sites (offsets from their joint), named `names` in the skin; None when
/// no bone has a length.
pub fn bone_mesh(
    name: &str,
    names: &[String],
    heads: &[Vec3],
    parents: &[Option<usize>],
    ends: &[Vec<Vec3>],
) -> Option<CustomMesh> {
    let mut geometry = Geometry::default();
    let mut holders: Vec<u16> = Vec::new();
    let mut bone = |j: usize, tail: Vec3| {
        let before = geometry.vertices.len();
        octahedron(&mut geometry, heads[j], tail);
        holders.extend(std::iter::repeat_n(
            j as u16,
            geometry.vertices.len() - before,
        ));
    };
    for (j, parent) in parents.iter().enumerate() {
        if let Some(p) = *parent {
            bone(p, heads[j]);
        }
        for &end in &ends[j] {
            bone(j, heads[j] + end);
        }
    }
    if geometry.vertices.is_empty() {
        return None;
    }
    let mut mesh = CustomMesh::normalized(name, geometry, false);
    mesh.skin = Some(Skin {
        joints: names.to_vec(),
        inverse_bind: heads.iter().map(|&h| Mat4::from_translation(-h)).collect(),
        influences: holders
            .into_iter()
            .map(|j| Influence {
                joints: [j, 0, 0, 0],
                weights: [1.0, 0.0, 0.0, 0.0],
            })
            .collect(),
    });
    Some(mesh)
}

/// An octahedral bone from `head` to `tail` (nothing when they are within
/// a millionth of each other): eight flat triangles, counter-clockwise seen
/// from outside.
fn octahedron(g: &mut Geometry, head: Vec3, tail: Vec3) {
    let along = tail - head;
    let length = along.length();
    if length <= 1e-6 {
        return;
    }
    let axis = along / length;
    let (u, v) = axis.any_orthonormal_pair();
    let waist = head + along * WAIST;
    let w = length * WAIST;
    let ring = [waist + u * w, waist + v * w, waist - u * w, waist - v * w];
    for k in 0..4 {
        let (a, b) = (ring[k], ring[(k + 1) % 4]);
        for apex in [head, tail] {
            let centre = (a + b + apex) / 3.0;
            let outward = centre - waist;
            let mut n = (b - a).cross(apex - a);
            let (b, c) = if n.dot(outward) >= 0.0 {
                (b, apex)
            } else {
                n = -n;
                (apex, b)
            };
            let i = g.vertex(a, n);
            let j = g.vertex(b, n);
            let k = g.vertex(c, n);
            g.indices.extend_from_slice(&[i, j, k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_octahedron_is_closed_and_faces_out() {
        let mut g = Geometry::default();
        // A bone along no axis: its ring must still be square to it.
        let (head, tail) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(2.0, 3.0, 5.0));
        let axis = (tail - head).normalize();
        let length = 6f32.sqrt();
        octahedron(&mut g, head, tail);
        assert_eq!((g.vertices.len(), g.indices.len()), (24, 24));
        let p = |i: u32| Vec3::from(g.vertices[i as usize].position);
        let mut volume = 0.0;
        for t in g.indices.chunks(3) {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = Vec3::from(g.vertices[t[0] as usize].normal);
            // Counter-clockwise from outside: the winding's normal is the
            // vertex normal, which points away from the bone's axis.
            assert!((b - a).cross(c - a).normalize().dot(n) > 0.999);
            let off = (a + b + c) / 3.0 - head;
            assert!(n.dot(off - axis * axis.dot(off)) > 0.0);
            volume += a.dot(b.cross(c)) / 6.0;
        }
        // Two square pyramids on a square of side w·√2 (w = L/10): heights
        // L/10 and 9L/10, so 0.02·L³/3 in all.
        let want = 0.02 * length.powi(3) / 3.0;
        assert!((volume - want).abs() < 1e-5, "{volume} against {want}");
        // Along the bone, from head to tail; the waist L/10 from the axis.
        let along: Vec<f32> = g
            .vertices
            .iter()
            .map(|v| axis.dot(Vec3::from(v.position) - head))
            .collect();
        let lo = along.iter().copied().fold(9.0, f32::min);
        let hi = along.iter().copied().fold(-9.0, f32::max);
        assert!(lo.abs() < 1e-5 && (hi - length).abs() < 1e-5, "{lo} {hi}");
        let widest = g
            .vertices
            .iter()
            .map(|v| {
                let off = Vec3::from(v.position) - head;
                (off - axis * axis.dot(off)).length()
            })
            .fold(0.0, f32::max);
        assert!((widest - length / 10.0).abs() < 1e-5, "{widest}");
        let mut none = Geometry::default();
        octahedron(&mut none, head, head + Vec3::splat(1e-7));
        assert!(none.vertices.is_empty());
    }

    #[test]
    fn each_bone_is_held_by_the_joint_it_starts_at() {
        let names = ["hips".to_string(), "leg".to_string(), "foot".to_string()];
        let heads = [
            Vec3::ZERO,
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, -2.0, 0.0),
        ];
        let parents = [None, Some(0), Some(1)];
        let ends = [vec![], vec![], vec![Vec3::new(0.0, 0.0, 0.5)]];
        let mesh = bone_mesh("walk", &names, &heads, &parents, &ends).unwrap();
        let skin = mesh.skin.as_ref().unwrap();
        assert_eq!(skin.joints, names);
        assert_eq!(
            skin.inverse_bind[2],
            Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0))
        );
        // hips -> leg, leg -> foot, foot -> its end: 24 vertices each.
        let held: Vec<u16> = skin.influences.iter().map(|i| i.joints[0]).collect();
        assert_eq!(held.len(), 72);
        assert!(held[..24].iter().all(|&j| j == 0));
        assert!(held[24..48].iter().all(|&j| j == 1));
        assert!(held[48..].iter().all(|&j| j == 2));
        assert!(
            skin.influences
                .iter()
                .all(|i| i.weights == [1.0, 0.0, 0.0, 0.0])
        );
        // The mesh's own space is the skeleton's: placement takes the
        // normalised vertices back onto the bones.
        let back: Vec<Vec3> = mesh
            .geometry
            .vertices
            .iter()
            .map(|v| mesh.placement.transform_point3(Vec3::from(v.position)))
            .collect();
        assert!(
            back[48..]
                .iter()
                .any(|p| p.abs_diff_eq(Vec3::new(0.0, -2.0, 0.5), 1e-6))
        );
        assert!(bone_mesh("x", &names[..1], &heads[..1], &[None], &[vec![]]).is_none());
    }
}
