//! The scene hierarchy, declared once and shared by every keyframe.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Mat4, Quat, Vec3};

use super::rotation::{euler_to_quat, quat_to_euler_deg};
use crate::common::geometry::CustomMesh;
use crate::common::material::{Material, ShapeRef};

/// What a node draws: a shape (built-in or one of the scene's own meshes)
/// with its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mesh {
    pub shape: ShapeRef,
    pub material: Material,
}

/// A node's identity for the length of a session: kept through renames,
/// reparenting and every tree edit that keeps the node, never reused (unique
/// across all scenes of a process). Selections, undo steps and overlays hold
/// it, so they need not re-find a node by name after the tree changes.
/// Not written to files: a loaded node gets a new one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(u64);

impl NodeId {
    /// An identity no node has had (for a node about to be added).
    pub fn fresh() -> NodeId {
        static NEXT: AtomicU64 = AtomicU64::new(1);
        NodeId(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

/// One node of the tree. Nodes are stored depth-first, so a parent always
/// comes before its children and a node's subtree is the run of nodes after it.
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

    /// The translation, rotation and scale of an affine matrix (T·R·S), or
    /// None when it has none: not finite, or a zero scale. A matrix with
    /// shear has no exact T·R·S; it gets the nearest rotation.
    pub fn from_matrix(m: Mat4) -> Option<Transform> {
        if !m.is_finite() || m.determinant().abs() < 1e-12 {
            return None;
        }
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        let t = Transform {
            translation,
            rotation_deg: quat_to_euler_deg(rotation.normalize()),
            scale,
        };
        t.is_finite().then_some(t)
    }
}

/// Why a node could not be added, renamed or moved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    #[error("a node has an empty name")]
    EmptyName,
    #[error("node name `{0}` is used twice")]
    DuplicateName(String),
    #[error("node `{name}`: parent {parent} breaks depth-first order")]
    NotDepthFirst { name: String, parent: usize },
    #[error("`{node}` cannot move under `{parent}`, which is inside it")]
    Cycle { node: String, parent: String },
    #[error("there is no node {0}")]
    NoNode(usize),
    #[error("node `{node}` draws mesh {mesh}, but the scene has {count} meshes")]
    NoMesh {
        node: String,
        mesh: u32,
        count: usize,
    },
}

/// The node tree. Built with [`Scene::add`], which keeps depth-first order and
/// unique names, or rebuilt from a [`TreeEdit`]. Looking a name up, and a
/// node's children, cost no more than the answer.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    nodes: Vec<Node>,
    /// The scene's own meshes (imported), drawn by nodes through
    /// `ShapeRef::Custom(index)`.
    meshes: Vec<Arc<CustomMesh>>,
    /// One past the last node of each node's subtree.
    subtree_end: Vec<usize>,
    by_name: HashMap<String, usize>,
    /// Each node's identity, by index, and the way back.
    ids: Vec<NodeId>,
    by_id: HashMap<NodeId, usize>,
    /// Changes whenever the nodes do; unique across all scenes of a process,
    /// so a [`super::Pose`] can tell cheaply whether it still matches.
    revision: u64,
}

impl PartialEq for Scene {
    fn eq(&self, other: &Self) -> bool {
        self.nodes == other.nodes && self.meshes == other.meshes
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
    ) -> Result<usize, SceneError> {
        self.add_as(name, parent, mesh, NodeId::fresh())
    }

