//! Morph target weights on the timeline: each key of a node that draws a
//! mesh with targets holds one weight per target, kept in step with the
//! scene's meshes, and interpolated among the node's keys as its
//! translation is.

use std::sync::Arc;

use super::Timeline;
use super::error::TimelineError;
use super::keyframe::Keyframe;
use super::sampling::NodeSpan;
use crate::anim::curve::Interpolation;

impl Timeline {
    /// Gives every key of every node that has morph targets as many
    /// weights as its mesh has targets (the mesh's own weights where a key
    /// has none yet, or had another mesh's), and none to the others.
    pub(super) fn conform_weights(&mut self) {
        let scene = Arc::clone(&self.scene);
        let targets: Vec<Option<&[f32]>> = (0..scene.len())
            .map(|n| scene.morph_of(n).map(|m| &m.weights[..]))
            .collect();
        let any = targets.iter().any(Option::is_some);
        for key in &mut self.keys {
            let fits = |k: &Keyframe| {
                if !any {
                    return k.weights.is_empty();
                }
                k.weights.len() == targets.len()
                    && k.weights
                        .iter()
                        .zip(&targets)
                        .all(|(w, t)| w.len() == t.map_or(0, <[f32]>::len))
            };
            if fits(key) {
                continue;
            }
            let key = Arc::make_mut(key);
            if !any {
                key.weights = Vec::new();
                continue;
            }
            key.weights.resize_with(targets.len(), Default::default);
            for (w, t) in key.weights.iter_mut().zip(&targets) {
                let want = t.unwrap_or(&[]);
                if w.len() != want.len() {
                    *w = want.into();
                }
            }
        }
    }

    /// Keys node `node`'s morph target weights at `frame`, where the node
    /// has a key (one weight per target of its mesh, finite).
    pub fn key_weights(
        &mut self,
        frame: u32,
        node: usize,
        weights: &[f32],
    ) -> Result<(), TimelineError> {
        let want = self.scene.morph_of(node).map_or(0, |m| m.targets.len());
        if weights.len() != want {
            return Err(TimelineError::WrongWeightCount {
                node,
                got: weights.len(),
                want,
            });
        }
        if !weights.iter().all(|w| w.is_finite()) {
            return Err(TimelineError::WeightNotFinite { node, frame });
        }
        let i = self.node_key(frame, node)?;
        if want > 0 {
            Arc::make_mut(&mut self.keys[i]).weights[node] = weights.into();
        }
        Ok(())
    }

    /// Whether some node draws a mesh with morph targets.
    pub fn has_morphs(&self) -> bool {
        self.keys[0].weights.iter().any(|w| !w.is_empty())
    }

    /// Node `node`'s morph target weights at `frame`, interpolated among
    /// its own keys as its translation is (the same span, weights, shapes
    /// and holds); empty for a node without targets.
    pub fn node_weights(&self, node: usize, frame: u32, mode: Interpolation) -> Vec<f32> {
        let mut out = Vec::new();
        self.node_weights_into(node, frame, mode, &mut out);
        out
    }

