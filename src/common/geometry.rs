//! The primitive shapes as triangle meshes: generated once with per-vertex
//! normals, all inside [-1, 1]^3, counter-clockwise seen from outside. The
//! renderer uploads them; picking ray-casts against the same triangles, so a
//! click hits exactly what is drawn.

use std::f32::consts::{PI, TAU};
use std::sync::{Arc, OnceLock};

use glam::{Mat4, Vec3};

use crate::common::material::Shape;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// CPU geometry of one mesh: triangles, counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl Geometry {
    pub fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.vertices.push(Vertex {
            position: p.into(),
            normal: n.normalize().into(),
        });
        self.vertices.len() as u32 - 1
    }

    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        // a b c d counter-clockwise
        self.indices.extend_from_slice(&[a, b, c, a, c, d]);
    }

    /// A grid of (u, v) in [0, 1]^2 mapped through `f` to (position, normal);
    /// counter-clockwise when `f` maps increasing u then v counter-clockwise.
    fn grid(&mut self, nu: u32, nv: u32, f: impl Fn(f32, f32) -> (Vec3, Vec3)) {
        let base = self.vertices.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                let (p, n) = f(i as f32 / nu as f32, j as f32 / nv as f32);
                self.vertex(p, n);
            }
        }
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let a = base + j * row + i;
                self.quad(a, a + 1, a + 1 + row, a + row);
            }
        }
    }

    /// A flat disc at height y facing `up` (+1) or down (-1).
    fn disc(&mut self, y: f32, up: f32, segments: u32) {
        let n = Vec3::new(0.0, up, 0.0);
        let center = self.vertex(Vec3::new(0.0, y, 0.0), n);
        let first = self.vertices.len() as u32;
        for i in 0..segments {
            let a = i as f32 / segments as f32 * TAU;
            self.vertex(Vec3::new(a.cos(), y, -a.sin()), n);
        }
        for i in 0..segments {
            let (p, q) = (first + i, first + (i + 1) % segments);
            if up > 0.0 {
                self.indices.extend_from_slice(&[center, p, q]);
            } else {
                self.indices.extend_from_slice(&[center, q, p]);
            }
        }
    }
}

/// Segments around the curved shapes at full detail.
pub const SEGMENTS: u32 = 48;

/// Geometry of a shape, in model space inside [-1, 1]^3.
pub fn generate(shape: Shape) -> Geometry {
    generate_with(shape, SEGMENTS)
}

/// Whether a shape is curved: built of `segments` around, so coarser levels
/// of detail of it exist.
pub fn is_curved(shape: Shape) -> bool {
    matches!(
        shape,
        Shape::Sphere | Shape::Cylinder | Shape::Cone | Shape::Torus
    )
}

/// Geometry of a shape with `segments` (even, at least 4) around its curved
/// surface, in model space inside [-1, 1]^3: [`generate`] at a coarser level
/// of detail. Cubes and planes do not depend on it.
pub fn generate_with(shape: Shape, segments: u32) -> Geometry {
    let segments = segments.max(4);
    let rings = (8 * segments / SEGMENTS).max(1);
    let mut g = Geometry::default();
    match shape {
        Shape::Cube => {
            for axis in 0..3 {
                for sign in [1.0f32, -1.0] {
                    let mut n = Vec3::ZERO;
                    n[axis] = sign;
                    // two tangents with t × b = n
                    let t = Vec3::new(n.y, n.z, n.x);
                    let b = n.cross(t);
                    g.grid(1, 1, |u, v| {
                        (n + t * (2.0 * u - 1.0) + b * (2.0 * v - 1.0), n)
                    });
                }
            }
        }
        Shape::Sphere => g.grid(segments, segments / 2, |u, v| {
            let (theta, phi) = (u * TAU, v * PI);
            let p = Vec3::new(
                phi.sin() * theta.cos(),
                -phi.cos(),
                -phi.sin() * theta.sin(),
            );
            (p, p)
        }),
        Shape::Cylinder => {
            g.grid(segments, 1, |u, v| {
                let a = u * TAU;
                let n = Vec3::new(a.cos(), 0.0, -a.sin());
                (n + Vec3::Y * (2.0 * v - 1.0), n)
            });
            g.disc(1.0, 1.0, segments);
            g.disc(-1.0, -1.0, segments);
        }
        Shape::Cone => {
            // apex at y = 1, base of radius 1 at y = -1: the side's normal
            // leans up by the slope (height 2, radius 1).
            g.grid(segments, rings, |u, v| {
                let a = u * TAU;
                let r = 1.0 - v;
                let n = Vec3::new(2.0 * a.cos(), 1.0, -2.0 * a.sin());
                (Vec3::new(r * a.cos(), 2.0 * v - 1.0, -r * a.sin()), n)
            });
            g.disc(-1.0, -1.0, segments);
        }
        Shape::Torus => {
            const MAJOR: f32 = 0.7;
            const MINOR: f32 = 0.3;
            g.grid(segments, segments / 2, |u, v| {
                let (a, b) = (u * TAU, v * TAU);
                let ring = Vec3::new(a.cos(), 0.0, -a.sin());
                let n = ring * -b.cos() + Vec3::Y * -b.sin();
                (ring * MAJOR + n * MINOR, n)
            });
        }
        Shape::Plane => g.grid(1, 1, |u, v| {
            (Vec3::new(2.0 * u - 1.0, 0.0, 1.0 - 2.0 * v), Vec3::Y)
        }),
    }
    g
}