    /// [`Scene::add`] of a node that keeps its identity `id`.
    fn add_as(
        &mut self,
        name: &str,
        parent: Option<usize>,
        mesh: Option<Mesh>,
        id: NodeId,
    ) -> Result<usize, SceneError> {
        if name.is_empty() {
            return Err(SceneError::EmptyName);
        }
        if self.by_name.contains_key(name) {
            return Err(SceneError::DuplicateName(name.to_string()));
        }
        if let Some(Mesh {
            shape: ShapeRef::Custom(m),
            ..
        }) = mesh
            && m as usize >= self.meshes.len()
        {
            return Err(SceneError::NoMesh {
                node: name.to_string(),
                mesh: m,
                count: self.meshes.len(),
            });
        }
        let index = self.nodes.len();
        if let Some(p) = parent {
            // On the path from the last node up: exactly the nodes whose
            // subtree still ends at the end of the list.
            if p >= index || self.subtree_end[p] != index {
                return Err(SceneError::NotDepthFirst {
                    name: name.to_string(),
                    parent: p,
                });
            }
        }
        let mut up = parent;
        while let Some(a) = up {
            self.subtree_end[a] = index + 1;
            up = self.nodes[a].parent;
        }
        self.nodes.push(Node {
            name: name.to_string(),
            parent,
            mesh,
        });
        self.subtree_end.push(index + 1);
        self.by_name.insert(name.to_string(), index);
        self.ids.push(id);
        self.by_id.insert(id, index);
        self.revision = next_revision();
        Ok(index)
    }

    /// The node's identity (see [`NodeId`]).
    pub fn id(&self, node: usize) -> NodeId {
        self.ids[node]
    }

