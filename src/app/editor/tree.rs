//! Tree surgery: adding, deleting, renaming, duplicating and reparenting
//! nodes, each with its keyframes kept in step.

use glam::Mat4;

use super::{EditError, Editor};
use crate::anim::{EditNode, Mesh, NodeId, Overrides, Source, Transform, TreeEdit};
use crate::common::material::{Material, Shader, Shape};

impl Editor {
    /// Runs a hierarchy edit as one step: the tree edit, the keyframes
    /// rebuilt to match, the unkeyed edits carried over. The selection is an
    /// identity, so it follows its node; `select` selects another (a node
    /// the edit adds). `fix(node, t)` may change a carried-over transform (by
    /// its new index), in every keyframe and in the unkeyed edits.
    pub(super) fn restructure(
        &mut self,
        label: String,
        edit: TreeEdit,
        fix: impl Fn(usize, Transform) -> Transform,
        select: Option<NodeId>,
    ) -> Result<(), EditError> {
        let (_, sources) = edit.build()?;
        self.history.edit(None, |s| {
            s.doc_mut()
                .timeline
                .edit_hierarchy(&edit, |_, n, t| fix(n, t))?;
            let mut moved = Overrides::default();
            for (n, src) in sources.iter().enumerate() {
                if let Source::Old(i) = src
                    && let Some(t) = s.overrides.get(*i)
                {
                    moved.set(n, fix(n, *t));
                }
            }
            s.overrides = moved;
            Ok::<_, EditError>(label)
        })?;
        if select.is_some() {
            self.selection.node = select;
        }
        Ok(())
    }

    pub(super) fn add_node(
        &mut self,
        parent: Option<usize>,
        shape: Option<Shape>,
    ) -> Result<(), EditError> {
        let scene = self.doc().timeline.scene();
        if let Some(p) = parent.filter(|&p| p >= scene.len()) {
            return Err(EditError::NoNode(p));
        }
        let name = scene.unique_name(shape.map_or("empty", Shape::name), &[]);
        let placed = self.placement(parent);
        let id = NodeId::fresh();
        let scene = self.doc().timeline.scene();
        let mut edit = TreeEdit::of(scene);
        edit.nodes.push(EditNode {
            name: name.clone(),
            parent,
            mesh: shape.map(|shape| Mesh {
                shape: shape.into(),
                material: Material::new_in(&self.shaders, Shader::Lambert),
            }),
            source: Source::New(placed),
            id: Some(id),
        });
        self.restructure(format!("Add {name}"), edit, |_, t| t, Some(id))
    }

    /// Where a new node goes: halfway between the eye and what the view
    /// looks at (in front of the model, not inside it at the origin), upright
    /// in the world, its unit shape an eighth of the view's height there;
    /// as a local transform under `parent` at this frame.
    pub(super) fn placement(&self, parent: Option<usize>) -> Transform {
        let cam = self.view_camera();
        let at = cam.eye.lerp(cam.target, 0.5);
        let distance = at.distance(cam.eye);
        let half_height = distance * (cam.fov_y_deg.to_radians() * 0.5).tan();
        // The shapes span [-1, 1]: a scale s is 2s tall, 1/8 of 2 half_height.
        let size = half_height / 8.0;
        let world = Mat4::from_scale_rotation_translation(
            glam::Vec3::splat(size),
            glam::Quat::IDENTITY,
            at,
        );
        let parent_world = parent.map_or(Mat4::IDENTITY, |p| self.pose().world(p));
        let local = parent_world.inverse() * world;
        // (A parent that scales to nothing has no local space: the identity.)
        Transform::from_matrix(local).unwrap_or_default()
    }

    pub(super) fn delete_node(&mut self, node: usize) -> Result<(), EditError> {
        let scene = self.doc().timeline.scene();
        if node >= scene.len() {
            return Err(EditError::NoNode(node));
        }
        let gone = scene.subtree(node);
        if gone.len() == scene.len() {
            return Err(EditError::LastNode);
        }
        let name = self.node_name(node).to_string();
        let mut edit = TreeEdit::empty_of(scene);
        // Old index -> index in the edit, for the nodes that stay.
        let mut at = vec![usize::MAX; scene.len()];
        for (i, n) in scene.nodes().iter().enumerate() {
            if gone.contains(&i) {
                continue;
            }
            at[i] = edit.nodes.len();
            edit.nodes.push(EditNode {
                name: n.name.clone(),
                parent: n.parent.map(|p| at[p]),
                mesh: n.mesh,
                source: Source::Old(i),
                id: Some(scene.id(i)),
            });
        }
        // A selection inside the deleted subtree goes with it (after_history
        // drops an identity the scene no longer has).
        self.restructure(format!("Delete {name}"), edit, |_, t| t, None)
    }