/// A mesh of the scene's own (imported, not one of the shapes), normalised
/// into [-1, 1]^3 like the shapes, because every shader works in that model
/// space: its bounds are centred and scaled uniformly so the longest side
/// spans 2. `placement` maps the normalised mesh back onto the original, so
/// drawing it at world × placement puts it exactly where it was.
#[derive(Clone, Debug, PartialEq)]
pub struct CustomMesh {
    pub name: String,
    pub geometry: Geometry,
    pub placement: Mat4,
    /// Drawn from both sides (open meshes); otherwise back faces are culled.
    pub two_sided: bool,
    /// Bound to a skeleton: each vertex follows the joints that hold it.
    pub skin: Option<Skin>,
    /// Texture coordinates, one per vertex of `geometry` (or none): where
    /// the vertex is in `texture`, glTF's convention (0, 0 the image's top
    /// left, v down).
    pub uvs: Vec<[f32; 2]>,
    /// The base colour image the lambert shader multiplies its colour by.
    pub texture: Option<Arc<Texture>>,
    /// Morph targets (glTF 2.0 §3.7.2.2; Blender's shape keys): each moves
    /// every vertex by its own offset times its weight; a node drawing the
    /// mesh keys the weights.
    pub morph: Option<Morph>,
    /// A tangent-space normal map the lambert shader bends its normals by
    /// (glTF's normalTexture), read at `uvs`.
    pub normal_map: Option<NormalMap>,
    /// Per vertex with a normal map: the tangent (xyz, unit, along +u) and
    /// the bitangent's sign (w, ±1: bitangent = w · normal × tangent),
    /// glTF's TANGENT.
    pub tangents: Vec<[f32; 4]>,
    /// The vertex colours, one per vertex of `geometry` (or none): glTF's
    /// COLOR_0 as linear RGBA in [0, 1], which multiplies the material's
    /// base colour (lambert's and pbr's).
    pub colors: Vec<[f32; 4]>,
    /// The pbr shader's other maps, read at `uvs`.
    pub maps: PbrMaps,
}

/// The maps of glTF's metallic-roughness material besides the base colour
/// and the normal map, each linear but the emissive one (sRGB).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PbrMaps {
    /// metallicRoughnessTexture: blue the metalness, green the roughness,
    /// each multiplying its factor.
    pub metal_rough: Option<Arc<Texture>>,
    /// occlusionTexture: red, how much indirect light reaches the point.
    pub occlusion: Option<Arc<Texture>>,
    /// emissiveTexture: sRGB, multiplying the emissive factor.
    pub emissive: Option<Arc<Texture>>,
}

impl PbrMaps {
    pub fn is_empty(&self) -> bool {
        self.metal_rough.is_none() && self.occlusion.is_none() && self.emissive.is_none()
    }
}

/// A normal map: its image (linear RGBA8, +x right, +y up the texture's
/// v = 0 edge, as glTF has them; z out of the surface) and how much its
/// x and y bend (glTF's `scale`).
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    pub texture: Arc<Texture>,
    pub scale: f32,
}