    /// Where the node with identity `id` is now; None once it is gone.
    pub fn index_of_id(&self, id: NodeId) -> Option<usize> {
        self.by_id.get(&id).copied()
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The scene's own meshes, by index.
    pub fn meshes(&self) -> &[Arc<CustomMesh>] {
        &self.meshes
    }

    /// The morph targets of the mesh node `node` draws, if it has any.
    pub fn morph_of(&self, node: usize) -> Option<&crate::common::geometry::Morph> {
        match self.nodes.get(node)?.mesh?.shape {
            ShapeRef::Custom(c) => self.meshes.get(c as usize)?.morph.as_ref(),
            ShapeRef::Builtin(_) => None,
        }
    }

    /// The name of a shape: a built-in's, or a custom mesh's.
    pub fn shape_name(&self, shape: ShapeRef) -> &str {
        match shape {
            ShapeRef::Builtin(s) => s.name(),
            ShapeRef::Custom(c) => self
                .meshes
                .get(c as usize)
                .map_or("(missing mesh)", |m| m.name.as_str()),
        }
    }

    /// Adds a mesh of the scene's own; nodes draw it as `ShapeRef::Custom(index)`.
    pub fn add_mesh(&mut self, mesh: CustomMesh) -> u32 {
        self.meshes.push(Arc::new(mesh));
        self.revision = next_revision();
        self.meshes.len() as u32 - 1
    }

    /// Binds one of the scene's own meshes to a skeleton.
    pub(crate) fn set_skin(&mut self, mesh: u32, skin: crate::common::geometry::Skin) {
        Arc::make_mut(&mut self.meshes[mesh as usize]).skin = Some(skin);
        self.revision = next_revision();
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Children of `node` (or the roots for `None`), in order.
    pub fn children(&self, node: Option<usize>) -> impl Iterator<Item = usize> + '_ {
        let (mut next, end) = match node {
            Some(n) => (n + 1, self.subtree_end[n]),
            None => (0, self.nodes.len()),
        };
        std::iter::from_fn(move || {
            (next < end).then(|| {
                let child = next;
                next = self.subtree_end[child];
                child
            })
        })
    }

    /// The node and everything under it: a contiguous range of indices.
    pub fn subtree(&self, node: usize) -> std::ops::Range<usize> {
        node..self.subtree_end[node]
    }

    /// The joint a click on `node`'s mesh poses: in a rig, links are leaf
    /// meshes hanging off an empty node (the joint, e.g. `elbow` above
    /// `forearm`), and rotating the link should turn it about the joint, not
    /// spin it about its own centre. `None` for anything else (a mesh with
    /// children, a root, a mesh under a mesh, an empty).
    pub fn joint_of(&self, node: usize) -> Option<usize> {
        let n = self.nodes.get(node)?;
        let parent = n.parent?;
        let leaf = self.subtree(node).len() == 1;
        (n.mesh.is_some() && leaf && self.nodes[parent].mesh.is_none()).then_some(parent)
    }

    /// Depth of a node; roots are 0.
    pub fn depth(&self, node: usize) -> usize {
        self.ancestors(node).count()
    }

    /// The node's parent, grandparent, ... up to its root.
    pub fn ancestors(&self, node: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(self.nodes[node].parent, |&i| self.nodes[i].parent)
    }

    pub(crate) fn set_mesh(&mut self, node: usize, mesh: Option<Mesh>) {
        self.nodes[node].mesh = mesh;
        self.revision = next_revision();
    }

    pub(crate) fn rename(&mut self, node: usize, name: &str) -> Result<(), SceneError> {
        if name.is_empty() {
            return Err(SceneError::EmptyName);
        }
        match self.by_name.get(name) {
            Some(&n) if n == node => return Ok(()),
            Some(_) => return Err(SceneError::DuplicateName(name.to_string())),
            None => {}
        }
        let old = std::mem::replace(&mut self.nodes[node].name, name.to_string());
        // Skins name their joints: they follow the node.
        for mesh in &mut self.meshes {
            if mesh.skin.as_ref().is_some_and(|s| s.joints.contains(&old)) {
                let skin = Arc::make_mut(mesh).skin.as_mut().expect("checked above");
                for j in skin.joints.iter_mut().filter(|j| **j == old) {
                    *j = name.to_string();
                }
            }
        }
        self.by_name.remove(&old);
        self.by_name.insert(name.to_string(), node);
        self.revision = next_revision();
        Ok(())
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Bytes this scene holds on the heap (nodes, names, the name index),
    /// about: for the undo history's budget.
    pub fn heap_bytes(&self) -> usize {
        let names: usize = self.nodes.iter().map(|n| n.name.capacity()).sum();
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.subtree_end.capacity() * std::mem::size_of::<usize>()
            + 2 * names
            + self.by_name.capacity() * (std::mem::size_of::<(String, usize)>() + 1)
            + self.meshes.len() * std::mem::size_of::<Arc<CustomMesh>>()
    }

    /// `base`, or `base.001`, `base.002`, ... (as Blender names copies): the
    /// first that no node has and `taken` does not hold.
    pub fn unique_name(&self, base: &str, taken: &[String]) -> String {
        let free = |n: &str| self.index_of(n).is_none() && !taken.iter().any(|t| t == n);
        if !base.is_empty() && free(base) {
            return base.to_string();
        }
        // A copy of a copy counts on from the original's name.
        let stem = match base.rsplit_once('.') {
            Some((s, n)) if n.len() == 3 && n.bytes().all(|b| b.is_ascii_digit()) => s,
            _ => base,
        };
        let stem = if stem.is_empty() { "node" } else { stem };
        (1..)
            .map(|i| format!("{stem}.{i:03}"))
            .find(|n| free(n))
            .expect("some number is free")
    }
}

/// Where a node of an edited tree comes from: a node of the old tree (its
/// transforms in every keyframe carry over) or a new one (this transform in
/// every keyframe).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    Old(usize),
    New(Transform),
}

/// A tree being edited: nodes in any order, each naming its parent by its
/// place in this list; siblings keep the order they have here. [`Self::build`]
/// flattens it depth-first into a new scene, with where each node came from.
#[derive(Clone, Debug, Default)]
pub struct TreeEdit {
    pub nodes: Vec<EditNode>,
    /// The scene's own meshes, carried over as they are.
    pub meshes: Vec<Arc<CustomMesh>>,
}

#[derive(Clone, Debug)]
pub struct EditNode {
    pub name: String,
    pub parent: Option<usize>,
    pub mesh: Option<Mesh>,
    pub source: Source,
    /// The identity it keeps (a node that stays), or None for a new node
    /// (an added one, a copy).
    pub id: Option<NodeId>,
}

impl TreeEdit {
    /// No nodes yet, and the scene's meshes.
    pub fn empty_of(scene: &Scene) -> TreeEdit {
        TreeEdit {
            nodes: Vec::new(),
            meshes: scene.meshes.clone(),
        }
    }

