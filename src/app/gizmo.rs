//! Manipulators: the translate, rotate and scale handles of the selected
//! node, laid out in screen space for drawing and hit testing, and the maths
//! of dragging them. No egui and no Vulkan here: the panel draws the shapes
//! with egui's painter and turns drags into transform edits.
//!
//! - Translate: an arrow per axis (the cursor ray's closest point on the
//!   axis line) and a square per plane (the cursor ray meeting the plane).
//! - Rotate: a ring per axis and a view ring (the angle of the cursor ray's
//!   crossing of the ring's plane, accumulated frame to frame so a drag can
//!   go round more than once; Euler angles then run on past ±180°).
//! - Scale: a handle per local axis (distance along the axis against where
//!   the drag began) and an outer circle for uniform scale.
//!
//! Axes are the node's own (local) or its parent's; scale is always along
//! the node's own axes, as T·R·S has it. Handles keep a constant size on
//! screen. With snapping: 0.1 units, 15°, 0.1 of the scale.

use std::f32::consts::{PI, TAU};

use glam::{Mat3, Mat4, Quat, Vec2, Vec3};

use super::editor::{Space, Tool};
use crate::anim::Transform;
use crate::anim::rotation::euler_near;
use crate::view::pick::Ray;
use crate::view::stage::Camera;

/// Length of an arrow, radius of a ring, in screen points.
pub const SIZE: f32 = 90.0;
/// How near the cursor must be to a handle, in points.
pub const GRAB: f32 = 7.0;
pub const SNAP_UNITS: f32 = 0.1;
pub const SNAP_DEGREES: f32 = 15.0;
pub const SNAP_SCALE: f32 = 0.1;

/// The viewport: a camera and where its picture is on screen (in points,
/// y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenView {
    pub camera: Camera,
    pub min: Vec2,
    pub size: Vec2,
}

impl ScreenView {
    pub fn aspect(&self) -> f32 {
        self.size.x / self.size.y.max(1.0)
    }

    fn clip(&self) -> Mat4 {
        self.camera.proj(self.aspect()) * self.camera.view()
    }

    /// Where a world point shows, or None behind the eye.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let c = self.clip() * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let ndc = Vec2::new(c.x, c.y) / c.w;
        Some(self.min + (ndc * 0.5 + 0.5) * self.size)
    }

    /// The ray from the eye through a screen point.
    pub fn ray(&self, screen: Vec2) -> Ray {
        let ndc = (screen - self.min) / self.size * 2.0 - 1.0;
        Ray::through(&self.camera, self.aspect(), ndc)
    }

    /// Screen points per world unit at the depth of `p`.
    pub fn points_per_unit(&self, p: Vec3) -> f32 {
        let forward = (self.camera.target - self.camera.eye).normalize();
        let depth = (p - self.camera.eye).dot(forward).max(1e-3);
        let half = (self.camera.fov_y_deg.to_radians() * 0.5).tan();
        self.size.y / (2.0 * depth * half)
    }

    /// The unit vector from `p` toward the eye.
    fn toward_eye(&self, p: Vec3) -> Vec3 {
        (self.camera.eye - p).normalize_or(Vec3::Z)
    }
}

/// One handle of a manipulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle {
    /// Move or scale along axis 0, 1 or 2.
    Axis(usize),
    /// Move in the plane whose normal is this axis.
    Plane(usize),
    /// Turn about this axis.
    Ring(usize),
    /// Turn about the line of sight.
    ViewRing,
    /// Scale all three axes alike.
    Uniform,
}

