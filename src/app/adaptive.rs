//! How the window holds its frame rate: a viewport's policy over the one
//! renderer. While the picture changes (playback, the camera, a drag, an
//! edit) the window draws at a lower internal resolution, scaled up, and
//! without bloom, choosing the resolution from the frame times it measures
//! so the frame rate holds its target; once the picture has been still for
//! a moment it draws the full picture (what `render` draws of that frame),
//! progressively: in bands of rows over as many frames as keep each within
//! the budget, shown over the last lowered picture as they come, and keeps
//! it, at the cost of a tone map per frame, until something moves.
//!
//! Pure logic on numbers: no window, no Vulkan; unit-tested below.

use crate::common::frame::{Contents, Fidelity, FrameParams, Shot};

/// View > Quality.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quality {
    /// Lowered while the picture moves, to hold the target frame rate; the
    /// full picture once it is still.
    #[default]
    Adaptive,
    /// Always the full picture, whatever it costs.
    Full,
    /// Always lowered: half resolution, no bloom, no shadows.
    Fast,
}

impl Quality {
    pub const ALL: [Quality; 3] = [Quality::Adaptive, Quality::Full, Quality::Fast];

    pub fn name(self) -> &'static str {
        match self {
            Quality::Adaptive => "Adaptive",
            Quality::Full => "Full",
            Quality::Fast => "Fast",
        }
    }

    pub fn help(self) -> &'static str {
        match self {
            Quality::Adaptive => {
                "Lower resolution while anything moves, to hold the target frame rate; \
                 the full picture once it is still"
            }
            Quality::Full => "Always the full picture, as `render` draws it, however slow",
            Quality::Fast => "Always half resolution, without bloom or shadows",
        }
    }
}

/// The frame rate Adaptive holds by default.
pub const DEFAULT_TARGET_FPS: f32 = 30.0;
/// How long the picture must stay unchanged to count as still, in seconds.
/// Short: refining starts soon after a drag stops, and costs a drag that
/// goes on nothing (a band is one frame's work; the next change drops it).
pub const SETTLE_S: f64 = 0.15;
/// The lowest scale Adaptive goes to (a sixteenth of the pixels).
pub const MIN_SCALE: f32 = 0.25;
/// Fast's scale.
pub const FAST_SCALE: f32 = 0.5;
/// Bands a still picture is drawn in before any frame was measured.
pub const UNMEASURED_BANDS: u32 = 4;

/// What the governor chose for one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice {
    pub fidelity: Fidelity,
    /// The picture counts as still: shaders show the frame's own time (as
    /// `render` does), so the full picture drawn once is kept.
    pub still: bool,
}

/// What the user asked of the viewport (View > Quality; `play --quality`,
/// `--target-fps`): the editor's session state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Policy {
    pub quality: Quality,
    /// Frames per second Adaptive holds.
    pub target_fps: f32,
}

impl Default for Policy {
    fn default() -> Self {
        Policy {
            quality: Quality::default(),
            target_fps: DEFAULT_TARGET_FPS,
        }
    }
}

/// Chooses each frame's fidelity from what changed and how long frames take.
#[derive(Clone, Debug)]
pub struct Governor {
    /// The scale of lowered frames, adjusted to the frame times measured.
    scale: f32,
    /// Seconds since the picture last changed.
    unchanged_s: f64,
    /// Smoothed seconds per lowered frame; None until one is measured.
    lowered_s: Option<f64>,
    /// Smoothed seconds per frame of any kind, for the status line.
    frame_s: Option<f64>,
    last: Option<Choice>,
}

impl Default for Governor {
    fn default() -> Self {
        Governor::new()
    }
}

impl Governor {
    pub fn new() -> Governor {
        Governor {
            scale: 0.5,
            unchanged_s: SETTLE_S, // a new window starts still: the full picture
            lowered_s: None,
            frame_s: None,
            last: None,
        }
    }

