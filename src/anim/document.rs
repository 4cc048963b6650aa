//! The document: what a keyframe file holds and what the editor changes
//! through undoable edits. Formats (`file.rs` for our JSON, later glTF) read
//! and write it; nothing here knows about files.

pub use super::clips::{Clip, ClipError, Clips};
use super::scene::{Mesh, Scene, Transform};
use super::stage_spec::{CameraSpec, LightSpec, SkySpec};
use super::timeline::{DEFAULT_FPS, Timeline, TimelineError};
use crate::common::material::{Material, Shader, Shape};

/// The hierarchy with its meshes, the keyframes, and the stage settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub timeline: Timeline,
    /// A still camera. Where the timeline keys the camera, that wins and
    /// this is None.
    pub camera: Option<CameraSpec>,
    pub light: Option<LightSpec>,
    /// None: the default sky.
    pub sky: Option<SkySpec>,
    /// Other animations of the same scene; the timeline plays one of them.
    pub clips: Clips,
}

/// A document of this timeline alone: no camera, light or sky of its own
/// (each is framed to the scene, as for any file that sets none) and no
/// other clips.
impl From<Timeline> for Document {
    fn from(timeline: Timeline) -> Document {
        Document {
            timeline,
            camera: None,
            light: None,
            sky: None,
            clips: Clips::default(),
        }
    }
}

impl Document {
    /// What File > New starts from: one cube at the origin, keyed at frame 0,
    /// five seconds at the default frame rate; camera, light and sky framed
    /// to the scene as for any file that sets none.
    pub fn new_scene() -> Document {
        let mut scene = Scene::new();
        let mesh = Mesh {
            shape: Shape::Cube.into(),
            material: Material::new(Shader::Lambert),
        };
        scene
            .add("cube", None, Some(mesh))
            .expect("one named node is a valid scene");
        let mut timeline = Timeline::new(scene, vec![Transform::default()])
            .expect("frame 0 of one node is a valid timeline");
        timeline.set_length(5 * DEFAULT_FPS as u32);
        Document::from(timeline)
    }

    /// Renames node `node`: in the scene, and in the keys of the clips the
    /// timeline does not play (they hold their keys by node name).
    pub fn rename_node(&mut self, node: usize, name: &str) -> Result<(), TimelineError> {
        let old = self.timeline.scene().nodes()[node].name.clone();
        self.timeline.rename(node, name)?;
        for clip in &mut self.clips.all {
            for (_, keys) in &mut clip.keys {
                for (n, _) in keys.iter_mut().filter(|(n, _)| *n == old) {
                    *n = name.to_string();
                }
            }
            for (_, n, _) in clip.shapes.iter_mut().filter(|(_, n, _)| *n == old) {
                *n = name.to_string();
            }
            for (_, n, _) in clip.weights.iter_mut().filter(|(_, n, _)| *n == old) {
                *n = name.to_string();
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::curve::KeyShape;

    #[test]
    fn a_rename_renames_the_node_in_every_part_of_the_other_clips_only() {
        let mut doc = Document::demo();
        let names: Vec<String> = doc
            .timeline
            .scene()
            .nodes()
            .iter()
            .map(|n| n.name.clone())
            .collect();
        let (a, b) = (names[0].clone(), names[1].clone());
        let shape = KeyShape {
            tension: 0.5,
            ..KeyShape::DEFAULT
        };
        let other = Clip {
            name: "other".into(),
            fps: 24.0,
            length: 20,
            keys: vec![(
                0,
                vec![
                    (a.clone(), Transform::default()),
                    (b.clone(), Transform::default()),
                ],
            )],
            shapes: vec![(0, a.clone(), shape), (0, b.clone(), shape)],
            weights: vec![(0, a.clone(), vec![0.5]), (0, b.clone(), vec![0.25])],
        };
        doc.clips = Clips {
            active: 0,
            all: vec![Clip::of("main", &doc.timeline), other],
        };
        doc.rename_node(0, "renamed").unwrap();
        assert_eq!(doc.timeline.scene().nodes()[0].name, "renamed");
        let clip = &doc.clips.all[1];
        let key_names: Vec<&str> = clip.keys[0].1.iter().map(|k| k.0.as_str()).collect();
        assert_eq!(key_names, ["renamed", b.as_str()]);
        let shape_names: Vec<&str> = clip.shapes.iter().map(|s| s.1.as_str()).collect();
        assert_eq!(shape_names, ["renamed", b.as_str()]);
        let weight_names: Vec<&str> = clip.weights.iter().map(|w| w.1.as_str()).collect();
        assert_eq!(weight_names, ["renamed", b.as_str()]);
    }
}
