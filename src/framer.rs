//! A document's frames turned into what the renderer draws: the pose at a
//! frame (with the editor's unkeyed edits on top), a camera, a light, and
//! shader time. `render` and the window both go through [`Framer`], so a
//! frame captured in the window is the frame `render` writes.

use crate::anim::{Interpolation, Overrides, Pose, Timeline};
use crate::render::{Draw, FrameParams, Mark};
use crate::stage::{Camera, Stage};

/// The editor's marks on nodes: hovered and selected (each with everything
/// under it), and onion-skin ghosts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marks {
    pub hover: Option<usize>,
    pub selected: Option<usize>,
}

/// The meshes of a pose as draws, grouped by shader (fewer pipeline binds;
/// the depth buffer makes the order otherwise irrelevant).
pub fn draws(pose: &Pose, out: &mut Vec<Draw>) {
    out.clear();
    push_draws(pose, &Marks::default(), None, out);
    sort(out);
}

fn sort(out: &mut [Draw]) {
    out.sort_by_key(|d| d.material.shader as u8);
}

/// Appends the draws of `pose` (only of nodes in `only`, when given), each
/// marked as `marks` says.
fn push_draws(
    pose: &Pose,
    marks: &Marks,
    only: Option<(std::ops::Range<usize>, Mark)>,
    out: &mut Vec<Draw>,
) {
    let within =
        |n: usize, m: Option<usize>, end: &[usize]| m.is_some_and(|m| n >= m && n < end[m]);
    let ends = pose.subtree_ends();
    out.extend(pose.draws().filter_map(|(n, model, mesh)| {
        let mark = match &only {
            Some((range, mark)) => {
                if !range.contains(&n) {
                    return None;
                }
                *mark
            }
            None if within(n, marks.selected, ends) => Mark::Selected,
            None if within(n, marks.hover, ends) => Mark::Hover,
            None => Mark::None,
        };
        Some(Draw {
            model,
            mesh: mesh.shape,
            material: mesh.material,
            mark,
        })
    }));
}

/// Background of every frame.
pub const CLEAR: [f32; 4] = [0.02, 0.022, 0.03, 1.0];

/// Poses a timeline and hands the renderer its draws. Reuses its buffers
/// from frame to frame.
#[derive(Default)]
pub struct Framer {
    pose: Pose,
    ghost: Pose,
    draws: Vec<Draw>,
    ghosts: Vec<Draw>,
    marks: Marks,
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

    /// Marks the hovered and selected nodes in the next draws.
    pub fn mark(&mut self, marks: Marks) {
        self.marks = marks;
    }

    /// Onion skin: `node`'s subtree drawn faintly as it is at each of
    /// `frames` of `tl`, from now on (none for `None`).
    pub fn onion_skin(
        &mut self,
        tl: &Timeline,
        mode: Interpolation,
        node: Option<usize>,
        frames: &[u32],
    ) {
        self.ghosts.clear();
        let Some(node) = node.filter(|&n| n < tl.scene().len()) else {
            return;
        };
        let range = tl.scene().subtree(node);
        for &f in frames {
            self.ghost.update(tl, f, mode);
            let only = Some((range.clone(), Mark::Ghost));
            push_draws(&self.ghost, &Marks::default(), only, &mut self.ghosts);
        }
    }

    /// The current pose seen through `camera` at `aspect`, lit from `light`,
    /// at shader time `time`; with `marks`, the editor's marks and ghosts.
    pub fn params(
        &mut self,
        camera: &Camera,
        aspect: f32,
        light: glam::Vec3,
        time: f32,
        marks: bool,
    ) -> FrameParams<'_> {
        self.draws.clear();
        let none = Marks::default();
        let m = if marks { &self.marks } else { &none };
        push_draws(&self.pose, m, None, &mut self.draws);
        if marks {
            self.draws.extend_from_slice(&self.ghosts);
        }
        sort(&mut self.draws);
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
        self.params(&camera, aspect, stage.light, frame as f32 / tl.fps(), false)
    }

    pub fn current_pose(&self) -> &Pose {
        &self.pose
    }
}
