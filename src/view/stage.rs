//! The stage of a document: its camera and light (the file's, or framing the
//! scene), and the orbit camera the window's mouse moves. The editor owns
//! these; the window and `render` only draw with them.

use glam::{Mat4, Vec3};

use crate::anim::{CameraSpec, Document, Interpolation, Pose, Timeline};
use crate::common::frame::{Light, Sky};

/// A perspective camera looking at a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y_deg: f32,
}

impl From<CameraSpec> for Camera {
    fn from(c: CameraSpec) -> Camera {
        Camera {
            eye: c.eye.into(),
            target: c.target.into(),
            fov_y_deg: c.fov_deg,
        }
    }
}

impl From<Camera> for CameraSpec {
    fn from(c: Camera) -> CameraSpec {
        CameraSpec {
            eye: c.eye.into(),
            target: c.target.into(),
            fov_deg: c.fov_y_deg,
        }
    }
}

impl Camera {
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, Vec3::Y)
    }

    /// Vulkan clip space: depth in [0, 1], y down.
    pub fn proj(&self, aspect: f32) -> Mat4 {
        let distance = (self.eye - self.target).length();
        let near = (distance * 0.01).max(1e-3);
        let far = distance * 20.0 + 10.0;
        glam::camera::rh::proj::vulkan::perspective(self.fov_y_deg.to_radians(), aspect, near, far)
    }

    /// A camera that fits the box `bounds` in view at `aspect`, from the front,
    /// a little above and to the right.
    pub fn framing(bounds: (Vec3, Vec3), aspect: f32) -> Camera {
        let (lo, hi) = bounds;
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let fov_y_deg = 40.0f32;
        // the narrower of the two fields of view decides the distance
        let half_y = (fov_y_deg.to_radians() * 0.5).tan();
        let half = half_y.min(half_y * aspect).atan();
        let distance = radius / half.sin() * 1.02;
        let dir = Vec3::new(0.45, 0.4, 1.0).normalize();
        Camera {
            eye: center + dir * distance,
            target: center,
            fov_y_deg,
        }
    }
}

/// A camera that orbits a target: what the window's mouse moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: Vec3,
    pub distance: f32,
    /// Radians about +y, 0 looking down -z.
    pub yaw: f32,
    /// Radians above the horizon.
    pub pitch: f32,
    pub fov_y_deg: f32,
}

impl Orbit {
    pub fn from_camera(c: &Camera) -> Orbit {
        let d = c.eye - c.target;
        let distance = d.length().max(1e-3);
        Orbit {
            target: c.target,
            distance,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / distance).clamp(-1.0, 1.0).asin(),
            fov_y_deg: c.fov_y_deg,
        }
    }

    pub fn camera(&self) -> Camera {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Camera {
            eye: self.target + dir * self.distance,
            target: self.target,
            fov_y_deg: self.fov_y_deg,
        }
    }

    /// Turns about the target; pitch stays short of straight up or down.
    pub fn rotate(&mut self, dyaw: f32, dpitch: f32) {
        self.yaw = (self.yaw + dyaw) % std::f32::consts::TAU;
        self.pitch = (self.pitch + dpitch).clamp(-1.5, 1.5);
    }

    /// Moves the target in the view plane; `dx`, `dy` in units of the distance.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let c = self.camera();
        let forward = (c.target - c.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        self.target += (right * dx + up * dy) * self.distance;
    }

    /// Moves toward (factor < 1) or away from (factor > 1) the target.
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor.clamp(0.1, 10.0)).clamp(1e-2, 1e5);
    }
}

/// How many node poses [`animation_bounds`] evaluates at most for one
/// interpolation, beyond the keyframes: every frame of a 30-node scene's
/// 1,600-frame animation, every 48th of a 10,000-node grid's 240. A node
/// pose costs about 55 ns here (walk-cycle, 30 nodes, both interpolations
/// over its 240 frames: 0.8 ms, test profile), so a stage costs at most
/// about 6 ms, once per edit in the window.
const BOUNDS_BUDGET: u64 = 50_000;

