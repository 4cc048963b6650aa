//! The scene hierarchy, declared once and shared by every keyframe.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Mat4, Quat, Vec3};

use super::rotation::euler_to_quat;
use crate::material::{Material, Shape};

/// A primitive shape with its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mesh {
    pub shape: Shape,
    pub material: Material,
}

/// One node of the tree. Nodes are stored depth-first, so a parent always
/// comes before its children.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub name: String,
    pub parent: Option<usize>,
    pub mesh: Option<Mesh>,
}

/// A node's local transform as the user edits it: rotation in Euler degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    /// Euler angles (a, b, c) in degrees about x, y, z; q = qz * qy * qx.
    pub rotation_deg: Vec3,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translation: Vec3::ZERO,
            rotation_deg: Vec3::ZERO,
            scale: Vec3::ONE,
        }
    }
}

impl Transform {
    pub fn rotation(&self) -> Quat {
        euler_to_quat(self.rotation_deg * (std::f32::consts::PI / 180.0))
    }

    /// T * R * S.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation(), self.translation)
    }

    pub fn is_finite(&self) -> bool {
        self.translation.is_finite() && self.rotation_deg.is_finite() && self.scale.is_finite()
    }
}

/// The node tree. Built with [`Scene::add`], which keeps depth-first order and
/// unique names.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    nodes: Vec<Node>,
    /// Changes whenever the nodes do; unique across all scenes of a process,
    /// so a [`super::Pose`] can tell cheaply whether it still matches.
    revision: u64,
}

impl PartialEq for Scene {
    fn eq(&self, other: &Self) -> bool {
        self.nodes == other.nodes
    }
}

fn next_revision() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

impl Scene {
    pub fn new() -> Self {
        Scene::default()
    }

    /// Appends a node under `parent` and returns its index. The parent must be
    /// the last node added or one of its ancestors (depth-first order), and the
    /// name must be new.
    pub fn add(
        &mut self,
        name: &str,
        parent: Option<usize>,
        mesh: Option<Mesh>,
    ) -> Result<usize, String> {
        if name.is_empty() {
            return Err("a node has an empty name".into());
        }
        if self.index_of(name).is_some() {
            return Err(format!("node name `{name}` is used twice"));
        }
        if let Some(p) = parent {
            let on_path = self.nodes.len().checked_sub(1).is_some_and(|last| {
                std::iter::successors(Some(last), |&i| self.nodes[i].parent).any(|i| i == p)
            });
            if !on_path {
                return Err(format!(
                    "node `{name}`: parent {p} breaks depth-first order"
                ));
            }
        }
        self.nodes.push(Node {
            name: name.to_string(),
            parent,
            mesh,
        });
        self.revision = next_revision();
        Ok(self.nodes.len() - 1)
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// Children of `node` (or the roots for `None`), in order.
    pub fn children(&self, node: Option<usize>) -> impl Iterator<Item = usize> + '_ {
        self.nodes
            .iter()
            .enumerate()
            .filter(move |(_, n)| n.parent == node)
            .map(|(i, _)| i)
    }

    /// Depth of a node; roots are 0.
    pub fn depth(&self, node: usize) -> usize {
        std::iter::successors(self.nodes[node].parent, |&i| self.nodes[i].parent).count()
    }

    pub(crate) fn set_mesh(&mut self, node: usize, mesh: Option<Mesh>) {
        self.nodes[node].mesh = mesh;
        self.revision = next_revision();
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }
}
