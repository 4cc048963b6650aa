//! The document: what a keyframe file holds and what the editor changes
//! through undoable edits. Formats (`file.rs` for our JSON, later glTF) read
//! and write it; nothing here knows about files.

use super::curve::KeyShape;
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

/// One of a document's animations of the same scene: a walk, an idle. The
/// timeline plays one clip; the others wait here with their keys by node
/// name, so tree edits between switches lose nothing but deleted nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    pub name: String,
    pub fps: f32,
    pub length: u32,
    /// (frame, node name and transform), frames increasing, frame 0 first;
    /// a key names the nodes keyed there (frame 0's: every node).
    pub keys: Vec<(u32, Vec<(String, Transform)>)>,
    /// The keys whose shape is not the default: (frame, node name, shape).
    pub shapes: Vec<(u32, String, KeyShape)>,
    /// The keys of nodes with morph targets: (frame, node name, weights).
    pub weights: Vec<(u32, String, Vec<f32>)>,
}

/// A document's clips: their names in order, which the timeline plays, and
/// the keys of the others (the played one's slot is empty: the timeline
/// holds it). No clips: a document of one unnamed animation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Clips {
    pub active: usize,
    pub all: Vec<Clip>,
}

/// Why a clip could not be played.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("no clip `{wanted}`; the file has {}", if .available.is_empty() { "no clips".to_string() } else { .available.join(", ") })]
    NoClip {
        wanted: String,
        available: Vec<String>,
    },
    #[error("the camera is animated; clips hold node keys only (make the camera still first)")]
    CameraKeyed,
    #[error("clip `{clip}`: {source}")]
    Timeline { clip: String, source: TimelineError },
}

impl Clip {
    /// The keys the timeline holds, by node name.
    pub fn of(name: &str, tl: &Timeline) -> Clip {
        let names: Vec<&str> = tl.scene().nodes().iter().map(|n| n.name.as_str()).collect();
        Clip {
            name: name.to_string(),
            fps: tl.fps(),
            length: tl.length(),
            keys: tl
                .frames()
                .iter()
                .map(|&f| {
                    let key = tl.keyframe(f).expect("listed frame");
                    (
                        f,
                        names
                            .iter()
                            .enumerate()
                            .filter_map(|(i, n)| key.transform(i).map(|t| (n.to_string(), *t)))
                            .collect(),
                    )
                })
                .collect(),
            shapes: tl
                .frames()
                .iter()
                .flat_map(|&f| {
                    let key = tl.keyframe(f).expect("listed frame");
                    names.iter().enumerate().filter_map(move |(i, n)| {
                        let s = key.shape(i);
                        (!s.is_default()).then(|| (f, n.to_string(), s))
                    })
                })
                .collect(),
            weights: tl
                .frames()
                .iter()
                .flat_map(|&f| {
                    let key = tl.keyframe(f).expect("listed frame");
                    names.iter().enumerate().filter_map(move |(i, n)| {
                        let w = key.weights(i);
                        (!w.is_empty()).then(|| (f, n.to_string(), w.to_vec()))
                    })
                })
                .collect(),
        }
    }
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

    /// The clips' names, in order (none for a document of one animation).
    pub fn clip_names(&self) -> Vec<String> {
        self.clips.all.iter().map(|c| c.name.clone()).collect()
    }

    /// The clip the timeline plays, by name.
    pub fn active_clip(&self) -> Option<&str> {
        self.clips
            .all
            .get(self.clips.active)
            .map(|c| c.name.as_str())
    }