    /// The choice for the next frame. `changed`: its picture differs from
    /// the last frame's in anything but the shader clock; `dt`: seconds
    /// since the last frame (how long that frame took, as the user saw it).
    pub fn next(&mut self, policy: Policy, changed: bool, dt: f64) -> Choice {
        let dt = dt.clamp(0.0, 1.0);
        let target = policy.target_fps.max(1.0);
        if let Some(last) = self.last {
            self.frame_s = Some(smooth(self.frame_s, dt));
            if policy.quality == Quality::Adaptive && !last.still && !last.fidelity.is_full() {
                self.learn(last.fidelity.scale, dt, target);
            }
        }
        if changed {
            self.unchanged_s = 0.0;
        } else {
            self.unchanged_s += dt;
        }
        let still = !changed && self.unchanged_s >= SETTLE_S;
        let fidelity = match policy.quality {
            Quality::Full => Fidelity::FULL,
            Quality::Fast => Fidelity {
                scale: FAST_SCALE,
                bloom: false,
                shadows: false,
                bands: 1,
            },
            Quality::Adaptive if still => Fidelity::in_bands(self.bands(target)),
            Quality::Adaptive => Fidelity {
                scale: self.scale,
                bloom: false,
                // Shadows go last, when even the least resolution is too slow.
                shadows: !(self.scale <= MIN_SCALE && self.over_budget(target)),
                bands: 1,
            },
        };
        let choice = Choice { fidelity, still };
        self.last = Some(choice);
        choice
    }

    /// A lowered frame at `scale` took `dt`: move the scale toward the one
    /// that fits the budget. The cost of the scene goes with its pixels,
    /// scale squared; the step is damped so the scale settles.
    fn learn(&mut self, scale: f32, dt: f64, target_fps: f32) {
        let s = smooth(self.lowered_s, dt);
        self.lowered_s = Some(s);
        let budget = 1.0 / f64::from(target_fps);
        let fit = f64::from(scale) * (budget / s.max(1e-4)).sqrt();
        let damped = f64::from(self.scale) + (fit - f64::from(self.scale)) * 0.25;
        self.scale = (damped as f32).clamp(MIN_SCALE, 1.0);
    }

    /// Over how many frames the full picture fits the budget: its cost, as
    /// the lowered frames measured it (their cost goes with the pixels,
    /// scale squared), over the budget.
    fn bands(&self, target_fps: f32) -> u32 {
        let Some(lowered) = self.lowered_s else {
            return UNMEASURED_BANDS;
        };
        let scale = f64::from(self.scale.max(MIN_SCALE));
        let full = lowered / (scale * scale);
        let n = (full * f64::from(target_fps)).ceil();
        n.clamp(1.0, f64::from(Fidelity::MAX_BANDS)) as u32
    }

    fn over_budget(&self, target_fps: f32) -> bool {
        self.lowered_s
            .is_some_and(|s| s > 1.05 / f64::from(target_fps))
    }

    /// The scale lowered frames are drawn at now.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// Smoothed frames per second over recent frames (None before two).
    pub fn fps(&self) -> Option<f64> {
        self.frame_s.map(|s| 1.0 / s.max(1e-6))
    }

    /// The last choice.
    pub fn last(&self) -> Option<Choice> {
        self.last
    }
}

/// The last frame's picture but for its shader clock: what tells a frame
/// that changed from one that did not.
#[derive(Debug, Default)]
pub struct Picture {
    view: Option<View>,
    contents: Contents,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct View {
    shot: Shot,
    /// Where in the window, in pixels: x, y, width, height.
    rect: [i64; 4],
}

impl Picture {
    /// Remembers `frame` shown in `rect` (x, y, width, height in pixels);
    /// whether it differs from the last one remembered (a first one does).
    pub fn update(&mut self, frame: &FrameParams, rect: [i64; 4]) -> bool {
        let view = View {
            shot: frame.shot,
            rect,
        };
        let same = self.view == Some(view) && self.contents.same(frame);
        if !same {
            self.view = Some(view);
            self.contents.remember(frame);
        }
        !same
    }
}

/// An exponential moving average that starts at its first value.
fn smooth(avg: Option<f64>, x: f64) -> f64 {
    match avg {
        Some(a) => a + (x - a) * 0.2,
        None => x,
    }
}

#[cfg(test)]
mod tests {
    use glam::{Mat4, Vec3};

    use super::*;
    use crate::common::frame::{Light, Sky};

    /// Runs `frames` frames whose time follows `cost(choice)`.
    fn policy(quality: Quality) -> Policy {
        Policy {
            quality,
            target_fps: 30.0,
        }
    }

    fn run(
        g: &mut Governor,
        quality: Quality,
        frames: usize,
        changed: bool,
        cost: impl Fn(&Choice) -> f64,
    ) -> Choice {
        let mut c = g.next(policy(quality), changed, 0.0);
        for _ in 1..frames {
            let dt = cost(&c);
            c = g.next(policy(quality), changed, dt);
        }
        c
    }

