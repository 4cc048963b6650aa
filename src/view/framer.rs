//! A document's frames turned into what the renderer draws: the pose at a
//! frame (with the editor's unkeyed edits on top), a camera, a light, and
//! shader time. `render` and the window both go through [`Framer`], so a
//! frame captured in the window is the frame `render` writes.

use glam::Mat4;

use crate::anim::{Interpolation, Overrides, Pose, Timeline};
use crate::common::frame::{CLEAR, Draw, FrameParams, Mark, Shot};
use crate::common::material::SEED_SLOT;
use crate::view::stage::{Camera, Stage};

/// The editor's marks on nodes: hovered and selected (each with everything
/// under it), and onion-skin ghosts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marks {
    pub hover: Option<usize>,
    pub selected: Option<usize>,
}

/// The meshes of a pose as draws, grouped by shader (fewer pipeline binds;
/// the depth buffer makes the order otherwise irrelevant), and the joint
/// matrices its skinned draws point into.
pub fn draws(pose: &Pose, out: &mut Vec<Draw>, joints: &mut Vec<Mat4>) {
    out.clear();
    joints.clear();
    push_draws(pose, &Marks::default(), &[], None, out, joints);
    sort(out);
}

fn sort(out: &mut [Draw]) {
    out.sort_by_key(|d| d.material.shader as u8);
}

/// A node's noise seed when its material leaves `seed` at 0: a hash of its
/// name (FNV-1a), in 1..=997, so the same name always looks the same.
pub fn name_seed(name: &str) -> f32 {
    let h = name.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ b as u32).wrapping_mul(0x0100_0193)
    });
    (h % 997 + 1) as f32
}

/// Appends the draws of `pose` (only of nodes in `only`, when given), each
/// marked as `marks` says, with its seed from `seeds` when its material has
/// none of its own; and the pose's joint matrices to `joints`, which the
/// skinned draws point into.
fn push_draws(
    pose: &Pose,
    marks: &Marks,
    seeds: &[f32],
    only: Option<(std::ops::Range<usize>, Mark)>,
    out: &mut Vec<Draw>,
    joints: &mut Vec<Mat4>,
) {
    let first_joint = joints.len() as u32;
    if pose.draws().any(|(n, _, _)| pose.deform_of(n).is_some()) {
        joints.extend_from_slice(pose.joints());
    }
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
        let mut material = mesh.material;
        if material.params[SEED_SLOT] == 0.0 {
            material.params[SEED_SLOT] = seeds.get(n).copied().unwrap_or(0.0);
        }
        Some(Draw {
            model,
            mesh: mesh.shape,
            material,
            mark,
            skin: pose.deform_of(n).map(|j| first_joint + j),
            morph: pose
                .morph_of(n)
                .map(|_| pack_weights(pose.weights_of(n), joints)),
        })
    }));
}

/// Appends `weights` to `joints`, 16 to a slot (the last slot padded with
/// zeros), as the vertex shader reads a morphed draw's weights; the slot
/// where they start.
fn pack_weights(weights: &[f32], joints: &mut Vec<Mat4>) -> u32 {
    let first = joints.len() as u32;
    for chunk in weights.chunks(16) {
        let mut slot = [0.0f32; 16];
        slot[..chunk.len()].copy_from_slice(chunk);
        joints.push(Mat4::from_cols_array(&slot));
    }
    first
}

/// Poses a timeline and hands the renderer its draws. Reuses its buffers
/// from frame to frame.
#[derive(Default)]
pub struct Framer {
    pose: Pose,
    ghost: Pose,
    draws: Vec<Draw>,
    ghosts: Vec<Draw>,
    /// The joint matrices of the draws, and of the ghosts.
    joints: Vec<Mat4>,
    ghost_joints: Vec<Mat4>,
    marks: Marks,
    /// Each node's name seed, and the scene revision they were made for.
    seeds: Vec<f32>,
    seeds_for: u64,
}

impl Framer {
    pub fn new() -> Framer {
        Framer::default()
    }

    /// Poses `tl` at `frame`, with `overrides` in place of the interpolated
    /// local transforms of the nodes they name.
    pub fn pose(&mut self, tl: &Timeline, frame: u32, mode: Interpolation, overrides: &Overrides) {
        self.pose.update_with(tl, frame, mode, overrides);
        self.name_seeds(tl);
    }

    /// Takes `pose`, already computed for `tl` (the editor's, shared with
    /// its handles and picking), instead of posing again.
    pub fn set_pose(&mut self, pose: &Pose, tl: &Timeline) {
        self.pose.clone_from(pose);
        self.name_seeds(tl);
    }

    fn name_seeds(&mut self, tl: &Timeline) {
        let scene = tl.scene();
        if self.seeds_for != scene.revision() || self.seeds.len() != scene.len() {
            self.seeds = scene.nodes().iter().map(|n| name_seed(&n.name)).collect();
            self.seeds_for = scene.revision();
        }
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
        self.ghost_joints.clear();
        let Some(node) = node.filter(|&n| n < tl.scene().len()) else {
            return;
        };
        let range = tl.scene().subtree(node);
        self.name_seeds(tl);
        for &f in frames {
            self.ghost.update(tl, f, mode);
            let only = Some((range.clone(), Mark::Ghost));
            push_draws(
                &self.ghost,
                &Marks::default(),
                &self.seeds,
                only,
                &mut self.ghosts,
                &mut self.ghost_joints,
            );
        }
    }

