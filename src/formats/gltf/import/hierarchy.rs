//! The default scene's node hierarchy as our nodes: its roots, each node's
//! unique name and its translation, rotation and scale (a matrix
//! decomposed), the meshes they draw (a child node per further material),
//! and our export's skinned meshes folded back onto their nodes.

use std::path::Path;

use glam::{Mat4, Quat, Vec3, Vec4};
use serde_json::Value;

use super::builder::{DrawnPart, SceneBuilder};
use super::extras::our_extras;
use crate::anim::scene::Mesh;
use crate::formats::gltf::GltfError;
use crate::formats::gltf::curve::NodeCurves;

/// The default scene's root nodes (the first scene's, or every node no
/// other holds); every node must have at most one parent.
pub(super) fn scene_roots(gltf: &gltf::Gltf, path: &Path) -> Result<Vec<usize>, GltfError> {
    let mut parent: Vec<Option<usize>> = vec![None; gltf.nodes().len()];
    for node in gltf.nodes() {
        for child in node.children() {
            let c = child.index();
            if let Some(p) = parent[c] {
                return Err(GltfError::invalid(
                    path,
                    format!("nodes[{c}]"),
                    format!("is a child of both nodes[{p}] and nodes[{}]", node.index()),
                ));
            }
            if c == node.index() {
                return Err(GltfError::invalid(
                    path,
                    format!("nodes[{c}]"),
                    "is its own child",
                ));
            }
            parent[c] = Some(node.index());
        }
    }
    let roots: Vec<usize> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(s) => s.nodes().map(|n| n.index()).collect(),
        None => (0..parent.len()).filter(|&i| parent[i].is_none()).collect(),
    };
    for &r in &roots {
        if let Some(p) = parent[r] {
            return Err(GltfError::invalid(
                path,
                format!("nodes[{r}]"),
                format!("is a root of the scene and a child of nodes[{p}]"),
            ));
        }
    }
    Ok(roots)
}

