//! A document's frames turned into what the renderer draws: the pose at a
//! frame (with the editor's unkeyed edits on top), a camera, a light, and
//! shader time. `render` and the window both go through [`Framer`], so a
//! frame captured in the window is the frame `render` writes.

use crate::anim::{Interpolation, Overrides, Pose, Timeline};
use crate::render::{Draw, FrameParams};
use crate::stage::{Camera, Stage};

/// The meshes of a pose as draws, grouped by shader (fewer pipeline binds;
/// the depth buffer makes the order otherwise irrelevant).
pub fn draws(pose: &Pose, out: &mut Vec<Draw>) {
    out.clear();
    out.extend(pose.draws().map(|(_, model, mesh)| Draw {
        model,
        shape: mesh.shape,
        material: mesh.material,
    }));
    out.sort_by_key(|d| d.material.shader as u8);
}

/// Background of every frame.
pub const CLEAR: [f32; 4] = [0.02, 0.022, 0.03, 1.0];

/// Poses a timeline and hands the renderer its draws. Reuses its buffers
/// from frame to frame.
#[derive(Default)]
pub struct Framer {
    pose: Pose,
    draws: Vec<Draw>,
}

impl Framer {
    pub fn new() -> Framer {
        Framer::default()
    }

    /// Poses `tl` at `frame`, with `overrides` in place of the interpolated
    /// local transforms of the nodes they name.
    pub fn pose(&mut self, tl: &Timeline, frame: u32, mode: Interpolation, overrides: &Overrides) {
        self.pose.update_with(tl, frame, mode, overrides);
    }

    /// The current pose seen through `camera` at `aspect`, lit from `light`,
    /// at shader time `time`.
    pub fn params(
        &mut self,
        camera: &Camera,
        aspect: f32,
        light: glam::Vec3,
        time: f32,
    ) -> FrameParams<'_> {
        draws(&self.pose, &mut self.draws);
        FrameParams {
            view: camera.view(),
            proj: camera.proj(aspect),
            eye: camera.eye,
            light,
            time,
            clear: CLEAR,
            draws: &self.draws,
        }
    }

    /// Frame `frame` of `tl` as `render` draws it: no unkeyed edits, the
    /// stage's camera at `aspect`, shader time frame / fps.
    pub fn at(
        &mut self,
        tl: &Timeline,
        stage: &Stage,
        frame: u32,
        mode: Interpolation,
        aspect: f32,
    ) -> FrameParams<'_> {
        self.pose(tl, frame, mode, &Overrides::NONE);
        let camera = stage.camera(aspect);
        self.params(&camera, aspect, stage.light, frame as f32 / tl.fps())
    }

    pub fn current_pose(&self) -> &Pose {
        &self.pose
    }
}