/// Per vertex, a tangent along +u and the bitangent's sign, from the
/// triangles' texture coordinates (Lengyel, "Computing Tangent Space Basis
/// Vectors for an Arbitrary Mesh", 2001: each triangle's dP/du and dP/dv
/// summed at its vertices, then made orthogonal to the normal). glTF asks
/// for MikkTSpace where a file has no TANGENT; this agrees with it on
/// meshes whose uv charts are not mirrored within a triangle fan, and
/// differs at most in how seams are split. A vertex no triangle with a uv
/// area touches gets any tangent orthogonal to its normal.
pub fn tangents_of(g: &Geometry, uvs: &[[f32; 2]]) -> Vec<[f32; 4]> {
    let n = g.vertices.len();
    let mut t = vec![Vec3::ZERO; n];
    let mut b = vec![Vec3::ZERO; n];
    for tri in g.indices.chunks_exact(3) {
        let [i, j, k] = [0, 1, 2].map(|c| tri[c] as usize);
        let (Some(ui), Some(uj), Some(uk)) = (uvs.get(i), uvs.get(j), uvs.get(k)) else {
            continue;
        };
        let p = |v: usize| Vec3::from(g.vertices[v].position);
        let (e1, e2) = (p(j) - p(i), p(k) - p(i));
        let (s1, t1) = (uj[0] - ui[0], uj[1] - ui[1]);
        let (s2, t2) = (uk[0] - ui[0], uk[1] - ui[1]);
        let det = s1 * t2 - s2 * t1;
        if det.abs() < 1e-12 {
            continue;
        }
        let r = 1.0 / det;
        let du = (e1 * t2 - e2 * t1) * r;
        let dv = (e2 * s1 - e1 * s2) * r;
        for v in [i, j, k] {
            t[v] += du;
            b[v] += dv;
        }
    }
    g.vertices
        .iter()
        .zip(t.iter().zip(&b))
        .map(|(v, (&t, &b))| {
            let n = Vec3::from(v.normal).normalize_or(Vec3::Z);
            let along = (t - n * n.dot(t)).normalize_or(n.any_orthonormal_vector());
            // glTF's v runs down the image: the bitangent along -v.
            let w = if n.cross(along).dot(-b) < 0.0 {
                -1.0
            } else {
                1.0
            };
            [along.x, along.y, along.z, w]
        })
        .collect()
}

/// A mesh's morph targets: a vertex at `p` with normal `n` is drawn at
/// p + Σ wₜ·Δpₜ with normal n + Σ wₜ·Δnₜ (then skinned, where the mesh is),
/// for the weights wₜ of the node that draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct Morph {
    pub targets: Vec<MorphTarget>,
    /// The weights where a node keys none of its own (glTF's mesh.weights;
    /// zeros where the file has none). One per target.
    pub weights: Vec<f32>,
}

/// One morph target: per vertex of the mesh, in the mesh's normalised
/// space, how far it moves at weight 1 and how its normal changes.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphTarget {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    /// Empty where the target leaves the normals as they are.
    pub normals: Vec<[f32; 3]>,
}

impl Morph {
    /// Per target, the box of its position offsets: what culling adds to a
    /// mesh's box per unit of weight (see [`Morph::reach`]).
    pub fn offset_boxes(&self) -> Vec<(Vec3, Vec3)> {
        self.targets
            .iter()
            .map(|t| {
                t.positions
                    .iter()
                    .fold((Vec3::ZERO, Vec3::ZERO), |(lo, hi), d| {
                        let d = Vec3::from(*d);
                        (lo.min(d), hi.max(d))
                    })
            })
            .collect()
    }

    /// A box that holds every vertex of `base` (the undeformed mesh's box)
    /// moved by targets whose offsets lie in `boxes`, at `weights`: per
    /// target the box scaled by its weight (flipped where negative).
    pub fn reach(base: (Vec3, Vec3), boxes: &[(Vec3, Vec3)], weights: &[f32]) -> (Vec3, Vec3) {
        boxes
            .iter()
            .zip(weights)
            .fold(base, |(lo, hi), (&(dlo, dhi), &w)| {
                let (a, b) = (dlo * w, dhi * w);
                (lo + a.min(b), hi + a.max(b))
            })
    }

    /// Vertex `v` moved by the targets at `weights`: position and normal
    /// (the normal not normalised), the sum taken in target order, as the
    /// vertex shader takes it (glsl/instance.glsl).
    pub fn apply(&self, v: usize, vertex: &Vertex, weights: &[f32]) -> (Vec3, Vec3) {
        let mut p = Vec3::from(vertex.position);
        let mut n = Vec3::from(vertex.normal);
        for (t, &w) in self.targets.iter().zip(weights) {
            if w != 0.0 {
                p += w * Vec3::from(t.positions[v]);
                if let Some(d) = t.normals.get(v) {
                    n += w * Vec3::from(*d);
                }
            }
        }
        (p, n)
    }
}