    /// [`Self::node_weights`], appended to `out`.
    pub fn node_weights_into(
        &self,
        node: usize,
        frame: u32,
        mode: Interpolation,
        out: &mut Vec<f32>,
    ) {
        if self.keys[0].weights(node).is_empty() {
            return;
        }
        match self.node_span(node, frame, mode) {
            NodeSpan::Key(i) => out.extend_from_slice(self.keys[i].weights(node)),
            NodeSpan::Between { keys, w, .. } => {
                let [a, b, c, d] = keys.map(|i| self.keys[i].weights(node));
                out.extend(
                    (0..a.len()).map(|t| a[t] * w[0] + b[t] * w[1] + c[t] * w[2] + d[t] * w[3]),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! Morph target weights through the timeline: keyed with a node's keys,
    //! interpolated on its translation's curve, kept through mesh and tree
    //! edits.
    use super::*;
    use crate::anim::curve::KeyShape;
    use crate::anim::fixtures::{moved, timeline, triangle};
    use crate::anim::scene::{Mesh, Scene, Source, Transform, TreeEdit};
    use crate::common::material::{Material, Shader, Shape, ShapeRef};

    #[test]
    fn frame_zero_takes_the_meshs_weights_and_other_nodes_have_none() {
        let tl = timeline();
        assert!(tl.has_morphs());
        assert_eq!(tl.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
        assert!(tl.keyframe(0).unwrap().weights(1).is_empty());
        assert!(tl.node_weights(1, 3, Interpolation::Linear).is_empty());
        assert_eq!(tl.node_weights(0, 3, Interpolation::Cubic), [0.25, 0.0]);
    }

    #[test]
    fn weights_follow_the_same_curve_as_translation() {
        // The weights keyed equal to translation x at every key: they must
        // sample equal at every frame, in both modes, with tangents,
        // shapes and holds.
        let mut tl = timeline();
        let keys = [(0, 0.25), (8, 1.0), (13, -0.5), (30, 2.0), (31, 0.0)];
        for &(f, x) in &keys {
            if f > 0 {
                tl.key_nodes(f, &[(0, moved(x))]).unwrap();
            } else {
                tl.key_nodes(0, &[(0, moved(x))]).unwrap();
            }
            tl.key_weights(f, 0, &[x, 2.0 * x]).unwrap();
        }
        tl.set_key_shape(
            8,
            0,
            KeyShape {
                tension: 0.5,
                continuity: -0.3,
                bias: 0.2,
                hold: false,
            },
        )
        .unwrap();
        tl.set_key_shape(
            30,
            0,
            KeyShape {
                hold: true,
                ..KeyShape::DEFAULT
            },
        )
        .unwrap();
        for tangents in [
            crate::anim::Tangents::Uniform,
            crate::anim::Tangents::TimeAware,
        ] {
            tl.set_tangents(tangents);
            for mode in [Interpolation::Linear, Interpolation::Cubic] {
                for f in 0..36 {
                    let x = tl.sample_node(0, f, mode).translation.x;
                    let w = tl.node_weights(0, f, mode);
                    assert_eq!(w[0], x, "frame {f} {mode:?} {tangents:?}");
                    assert_eq!(w[1], tl.node_weights(0, f, mode)[1]);
                    assert!(
                        (w[1] - 2.0 * x).abs() <= 1e-5 * x.abs().max(1.0),
                        "frame {f}"
                    );
                }
            }
        }
        // Between 0 and 8, linearly: 0.25 + (1 - 0.25) * 3/8 at frame 3.
        tl.set_tangents(crate::anim::Tangents::Uniform);
        let w = tl.node_weights(0, 3, Interpolation::Linear);
        assert!((w[0] - (0.25 + 0.75 * 3.0 / 8.0)).abs() < 1e-6, "{w:?}");
    }

    #[test]
    fn keying_weights_checks_the_node_the_count_and_the_numbers() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0)), (1, moved(0.0))])
            .unwrap();
        assert_eq!(
            tl.key_weights(10, 1, &[1.0]),
            Err(TimelineError::WrongWeightCount {
                node: 1,
                got: 1,
                want: 0
            })
        );
        assert_eq!(
            tl.key_weights(10, 0, &[1.0]),
            Err(TimelineError::WrongWeightCount {
                node: 0,
                got: 1,
                want: 2
            })
        );
        assert_eq!(
            tl.key_weights(10, 0, &[f32::NAN, 0.0]),
            Err(TimelineError::WeightNotFinite { node: 0, frame: 10 })
        );
        assert_eq!(
            tl.key_weights(5, 0, &[1.0, 0.0]),
            Err(TimelineError::NoNodeKey { node: 0, frame: 5 })
        );
        // A node with no targets takes an empty set of weights.
        assert_eq!(tl.key_weights(10, 1, &[]), Ok(()));
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        // Keyframes differ by their weights alone.
        let mut other = tl.clone();
        other.key_weights(10, 0, &[1.0, 0.25]).unwrap();
        assert_ne!(other, tl);
        assert!(
            tl.keyframe(10).unwrap().heap_bytes() > Keyframe::new(vec![moved(0.0); 2]).heap_bytes()
        );
    }