    /// Plays clip `name`: the timeline's keys go back to their clip, and the
    /// named clip's keys come into the timeline (a node its frame 0 does not
    /// name keeps the timeline's frame-0 transform there; a later key keys
    /// the nodes it names; names the scene lost are dropped). The scene,
    /// tangents and rotation curve stay.
    pub fn play_clip(&mut self, name: &str) -> Result<(), ClipError> {
        let Some(want) = self.clips.all.iter().position(|c| c.name == name) else {
            return Err(ClipError::NoClip {
                wanted: name.to_string(),
                available: self.clip_names(),
            });
        };
        if want == self.clips.active {
            return Ok(());
        }
        if self.timeline.camera_keyed() {
            return Err(ClipError::CameraKeyed);
        }
        let clip = self.clips.all[want].clone();
        let fail = |source| ClipError::Timeline {
            clip: clip.name.clone(),
            source,
        };
        let scene = self.timeline.scene().clone();
        let named = |named: &[(String, Transform)]| -> Vec<(usize, Transform)> {
            named
                .iter()
                .filter_map(|(n, t)| Some((scene.index_of(n)?, *t)))
                .collect()
        };
        let mut keys = clip.keys.iter();
        let mut first = self.timeline.rest().to_vec();
        if let Some((_, k)) = keys.next() {
            for (i, t) in named(k) {
                first[i] = t;
            }
        }
        let mut tl = Timeline::new(scene.clone(), first).map_err(fail)?;
        tl.set_fps(clip.fps).map_err(fail)?;
        tl.set_tangents(self.timeline.tangents());
        tl.set_rotation_curve(self.timeline.rotation_curve());
        for (f, k) in keys {
            tl.key_nodes(*f, &named(k)).map_err(fail)?;
        }
        for (f, n, shape) in &clip.shapes {
            if let Some(i) = scene.index_of(n) {
                tl.set_key_shape(*f, i, *shape).map_err(fail)?;
            }
        }
        for (f, n, weights) in &clip.weights {
            // A node whose mesh changed its targets since keeps its own.
            if let Some(i) = scene.index_of(n)
                && scene
                    .morph_of(i)
                    .is_some_and(|m| m.targets.len() == weights.len())
            {
                tl.key_weights(*f, i, weights).map_err(fail)?;
            }
        }
        tl.set_length(clip.length);
        let old = std::mem::replace(&mut self.timeline, tl);
        let leaving = self.clips.active;
        self.clips.all[leaving] = Clip::of(&self.clips.all[leaving].name, &old);
        // The played clip's slot holds only its name: the timeline has the rest.
        self.clips.all[want].keys.clear();
        self.clips.all[want].shapes.clear();
        self.clips.all[want].weights.clear();
        self.clips.all[want].length = 0;
        self.clips.active = want;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::fixtures::{moved, timeline};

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

    #[test]
    fn clips_keep_their_weights_through_switches_and_renames() {
        use crate::anim::document::{Clip, Clips, Document};
        let mut walk = timeline();
        walk.key_nodes(10, &[(0, moved(1.0))]).unwrap();
        walk.key_weights(10, 0, &[1.0, 0.5]).unwrap();
        let mut idle = timeline();
        idle.key_weights(0, 0, &[0.0, 1.0]).unwrap();
        idle.key_nodes(6, &[(0, moved(2.0))]).unwrap();
        idle.key_weights(6, 0, &[0.75, 0.0]).unwrap();
        let idle_clip = Clip::of("idle", &idle);
        assert_eq!(
            idle_clip.weights,
            [
                (0, "sheet".to_string(), vec![0.0, 1.0]),
                (6, "sheet".to_string(), vec![0.75, 0.0])
            ]
        );
        let mut doc = Document {
            timeline: walk.clone(),
            camera: None,
            light: None,
            sky: None,
            clips: Clips {
                active: 0,
                all: vec![Clip::of("walk", &walk), idle_clip],
            },
        };
        doc.clips.all[0].weights.clear();
        doc.play_clip("idle").unwrap();
        assert_eq!(doc.timeline.keyframe(0).unwrap().weights(0), &[0.0, 1.0]);
        assert_eq!(doc.timeline.keyframe(6).unwrap().weights(0), &[0.75, 0.0]);
        assert!(
            doc.clips.all[1].weights.is_empty(),
            "the played clip's slot is empty"
        );
        assert_eq!(
            doc.clips.all[0].weights.len(),
            2,
            "walk's went back to its clip"
        );
        doc.rename_node(0, "cloth").unwrap();
        assert!(doc.clips.all[0].weights.iter().all(|w| w.1 == "cloth"));
        doc.play_clip("walk").unwrap();
        assert_eq!(doc.timeline.keyframe(10).unwrap().weights(0), &[1.0, 0.5]);
        assert_eq!(doc.timeline.keyframe(0).unwrap().weights(0), &[0.25, 0.0]);
    }
}