impl SceneBuilder<'_> {
    /// `base`, or the first of `base.001`, `base.002`, ... not taken
    /// (counted as a rename).
    fn unique_name(&mut self, base: &str) -> String {
        let name = self.scene.unique_name(base, &[]);
        if name != base {
            self.renamed += 1;
        }
        name
    }

    /// Every node reached from `roots`, depth first, as our nodes.
    pub(super) fn hierarchy(
        &mut self,
        gltf: &gltf::Gltf,
        roots: &[usize],
    ) -> Result<(), GltfError> {
        let nodes: Vec<gltf::Node> = gltf.nodes().collect();
        // Depth-first, iteratively: (glTF node, our parent).
        let mut stack: Vec<(usize, Option<usize>)> =
            roots.iter().rev().map(|&r| (r, None)).collect();
        while let Some((g, parent)) = stack.pop() {
            if self.from_gltf[g].is_some() {
                return Err(GltfError::invalid(
                    self.path,
                    format!("nodes[{g}]"),
                    "is reached twice from the scene",
                ));
            }
            let node = &nodes[g];
            // Our export's root node drawing the skinned mesh of a node
            // with a parent: the mesh goes back onto that node.
            if parent.is_none()
                && let Some(target) = self.folded_onto(node)
                && let Some(m) = node.mesh()
            {
                self.fold_back(node, &m, target)?;
                continue;
            }
            let index = self.add_node(node, parent)?;
            let children: Vec<usize> = node.children().map(|c| c.index()).collect();
            stack.extend(children.into_iter().rev().map(|c| (c, Some(index))));
        }
        Ok(())
    }

    /// The node (by our index, one that draws no mesh yet) whose skinned
    /// mesh our export's root node `node` draws, by our extras' `mesh_of`.
    fn folded_onto(&self, node: &gltf::Node) -> Option<usize> {
        let target = our_extras(node.extras())
            .and_then(|v| v.get("mesh_of").and_then(Value::as_str).map(str::to_string))
            .and_then(|n| self.scene.index_of(&n))?;
        self.scene.nodes()[target].mesh.is_none().then_some(target)
    }

    /// Mesh `m` of our export's root node `node` drawn back on our node
    /// `target`.
    fn fold_back(
        &mut self,
        node: &gltf::Node,
        m: &gltf::Mesh,
        target: usize,
    ) -> Result<(), GltfError> {
        let groups = self.mesh(m, node.skin().map(|s| s.index()))?;
        if let Some(DrawnPart {
            shape, material, ..
        }) = groups.into_iter().next()
        {
            self.scene.set_mesh(target, Some(Mesh { shape, material }));
            self.drawn_by[node.index()].push(target);
            self.fixed_weights(node, target)?;
        }
        Ok(())
    }

    /// glTF node `node` as our node under `parent`, drawing its mesh's
    /// first part (and a child node for each further one); its index.
    fn add_node(&mut self, node: &gltf::Node, parent: Option<usize>) -> Result<usize, GltfError> {
        let g = node.index();
        let base = match node.name() {
            Some(n) if !n.is_empty() => n.to_string(),
            _ => {
                self.renamed += 1;
                format!("node{g}")
            }
        };
        let name = self.unique_name(&base);
        let (t, r, s) = trs(node, &name, self.path)?;
        let groups = match node.mesh() {
            Some(m) => self.mesh(&m, node.skin().map(|s| s.index()))?,
            None => Vec::new(),
        };
        let mut groups = groups.into_iter();
        let first = groups.next().map(
            |DrawnPart {
                 shape, material, ..
             }| Mesh { shape, material },
        );
        let index = self
            .scene
            .add(&name, parent, first)
            .expect("unique names in depth-first order");
        self.from_gltf[g] = Some(index);
        self.curves.push(NodeCurves::fixed(t, r, s));
        if first.is_some() {
            self.drawn_by[g].push(index);
            self.fixed_weights(node, index)?;
        }
        for DrawnPart {
            shape,
            material,
            label,
        } in groups
        {
            let child = self.unique_name(&format!("{name}.{label}"));
            let c = self
                .scene
                .add(&child, Some(index), Some(Mesh { shape, material }))
                .expect("unique names in depth-first order");
            self.curves
                .push(NodeCurves::fixed(Vec3::ZERO, Quat::IDENTITY, Vec3::ONE));
            self.drawn_by[g].push(c);
            self.fixed_weights(node, c)?;
        }
        if node
            .camera()
            .is_some_and(|c| matches!(c.projection(), gltf::camera::Projection::Orthographic(_)))
        {
            self.warnings
                .add("orthographic cameras are not imported (only perspective ones)");
        }
        Ok(index)
    }
}

/// A node's translation, rotation and scale; a matrix is decomposed, and
/// one that T·R·S cannot hold is an error.
fn trs(node: &gltf::Node, name: &str, path: &Path) -> Result<(Vec3, Quat, Vec3), GltfError> {
    let fail = |why| GltfError::Matrix {
        path: path.to_path_buf(),
        node: name.to_string(),
        why,
    };
    match node.transform() {
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let r = Quat::from_array(rotation);
            let r = if r.length() > 1e-6 {
                r.normalize()
            } else {
                Quat::IDENTITY
            };
            Ok((Vec3::from(translation), r, Vec3::from(scale)))
        }
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            if !m.is_finite() {
                return Err(fail("is not finite"));
            }
            if (m.row(3) - Vec4::W).abs().max_element() > 1e-6 {
                return Err(fail("is projective (its last row is not 0 0 0 1)"));
            }
            if m.determinant().abs() < 1e-12 {
                return Err(fail("is singular (a zero scale)"));
            }
            let (s, r, t) = m.to_scale_rotation_translation();
            let back = Mat4::from_scale_rotation_translation(s, r, t);
            let size = m.abs().to_cols_array().into_iter().fold(1f32, f32::max);
            if (back - m)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0f32, f32::max)
                > 1e-4 * size
            {
                return Err(fail("has shear"));
            }
            Ok((t, r.normalize(), s))
        }
    }
}