    /// The scene as it is, every node from itself.
    pub fn of(scene: &Scene) -> TreeEdit {
        TreeEdit {
            meshes: scene.meshes.clone(),
            nodes: scene
                .nodes()
                .iter()
                .enumerate()
                .map(|(i, n)| EditNode {
                    name: n.name.clone(),
                    parent: n.parent,
                    mesh: n.mesh,
                    source: Source::Old(i),
                    id: Some(scene.id(i)),
                })
                .collect(),
        }
    }

    /// Moves entry `i` to the end of the list, so it comes last among its
    /// siblings; parent references follow it.
    pub fn move_last(&mut self, i: usize) {
        let last = self.nodes.len() - 1;
        let entry = self.nodes.remove(i);
        self.nodes.push(entry);
        let at = |j: usize| match j.cmp(&i) {
            std::cmp::Ordering::Equal => last,
            std::cmp::Ordering::Greater => j - 1,
            std::cmp::Ordering::Less => j,
        };
        for n in &mut self.nodes {
            n.parent = n.parent.map(at);
        }
    }

    /// The scene, depth-first, and the source of each of its nodes. Fails on
    /// an empty or repeated name, or a parent loop.
    pub fn build(&self) -> Result<(Scene, Vec<Source>), SceneError> {
        let n = self.nodes.len();
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for (i, node) in self.nodes.iter().enumerate() {
            match node.parent {
                Some(p) if p < n => children[p].push(i),
                Some(p) => return Err(SceneError::NoNode(p)),
                None => roots.push(i),
            }
        }
        let mut scene = Scene {
            meshes: self.meshes.clone(),
            ..Scene::default()
        };
        let mut sources = Vec::with_capacity(n);
        // Depth-first, iteratively: (entry, parent's index in the new scene).
        let mut stack: Vec<(usize, Option<usize>)> =
            roots.iter().rev().map(|&r| (r, None)).collect();
        while let Some((e, parent)) = stack.pop() {
            let node = &self.nodes[e];
            // An identity claimed twice stays with the first node.
            let id = node
                .id
                .filter(|id| !scene.by_id.contains_key(id))
                .unwrap_or_else(NodeId::fresh);
            let index = scene.add_as(&node.name, parent, node.mesh, id)?;
            sources.push(node.source);
            stack.extend(children[e].iter().rev().map(|&c| (c, Some(index))));
        }
        if scene.len() != n {
            // Some nodes hang off a loop that never reaches a root.
            let stuck = self
                .nodes
                .iter()
                .find(|x| scene.index_of(&x.name).is_none())
                .map_or(String::new(), |x| x.name.clone());
            return Err(SceneError::Cycle {
                node: stuck.clone(),
                parent: stuck,
            });
        }
        Ok((scene, sources))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_survive_tree_edits_and_are_never_reused() {
        let s = tree();
        let ids: Vec<NodeId> = (0..s.len()).map(|i| s.id(i)).collect();
        let mut unique = ids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "one each");
        // Moving `b` last keeps every identity, at new indices.
        let mut edit = TreeEdit::of(&s);
        edit.move_last(1);
        let (moved, _) = edit.build().unwrap();
        for (i, id) in ids.iter().enumerate() {
            let at = moved.index_of_id(*id).unwrap();
            assert_eq!(moved.nodes()[at].name, s.nodes()[i].name);
        }
        assert_ne!(moved.index_of_id(ids[1]), Some(1), "b moved");
        // A node without one gets a fresh identity; one claimed twice stays
        // with the first node that claims it.
        let mut edit = TreeEdit::of(&s);
        for (name, id) in [("f", None), ("g", Some(ids[0]))] {
            edit.nodes.push(EditNode {
                name: name.into(),
                parent: None,
                mesh: None,
                source: Source::New(Transform::default()),
                id,
            });
        }
        let (grown, _) = edit.build().unwrap();
        let f = grown.index_of("f").unwrap();
        let g = grown.index_of("g").unwrap();
        assert!(!ids.contains(&grown.id(f)));
        assert!(!ids.contains(&grown.id(g)));
        assert_eq!(grown.index_of_id(ids[0]), grown.index_of("a"));
        // A rename keeps it; another scene's nodes never share it.
        let mut renamed = s.clone();
        renamed.rename(0, "z").unwrap();
        assert_eq!(renamed.id(0), ids[0]);
        assert!(!ids.contains(&tree().id(0)));
        assert_eq!(s.index_of_id(NodeId::fresh()), None);
    }