    pub(super) fn rename(&mut self, node: usize, name: String) -> Result<(), EditError> {
        if node >= self.doc().timeline.scene().len() {
            return Err(EditError::NoNode(node));
        }
        let name = name.trim().to_string();
        let old = self.node_name(node).to_string();
        if name == old {
            return Ok(());
        }
        if name.is_empty() {
            return Err(EditError::EmptyName(old));
        }
        if self.doc().timeline.scene().index_of(&name).is_some() {
            return Err(EditError::NameTaken { old, name });
        }
        self.history.edit(None, |s| {
            s.doc_mut().rename_node(node, &name)?;
            Ok(format!("Rename {old} to {name}"))
        })
    }

    pub(super) fn duplicate(&mut self, node: usize) -> Result<(), EditError> {
        let scene = self.doc().timeline.scene();
        if node >= scene.len() {
            return Err(EditError::NoNode(node));
        }
        let mut edit = TreeEdit::of(scene);
        let mut names: Vec<String> = Vec::new();
        let first = edit.nodes.len();
        let top = NodeId::fresh();
        for i in scene.subtree(node) {
            let n = &scene.nodes()[i];
            let name = scene.unique_name(&n.name, &names);
            names.push(name.clone());
            // The copy of the top hangs where the original does; the rest
            // hang off the copies of their parents.
            let parent = if i == node {
                n.parent
            } else {
                n.parent.map(|p| first + (p - node))
            };
            edit.nodes.push(EditNode {
                name,
                parent,
                mesh: n.mesh,
                // copies are new nodes, with keyframes from the originals
                source: Source::Old(i),
                id: Some(if i == node { top } else { NodeId::fresh() }),
            });
        }
        let label = format!("Duplicate {}", self.node_name(node));
        self.restructure(label, edit, |_, t| t, Some(top))
    }

    pub(super) fn reparent(
        &mut self,
        node: usize,
        parent: Option<usize>,
        keep_world: bool,
    ) -> Result<(), EditError> {
        let scene = self.doc().timeline.scene();
        if let Some(n) = Some(node)
            .into_iter()
            .chain(parent)
            .find(|&n| n >= scene.len())
        {
            return Err(EditError::NoNode(n));
        }
        let name = self.node_name(node).to_string();
        if let Some(p) = parent
            && scene.subtree(node).contains(&p)
        {
            return Err(EditError::IntoItself {
                node: name,
                parent: self.node_name(p).to_string(),
            });
        }
        if scene.nodes()[node].parent == parent {
            return Ok(());
        }
        // Keeping the world pose at this frame: one correction for every
        // keyframe, from the old parent's space into the new one's.
        let correction = if keep_world {
            let pose = self.pose();
            let old = scene.nodes()[node]
                .parent
                .map_or(Mat4::IDENTITY, |p| pose.world(p));
            let new = parent.map_or(Mat4::IDENTITY, |p| pose.world(p));
            Some(new.inverse() * old)
        } else {
            None
        };
        let mut edit = TreeEdit::of(scene);
        edit.nodes[node].parent = parent;
        edit.move_last(node);
        let label = format!(
            "Reparent {name} under {}",
            parent.map_or("the scene root", |p| self.node_name(p))
        );
        // The moved node keeps its identity: its new index, from the built scene.
        let id = scene.id(node);
        let new_index = edit.build()?.0.index_of_id(id);
        let fix = |t: Transform| -> Transform {
            match correction {
                Some(c) => Transform::from_matrix(c * t.matrix()).unwrap_or(t),
                None => t,
            }
        };
        self.restructure(
            label,
            edit,
            |n, t| if Some(n) == new_index { fix(t) } else { t },
            Some(id),
        )
    }
}