    /// A machine where the full picture costs 300 ms and a lowered frame 10
    /// ms plus 200 ms times its share of the pixels.
    fn slow(c: &Choice) -> f64 {
        if c.fidelity.is_full() {
            0.3
        } else {
            0.01 + 0.2 * f64::from(c.fidelity.scale).powi(2)
        }
    }

    #[test]
    fn adaptive_lowers_the_scale_until_the_target_holds() {
        let mut g = Governor::new();
        let c = run(&mut g, Quality::Adaptive, 200, true, slow);
        assert!(!c.still);
        assert!(!c.fidelity.bloom);
        // 0.01 + 0.2 s^2 = 1/30 at s = 0.342
        assert!((c.fidelity.scale - 0.342).abs() < 0.03, "{c:?}");
        assert!(c.fidelity.shadows);
        let fps = g.fps().unwrap();
        assert!((fps - 30.0).abs() < 2.0, "{fps}");
    }

    #[test]
    fn a_fast_machine_goes_up_to_full_resolution_while_moving() {
        let mut g = Governor::new();
        let c = run(&mut g, Quality::Adaptive, 200, true, |c| {
            0.005 + 0.01 * f64::from(c.fidelity.scale)
        });
        assert_eq!(c.fidelity.scale, 1.0);
        assert!(!c.fidelity.bloom, "moving frames drop bloom");
    }

    #[test]
    fn when_even_the_least_scale_is_too_slow_shadows_go_too() {
        let mut g = Governor::new();
        let c = run(&mut g, Quality::Adaptive, 300, true, |_| 0.1);
        assert_eq!(c.fidelity.scale, MIN_SCALE);
        assert!(!c.fidelity.shadows);
    }

    #[test]
    fn still_pictures_refine_to_the_full_one_after_settling() {
        let mut g = Governor::new();
        run(&mut g, Quality::Adaptive, 50, true, slow);
        // Frames of 40 ms: still after 0.15 s, i.e. on the 4th unchanged frame.
        let mut seen = Vec::new();
        for _ in 0..6 {
            seen.push(g.next(policy(Quality::Adaptive), false, 0.04).still);
        }
        assert_eq!(seen, [false, false, false, true, true, true]);
        let full = g.last().unwrap().fidelity;
        assert!(full.is_full());
        // In bands that fit the budget: the full picture costs what the
        // lowered frames cost over their share of the pixels.
        let cost = g.lowered_s.unwrap() / f64::from(g.scale).powi(2);
        assert_eq!(full.bands, (cost * 30.0).ceil() as u32, "{g:?}");
        assert!(full.bands > 1);
        // Any change lowers it again at once.
        let c = g.next(policy(Quality::Adaptive), true, 0.3);
        assert!(!c.still && c.fidelity.scale < 1.0);
    }

    #[test]
    fn bands_follow_the_measured_cost_and_stay_in_range() {
        // A fast machine: the full picture in one frame.
        let fast = |c: &Choice| 0.002 + 0.01 * f64::from(c.fidelity.scale);
        let mut g = Governor::new();
        run(&mut g, Quality::Adaptive, 200, true, fast);
        let c = run(&mut g, Quality::Adaptive, 40, false, fast);
        assert!(c.still);
        assert_eq!(c.fidelity.bands, 1);
        // A very slow one: no more than the most.
        let mut g = Governor::new();
        run(&mut g, Quality::Adaptive, 300, true, |_| 2.0);
        let c = run(&mut g, Quality::Adaptive, 2, false, |_| 2.0);
        assert!(c.still);
        assert_eq!(c.fidelity.bands, Fidelity::MAX_BANDS);
        // A higher target asks for more bands of the same picture.
        let mut a = Governor::new();
        run(&mut a, Quality::Adaptive, 100, true, slow);
        assert!(a.bands(10.0) < a.bands(60.0), "{a:?}");
        // Full draws in one frame, whatever it costs.
        let mut f = Governor::new();
        let c = run(&mut f, Quality::Full, 20, false, slow);
        assert_eq!(c.fidelity, Fidelity::FULL);
    }

    #[test]
    fn a_new_window_starts_with_the_full_picture() {
        let mut g = Governor::default();
        let c = g.next(Policy::default(), false, 0.0);
        assert!(c.still && c.fidelity.is_full());
        assert_eq!(c.fidelity.bands, UNMEASURED_BANDS, "nothing measured yet");
        assert_eq!(Policy::default().quality, Quality::Adaptive);
        assert_eq!(Policy::default().target_fps, DEFAULT_TARGET_FPS);
        assert_eq!(g.fps(), None);
        g.next(Policy::default(), false, 0.05);
        assert!((g.fps().unwrap() - 20.0).abs() < 1e-9);
    }

