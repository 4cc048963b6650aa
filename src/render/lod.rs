//! Level of detail: how coarse a curved shape may be drawn for its size on
//! screen. The segment counts of the levels ([`LOD_SEGMENTS`]), how far a
//! coarser outline strays from the true one ([`outline_error`]), how much a
//! coarser sphere is scaled to keep its outline's area ([`area_scale`],
//! which the mesh registry applies when it builds the levels), and the
//! level a pass picks ([`LodView`]). Pure math on glam types, no Vulkan, so
//! it unit-tests on the CPU.

use glam::{Mat4, Vec3};

use crate::common::geometry::SEGMENTS;
use crate::common::material::{Shape, ShapeRef};

/// Segment counts of the curved shapes' levels of detail, finest first.
pub const LOD_SEGMENTS: [u32; 4] = [SEGMENTS, SEGMENTS / 2, SEGMENTS / 4, SEGMENTS / 8];

/// Levels of detail of each shape: the curved shapes at each of
/// [`LOD_SEGMENTS`] around; the cube and plane the same at every level.
pub const LEVELS: usize = LOD_SEGMENTS.len();

/// The largest silhouette error, in pixels, a coarser level may make:
/// the gap between a circle of the sphere's projected radius r and its
/// polygon of n segments, r (1 - cos(pi / n)). Half a pixel: below what an
/// anti-aliased edge shows. A sphere keeps its 48 segments down to a radius
/// of 58 px, 24 down to 14.7 px, 12 down to 3.7 px, then 6. A material may
/// ask for less ([`crate::common::material::Shader::lod_error_px`]). (The examples'
/// golden frames change with it: they compare perceptually.)
pub const LOD_MAX_ERROR_PX: f32 = 0.5;

/// Picks the level of detail for a bounding sphere on screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodView {
    view_proj: Mat4,
    /// Pixels per unit of normalised device coordinates times the
    /// projection's focal scale, the larger of x and y.
    pixels: f32,
}

impl LodView {
    /// For `proj * view` drawn into a viewport of `width` x `height` pixels.
    pub fn new(view: Mat4, proj: Mat4, width: f32, height: f32) -> LodView {
        let pixels = (proj.x_axis.x.abs() * width * 0.5).max(proj.y_axis.y.abs() * height * 0.5);
        LodView {
            view_proj: proj * view,
            pixels,
        }
    }

    /// The radius on screen, in pixels, of a sphere; infinite when it reaches
    /// the eye's plane (nothing to gain from a coarser level there).
    pub fn projected_radius(&self, center: Vec3, radius: f32) -> f32 {
        let w = (self.view_proj * center.extend(1.0)).w;
        if w <= radius {
            return f32::INFINITY;
        }
        radius * self.pixels / w
    }

    /// The index into [`LOD_SEGMENTS`] for a bounding sphere of `shape`
    /// whose outline may be `max_error` pixels off (see [`level_for_radius`]).
    pub fn level(&self, center: Vec3, radius: f32, max_error: f32, shape: ShapeRef) -> usize {
        let scale = |n| match shape {
            ShapeRef::Builtin(s) => area_scale(s, n),
            ShapeRef::Custom(_) => 1.0,
        };
        level_for_radius(self.projected_radius(center, radius), max_error, scale)
    }
}

/// How far, per unit of radius, the outline of a polygon of `segments`
/// around, scaled by `scale` from the inscribed one, strays from its
/// circle: out by scale - 1 at its corners, in by 1 - scale cos(pi / n) at
/// its edges' middles.
pub fn outline_error(segments: u32, scale: f32) -> f32 {
    let inside = 1.0 - scale * (std::f32::consts::PI / segments as f32).cos();
    (scale - 1.0).max(inside)
}

/// For a circle of `radius_px` pixels, the coarsest level whose silhouette
/// error is at most `max_error` pixels ([`LOD_MAX_ERROR_PX`] unless the
/// material asks for less); 0 (finest) otherwise. `scale(segments)`: how
/// the shape's coarser levels are scaled ([`area_scale`]).
pub fn level_for_radius(radius_px: f32, max_error: f32, scale: impl Fn(u32) -> f32) -> usize {
    if !radius_px.is_finite() {
        return 0;
    }
    (0..LOD_SEGMENTS.len())
        .rev()
        .find(|&l| {
            let n = LOD_SEGMENTS[l];
            radius_px * outline_error(n, scale(n)) <= max_error
        })
        .unwrap_or(0)
}

