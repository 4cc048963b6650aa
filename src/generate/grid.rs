//! Big scenes on demand, for trying and measuring scale: `inbetween
//! generate`, the benchmarks and the scale tests all use these.
//!
//! A grid of little jointed arms spread over a square: each arm is a base
//! and a chain of links, every node keyed on unevenly spaced frames (turns
//! and bobs), so interpolation, picking and drawing all have real work.

use glam::Vec3;

use super::framing::framed;
use crate::anim::document::Document;
use crate::anim::scene::{Mesh, Scene, Transform};
use crate::anim::stage_spec::CameraSpec;
use crate::anim::timeline::Timeline;
use crate::common::material::{Material, Shader, Shape};

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Nodes in all (at least 1).
    pub nodes: usize,
    /// Keyframes (at least 1), unevenly spaced.
    pub keys: u32,
    /// The shape of every mesh, or None for a mix of all six.
    pub shape: Option<Shape>,
    /// Links per arm below its base (the depth of the tree is one more).
    pub links: usize,
}

impl Default for Spec {
    fn default() -> Self {
        Spec {
            nodes: 1000,
            keys: 16,
            shape: None,
            links: 4,
        }
    }
}

/// A small deterministic generator, so every run makes the same scene.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

/// The frames of `keys` keyframes: 0, then gaps of 5 to 15 frames.
pub fn key_frames(keys: u32) -> Vec<u32> {
    let mut frame = 0;
    (0..keys.max(1))
        .map(|k| {
            if k > 0 {
                frame += 5 + (k * 7) % 11;
            }
            frame
        })
        .collect()
}

/// A scene as `spec` says, with a camera that sees all of it.
pub fn grid(spec: &Spec) -> Document {
    let n = spec.nodes.max(1);
    let per_arm = spec.links + 1;
    let arms = n.div_ceil(per_arm);
    let side = (arms as f32).sqrt().ceil() as usize;
    let spacing = 2.5;
    let mut rng = Lcg(0x5eed ^ n as u64);
    let mut scene = Scene::new();
    let mut homes: Vec<Transform> = Vec::with_capacity(n);
    // A mix cycles through the shapes, and the shaders once per round of shapes.
    let mut count = 0usize;
    let mut mesh = |only: Option<Shape>| -> Option<Mesh> {
        let (shape, shader) = match only {
            Some(s) => (s, Shader::Lambert),
            None => (
                Shape::ALL[count % Shape::ALL.len()],
                Shader::ALL[count / Shape::ALL.len() % Shader::ALL.len()],
            ),
        };
        count += 1;
        Some(Mesh {
            shape: shape.into(),
            material: Material::new(shader),
        })
    };
    'arms: for a in 0..arms {
        let (gx, gz) = ((a % side) as f32, (a / side) as f32);
        let center = (side as f32 - 1.0) * 0.5;
        let base = scene
            .add(&format!("arm{a}"), None, mesh(spec.shape))
            .expect("fresh names in depth-first order");
        homes.push(Transform {
            translation: Vec3::new((gx - center) * spacing, 0.3, (gz - center) * spacing),
            rotation_deg: Vec3::new(0.0, rng.range(-180.0, 180.0), 0.0),
            scale: Vec3::splat(0.3),
        });
        let mut parent = base;
        for l in 0..spec.links {
            if scene.len() == n {
                break 'arms;
            }
            parent = scene
                .add(&format!("arm{a}.link{l}"), Some(parent), mesh(spec.shape))
                .expect("fresh names in depth-first order");
            homes.push(Transform {
                translation: Vec3::new(0.0, 2.2, 0.0),
                rotation_deg: Vec3::new(0.0, 0.0, rng.range(-30.0, 30.0)),
                scale: Vec3::splat(0.8),
            });
        }
        if scene.len() == n {
            break;
        }
    }
    let frames = key_frames(spec.keys);
    let wobble = |rng: &mut Lcg, home: &Transform| Transform {
        translation: home.translation + Vec3::new(0.0, rng.range(-0.2, 0.2), 0.0),
        rotation_deg: home.rotation_deg
            + Vec3::new(
                rng.range(-25.0, 25.0),
                rng.range(-40.0, 40.0),
                rng.range(-25.0, 25.0),
            ),
        scale: home.scale,
    };
    let mut timeline = Timeline::new(scene, homes.clone()).expect("one transform per node");
    for &f in &frames[1..] {
        let key = homes.iter().map(|h| wobble(&mut rng, h)).collect();
        timeline
            .set_keyframe(f, key)
            .expect("one transform per node");
    }
    let extent = side as f32 * spacing * 0.5 + 2.0;
    let camera = CameraSpec {
        eye: [extent * 0.9, extent * 1.1, extent * 1.6],
        target: [0.0, 1.0, 0.0],
        fov_deg: 45.0,
    };
    framed(timeline, camera, [extent, extent * 2.0, extent])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_the_nodes_keys_and_depth_asked_for() {
        for nodes in [1, 7, 1000] {
            let d = grid(&Spec {
                nodes,
                ..Spec::default()
            });
            let tl = &d.timeline;
            assert_eq!(tl.scene().len(), nodes);
            assert_eq!(tl.frames(), &key_frames(16)[..]);
            let depth = (0..nodes).map(|i| tl.scene().depth(i)).max().unwrap();
            assert_eq!(depth, 4.min(nodes - 1));
        }
        let spheres = grid(&Spec {
            nodes: 50,
            shape: Some(Shape::Sphere),
            ..Spec::default()
        });
        assert!(
            spheres
                .timeline
                .scene()
                .nodes()
                .iter()
                .all(|n| n.mesh.unwrap().shape == Shape::Sphere.into())
        );
        // uneven spacing
        let f = key_frames(6);
        let gaps: Vec<u32> = f.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(gaps.windows(2).any(|g| g[0] != g[1]), "{gaps:?}");
    }
}