    #[test]
    fn full_and_fast_ignore_motion_and_time() {
        for changed in [true, false] {
            let mut full = Governor::new();
            let c = run(&mut full, Quality::Full, 20, changed, slow);
            assert!(c.fidelity.is_full());
            let mut fast = Governor::new();
            let c = run(&mut fast, Quality::Fast, 20, changed, slow);
            assert_eq!(
                c.fidelity,
                Fidelity {
                    scale: FAST_SCALE,
                    bloom: false,
                    shadows: false,
                    bands: 1,
                }
            );
        }
        // Full frames do not teach the scale.
        let mut g = Governor::new();
        run(&mut g, Quality::Full, 20, true, slow);
        assert_eq!(g.scale(), 0.5);
    }

    #[test]
    fn a_picture_changes_with_anything_but_its_shader_clock() {
        use crate::common::frame::Draw;
        use crate::common::material::{Material, Shader, Shape};
        let draws = [Draw {
            model: Mat4::IDENTITY,
            mesh: Shape::Cube.into(),
            material: Material::new(Shader::Fire),
            mark: crate::common::frame::Mark::None,
            skin: None,
            morph: None,
        }];
        let frame = FrameParams {
            shot: Shot {
                view: Mat4::IDENTITY,
                proj: Mat4::IDENTITY,
                eye: Vec3::Z,
                light: Light {
                    position: Vec3::Y,
                    color: Vec3::ONE,
                },
                sky: Sky {
                    zenith: Vec3::Z,
                    horizon: Vec3::Y,
                    ground: Vec3::X,
                    floor: None,
                },
                bounds: (Vec3::ZERO, Vec3::ONE),
                clear: [0.0; 4],
            },
            time: 0.0,
            draws: &draws,
            joints: &[],
        };
        let rect = [0, 0, 640, 360];
        let mut p = Picture::default();
        assert!(p.update(&frame, rect), "the first frame is new");
        assert!(!p.update(&frame, rect));
        assert!(!p.update(&FrameParams { time: 9.0, ..frame }, rect));
        assert!(p.update(&frame, [0, 0, 640, 361]), "a resized view");
        let eye = FrameParams {
            shot: Shot {
                eye: Vec3::X,
                ..frame.shot
            },
            ..frame
        };
        assert!(p.update(&eye, [0, 0, 640, 361]));
        let mut moved = draws;
        moved[0].model = Mat4::from_translation(Vec3::X);
        assert!(p.update(
            &FrameParams {
                draws: &moved,
                ..eye
            },
            [0, 0, 640, 361]
        ));
        assert!(!p.update(
            &FrameParams {
                draws: &moved,
                ..eye
            },
            [0, 0, 640, 361]
        ));
    }

    #[test]
    fn a_lowered_frame_moves_the_scale_a_quarter_of_the_way_to_the_fit() {
        let mut g = Governor::new();
        g.next(policy(Quality::Adaptive), true, 0.0);
        // At 0.5 a frame took four budgets: the fit is 0.5 * sqrt(1/4).
        g.next(policy(Quality::Adaptive), true, 4.0 / 30.0);
        let want = 0.5 + (0.25 - 0.5) * 0.25;
        assert!((g.scale() - want).abs() < 1e-6, "{}", g.scale());
    }

    #[test]
    fn fast_frames_do_not_teach_the_scale() {
        let mut g = Governor::new();
        run(&mut g, Quality::Fast, 20, true, slow);
        assert_eq!(g.scale(), 0.5);
    }

    #[test]
    fn shadows_stay_while_the_least_scale_holds_the_budget() {
        // A little over the budget at any scale: down to the least, but
        // within the 5% slack, so the shadows stay.
        let mut g = Governor::new();
        let c = run(&mut g, Quality::Adaptive, 400, true, |_| 0.034);
        assert_eq!(c.fidelity.scale, MIN_SCALE);
        assert!(c.fidelity.shadows, "{c:?}");
    }

    #[test]
    fn names_and_help_of_every_quality() {
        let names: Vec<_> = Quality::ALL.iter().map(|q| q.name()).collect();
        assert_eq!(names, ["Adaptive", "Full", "Fast"]);
        assert!(Quality::ALL.iter().all(|q| q.help().len() > 20));
    }
}