/// What a handle looks like on screen.
#[derive(Clone, Debug, PartialEq)]
pub enum Outline {
    /// An arrow (translate) or a line with a box at its end (scale).
    Arrow { from: Vec2, to: Vec2, boxed: bool },
    /// A filled square, corners in order.
    Square([Vec2; 4]),
    /// A closed ring; each point says whether it is on the side facing the
    /// viewer (the far side is drawn dimmed and cannot be grabbed).
    Ring(Vec<(Vec2, bool)>),
    /// A circle that faces the viewer.
    Circle { center: Vec2, radius: f32 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct HandleShape {
    pub handle: Handle,
    /// 0, 1, 2 for x, y, z (red, green, blue); 3 for the view ring and uniform scale.
    pub axis: usize,
    pub outline: Outline,
}

/// A manipulator for one node as it stands at the current frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gizmo {
    pub tool: Tool,
    /// Where the handles are: the node's origin in world space.
    pub origin: Vec3,
    /// The parent's world matrix (identity for a root).
    pub parent: Mat4,
    /// The handles' axes in the parent's space, unit length.
    pub axes: [Vec3; 3],
    /// World length of an arrow or the radius of a ring.
    pub length: f32,
}

impl Gizmo {
    pub fn new(
        tool: Tool,
        space: Space,
        parent: Mat4,
        local: &Transform,
        view: &ScreenView,
    ) -> Gizmo {
        let origin = parent.transform_point3(local.translation);
        // Scale is along the node's own axes whatever the space.
        let own = tool == Tool::Scale || space == Space::Local;
        let rotation = if own {
            local.rotation()
        } else {
            Quat::IDENTITY
        };
        Gizmo {
            tool,
            origin,
            parent,
            axes: [Vec3::X, Vec3::Y, Vec3::Z].map(|a| rotation * a),
            length: SIZE / view.points_per_unit(origin),
        }
    }

    fn linear(&self) -> Mat3 {
        Mat3::from_mat4(self.parent)
    }

    /// An axis in world space, unit length.
    pub fn world_axis(&self, a: usize) -> Vec3 {
        (self.linear() * self.axes[a]).normalize_or(self.axes[a])
    }

    /// The handles of the tool, in screen space.
    pub fn shapes(&self, view: &ScreenView) -> Vec<HandleShape> {
        let Some(center) = view.project(self.origin) else {
            return Vec::new();
        };
        let at = |v: Vec3| view.project(self.origin + v * self.length);
        let mut out = Vec::new();
        match self.tool {
            Tool::Select => {}
            Tool::Translate | Tool::Scale => {
                let boxed = self.tool == Tool::Scale;
                for a in 0..3 {
                    let w = self.world_axis(a);
                    if let (Some(from), Some(to)) = (at(w * 0.2), at(w)) {
                        out.push(HandleShape {
                            handle: Handle::Axis(a),
                            axis: a,
                            outline: Outline::Arrow { from, to, boxed },
                        });
                    }
                }
                if self.tool == Tool::Translate {
                    for n in 0..3 {
                        let (u, v) = (self.world_axis((n + 1) % 3), self.world_axis((n + 2) % 3));
                        let corners = [(0.25, 0.25), (0.45, 0.25), (0.45, 0.45), (0.25, 0.45)]
                            .map(|(a, b)| at(u * a + v * b));
                        // Seen edge-on a square is a sliver that cannot be
                        // grabbed (or drawn cleanly): leave it out.
                        if let [Some(a), Some(b), Some(c), Some(d)] = corners
                            && (c - a).perp_dot(d - b).abs() * 0.5 > 30.0
                        {
                            out.push(HandleShape {
                                handle: Handle::Plane(n),
                                axis: n,
                                outline: Outline::Square([a, b, c, d]),
                            });
                        }
                    }
                } else {
                    out.push(HandleShape {
                        handle: Handle::Uniform,
                        axis: 3,
                        outline: Outline::Circle {
                            center,
                            radius: SIZE * 1.2,
                        },
                    });
                }
            }
            Tool::Rotate => {
                let eye = view.toward_eye(self.origin);
                for a in 0..3 {
                    let w = self.world_axis(a);
                    let (e1, e2) = plane_basis(w);
                    let points: Option<Vec<(Vec2, bool)>> = (0..=64)
                        .map(|i| {
                            let t = i as f32 / 64.0 * TAU;
                            let dir = e1 * t.cos() + e2 * t.sin();
                            at(dir).map(|p| (p, dir.dot(eye) >= -0.05))
                        })
                        .collect();
                    if let Some(points) = points {
                        out.push(HandleShape {
                            handle: Handle::Ring(a),
                            axis: a,
                            outline: Outline::Ring(points),
                        });
                    }
                }
                out.push(HandleShape {
                    handle: Handle::ViewRing,
                    axis: 3,
                    outline: Outline::Circle {
                        center,
                        radius: SIZE * 1.2,
                    },
                });
            }
        }
        out
    }