    #[test]
    fn new_keys_take_the_weights_their_mode_plays_there() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 1.0]).unwrap();
        tl.key_nodes(20, &[(0, moved(10.0))]).unwrap();
        tl.key_weights(20, 0, &[0.0, 1.0]).unwrap();
        for mode in [Interpolation::Linear, Interpolation::Cubic] {
            let mut t = tl.clone();
            let want = t.node_weights(0, 4, mode);
            t.key_nodes_in(4, &[(0, moved(10.0))], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
            let mut t = tl.clone();
            t.set_keyframe_in(4, vec![moved(10.0); 2], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
            // Keying again where it has a key keeps its weights.
            t.key_nodes_in(4, &[(0, moved(3.0))], mode).unwrap();
            t.set_keyframe_in(4, vec![moved(3.0); 2], mode).unwrap();
            assert_eq!(t.keyframe(4).unwrap().weights(0), &want[..], "{mode:?}");
        }
        assert_ne!(
            tl.node_weights(0, 4, Interpolation::Linear),
            tl.node_weights(0, 4, Interpolation::Cubic)
        );
        // Moving a key takes its weights along.
        tl.move_node_keys(0, &[(10, 12)]).unwrap();
        assert_eq!(tl.keyframe(12).unwrap().weights(0), &[1.0, 1.0]);
    }

    #[test]
    fn a_new_mesh_or_tree_keeps_the_weights_that_still_fit() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        tl.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        // The cube goes, a new node comes: the sheet keeps its weights.
        let mut edit = TreeEdit::of(tl.scene());
        edit.nodes.remove(1);
        edit.nodes.push(crate::anim::scene::EditNode {
            name: "new".into(),
            parent: None,
            mesh: tl.scene().nodes()[0].mesh,
            source: Source::New(Transform::default()),
            id: None,
        });
        tl.edit_hierarchy(&edit, |_, _, t| t).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        // The new node draws the triangle too: the mesh's own weights.
        assert_eq!(tl.keyframe(0).unwrap().weights(1), &[0.25, 0.0]);
        // A node that stops drawing the mesh has no weights any more.
        tl.set_mesh(0, None);
        assert!(tl.keyframe(10).unwrap().weights(0).is_empty());
        assert!(tl.has_morphs(), "the new node still draws it");
        tl.set_mesh(1, None);
        assert!(!tl.has_morphs());
        assert!(tl.node_weights(1, 10, Interpolation::Linear).is_empty());
    }

    #[test]
    fn keyframes_answer_for_the_nodes_they_hold_and_count_their_weights() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(1, moved(2.0))]).unwrap();
        let key = tl.keyframe(10).unwrap();
        assert!(!key.holds(0));
        assert!(key.weights(0).is_empty(), "not held: no weights");
        assert_eq!(tl.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
        // The weights' bytes: two boxes and two floats more than a scene
        // of the same nodes without targets.
        let mut plain = Scene::new();
        plain.add("sheet", None, None).unwrap();
        plain.add("cube", None, None).unwrap();
        let plain = Timeline::new(plain, vec![moved(0.0); 2]).unwrap();
        let with = tl.keyframe(0).unwrap().heap_bytes();
        let without = plain.keyframe(0).unwrap().heap_bytes();
        assert_eq!(
            with - without,
            2 * std::mem::size_of::<Box<[f32]>>() + 2 * 4
        );
        // A scene without targets takes no weights, and has no morphs.
        let mut plain = plain;
        assert_eq!(plain.key_weights(0, 0, &[]), Ok(()));
        assert!(!plain.has_morphs());
        // Every node with targets: it has morphs.
        let mut scene = Scene::new();
        let c = scene.add_mesh(triangle());
        let mesh = Mesh {
            shape: ShapeRef::Custom(c),
            material: Material::new(Shader::Lambert),
        };
        scene.add("only", None, Some(mesh)).unwrap();
        assert!(Timeline::new(scene, vec![moved(0.0)]).unwrap().has_morphs());
    }

    #[test]
    fn a_mesh_edit_that_leaves_the_targets_alone_copies_no_keyframe() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        let before = tl.clone();
        tl.set_mesh(
            1,
            Some(Mesh {
                shape: Shape::Sphere.into(),
                material: Material::new(Shader::Lambert),
            }),
        );
        for (a, b) in tl.shared_keys().iter().zip(before.shared_keys()) {
            assert!(Arc::ptr_eq(a, b), "the undo history shares them");
        }
    }

    #[test]
    fn a_key_not_held_cannot_be_moved_and_a_new_key_beside_one_samples_its_weights() {
        let mut tl = timeline();
        tl.key_nodes(10, &[(1, moved(2.0))]).unwrap();
        assert_eq!(
            tl.move_node_keys(0, &[(10, 12)]),
            Err(TimelineError::NoNodeKey { node: 0, frame: 10 })
        );
        // The sheet keyed at 10, where the cube already is: its weights
        // there are its curve's (frame 0's, its only key).
        tl.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        assert_eq!(tl.keyframe(10).unwrap().weights(0), &[0.25, 0.0]);
    }
}