/// A base-colour image: sRGB RGBA8 pixels, rows from the top, and how it
/// is sampled (glTF's sampler). Two are equal when they draw the same:
/// name, size, pixels and sampler; the bytes they were decoded from
/// (`encoded`) are how one is stored, not what it is.
#[derive(Clone, Debug)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// `width` × `height` × 4 bytes: sRGB colour, straight alpha.
    pub rgba: Vec<u8>,
    pub sampler: Sampler,
    /// The PNG or JPEG the pixels were decoded from, as the file held it
    /// (shared by every texture of the same image); None for an image made
    /// in memory. Files we write store these bytes as they are, so a JPEG
    /// stays that JPEG.
    pub encoded: Option<EncodedImage>,
}

/// An image's bytes as a file held them, and which format they are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EncodedImage {
    pub format: ImageFormat,
    pub bytes: Arc<[u8]>,
}

/// The two image formats glTF 2.0 allows (§5.18 image.mimeType).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    Png,
    Jpeg,
}

impl ImageFormat {
    /// Its MIME type, as glTF names it.
    pub fn mime_type(self) -> &'static str {
        match self {
            ImageFormat::Png => "image/png",
            ImageFormat::Jpeg => "image/jpeg",
        }
    }

    /// The format whose signature `bytes` start with: PNG's eight bytes
    /// (ISO/IEC 15948 §5.2), or JPEG's start-of-image marker and the next
    /// marker's 0xFF (ITU T.81 §B.1.1.3).
    pub fn sniff(bytes: &[u8]) -> Option<ImageFormat> {
        if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            Some(ImageFormat::Png)
        } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
            Some(ImageFormat::Jpeg)
        } else {
            None
        }
    }
}

impl EncodedImage {
    /// `bytes` as an encoded PNG or JPEG, by their signature; None for
    /// anything else.
    pub fn sniffed(bytes: Vec<u8>) -> Option<EncodedImage> {
        let format = ImageFormat::sniff(&bytes)?;
        Some(EncodedImage {
            format,
            bytes: bytes.into(),
        })
    }
}

/// How a texture repeats past its edges, per axis (glTF's wrapS, wrapT).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// Between texels: the nearest, or linear.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    Nearest,
    #[default]
    Linear,
}

/// A texture's sampler (glTF 2.0 §5.26): wrap per axis, the filters when
/// magnified and minified, and whether minified lookups use mip maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampler {
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
    pub magnify: Filter,
    pub minify: Filter,
    pub mipmaps: bool,
}

impl Default for Sampler {
    /// glTF leaves an absent sampler's filters to the viewer: linear, mip
    /// mapped, repeating.
    fn default() -> Self {
        Sampler {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            magnify: Filter::Linear,
            minify: Filter::Linear,
            mipmaps: true,
        }
    }
}

impl PartialEq for Texture {
    fn eq(&self, other: &Texture) -> bool {
        self.name == other.name
            && self.width == other.width
            && self.height == other.height
            && self.sampler == other.sampler
            && self.rgba == other.rgba
    }
}

impl Texture {
    /// A texture of `width` × `height` RGBA8 pixels; None when the bytes
    /// are not that many or a side is 0 or over 16384.
    pub fn new(
        name: &str,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        sampler: Sampler,
    ) -> Option<Texture> {
        let sides = 1..=16384;
        (sides.contains(&width)
            && sides.contains(&height)
            && rgba.len() as u64 == u64::from(width) * u64::from(height) * 4)
            .then(|| Texture {
                name: name.to_string(),
                width,
                height,
                rgba,
                sampler,
                encoded: None,
            })
    }

    /// The texture, remembering the bytes its pixels were decoded from.
    pub fn with_encoded(self, encoded: Option<EncodedImage>) -> Texture {
        Texture { encoded, ..self }
    }
}

/// Up to four joints that move a vertex, and how much each (the weights
/// are at least 0 and add up to 1; unused ones are 0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Influence {
    /// Indices into [`Skin::joints`].
    pub joints: [u16; 4],
    pub weights: [f32; 4],
}

impl Influence {
    /// The four largest of any number of (joint, weight) pairs, scaled to
    /// add up to 1 (glTF's JOINTS_1/WEIGHTS_1 folded in); None when no
    /// weight is positive.
    pub fn strongest(pairs: impl IntoIterator<Item = (u16, f32)>) -> Option<Influence> {
        let mut all: Vec<(u16, f32)> = pairs
            .into_iter()
            .filter(|&(_, w)| w > 0.0 && w.is_finite())
            .collect();
        // Stable: of equal weights the earlier stays.
        all.sort_by(|a, b| b.1.total_cmp(&a.1));
        all.truncate(4);
        let sum: f32 = all.iter().map(|p| p.1).sum();
        if sum <= 0.0 {
            return None;
        }
        let mut out = Influence::default();
        for (k, (j, w)) in all.into_iter().enumerate() {
            out.joints[k] = j;
            out.weights[k] = w / sum;
        }
        Some(out)
    }
}