/// How much a coarser level of `shape` with `segments` around is scaled so
/// that its outline keeps the area of the true one: a sphere's n-gon
/// outline inscribed in its circle has (n/2) sin(2 pi / n) r^2 of the
/// circle's pi r^2 (a hexagon 17% less), and thousands of far spheres would
/// darken by that much. Scaled by the square root of the ratio, the polygon
/// has the circle's area and strays from it less (see
/// [`outline_error`]). The other curved shapes keep their size.
pub fn area_scale(shape: Shape, segments: u32) -> f32 {
    if shape != Shape::Sphere {
        return 1.0;
    }
    let n = segments as f32;
    let polygon = 0.5 * n * (std::f32::consts::TAU / n).sin();
    (std::f32::consts::PI / polygon).sqrt()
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

    /// Levels of a shape whose coarser levels keep their size.
    fn unscaled(r: f32, err: f32) -> usize {
        level_for_radius(r, err, |_| 1.0)
    }

    fn sphere(r: f32) -> usize {
        level_for_radius(r, LOD_MAX_ERROR_PX, |n| area_scale(Shape::Sphere, n))
    }

    #[test]
    fn levels_coarsen_as_spheres_shrink_on_screen() {
        let e = LOD_MAX_ERROR_PX;
        assert_eq!(unscaled(f32::INFINITY, e), 0);
        assert_eq!(unscaled(10_000.0, e), 0);
        assert_eq!(unscaled(f32::NAN, e), 0);
        // 120 px across and more: full detail
        assert_eq!(unscaled(60.0, e), 0);
        assert_eq!(LOD_SEGMENTS[unscaled(58.0, e)], 24);
        // 10 px across: 12 segments (144 triangles, not 2,304)
        assert_eq!(LOD_SEGMENTS[unscaled(14.0, e)], 12);
        assert_eq!(LOD_SEGMENTS[unscaled(5.0, e)], 12);
        // 6 px across and less: 6 (36)
        assert_eq!(LOD_SEGMENTS[unscaled(3.0, e)], 6);
        assert_eq!(unscaled(0.1, e), LOD_SEGMENTS.len() - 1);
        // Spheres keep their outline's area, and stray less: coarser sooner.
        assert_eq!(LOD_SEGMENTS[sphere(80.0)], 24);
        assert_eq!(LOD_SEGMENTS[sphere(20.0)], 12);
        assert_eq!(LOD_SEGMENTS[sphere(4.9)], 6);
        assert_eq!(sphere(90.0), 0);
        for scaled in [false, true] {
            let mut last = 0;
            for r in (1..30_000).rev().map(|r| r as f32 * 0.01) {
                let l = if scaled { sphere(r) } else { unscaled(r, e) };
                assert!(l >= last, "level goes back at {r} px");
                last = l;
                let n = LOD_SEGMENTS[l];
                let k = if scaled {
                    area_scale(Shape::Sphere, n)
                } else {
                    1.0
                };
                let err = r * outline_error(n, k);
                assert!(l == 0 || err <= LOD_MAX_ERROR_PX, "{r} px: {err}");
            }
            assert_eq!(last, LOD_SEGMENTS.len() - 1);
        }
        // A stricter bound keeps more detail.
        assert_eq!(unscaled(5.0, 0.03), 0);
        assert_eq!(LOD_SEGMENTS[unscaled(3.0, 0.03)], 24);
    }

    #[test]
    fn outlines_stray_out_at_corners_and_in_between() {
        // Inscribed: only inward, by the sagitta.
        let n = 6;
        assert!((outline_error(n, 1.0) - (1.0 - (std::f32::consts::PI / 6.0).cos())).abs() < 1e-6);
        // Scaled to the circle's area: out by 10% at the corners, which is
        // more than the 4.8% it falls short in between.
        let k = area_scale(Shape::Sphere, n);
        assert!((k - 1.0996).abs() < 1e-3, "{k}");
        assert!((outline_error(n, k) - (k - 1.0)).abs() < 1e-6);
        // The hexagon's area is the circle's.
        let area = 0.5 * 6.0 * (std::f32::consts::TAU / 6.0).sin() * k * k;
        assert!((area - std::f32::consts::PI).abs() < 1e-4);
        assert_eq!(area_scale(Shape::Torus, n), 1.0);
    }

    #[test]
    fn projected_radius_follows_distance_and_viewport() {
        let (view, proj) = camera();
        let lod = LodView::new(view, proj, 1280.0, 720.0);
        // at distance 10 with a 60° vertical fov, 1 unit is 720/2/(10 tan 30°) px
        let expect = 360.0 / (10.0 * 30f32.to_radians().tan());
        let got = lod.projected_radius(Vec3::ZERO, 1.0);
        assert!((got - expect).abs() < 1e-2, "{got} vs {expect}");
        let far = lod.projected_radius(Vec3::new(0.0, 0.0, -10.0), 1.0);
        assert!((far - expect / 2.0).abs() < 1e-2);
        assert_eq!(
            lod.projected_radius(Vec3::new(0.0, 0.0, 10.0), 1.0),
            f32::INFINITY
        );
        let torus = ShapeRef::Builtin(Shape::Torus);
        assert_eq!(lod.level(Vec3::ZERO, 5.0, LOD_MAX_ERROR_PX, torus), 0);
        assert_eq!(
            LOD_SEGMENTS[lod.level(Vec3::ZERO, 0.2, LOD_MAX_ERROR_PX, torus)],
            12
        );
        assert!(lod.level(Vec3::new(0.0, 0.0, -80.0), 0.02, LOD_MAX_ERROR_PX, torus) > 0);
    }
}