    /// The handle under the cursor, the nearest one within [`GRAB`].
    pub fn hit(&self, view: &ScreenView, cursor: Vec2) -> Option<Handle> {
        let mut best: Option<(f32, Handle)> = None;
        for s in self.shapes(view) {
            let d = match &s.outline {
                Outline::Arrow { from, to, .. } => segment_distance(cursor, *from, *to),
                Outline::Square(c) => {
                    if inside(cursor, c) {
                        0.0
                    } else {
                        f32::INFINITY
                    }
                }
                Outline::Ring(points) => points
                    .windows(2)
                    .filter(|w| w[0].1 && w[1].1)
                    .map(|w| segment_distance(cursor, w[0].0, w[1].0))
                    .fold(f32::INFINITY, f32::min),
                Outline::Circle { center, radius } => ((cursor - *center).length() - radius).abs(),
            };
            if d <= GRAB && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, s.handle));
            }
        }
        best.map(|(_, h)| h)
    }
}

/// Two unit vectors spanning the plane perpendicular to `n`, with e1 × e2 = n.
fn plane_basis(n: Vec3) -> (Vec3, Vec3) {
    let e1 = n.any_orthonormal_vector();
    (e1, n.cross(e1))
}

fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-9)).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

fn inside(p: Vec2, quad: &[Vec2; 4]) -> bool {
    let mut sign = 0.0f32;
    for i in 0..4 {
        let (a, b) = (quad[i], quad[(i + 1) % 4]);
        let c = (b - a).perp_dot(p - a);
        if c != 0.0 {
            if sign != 0.0 && c.signum() != sign {
                return false;
            }
            sign = c.signum();
        }
    }
    true
}

/// Where the ray's closest approach to the line `origin + s * dir` is: s.
/// None when the two are nearly parallel.
fn line_parameter(ray: &Ray, origin: Vec3, dir: Vec3) -> Option<f32> {
    let b = dir.dot(ray.dir);
    let denom = 1.0 - b * b;
    if denom < 1e-4 {
        return None;
    }
    let r = origin - ray.origin;
    Some((b * ray.dir.dot(r) - dir.dot(r)) / denom)
}

/// Where the ray meets the plane through `origin` with unit normal `n`.
fn plane_point(ray: &Ray, origin: Vec3, n: Vec3) -> Option<Vec3> {
    let d = ray.dir.dot(n);
    if d.abs() < 1e-4 {
        return None;
    }
    let t = (origin - ray.origin).dot(n) / d;
    (t > 0.0).then(|| ray.at(t))
}

fn snap(value: f32, step: f32, on: bool) -> f32 {
    if on {
        (value / step).round() * step
    } else {
        value
    }
}

/// A drag of one handle, from the moment the button went down.
#[derive(Clone, Debug, PartialEq)]
pub struct Drag {
    pub handle: Handle,
    pub gizmo: Gizmo,
    pub start: Transform,
    start_cursor: Vec2,
    /// Rings: the cursor's angle last time, and the total turned so far.
    last_angle: Option<f32>,
    turned: f32,
    /// Rings: the Euler angles last handed out, so the next stay near them.
    last_euler: Vec3,
}

impl Drag {
    pub fn begin(gizmo: Gizmo, handle: Handle, cursor: Vec2, start: Transform) -> Drag {
        Drag {
            handle,
            gizmo,
            start,
            start_cursor: cursor,
            last_angle: None,
            turned: 0.0,
            last_euler: start.rotation_deg,
        }
    }