/// Every how many frames [`animation_bounds`] poses an animation of
/// `frames` frames and `nodes` nodes: 1 within [`BOUNDS_BUDGET`].
fn bounds_step(frames: u64, nodes: u64) -> usize {
    (frames * nodes.max(1)).div_ceil(BOUNDS_BUDGET).max(1) as usize
}

/// The frames [`animation_bounds`] poses: every keyframe, and every frame
/// the animation plays (0 to `length`, and the last keyframe), or where
/// that is more than [`BOUNDS_BUDGET`] node poses, evenly spaced ones.
fn bounds_frames(tl: &Timeline) -> Vec<u32> {
    let last = tl.length().max(tl.last_frame());
    let step = bounds_step(last as u64 + 1, tl.scene().nodes().len() as u64);
    let mut frames: Vec<u32> = (0..=last).step_by(step).collect();
    frames.extend_from_slice(tl.frames());
    frames.push(last);
    frames.sort_unstable();
    frames.dedup();
    frames
}

/// The bounds of all meshes over the whole animation, as it plays in
/// either interpolation (between keyframes a pose can leave the box of
/// the keyed ones: a slerp's arc, a cubic curve's overshoot), so that the
/// framing camera holds still while the animation plays and keeps all of
/// it in view.
pub fn animation_bounds(tl: &Timeline) -> (Vec3, Vec3) {
    let mut pose = Pose::new(tl.scene());
    let mut out: Option<(Vec3, Vec3)> = None;
    let frames = bounds_frames(tl);
    for mode in [Interpolation::Linear, Interpolation::Cubic] {
        for &f in &frames {
            pose.update(tl, f, mode);
            if let Some((lo, hi)) = pose.mesh_bounds() {
                out = Some(match out {
                    Some((a, b)) => (a.min(lo), b.max(hi)),
                    None => (lo, hi),
                });
            }
        }
    }
    out.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)))
}

/// Camera, light and sky of a document: the file's, or a camera framing
/// the bounds of the scene over its whole animation (at whatever aspect the
/// picture has) and a white light above, in front and to the right of it.
/// Where the timeline keys the camera, that is the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    /// The document's still camera, if it has one.
    pub camera: Option<Camera>,
    /// Bounds of every mesh over the whole animation ([`animation_bounds`]).
    pub bounds: (Vec3, Vec3),
    pub light: Light,
    pub sky: Sky,
}

impl Stage {
    pub fn for_document(doc: &Document) -> Stage {
        let bounds = animation_bounds(&doc.timeline);
        let camera = doc.camera.map(Camera::from);
        let light = match doc.light {
            Some(l) => Light {
                position: l.position.into(),
                color: Vec3::from(l.color) * l.intensity,
            },
            None => {
                let (lo, hi) = bounds;
                let c = (lo + hi) * 0.5;
                let r = (hi - lo).length().max(1.0);
                Light {
                    position: c + Vec3::new(0.8 * r, 1.5 * r, 1.2 * r),
                    color: Vec3::ONE,
                }
            }
        };
        let sky = doc.sky.unwrap_or_default();
        Stage {
            camera,
            bounds,
            light,
            sky: Sky {
                zenith: sky.zenith.into(),
                horizon: sky.horizon.into(),
                ground: sky.ground.into(),
                floor: sky.floor.then_some(bounds.0.y),
            },
        }
    }

    /// The camera at `frame` of `tl` for a picture of this aspect (width /
    /// height): the keyed camera, else the still one, else a framing.
    pub fn camera(&self, tl: &Timeline, frame: u32, mode: Interpolation, aspect: f32) -> Camera {
        match tl.camera_at(frame, mode) {
            Some(c) => c.into(),
            None => self.still_camera(aspect),
        }
    }