    fn tree() -> Scene {
        // a ( b ( c ) d ) e
        let mut s = Scene::new();
        let a = s.add("a", None, None).unwrap();
        let b = s.add("b", Some(a), None).unwrap();
        s.add("c", Some(b), None).unwrap();
        s.add("d", Some(a), None).unwrap();
        s.add("e", None, None).unwrap();
        s
    }

    #[test]
    fn children_subtrees_and_lookups() {
        let s = tree();
        assert_eq!(s.children(None).collect::<Vec<_>>(), [0, 4]);
        assert_eq!(s.children(Some(0)).collect::<Vec<_>>(), [1, 3]);
        assert_eq!(s.children(Some(1)).collect::<Vec<_>>(), [2]);
        assert_eq!(s.children(Some(2)).count(), 0);
        assert_eq!(s.subtree(0), 0..4);
        assert_eq!(s.subtree(1), 1..3);
        assert_eq!(s.depth(2), 2);
        assert_eq!(s.index_of("d"), Some(3));
        assert_eq!(s.index_of("z"), None);
    }

    #[test]
    fn add_refuses_bad_names_and_order() {
        let mut s = tree();
        assert_eq!(s.add("", None, None), Err(SceneError::EmptyName));
        assert_eq!(
            s.add("a", None, None),
            Err(SceneError::DuplicateName("a".into()))
        );
        // b's subtree is closed: d came after it
        assert!(matches!(
            s.add("x", Some(1), None),
            Err(SceneError::NotDepthFirst { .. })
        ));
        assert_eq!(s.add("x", Some(4), None), Ok(5));
    }

    #[test]
    fn rename_keeps_names_unique() {
        let mut s = tree();
        assert_eq!(s.rename(1, "c"), Err(SceneError::DuplicateName("c".into())));
        assert_eq!(s.rename(1, ""), Err(SceneError::EmptyName));
        s.rename(1, "bee").unwrap();
        assert_eq!(s.index_of("bee"), Some(1));
        assert_eq!(s.index_of("b"), None);
        assert_eq!(s.unique_name("bee", &[]), "bee.001");
        assert_eq!(s.unique_name("zed", &[]), "zed");
        assert_eq!(
            s.unique_name("zed", &["zed".into(), "zed.001".into()]),
            "zed.002"
        );
        s.rename(2, "bee.001").unwrap();
        assert_eq!(s.unique_name("bee.001", &[]), "bee.002");
    }

    #[test]
    fn tree_edits_flatten_depth_first_and_report_sources() {
        let s = tree();
        // move e under b, before nothing: b's children become c, e
        let mut edit = TreeEdit::of(&s);
        edit.nodes[4].parent = Some(1);
        let (t, sources) = edit.build().unwrap();
        let names: Vec<&str> = t.nodes().iter().map(|n| n.name.as_str()).collect();
        assert_eq!(names, ["a", "b", "c", "e", "d"]);
        assert_eq!(
            sources,
            [0, 1, 2, 4, 3].map(Source::Old).to_vec(),
            "each node remembers where it came from"
        );
        assert_eq!(t.nodes()[3].parent, Some(1));
        // a loop is refused
        let mut edit = TreeEdit::of(&s);
        edit.nodes[0].parent = Some(2);
        assert!(matches!(edit.build(), Err(SceneError::Cycle { .. })));
    }
}