    /// The current pose seen through `camera` at `aspect`, on `stage` (its
    /// light, sky and bounds), at shader time `time`; with `marks`, the
    /// editor's marks and ghosts.
    pub fn params(
        &mut self,
        camera: &Camera,
        aspect: f32,
        stage: &Stage,
        time: f32,
        marks: bool,
    ) -> FrameParams<'_> {
        self.draws.clear();
        self.joints.clear();
        let none = Marks::default();
        let m = if marks { &self.marks } else { &none };
        push_draws(
            &self.pose,
            m,
            &self.seeds,
            None,
            &mut self.draws,
            &mut self.joints,
        );
        if marks {
            // The ghosts' joints follow the pose's.
            let shift = self.joints.len() as u32;
            self.draws.extend(self.ghosts.iter().map(|g| Draw {
                skin: g.skin.map(|j| j + shift),
                morph: g.morph.map(|j| j + shift),
                ..*g
            }));
            self.joints.extend_from_slice(&self.ghost_joints);
        }
        sort(&mut self.draws);
        FrameParams {
            shot: Shot {
                view: camera.view(),
                proj: camera.proj(aspect),
                eye: camera.eye,
                light: stage.light,
                sky: stage.sky,
                bounds: stage.bounds,
                clear: CLEAR,
            },
            time,
            draws: &self.draws,
            joints: &self.joints,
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
        let camera = stage.camera(tl, frame, mode, aspect);
        self.params(&camera, aspect, stage, frame as f32 / tl.fps(), false)
    }

    pub fn current_pose(&self) -> &Pose {
        &self.pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::fixtures::{moved, timeline};

    #[test]
    fn weights_go_sixteen_to_a_slot_each_run_from_a_slot_of_its_own() {
        let mut joints = vec![Mat4::IDENTITY];
        let w: Vec<f32> = (1..=17).map(|i| i as f32).collect();
        assert_eq!(pack_weights(&w, &mut joints), 1);
        assert_eq!(joints.len(), 3);
        assert_eq!(
            joints[1].to_cols_array(),
            std::array::from_fn(|i| (i + 1) as f32)
        );
        let mut last = [0.0; 16];
        last[0] = 17.0;
        assert_eq!(joints[2].to_cols_array(), last);
        assert_eq!(pack_weights(&[0.5, 0.25], &mut joints), 3);
        let mut two = [0.0; 16];
        two[..2].copy_from_slice(&[0.5, 0.25]);
        assert_eq!(joints[3].to_cols_array(), two);
        assert_eq!(pack_weights(&[], &mut joints), 4);
        assert_eq!(joints.len(), 4);
    }

    #[test]
    fn the_framer_hands_the_renderer_weights_and_model_matrices() {
        use crate::view::framer::{self, Framer};
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        let mut pose = Pose::new(tl.scene());
        pose.update(&tl, 10, Interpolation::Linear);
        let (mut draws, mut joints) = (vec![], vec![Mat4::IDENTITY]);
        framer::draws(&pose, &mut draws, &mut joints);
        assert_eq!(draws.len(), 2);
        let sheet = draws.iter().find(|d| d.morph.is_some()).unwrap();
        // framer::draws starts afresh: the pose's matrices first.
        let m = sheet.skin.unwrap() as usize;
        assert_eq!(
            joints[m],
            pose.joints()[pose.deform_of(0).unwrap() as usize]
        );
        let w = joints[sheet.morph.unwrap() as usize].to_cols_array();
        assert_eq!(&w[..3], &[1.0, 0.5, 0.0]);
        // With marks and ghosts: the ghosts' joints and weights after the
        // pose's, each ghost pointing at its own.
        let mut f = Framer::new();
        f.pose(
            &tl,
            10,
            Interpolation::Linear,
            &crate::anim::Overrides::NONE,
        );
        f.onion_skin(&tl, Interpolation::Linear, Some(0), &[5, 0]);
        let doc = crate::anim::Document::from(tl.clone());
        let stage = crate::view::stage::Stage::for_document(&doc);
        let camera = stage.still_camera(1.0);
        let p = f.params(&camera, 1.0, &stage, 0.0, true);
        let ghosts: Vec<_> = p
            .draws
            .iter()
            .filter(|d| d.mark == crate::common::frame::Mark::Ghost && d.morph.is_some())
            .collect();
        assert_eq!(ghosts.len(), 2);
        // Each ghost points at its own run (the second's after the first's).
        let ghost = *ghosts
            .iter()
            .find(|g| p.joints[g.morph.unwrap() as usize].to_cols_array()[0] == 0.25)
            .unwrap();
        let other = *ghosts.iter().find(|g| g.morph != ghost.morph).unwrap();
        assert_eq!(
            &p.joints[other.morph.unwrap() as usize].to_cols_array()[..2],
            &tl.node_weights(0, 5, Interpolation::Linear)[..]
        );
        let mut at_5 = Pose::new(tl.scene());
        at_5.update(&tl, 5, Interpolation::Linear);
        assert_eq!(
            p.joints[other.skin.unwrap() as usize],
            at_5.world(0) * tl.scene().meshes()[0].placement
        );
        let live = p
            .draws
            .iter()
            .find(|d| d.mark != crate::common::frame::Mark::Ghost && d.morph.is_some())
            .unwrap();
        assert_ne!(ghost.morph, live.morph);
        let at =
            |d: &crate::common::frame::Draw| p.joints[d.morph.unwrap() as usize].to_cols_array();
        assert_eq!(&at(live)[..2], &[1.0, 0.5]);
        assert_eq!(&at(ghost)[..2], &[0.25, 0.0], "frame 0's");
        assert_ne!(ghost.skin, live.skin);
        let mut at_0 = Pose::new(tl.scene());
        at_0.update(&tl, 0, Interpolation::Linear);
        assert_eq!(
            p.joints[ghost.skin.unwrap() as usize],
            at_0.world(0) * tl.scene().meshes()[0].placement
        );
    }
}
