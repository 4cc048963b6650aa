//! Picking: which node's mesh is under a point of the viewport.
//!
//! A CPU ray cast against the very triangles the renderer draws
//! ([`crate::common::geometry`]), in each node's model space, rather than an ID
//! attachment read back from the GPU. Why: it answers at once (no waiting for
//! a frame and a readback, so hover follows the cursor), it costs nothing in
//! the render pass (no extra attachment, nothing to resolve under MSAA), it
//! works the same in every target, and the editor tests it without Vulkan. A
//! box test against [-1, 1]^3 in model space rejects most nodes before any
//! triangle is tested, and candidates are tried nearest box first, so a
//! 1,000-node scene picks in well under a millisecond (`cargo bench --bench
//! editor`).

use glam::{Mat4, Vec2, Vec3};

use crate::anim::Pose;
use crate::view::stage::Camera;

/// A half-line in world space; `dir` has unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
}

impl Ray {
    /// The ray from the eye through a point of the picture, given in
    /// normalised device coordinates: x from -1 (left) to 1 (right), y from
    /// -1 (top) to 1 (bottom), as Vulkan has them.
    pub fn through(camera: &Camera, aspect: f32, ndc: Vec2) -> Ray {
        let inv = (camera.proj(aspect) * camera.view()).inverse();
        let near = inv.project_point3(ndc.extend(0.0));
        let far = inv.project_point3(ndc.extend(1.0));
        Ray {
            origin: near,
            dir: (far - near).normalize(),
        }
    }

    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// What a ray hit: the node, how far along the ray, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub node: usize,
    pub distance: f32,
    pub point: Vec3,
}

/// The front-most mesh the ray hits, if any.
pub fn pick(pose: &Pose, ray: &Ray) -> Option<Hit> {
    // Boxes first: (entry distance, node, shape, model-space ray).
    let mut candidates = Vec::new();
    for (node, world, mesh) in pose.draws() {
        let Some(inv) = invert(world) else { continue };
        // An affine map keeps the ray parameter: o' + t d' is the image of o + t d.
        let o = inv.transform_point3(ray.origin);
        let d = inv.transform_vector3(ray.dir);
        if let Some((enter, exit)) = unit_box(o, d)
            && exit >= 0.0
        {
            candidates.push((enter.max(0.0), node, mesh.shape, o, d));
        }
    }
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<(f32, usize)> = None;
    for (enter, node, shape, o, d) in candidates {
        if best.is_some_and(|(t, _)| enter > t) {
            break; // every later box starts behind the nearest hit
        }
        let g = pose.geometry(shape);
        // A skinned mesh is hit where its joints put it; the joint that
        // moves the triangle most is what was clicked.
        let hit = match pose.deformed(node) {
            Some(points) => nearest_triangle(|i| points[i], &g.indices, ray.origin, ray.dir)
                .map(|(t, tri)| (t, pose.strongest_joint(node, tri).unwrap_or(node))),
            None => nearest_triangle(|i| g.vertices[i].position.into(), &g.indices, o, d)
                .map(|(t, _)| (t, node)),
        };
        if let Some((t, hit)) = hit
            && best.is_none_or(|(b, _)| t < b)
        {
            best = Some((t, hit));
        }
    }
    best.map(|(t, node)| Hit {
        node,
        distance: t,
        point: ray.at(t),
    })
}

fn invert(m: Mat4) -> Option<Mat4> {
    let det = m.determinant();
    (det.is_finite() && det.abs() > 1e-20).then(|| m.inverse())
}

/// How far the box reaches past [-1, 1] on each axis, so that a ray along a
/// face still meets the triangles on it.
const BOX_SLACK: f32 = 1e-4;

/// Where the ray o + t d is inside [-1, 1]^3 (widened by [`BOX_SLACK`]):
/// (t entering, t leaving).
fn unit_box(o: Vec3, d: Vec3) -> Option<(f32, f32)> {
    let (mut lo, mut hi) = (f32::NEG_INFINITY, f32::INFINITY);
    let reach = 1.0 + BOX_SLACK;
    for k in 0..3 {
        if d[k].abs() < 1e-12 {
            // Parallel to this axis' faces: inside the slab all along, or never.
            if o[k].abs() > reach {
                return None;
            }
            continue;
        }
        let inv = 1.0 / d[k];
        let (a, b) = ((-reach - o[k]) * inv, (reach - o[k]) * inv);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    (lo <= hi).then_some((lo, hi))
}

/// The nearest t > 0 at which o + t d crosses a triangle (either side), and
/// which triangle, by Möller and Trumbore, "Fast, Minimum Storage
/// Ray/Triangle Intersection", JGT 1997.
fn nearest_triangle(
    point: impl Fn(usize) -> Vec3,
    indices: &[u32],
    o: Vec3,
    d: Vec3,
) -> Option<(f32, usize)> {
    let mut best: Option<(f32, usize)> = None;
    for (i, tri) in indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| point(tri[k] as usize));
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let inv = 1.0 / det;
        let s = o - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = d.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let t = e2.dot(q) * inv;
        if t > 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, i));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_box_is_entered_and_left() {
        let (enter, exit) = unit_box(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z).unwrap();
        assert!((enter - 4.0).abs() < 1e-3 && (exit - 6.0).abs() < 1e-3);
        assert!(unit_box(Vec3::new(3.0, 0.0, 5.0), Vec3::NEG_Z).is_none());
    }

    #[test]
    fn a_ray_along_a_face_meets_the_box_as_a_ray_nearly_along_it_does() {
        // Parallel to the x faces, just inside the slack and just outside
        // it: the same answer as a ray tilted by a hair, which takes the
        // general slab test.
        for (x, inside) in [
            (1.0 + 0.5 * BOX_SLACK, true),
            (1.0 + 2.0 * BOX_SLACK, false),
        ] {
            let o = Vec3::new(x, 0.0, 5.0);
            let along = unit_box(o, Vec3::NEG_Z);
            let tilted = unit_box(o, Vec3::new(1e-9, 0.0, -1.0).normalize());
            assert_eq!(along.is_some(), inside, "x = {x}");
            assert_eq!(tilted.is_some(), inside, "x = {x}, tilted");
            if let (Some(a), Some(t)) = (along, tilted) {
                assert!((a.0 - t.0).abs() < 1e-3 && (a.1 - t.1).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn a_ray_through_the_centre_of_the_picture_looks_at_the_target() {
        let cam = Camera {
            eye: Vec3::new(1.0, 2.0, 6.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            fov_y_deg: 40.0,
        };
        let r = Ray::through(&cam, 1.5, Vec2::ZERO);
        assert!(r.dir.dot((cam.target - cam.eye).normalize()) > 0.99999);
        // the top of the picture is up
        let up = Ray::through(&cam, 1.5, Vec2::new(0.0, -1.0));
        assert!(up.dir.y > r.dir.y);
    }
}