/// Linear blend skinning data of one mesh (glTF 2.0 §3.7.3): the joints
/// are nodes of the scene, by name; a vertex at `p` (in the mesh's
/// normalised space) is drawn at Σ wᵢ · world(jointᵢ) · inverse_bindᵢ ·
/// placement · p. The node that draws a skinned mesh does not move it.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    pub joints: Vec<String>,
    /// Per joint: the mesh's own coordinates to the joint's at bind time.
    pub inverse_bind: Vec<Mat4>,
    /// Per vertex of the geometry.
    pub influences: Vec<Influence>,
}

impl Skin {
    /// Per joint, the box (in the mesh's normalised space) of the vertices
    /// it moves (each given as a box: a point, or where morph targets may
    /// take it), or None for a joint that moves none: a skinned vertex lies
    /// in the convex hull of its joints' transforms of itself, so the union
    /// of each joint's transformed box holds the deformed mesh.
    pub fn joint_boxes(&self, points: &[(Vec3, Vec3)]) -> Vec<Option<(Vec3, Vec3)>> {
        let mut out: Vec<Option<(Vec3, Vec3)>> = vec![None; self.joints.len()];
        for (&(plo, phi), inf) in points.iter().zip(&self.influences) {
            for (&j, &w) in inf.joints.iter().zip(&inf.weights) {
                if w > 0.0
                    && let Some(b) = out.get_mut(j as usize)
                {
                    *b = Some(match *b {
                        Some((lo, hi)) => (lo.min(plo), hi.max(phi)),
                        None => (plo, phi),
                    });
                }
            }
        }
        out
    }
}

impl CustomMesh {
    /// Normalises `geometry` (in its own units) into [-1, 1]^3.
    pub fn normalized(name: &str, mut geometry: Geometry, two_sided: bool) -> CustomMesh {
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for v in &geometry.vertices {
            let p = Vec3::from(v.position);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if geometry.vertices.is_empty() {
            (lo, hi) = (Vec3::splat(-1.0), Vec3::ONE);
        }
        let center = (lo + hi) * 0.5;
        let half = ((hi - lo).max_element() * 0.5).max(1e-12);
        for v in &mut geometry.vertices {
            v.position = ((Vec3::from(v.position) - center) / half).into();
        }
        CustomMesh {
            name: name.to_string(),
            geometry,
            placement: Mat4::from_translation(center) * Mat4::from_scale(Vec3::splat(half)),
            two_sided,
            skin: None,
            uvs: Vec::new(),
            texture: None,
            morph: None,
            normal_map: None,
            tangents: Vec::new(),
            colors: Vec::new(),
            maps: PbrMaps::default(),
        }
    }

    /// The mesh with a normal map and a tangent per vertex (`uvs` must be
    /// there: the map is read at them).
    pub fn normal_mapped(self, map: NormalMap, tangents: Vec<[f32; 4]>) -> CustomMesh {
        CustomMesh {
            normal_map: Some(map),
            tangents,
            ..self
        }
    }

    /// The mesh with morph targets whose offsets are in the geometry's own
    /// units (as a file gives them): scaled into the normalised space as
    /// the vertices were.
    pub fn morphed(self, mut morph: Morph) -> CustomMesh {
        let s = 1.0 / self.placement.x_axis.x;
        for t in &mut morph.targets {
            for d in &mut t.positions {
                *d = (Vec3::from(*d) * s).into();
            }
        }
        CustomMesh {
            morph: Some(morph),
            ..self
        }
    }

    /// How many morph targets the mesh has.
    pub fn targets(&self) -> usize {
        self.morph.as_ref().map_or(0, |m| m.targets.len())
    }

    /// The mesh with texture coordinates (one per vertex) and its image.
    pub fn textured(self, uvs: Vec<[f32; 2]>, texture: Option<Arc<Texture>>) -> CustomMesh {
        CustomMesh {
            uvs,
            texture,
            ..self
        }
    }

    /// The mesh with a colour per vertex (linear RGBA).
    pub fn colored(self, colors: Vec<[f32; 4]>) -> CustomMesh {
        CustomMesh { colors, ..self }
    }

    /// The mesh with the pbr shader's other maps (`uvs` must be there).
    pub fn with_maps(self, maps: PbrMaps) -> CustomMesh {
        CustomMesh { maps, ..self }
    }
}

/// The geometry of a shape, generated on first use.
pub fn shape(shape: Shape) -> &'static Geometry {
    static ALL: OnceLock<Vec<Geometry>> = OnceLock::new();
    &ALL.get_or_init(|| Shape::ALL.iter().map(|&s| generate(s)).collect())[shape as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape_geometry(s: Shape) -> &'static Geometry {
        super::shape(s)
    }

