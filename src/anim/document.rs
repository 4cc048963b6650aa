//! The document: what a keyframe file holds and what the editor changes
//! through undoable edits. Formats (`file.rs` for our JSON, later glTF) read
//! and write it; nothing here knows about files.

pub use super::clips::{Clip, ClipError, Clips};
use super::curve::Interpolation;
use super::scene::{Mesh, Scene, Transform};
use super::stage_spec::{CameraSpec, LightSpec, SkySpec};
use super::strips::{STRIPS_CLIP, Sequence, Strip, StripError};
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
    /// The strip track: clips in sequence, baked into clip [`STRIPS_CLIP`]
    /// whenever they change; empty for none.
    pub strips: Vec<Strip>,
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
            strips: Vec::new(),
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
        self.clips.names()
    }

    /// How many frames clip `name` plays (the timeline's, for the one it
    /// plays); None for no such clip.
    pub fn clip_length(&self, name: &str) -> Option<u32> {
        let i = self.clips.all.iter().position(|c| c.name == name)?;
        Some(if i == self.clips.active {
            self.timeline.length()
        } else {
            self.clips.all[i].length
        })
    }

    /// The clip the timeline plays, by name.
    pub fn active_clip(&self) -> Option<&str> {
        self.clips.playing()
    }

    /// Plays clip `name` ([`Clips::play`]).
    pub fn play_clip(&mut self, name: &str) -> Result<(), ClipError> {
        self.clips.play(&mut self.timeline, name)
    }

    /// Makes clip `name` and plays it ([`Clips::make`]).
    pub fn new_clip(&mut self, name: &str, copy: bool) -> Result<(), ClipError> {
        self.clips.make(&mut self.timeline, name, copy)
    }

    /// The strip track is `strips`, of this document's clips: baked
    /// ([`Sequence::bake`], clips played as `mode` plays them) into clip
    /// [`STRIPS_CLIP`] (made, or replaced), which plays. No strips: no
    /// track (the clip it baked into stays a clip).
    pub fn set_strips(
        &mut self,
        strips: Vec<Strip>,
        mode: Interpolation,
    ) -> Result<(), StripError> {
        if !strips.is_empty() {
            let baked = Sequence::new(&self.timeline, &self.clips, strips.clone())?.bake(mode)?;
            self.clips.put(&mut self.timeline, STRIPS_CLIP, &baked)?;
        }
        self.strips = strips;
        Ok(())
    }

    /// Renames clip `from` to `to` ([`Clips::rename`]), in the strips too.
    pub fn rename_clip(&mut self, from: &str, to: &str) -> Result<(), ClipError> {
        self.clips.rename(from, to)?;
        for s in self.strips.iter_mut().filter(|s| s.clip == from) {
            s.clip = to.to_string();
        }
        Ok(())
    }

    /// Deletes clip `name` ([`Clips::delete`]); not one a strip plays.
    pub fn delete_clip(&mut self, name: &str) -> Result<(), ClipError> {
        if let Some(s) = self.strips.iter().find(|s| s.clip == name) {
            return Err(ClipError::InStrips {
                clip: name.to_string(),
                start: s.start,
            });
        }
        self.clips.delete(&mut self.timeline, name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::clips::FIRST_CLIP;
    use crate::anim::curve::KeyShape;
    use crate::anim::fixtures::{moved, timeline, two_clips};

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
            strips: Vec::new(),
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

    #[test]
    fn a_new_clip_makes_the_one_animation_a_clip_and_plays_empty_or_a_copy() {
        let mut doc = Document::demo();
        let before = doc.timeline.clone();
        let frames = before.frames();
        assert!(frames.len() > 2);
        doc.new_clip("wave", false).unwrap();
        assert_eq!(doc.clip_names(), [FIRST_CLIP, "wave"]);
        assert_eq!(doc.active_clip(), Some("wave"));
        // Empty: frame 0's pose only, as long and as fast.
        assert_eq!(doc.timeline.frames(), [0]);
        assert_eq!(doc.timeline.rest(), before.rest());
        assert_eq!(doc.timeline.length(), before.length());
        assert_eq!(doc.timeline.fps(), before.fps());
        // A copy of the one playing ("wave"), then back to the first.
        doc.timeline
            .key_nodes(7, &[(0, Transform::default())])
            .unwrap();
        doc.new_clip("wave 2", true).unwrap();
        assert_eq!(doc.timeline.frames(), [0, 7]);
        doc.play_clip(FIRST_CLIP).unwrap();
        assert_eq!(doc.timeline.frames(), frames);
        assert_eq!(doc.timeline, before);
        // A first clip named as the new one would be is numbered.
        let mut other = Document::demo();
        other.new_clip(FIRST_CLIP, true).unwrap();
        assert_eq!(other.clip_names(), ["Action.001", FIRST_CLIP]);
    }

    #[test]
    fn an_empty_clip_keeps_frame_0s_morph_weights() {
        let mut tl = timeline();
        tl.key_weights(0, 0, &[0.25, 0.5]).unwrap();
        tl.key_nodes(6, &[(0, moved(2.0))]).unwrap();
        tl.key_weights(6, 0, &[1.0, 0.0]).unwrap();
        let mut doc = Document::from(tl);
        doc.new_clip("still", false).unwrap();
        assert_eq!(doc.timeline.frames(), [0]);
        assert_eq!(doc.timeline.keyframe(0).unwrap().weights(0), &[0.25, 0.5]);
        // Only the node with targets has weights.
        let clip = Clip::of("x", &doc.timeline);
        assert_eq!(clip.weights, [(0, "sheet".to_string(), vec![0.25, 0.5])]);
    }

    #[test]
    fn clip_names_are_unique_and_not_empty() {
        let mut doc = Document::demo();
        doc.new_clip("a", false).unwrap();
        for bad in ["", "  "] {
            assert_eq!(doc.new_clip(bad, false), Err(ClipError::EmptyName));
            assert_eq!(doc.rename_clip("a", bad), Err(ClipError::EmptyName));
        }
        assert_eq!(
            doc.new_clip("a", true),
            Err(ClipError::NameTaken("a".into()))
        );
        assert_eq!(
            doc.rename_clip(FIRST_CLIP, "a"),
            Err(ClipError::NameTaken("a".into()))
        );
        assert_eq!(doc.rename_clip("a", "a"), Ok(()));
        doc.rename_clip("a", "b").unwrap();
        assert_eq!(doc.clip_names(), [FIRST_CLIP, "b"]);
        assert_eq!(doc.active_clip(), Some("b"));
        assert!(matches!(
            doc.rename_clip("zz", "c"),
            Err(ClipError::NoClip { .. })
        ));
        assert_eq!(
            ClipError::NameTaken("a".into()).to_string(),
            "there is a clip `a` already"
        );
    }

    #[test]
    fn deleting_the_playing_clip_plays_its_neighbour_and_the_last_clip_stays() {
        let mut doc = Document::demo();
        let first = doc.timeline.clone();
        doc.new_clip("b", false).unwrap();
        doc.new_clip("c", true).unwrap();
        doc.timeline
            .key_nodes(5, &[(0, Transform::default())])
            .unwrap();
        // c plays; deleting b keeps c playing, at its new place.
        doc.delete_clip("b").unwrap();
        assert_eq!(doc.clip_names(), [FIRST_CLIP, "c"]);
        assert_eq!(doc.active_clip(), Some("c"));
        assert_eq!(doc.timeline.frames(), [0, 5]);
        // Deleting the last one, playing, plays the one before.
        doc.delete_clip("c").unwrap();
        assert_eq!(doc.active_clip(), Some(FIRST_CLIP));
        assert_eq!(doc.timeline, first);
        assert_eq!(
            doc.delete_clip(FIRST_CLIP),
            Err(ClipError::LastClip(FIRST_CLIP.into()))
        );
        // Deleting the first, playing, plays the one after.
        doc.new_clip("d", false).unwrap();
        doc.play_clip(FIRST_CLIP).unwrap();
        doc.delete_clip(FIRST_CLIP).unwrap();
        assert_eq!(doc.clip_names(), ["d"]);
        assert_eq!((doc.active_clip(), doc.clips.active), (Some("d"), 0));
        assert_eq!(doc.timeline.frames(), [0]);
    }

    /// Two clips ([`two_clips`]) as a document, `b` playing.
    fn two_clip_doc() -> Document {
        let (timeline, clips) = two_clips();
        Document {
            clips,
            ..Document::from(timeline)
        }
    }

    fn strips(spec: &str) -> Vec<Strip> {
        crate::anim::strips::parse_strips(spec).unwrap()
    }

    #[test]
    fn strips_bake_into_a_clip_that_plays_and_is_replaced_when_they_change() {
        let mut doc = two_clip_doc();
        let baked = Sequence::new(&doc.timeline, &doc.clips, strips("a@0,b@20+10"))
            .unwrap()
            .bake(Interpolation::Linear)
            .unwrap();
        doc.set_strips(strips("a@0,b@20+10"), Interpolation::Linear)
            .unwrap();
        assert_eq!(doc.clip_names(), ["a", "b", STRIPS_CLIP]);
        assert_eq!(doc.active_clip(), Some(STRIPS_CLIP));
        assert_eq!(doc.timeline, baked);
        // Baked again (while another clip plays, then while it plays
        // itself): replaced, not added.
        doc.play_clip("a").unwrap();
        doc.set_strips(strips("b@0,a@3+2"), Interpolation::Linear)
            .unwrap();
        assert_eq!(doc.clip_names(), ["a", "b", STRIPS_CLIP]);
        assert_eq!(doc.timeline.length(), 13);
        doc.set_strips(strips("b@0"), Interpolation::Linear)
            .unwrap();
        assert_eq!(doc.clip_names(), ["a", "b", STRIPS_CLIP]);
        assert_eq!(doc.timeline.length(), 5);
        assert_eq!(
            doc.timeline.sample(0, Interpolation::Linear)[crate::anim::fixtures::CUBE]
                .translation
                .x,
            100.0
        );
    }

    #[test]
    fn the_track_follows_its_clips_renames_and_keeps_the_clips_it_plays() {
        let mut doc = two_clip_doc();
        doc.set_strips(strips("a@0,b@20+10"), Interpolation::Linear)
            .unwrap();
        doc.rename_clip("b", "run").unwrap();
        assert_eq!(doc.strips, strips("a@0,run@20+10"));
        assert_eq!(
            doc.delete_clip("run"),
            Err(ClipError::InStrips {
                clip: "run".into(),
                start: 20
            })
        );
        assert_eq!(
            doc.delete_clip("run").unwrap_err().to_string(),
            "clip `run` plays in the strip track (from frame 20): delete its strips first"
        );
        // The bake is a clip: deleted, the track stays, baked again on its
        // next change.
        doc.delete_clip(STRIPS_CLIP).unwrap();
        assert_eq!(doc.strips.len(), 2);
        let before = doc.clone();
        assert!(
            doc.set_strips(strips("a@0+1"), Interpolation::Linear)
                .is_err()
        );
        assert_eq!(doc, before, "nothing changes when the strips cannot play");
        doc.set_strips(Vec::new(), Interpolation::Linear).unwrap();
        assert!(doc.strips.is_empty());
        assert_eq!(doc.clip_names(), before.clip_names());
        doc.delete_clip("run").unwrap();
    }
}
