//! What a pass can skip: frustum culling of bounding spheres (the level of
//! detail a pass draws a shape at is [`super::lod`]'s). Pure math on glam
//! types, no Vulkan, so it unit-tests on the CPU.
//!
//! Culling is conservative: a draw is skipped only when its bounding sphere
//! lies wholly outside one of the six clip planes, where it cannot produce a
//! fragment, so a frame with culling is the frame without it, byte for byte.

use glam::{Mat4, Vec3, Vec4};

/// A mesh's bounding sphere moved by `model`: the centre transformed, the
/// radius scaled by the longest axis of `model` (conservative for shear and
/// non-uniform scale).
pub fn world_sphere(model: &Mat4, center: Vec3, radius: f32) -> (Vec3, f32) {
    let scale = model
        .x_axis
        .truncate()
        .length()
        .max(model.y_axis.truncate().length())
        .max(model.z_axis.truncate().length());
    (model.transform_point3(center), radius * scale)
}

/// The six planes of a view-projection's clip volume (Vulkan: x, y in
/// [-w, w], z in [0, w]), each `n·p + d >= 0` inside, with |n| = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    planes: [Vec4; 6],
}

impl Frustum {
    /// The planes of `view_proj` (Gribb and Hartmann's row combinations).
    pub fn new(view_proj: Mat4) -> Frustum {
        let m = view_proj.transpose(); // rows of view_proj as columns
        let (r0, r1, r2, r3) = (m.x_axis, m.y_axis, m.z_axis, m.w_axis);
        let raw = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2];
        Frustum {
            planes: raw.map(|p| {
                let len = p.truncate().length();
                if len > 0.0 && len.is_finite() {
                    p / len
                } else {
                    // A degenerate plane culls nothing.
                    Vec4::new(0.0, 0.0, 0.0, 1.0)
                }
            }),
        }
    }

    /// Whether any of the sphere may lie inside: false only when it is wholly
    /// outside one plane. A small margin keeps rounding on the safe side.
    pub fn sees(&self, center: Vec3, radius: f32) -> bool {
        let margin = radius * 1e-3 + 1e-5;
        self.planes
            .iter()
            .all(|p| p.truncate().dot(center) + p.w >= -(radius + margin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> (Mat4, Mat4) {
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, Vec3::Y);
        let proj =
            glam::camera::rh::proj::vulkan::perspective(60f32.to_radians(), 16.0 / 9.0, 0.1, 100.0);
        (view, proj)
    }

    #[test]
    fn planes_are_normalised_and_face_inward() {
        let (view, proj) = camera();
        let f = Frustum::new(proj * view);
        for p in f.planes {
            assert!((p.truncate().length() - 1.0).abs() < 1e-5, "{p}");
            // the point the camera looks at is inside every plane
            assert!(p.w > 0.0, "{p}");
        }
        // near is 0.1 in front of the eye, far 100
        let near = f.planes[4];
        assert!((near.truncate().dot(Vec3::new(0.0, 0.0, 9.9)) + near.w).abs() < 1e-4);
        let far = f.planes[5];
        assert!((far.truncate().dot(Vec3::new(0.0, 0.0, -90.0)) + far.w).abs() < 1e-3);
    }

    #[test]
    fn spheres_inside_touching_and_outside() {
        let (view, proj) = camera();
        let f = Frustum::new(proj * view);
        assert!(f.sees(Vec3::ZERO, 0.5));
        // behind the eye, beyond the far plane
        assert!(!f.sees(Vec3::new(0.0, 0.0, 12.0), 1.0));
        assert!(!f.sees(Vec3::new(0.0, 0.0, -95.0), 1.0));
        assert!(f.sees(Vec3::new(0.0, 0.0, -95.0), 6.0));
        // half-width of the view at the origin: 10 * tan(30°) * 16/9
        let half = 10.0 * 30f32.to_radians().tan() * 16.0 / 9.0;
        assert!(f.sees(Vec3::new(half + 0.9, 0.0, 0.0), 1.0), "straddles");
        assert!(
            !f.sees(Vec3::new(half + 1.5, 0.0, 0.0), 1.0),
            "right of the view"
        );
        assert!(!f.sees(Vec3::new(-half - 1.5, 0.0, 0.0), 1.0), "left");
        let up = 10.0 * 30f32.to_radians().tan();
        assert!(!f.sees(Vec3::new(0.0, up + 1.5, 0.0), 1.0), "above");
        assert!(!f.sees(Vec3::new(0.0, -up - 1.5, 0.0), 1.0), "below");
        assert!(f.sees(Vec3::new(0.0, -up - 0.9, 0.0), 1.0));
    }

    #[test]
    fn every_vertex_of_a_culled_sphere_is_clipped() {
        // Brute force against clip space: wherever `sees` says no, all
        // points of the sphere are outside the clip volume.
        let (view, proj) = camera();
        let vp = proj * view;
        let f = Frustum::new(vp);
        let mut culled = 0;
        for i in -12..=12 {
            for j in -8..=8 {
                for k in -3..=1 {
                    let c = Vec3::new(i as f32, j as f32 * 0.9, k as f32 * 4.0 + 2.0);
                    if f.sees(c, 1.0) {
                        continue;
                    }
                    culled += 1;
                    for a in 0..24 {
                        for b in 0..12 {
                            let (t, p) = (
                                a as f32 / 24.0 * std::f32::consts::TAU,
                                b as f32 / 11.0 * std::f32::consts::PI,
                            );
                            let q = c + Vec3::new(p.sin() * t.cos(), p.cos(), p.sin() * t.sin());
                            let clip = vp * q.extend(1.0);
                            let inside = clip.x.abs() <= clip.w
                                && clip.y.abs() <= clip.w
                                && clip.z >= 0.0
                                && clip.z <= clip.w;
                            assert!(!inside, "{c} culled but {q} is inside");
                        }
                    }
                }
            }
        }
        assert!(culled > 100, "{culled}");
    }

    #[test]
    fn world_spheres_grow_with_the_largest_scale() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 3.0, 0.5),
            glam::Quat::from_rotation_z(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let (c, r) = world_sphere(&m, Vec3::ZERO, 2.0);
        assert!((c - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
        assert!((r - 6.0).abs() < 1e-5);
    }
}