    /// The node's transform with the cursor at `cursor`.
    pub fn update(&mut self, view: &ScreenView, cursor: Vec2, snapping: bool) -> Transform {
        let g = self.gizmo;
        let mut t = self.start;
        match (g.tool, self.handle) {
            (Tool::Translate, Handle::Axis(a)) => {
                let w = g.world_axis(a);
                let s = |c: Vec2| line_parameter(&view.ray(c), g.origin, w);
                if let (Some(s0), Some(s1)) = (s(self.start_cursor), s(cursor)) {
                    // World distance along the axis, in the parent's units.
                    let units = (g.linear() * g.axes[a]).length().max(1e-9);
                    let along = snap((s1 - s0) / units, SNAP_UNITS, snapping);
                    t.translation += g.axes[a] * along;
                }
            }
            (Tool::Translate, Handle::Plane(n)) => {
                let (a, b) = ((n + 1) % 3, (n + 2) % 3);
                let normal = g.world_axis(a).cross(g.world_axis(b)).normalize_or(Vec3::Y);
                let q = |c: Vec2| plane_point(&view.ray(c), g.origin, normal);
                if let (Some(q0), Some(q1)) = (q(self.start_cursor), q(cursor)) {
                    let delta = g.linear().inverse() * (q1 - q0);
                    for axis in [a, b] {
                        let along = snap(delta.dot(g.axes[axis]), SNAP_UNITS, snapping);
                        t.translation += g.axes[axis] * along;
                    }
                }
            }
            (Tool::Rotate, Handle::Ring(_) | Handle::ViewRing) => {
                let world_axis = match self.handle {
                    Handle::Ring(a) => g.world_axis(a),
                    _ => view.toward_eye(g.origin),
                };
                if self.last_angle.is_none() {
                    self.last_angle = ring_angle(view, &g, world_axis, self.start_cursor);
                }
                if let Some(angle) = ring_angle(view, &g, world_axis, cursor) {
                    if let Some(last) = self.last_angle {
                        // Wrapped into (-π, π]: the short way since last time.
                        let mut d = angle - last;
                        d -= TAU * ((d + PI) / TAU).floor();
                        self.turned += d;
                    }
                    self.last_angle = Some(angle);
                }
                let turned = snap(self.turned.to_degrees(), SNAP_DEGREES, snapping);
                t = self.turn(world_axis, turned.to_radians());
            }
            (Tool::Scale, Handle::Axis(a)) => {
                let w = g.world_axis(a);
                let s = |c: Vec2| line_parameter(&view.ray(c), g.origin, w);
                if let (Some(s0), Some(s1)) = (s(self.start_cursor), s(cursor))
                    && s0.abs() > 1e-6
                {
                    let factor = snap(s1 / s0, SNAP_SCALE, snapping);
                    t.scale[a] = self.start.scale[a] * factor;
                }
            }
            (Tool::Scale, Handle::Uniform) => {
                if let Some(center) = view.project(g.origin) {
                    let d0 = (self.start_cursor - center).length();
                    if d0 > 1e-3 {
                        let factor = snap((cursor - center).length() / d0, SNAP_SCALE, snapping);
                        t.scale = self.start.scale * factor;
                    }
                }
            }
            _ => {}
        }
        t
    }
}

impl Drag {
    /// The start transform turned by `angle` (radians, right-handed) about
    /// `world_axis` through the node's origin, with Euler angles near the
    /// last ones handed out.
    fn turn(&mut self, world_axis: Vec3, angle: f32) -> Transform {
        // About the axis as the parent sees it; a mirroring parent turns the
        // other way.
        let lin = self.gizmo.linear();
        let axis = (lin.inverse() * world_axis).normalize_or(Vec3::Z);
        let sign = lin.determinant().signum();
        let q = Quat::from_axis_angle(axis, angle * sign) * self.start.rotation();
        let mut t = self.start;
        t.rotation_deg = euler_near(q.normalize(), self.last_euler);
        self.last_euler = t.rotation_deg;
        t
    }
}

