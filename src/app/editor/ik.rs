//! Posing by the end of a chain: the move handle in IK mode (or with Alt)
//! turns the joints above the dragged node, up to its IK root, so that the
//! node's origin follows the pointer. The result is a pose like any other:
//! unkeyed edits of the joints (keyed at once with auto-key), one undo step
//! per drag, Euler angles running on from where each joint was.

use glam::{Affine3A, Vec3};

use super::snapshot::transform_in;
use super::{EditError, Editor};
use crate::anim::Transform;
use crate::anim::ik::{self, Chain};
use crate::anim::rotation::euler_near;
use crate::app::history::MergeKey;

impl Editor {
    /// The joints IK turns when `node` is dragged, root first: its
    /// ancestors up to the nearest one marked as an IK root, else the
    /// nearest where the tree branches in three or more (children that
    /// have children of their own: a mesh hung on a joint is not a
    /// branch), else the scene root.
    pub fn ik_chain(&self, node: usize) -> Vec<usize> {
        let scene = self.doc().timeline.scene();
        let branches = |a: usize| {
            scene
                .children(Some(a))
                .filter(|&c| scene.children(Some(c)).next().is_some())
                .count()
        };
        let mut chain = Vec::new();
        for a in scene.ancestors(node) {
            chain.push(a);
            let marked = self.view.ik_roots.contains(&scene.id(a));
            if marked || branches(a) >= 3 {
                break;
            }
        }
        chain.reverse();
        chain
    }

    /// Whether node `node` is marked as an IK root (chains stop there).
    pub fn is_ik_root(&self, node: usize) -> bool {
        let scene = self.doc().timeline.scene();
        node < scene.len() && self.view.ik_roots.contains(&scene.id(node))
    }

    pub(super) fn pose_ik(&mut self, node: usize, target: Vec3) -> Result<(), EditError> {
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        if !target.is_finite() {
            return Err(EditError::NotFinite);
        }
        let joints = self.ik_chain(node);
        if joints.is_empty() {
            return Err(EditError::NoChain(self.node_name(node).to_string()));
        }
        let (frame, mode, auto_key) = (
            self.playback.frame,
            self.playback.mode,
            self.playback.auto_key,
        );
        let scene = self.doc().timeline.scene();
        let label = format!("Pose {} by IK", scene.nodes()[node].name);
        let key = MergeKey::Ik(scene.id(node));
        let above: Vec<usize> = scene.ancestors(joints[0]).collect();
        self.history.edit(Some(key), |s| {
            s.edits_at = frame;
            let local = |n: usize| transform_in(s, n, frame, mode);
            let parent_world = above.iter().rev().fold(Affine3A::IDENTITY, |m, &a| {
                m * Affine3A::from_mat4(local(a).matrix())
            });
            let chain = Chain {
                parent_world,
                joints: joints.iter().map(|&j| local(j)).collect(),
                end: local(node),
            };
            let turns = ik::solve(&chain, target);
            let posed: Vec<(usize, Transform)> = joints
                .iter()
                .zip(turns)
                .map(|(&j, q)| {
                    let mut t = local(j);
                    t.rotation_deg = euler_near(q, t.rotation_deg);
                    (j, t)
                })
                .collect();
            if auto_key {
                let mut keys: Vec<(usize, Transform)> =
                    s.overrides.iter().map(|(n, t)| (n, *t)).collect();
                keys.retain(|(n, _)| !joints.contains(n));
                keys.extend(posed);
                s.doc_mut().timeline.key_nodes_in(frame, &keys, mode)?;
                s.overrides.clear();
            } else {
                for (j, t) in posed {
                    s.overrides.set(j, t);
                }
            }
            Ok::<_, EditError>(label)
        })
    }
}