    /// The camera when it is not keyed: the document's, or a framing.
    pub fn still_camera(&self, aspect: f32) -> Camera {
        self.camera
            .unwrap_or_else(|| Camera::framing(self.bounds, aspect))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_round_trips_a_camera_and_zoom_keeps_the_target() {
        let cam = Camera {
            eye: Vec3::new(3.0, 2.0, 5.0),
            target: Vec3::new(0.5, 1.0, 0.0),
            fov_y_deg: 40.0,
        };
        let mut o = Orbit::from_camera(&cam);
        assert!((o.camera().eye - cam.eye).length() < 1e-4);
        o.zoom(0.5);
        assert!(
            (o.camera().eye - cam.target).length() - (cam.eye - cam.target).length() * 0.5 < 1e-4
        );
        assert_eq!(o.camera().target, cam.target);
        o.rotate(0.3, 10.0);
        assert!(o.pitch <= 1.5);
        o.pan(0.1, 0.0);
        assert_ne!(o.target, cam.target);
    }

    #[test]
    fn a_keyed_camera_wins_over_the_still_one_and_moves() {
        let mut doc = crate::anim::Document::demo();
        let stage = Stage::for_document(&doc);
        let tl = &mut doc.timeline;
        let still = stage.still_camera(1.5);
        assert_eq!(stage.camera(tl, 5, Interpolation::Linear, 1.5), still);
        let last = tl.last_frame();
        let spec = CameraSpec {
            eye: [9.0, 1.0, 0.0],
            target: [0.0, 1.0, 0.0],
            fov_deg: 60.0,
        };
        tl.key_camera(last, spec, still.into()).unwrap();
        assert_eq!(stage.camera(tl, 0, Interpolation::Linear, 1.5), still);
        assert_eq!(
            stage.camera(tl, last, Interpolation::Cubic, 1.5),
            spec.into()
        );
        let between = stage.camera(tl, last - 1, Interpolation::Cubic, 1.5);
        assert!(between != still && between.fov_y_deg > still.fov_y_deg);
    }

    #[test]
    fn framing_puts_the_box_in_view() {
        let bounds = (Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 2.0));
        for aspect in [0.5, 1.0, 16.0 / 9.0] {
            let cam = Camera::framing(bounds, aspect);
            let clip = cam.proj(aspect) * cam.view();
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { bounds.0.x } else { bounds.1.x },
                    if i & 2 == 0 { bounds.0.y } else { bounds.1.y },
                    if i & 4 == 0 { bounds.0.z } else { bounds.1.z },
                );
                let p = clip.project_point3(corner);
                assert!(
                    p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z),
                    "{aspect}: {p}"
                );
            }
        }
    }

    #[test]
    fn bounds_pose_every_frame_within_the_budget_and_every_keyframe_beyond_it() {
        assert_eq!(bounds_step(241, 30), 1);
        assert_eq!(bounds_step(1666, 30), 1);
        assert_eq!(bounds_step(1667, 30), 2);
        assert_eq!(bounds_step(240, 10_000), 48);
        assert_eq!(bounds_step(10, 0), 1);
        let mut tl = crate::anim::fixtures::timeline();
        tl.key_nodes(7, &[(0, crate::anim::fixtures::moved(1.0))])
            .unwrap();
        tl.set_length(12);
        let frames = bounds_frames(&tl);
        assert_eq!(frames, (0..=12).collect::<Vec<u32>>());
    }

    /// Between keyframes a cubic curve overshoots the keyed values: the
    /// bounds hold the overshoot too.
    #[test]
    fn bounds_hold_the_poses_between_keyframes_in_both_interpolations() {
        use crate::anim::fixtures::{moved, timeline};
        let mut tl = timeline();
        for (f, x) in [(10, 0.0), (20, 10.0), (30, 10.0)] {
            tl.key_nodes(f, &[(0, moved(x))]).unwrap();
        }
        let (lo, hi) = animation_bounds(&tl);
        let mut pose = Pose::new(tl.scene());
        let mut reach = f32::MIN;
        for f in 0..=30 {
            for mode in [Interpolation::Linear, Interpolation::Cubic] {
                pose.update(&tl, f, mode);
                let (a, b) = pose.mesh_bounds().unwrap();
                assert!(a.cmpge(lo).all() && b.cmple(hi).all(), "{f} {mode:?}");
                reach = reach.max(b.x);
            }
        }
        let mut keyed = f32::MIN;
        for &f in tl.frames() {
            pose.update(&tl, f, Interpolation::Cubic);
            keyed = keyed.max(pose.mesh_bounds().unwrap().1.x);
        }
        assert!(
            reach > keyed + 0.1,
            "the curve overshoots: {reach} > {keyed}"
        );
        assert_eq!(hi.x, reach);
    }
}