/// The cursor's angle about `axis` through the gizmo's origin: where its ray
/// crosses the ring's plane, or, seen edge-on, its angle on screen.
fn ring_angle(view: &ScreenView, g: &Gizmo, axis: Vec3, cursor: Vec2) -> Option<f32> {
    let (e1, e2) = plane_basis(axis);
    let ray = view.ray(cursor);
    if ray.dir.dot(axis).abs() > 0.1
        && let Some(q) = plane_point(&ray, g.origin, axis)
    {
        let v = q - g.origin;
        return Some(v.dot(e2).atan2(v.dot(e1)));
    }
    // Edge-on: the angle around the origin on screen, counter-clockwise as
    // seen from where the axis points (screen y is down).
    let center = view.project(g.origin)?;
    let v = cursor - center;
    let facing = axis.dot(view.toward_eye(g.origin)).signum();
    Some((-v.y).atan2(v.x) * facing)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A camera on +z, 10 units from the origin, looking at it; 800x600 points.
    fn view() -> ScreenView {
        ScreenView {
            camera: Camera {
                eye: Vec3::new(0.0, 0.0, 10.0),
                target: Vec3::ZERO,
                fov_y_deg: 40.0,
            },
            min: Vec2::new(100.0, 50.0),
            size: Vec2::new(800.0, 600.0),
        }
    }

    fn gizmo(tool: Tool, space: Space, parent: Mat4, local: &Transform) -> Gizmo {
        Gizmo::new(tool, space, parent, local, &view())
    }

    #[test]
    fn projection_and_rays_agree_and_handles_keep_their_size() {
        let v = view();
        let center = v.project(Vec3::ZERO).unwrap();
        assert!((center - Vec2::new(500.0, 350.0)).length() < 1e-3);
        let r = v.ray(center + Vec2::new(40.0, -30.0));
        let p = r.at((10.0 - 0.0) / -r.dir.z);
        let back = v.project(p).unwrap();
        assert!((back - (center + Vec2::new(40.0, -30.0))).length() < 1e-2);
        // 600 points over 2 * 10 * tan 20° world units
        let ppu = 600.0 / (20.0 * 20f32.to_radians().tan());
        assert!((v.points_per_unit(Vec3::ZERO) - ppu).abs() < 1e-2);
        let near = gizmo(
            Tool::Translate,
            Space::Local,
            Mat4::IDENTITY,
            &Transform {
                translation: Vec3::new(0.0, 0.0, 5.0),
                ..Transform::default()
            },
        );
        let far = gizmo(
            Tool::Translate,
            Space::Local,
            Mat4::IDENTITY,
            &Transform::default(),
        );
        assert!(
            (far.length / near.length - 2.0).abs() < 1e-3,
            "same size on screen"
        );
    }

    #[test]
    fn dragging_the_x_arrow_moves_the_node_by_the_distance_on_screen() {
        let v = view();
        let start = Transform::default();
        let g = gizmo(Tool::Translate, Space::Local, Mat4::IDENTITY, &start);
        let center = v.project(Vec3::ZERO).unwrap();
        let grab = center + Vec2::new(SIZE * 0.8, 0.0);
        assert_eq!(g.hit(&v, grab), Some(Handle::Axis(0)));
        let mut d = Drag::begin(g, Handle::Axis(0), grab, start);
        let t = d.update(&v, grab + Vec2::new(100.0, 7.0), false);
        let want = 100.0 / v.points_per_unit(Vec3::ZERO);
        assert!(
            (t.translation.x - want).abs() < 1e-3,
            "{} vs {want}",
            t.translation.x
        );
        assert!(t.translation.y.abs() < 1e-5 && t.translation.z.abs() < 1e-5);
        // snapped to 0.1 units
        let t = d.update(&v, grab + Vec2::new(100.0, 0.0), true);
        assert!((t.translation.x - (want * 10.0).round() / 10.0).abs() < 1e-5);
        // under a parent scaled by 2, the same drag moves it half as far in
        // the parent's units, the same in the world
        let parent = Mat4::from_scale(Vec3::splat(2.0));
        let g = gizmo(Tool::Translate, Space::Parent, parent, &start);
        let mut d = Drag::begin(g, Handle::Axis(0), grab, start);
        let t = d.update(&v, grab + Vec2::new(100.0, 0.0), false);
        assert!((t.translation.x * 2.0 - want).abs() < 1e-3);
    }

    #[test]
    fn the_plane_square_moves_in_its_plane() {
        let v = view();
        let start = Transform::default();
        let g = gizmo(Tool::Translate, Space::Parent, Mat4::IDENTITY, &start);
        let center = v.project(Vec3::ZERO).unwrap();
        // the xy square, seen face on: between 0.25 and 0.45 of the arrow
        let grab = center + Vec2::new(SIZE * 0.35, -SIZE * 0.35);
        assert_eq!(g.hit(&v, grab), Some(Handle::Plane(2)));
        let mut d = Drag::begin(g, Handle::Plane(2), grab, start);
        let t = d.update(&v, grab + Vec2::new(50.0, 80.0), false);
        let ppu = v.points_per_unit(Vec3::ZERO);
        assert!((t.translation - Vec3::new(50.0 / ppu, -80.0 / ppu, 0.0)).length() < 1e-3);
    }

    #[test]
    fn a_quarter_turn_of_the_ring_rotates_a_quarter_turn_about_its_axis() {
        let v = view();
        let start = Transform::default();
        let g = gizmo(Tool::Rotate, Space::Local, Mat4::IDENTITY, &start);
        let center = v.project(Vec3::ZERO).unwrap();
        // The z ring faces the camera: a circle of radius SIZE.
        let on_ring = |deg: f32| {
            let a = deg.to_radians();
            center + Vec2::new(a.cos(), -a.sin()) * SIZE
        };
        // (away from where the x and y rings, seen edge-on, cross it)
        assert_eq!(g.hit(&v, on_ring(30.0)), Some(Handle::Ring(2)));
        let mut d = Drag::begin(g, Handle::Ring(2), on_ring(30.0), start);
        let mut t = start;
        for deg in (30..=120).step_by(10) {
            t = d.update(&v, on_ring(deg as f32), false);
        }
        assert!(
            (t.rotation_deg - Vec3::new(0.0, 0.0, 90.0)).length() < 0.05,
            "{t:?}"
        );
        // on round, past 180°: no jump to -170°
        for deg in (130..=230).step_by(10) {
            t = d.update(&v, on_ring(deg as f32), false);
        }
        assert!((t.rotation_deg.z - 200.0).abs() < 0.05, "{t:?}");
        // snapping: 37° becomes 30°
        let mut d = Drag::begin(g, Handle::Ring(2), on_ring(30.0), start);
        d.update(&v, on_ring(50.0), true);
        let t = d.update(&v, on_ring(67.0), true);
        assert!((t.rotation_deg.z - 30.0).abs() < 1e-3, "{t:?}");
    }

    #[test]
    fn local_rings_turn_about_the_nodes_own_axes() {
        // turned 90° about z: its own x axis is the world's y
        let start = Transform {
            rotation_deg: Vec3::new(0.0, 0.0, 90.0),
            ..Transform::default()
        };
        let g = gizmo(Tool::Rotate, Space::Local, Mat4::IDENTITY, &start);
        assert!((g.world_axis(0) - Vec3::Y).length() < 1e-5);
        // Drive a turn about the local x axis by 30°: the result is the
        // start rotation followed by 30° about its own x.
        let mut d = Drag::begin(g, Handle::Ring(0), Vec2::ZERO, start);
        let t = d.turn(g.world_axis(0), 30f32.to_radians());
        let want = start.rotation() * Quat::from_rotation_x(30f32.to_radians());
        assert!(t.rotation().dot(want).abs() > 1.0 - 1e-5, "{t:?}");
    }

    #[test]
    fn scale_handles_scale_by_the_distance_ratio_with_snapping() {
        let v = view();
        let start = Transform {
            scale: Vec3::new(2.0, 1.0, 1.0),
            ..Transform::default()
        };
        let g = gizmo(Tool::Scale, Space::Parent, Mat4::IDENTITY, &start);
        let center = v.project(Vec3::ZERO).unwrap();
        let grab = center + Vec2::new(SIZE, 0.0);
        assert_eq!(g.hit(&v, grab), Some(Handle::Axis(0)));
        let mut d = Drag::begin(g, Handle::Axis(0), grab, start);
        let t = d.update(&v, center + Vec2::new(SIZE * 1.5, 0.0), false);
        assert!((t.scale.x - 3.0).abs() < 1e-3 && t.scale.y == 1.0, "{t:?}");
        let t = d.update(&v, center + Vec2::new(SIZE * 1.53, 0.0), true);
        assert!((t.scale.x - 3.0).abs() < 1e-5, "snapped: {t:?}");
        // the outer circle scales uniformly
        let edge = center + Vec2::new(0.0, SIZE * 1.2);
        assert_eq!(g.hit(&v, edge), Some(Handle::Uniform));
        let mut d = Drag::begin(g, Handle::Uniform, edge, start);
        let t = d.update(&v, center + Vec2::new(0.0, SIZE * 0.6), false);
        assert!((t.scale - start.scale * 0.5).length() < 1e-4, "{t:?}");
    }
}