    #[test]
    fn shapes_fit_the_unit_cube_and_face_outward() {
        for shape in Shape::ALL {
            let g = shape_geometry(shape);
            assert!(!g.indices.is_empty(), "{shape:?}");
            for v in &g.vertices {
                let p = Vec3::from(v.position);
                assert!(p.abs().max_element() <= 1.0 + 1e-5, "{shape:?}: {p}");
                assert!(
                    (Vec3::from(v.normal).length() - 1.0).abs() < 1e-4,
                    "{shape:?}"
                );
            }
            let mut checked = 0;
            for tri in g.indices.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| g.vertices[tri[k] as usize]);
                let (pa, pb, pc) = (
                    Vec3::from(a.position),
                    Vec3::from(b.position),
                    Vec3::from(c.position),
                );
                let face = (pb - pa).cross(pc - pa);
                if face.length() < 1e-7 {
                    continue; // degenerate at a pole or apex
                }
                let n = Vec3::from(a.normal) + Vec3::from(b.normal) + Vec3::from(c.normal);
                assert!(
                    face.dot(n) > 0.0,
                    "{shape:?}: triangle {tri:?} winds inward"
                );
                checked += 1;
            }
            assert!(checked > 0);
        }
    }

    #[test]
    fn coarser_levels_are_the_same_shape_with_fewer_triangles() {
        for shape in Shape::ALL {
            assert_eq!(generate_with(shape, SEGMENTS), generate(shape), "{shape:?}");
            let mut last = usize::MAX;
            for segments in [48, 24, 12, 6] {
                let g = generate_with(shape, segments);
                let tris = g.indices.len() / 3;
                if is_curved(shape) {
                    assert!(tris < last, "{shape:?} at {segments}: {tris}");
                } else {
                    assert_eq!(g, generate(shape), "{shape:?}");
                }
                last = tris;
                for v in &g.vertices {
                    let p = Vec3::from(v.position);
                    assert!(p.abs().max_element() <= 1.0 + 1e-5, "{shape:?}: {p}");
                }
                assert!(g.indices.iter().all(|&i| (i as usize) < g.vertices.len()));
            }
        }
        assert_eq!(generate_with(Shape::Sphere, 6).indices.len() / 3, 36);
    }

    #[test]
    fn shapes_reach_the_faces_of_the_unit_cube_on_y() {
        for shape in [Shape::Cube, Shape::Sphere, Shape::Cylinder, Shape::Cone] {
            let ys: Vec<f32> = shape_geometry(shape)
                .vertices
                .iter()
                .map(|v| v.position[1])
                .collect();
            let (lo, hi) = ys
                .iter()
                .fold((f32::MAX, f32::MIN), |(l, h), y| (l.min(*y), h.max(*y)));
            assert!(
                (lo + 1.0).abs() < 1e-5 && (hi - 1.0).abs() < 1e-5,
                "{shape:?}: {lo}..{hi}"
            );
        }
    }

    fn morph() -> Morph {
        Morph {
            targets: vec![
                MorphTarget {
                    name: "a".into(),
                    positions: vec![[1.0, -2.0, 0.0], [3.0, 0.5, -1.0]],
                    normals: vec![[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
                },
                MorphTarget {
                    name: "b".into(),
                    positions: vec![[0.0, 0.0, 4.0], [0.0, 0.0, 0.0]],
                    normals: Vec::new(),
                },
            ],
            weights: vec![0.0, 0.0],
        }
    }

    #[test]
    fn morph_targets_move_vertices_by_their_weighted_offsets() {
        let m = morph();
        assert_eq!(
            m.offset_boxes(),
            [
                (Vec3::new(0.0, -2.0, -1.0), Vec3::new(3.0, 0.5, 0.0)),
                (Vec3::ZERO, Vec3::new(0.0, 0.0, 4.0))
            ]
        );
        let v = Vertex {
            position: [1.0, 1.0, 1.0],
            normal: [0.0, 1.0, 0.0],
        };
        assert_eq!(
            m.apply(0, &v, &[0.5, 0.25]),
            (Vec3::new(1.5, 0.0, 2.0), Vec3::new(0.0, 1.0, 0.5))
        );
        assert_eq!(
            m.apply(1, &v, &[2.0, 1.0]),
            (Vec3::new(7.0, 2.0, -1.0), Vec3::new(2.0, 1.0, 0.0))
        );
        assert_eq!(m.apply(1, &v, &[0.0, 0.0]), (Vec3::ONE, Vec3::Y));
        // Fewer weights than targets: the rest count as 0.
        assert_eq!(
            m.apply(0, &v, &[1.0]),
            (Vec3::new(2.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.0))
        );
        // The box at some weights holds each vertex moved by them.
        let base = (Vec3::splat(-1.0), Vec3::ONE);
        let boxes = m.offset_boxes();
        for w in [[0.5, 0.25], [-1.0, 2.0], [0.0, -0.5]] {
            let (lo, hi) = Morph::reach(base, &boxes, &w);
            for i in 0..2 {
                let (p, _) = m.apply(i, &v, &w);
                assert!(
                    p.cmpge(lo).all() && p.cmple(hi).all(),
                    "{w:?}: {p} {lo} {hi}"
                );
            }
        }
        assert_eq!(
            Morph::reach(base, &boxes, &[-1.0, 0.0]),
            (Vec3::new(-4.0, -1.5, -1.0), Vec3::new(1.0, 3.0, 2.0))
        );
        assert_eq!(Morph::reach(base, &boxes, &[]), base);
        assert_eq!(
            Morph::reach(base, &boxes, &[0.5, 0.25]),
            (Vec3::new(-1.0, -2.0, -1.5), Vec3::new(2.5, 1.25, 2.0))
        );
    }

    #[test]
    fn offsets_in_a_files_units_are_scaled_into_the_normalised_mesh() {
        let g = Geometry {
            vertices: vec![
                Vertex {
                    position: [0.0, 0.0, 0.0],
                    normal: [0.0, 0.0, 1.0],
                },
                Vertex {
                    position: [8.0, 0.0, 0.0],
                    normal: [0.0, 0.0, 1.0],
                },
            ],
            indices: vec![],
        };
        let plain = CustomMesh::normalized("m", g, false);
        assert_eq!(plain.targets(), 0);
        let m = plain.morphed(morph());
        assert_eq!(m.targets(), 2);
        // The mesh spans 8 units and 2 normalised: offsets shrink by 4,
        // normal offsets stay.
        let t = &m.morph.as_ref().unwrap().targets[0];
        assert_eq!(t.positions, [[0.25, -0.5, 0.0], [0.75, 0.125, -0.25]]);
        assert_eq!(t.normals, morph().targets[0].normals);
    }

    /// A square in the xy plane facing +z, made of two triangles, with a
    /// skewed, scaled uv layout so each component of the tangent maths
    /// shows: u runs along +x at 2 units a unit, v down −y.
    fn square() -> (Geometry, Vec<[f32; 2]>) {
        let mut g = Geometry::default();
        for p in [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
        ] {
            g.vertex(Vec3::from(p), Vec3::Z);
        }
        g.indices = vec![0, 1, 2, 0, 2, 3];
        (g, vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    }

    fn close(a: [f32; 4], b: [f32; 4]) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn tangents_follow_u_and_the_bitangent_sign_follows_v() {
        let (g, uvs) = square();
        for t in tangents_of(&g, &uvs) {
            assert!(close(t, [1.0, 0.0, 0.0, 1.0]), "{t:?}");
        }
        // v up the image instead: the same tangent, the other sign.
        let up: Vec<[f32; 2]> = uvs.iter().map(|uv| [uv[0], 1.0 - uv[1]]).collect();
        for t in tangents_of(&g, &up) {
            assert!(close(t, [1.0, 0.0, 0.0, -1.0]), "{t:?}");
        }
        // u along +y (the layout turned a quarter): the tangent turns too.
        let turned: Vec<[f32; 2]> = uvs.iter().map(|uv| [1.0 - uv[1], uv[0]]).collect();
        for t in tangents_of(&g, &turned) {
            assert!(close(t, [0.0, 1.0, 0.0, 1.0]), "{t:?}");
        }
        // A tilted normal: the tangent is made orthogonal to it.
        let (mut tilted, _) = square();
        for v in &mut tilted.vertices {
            v.normal = Vec3::new(0.6, 0.0, 0.8).into();
        }
        for t in tangents_of(&tilted, &uvs) {
            assert!(close(t, [0.8, 0.0, -0.6, 1.0]), "{t:?}");
        }
    }

    #[test]
    fn tangents_do_not_depend_on_where_the_mesh_or_its_uvs_are() {
        let (mut g, uvs) = square();
        for v in &mut g.vertices {
            v.position = (Vec3::from(v.position) + Vec3::new(5.0, 3.0, 1.0)).into();
        }
        let moved: Vec<[f32; 2]> = uvs.iter().map(|uv| [uv[0] + 0.25, uv[1] + 0.5]).collect();
        let turned: Vec<[f32; 2]> = uvs.iter().map(|uv| [1.5 - uv[1], uv[0] + 0.75]).collect();
        for t in tangents_of(&g, &moved) {
            assert!(close(t, [1.0, 0.0, 0.0, 1.0]), "{t:?}");
        }
        for t in tangents_of(&g, &turned) {
            assert!(close(t, [0.0, 1.0, 0.0, 1.0]), "{t:?}");
        }
    }

    #[test]
    fn a_sheared_layout_gives_the_gradient_of_u_and_a_shared_vertex_sums_its_triangles() {
        // u = 0.5x + 0.25y, v = 0.1x - 0.5y over the whole square: dP/du
        // is the first column of the layout's inverse, (1.818, 0.364).
        let (g, _) = square();
        let uvs: Vec<[f32; 2]> = g
            .vertices
            .iter()
            .map(|v| {
                let [x, y, _] = v.position;
                [0.5 * x + 0.25 * y, 0.1 * x - 0.5 * y]
            })
            .collect();
        let d = Vec3::new(0.5, 0.1, 0.0).normalize();
        for t in tangents_of(&g, &uvs) {
            assert!(close(t, [d.x, d.y, 0.0, 1.0]), "{t:?} vs {d}");
        }
        // Two triangles about vertex 0 with their own layouts: u = x on
        // one (dP/du = (1, 0, 0)), u = 2y on the other ((0, 0.5, 0)); the
        // vertex's tangent is their sum's direction.
        // (Vertex 0 is their only shared vertex; the other corner at
        // (0, 1) is split, a seam, with a uv in each layout.)
        let mut fan = Geometry::default();
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
        ] {
            fan.vertex(Vec3::from(p), Vec3::Z);
        }
        fan.indices = vec![0, 1, 2, 0, 3, 4];
        let uvs = [[0.0, 0.0], [1.0, 0.0], [0.0, -1.0], [2.0, 0.0], [0.0, -1.0]];
        let t = tangents_of(&fan, &uvs);
        let sum = Vec3::new(1.0, 0.5, 0.0).normalize();
        assert!(close(t[0], [sum.x, sum.y, 0.0, 1.0]), "{:?}", t[0]);
    }

    #[test]
    fn a_triangle_without_uv_area_adds_nothing_to_its_vertices() {
        let (g, _) = square();
        // The first triangle maps to a uv triangle (its tangent along
        // (1, 1, 0)); the second's uvs lie on a line (no area, det 0).
        let uvs = vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [2.0, 0.0]];
        let t = tangents_of(&g, &uvs);
        let h = std::f32::consts::FRAC_1_SQRT_2;
        for v in [0, 1, 2] {
            assert!(close(t[v], [h, h, 0.0, 1.0]), "vertex {v}: {:?}", t[v]);
        }
        // Vertex 3, only in the second: some unit tangent across its normal.
        let v3 = Vec3::new(t[3][0], t[3][1], t[3][2]);
        assert!(
            (v3.length() - 1.0).abs() < 1e-5 && v3.z.abs() < 1e-5,
            "{v3}"
        );
        // Missing coordinates: the same for every vertex, sign +1.
        for t in tangents_of(&g, &[]) {
            let v = Vec3::new(t[0], t[1], t[2]);
            assert!((v.length() - 1.0).abs() < 1e-5 && v.z.abs() < 1e-5);
            assert_eq!(t[3], 1.0);
        }
        // A normal-mapped mesh keeps the map and the tangents it is given.
        let map = NormalMap {
            texture: Arc::new(
                Texture::new("n", 1, 1, vec![128, 128, 255, 255], Sampler::default()).unwrap(),
            ),
            scale: 0.5,
        };
        let tangents = tangents_of(&g, &[]);
        let m = CustomMesh::normalized("m", g, false).normal_mapped(map.clone(), tangents.clone());
        assert_eq!((m.normal_map, m.tangents), (Some(map), tangents));
    }
}
