//! A document's clips: its animations of the same scene (a walk, an idle),
//! one played by the timeline, the others kept by node name; playing
//! another, and making, renaming and deleting them.

use super::curve::KeyShape;
use super::document::Document;
use super::scene::Transform;
use super::timeline::{Timeline, TimelineError};

/// What the one animation of a document is called once it has others:
/// Blender's name for an action.
pub const FIRST_CLIP: &str = "Action";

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

/// Why a clip could not be played, made, renamed or deleted.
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
    #[error("a clip needs a name")]
    EmptyName,
    #[error("there is a clip `{0}` already")]
    NameTaken(String),
    #[error("`{0}` is the document's only clip: a document keeps one animation")]
    LastClip(String),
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

impl Document {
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

    /// Makes clip `name` and plays it: a copy of the clip playing (`copy`),
    /// or an empty one (the pose of the playing clip's frame 0, keyed there
    /// only, as long and as fast). A document of one animation first makes
    /// that animation a clip, named [`FIRST_CLIP`] (or `Action.001`, ...,
    /// where `name` is that).
    pub fn new_clip(&mut self, name: &str, copy: bool) -> Result<(), ClipError> {
        self.check_new_name(name)?;
        if self.timeline.camera_keyed() {
            return Err(ClipError::CameraKeyed);
        }
        if self.clips.all.is_empty() {
            let first = if name == FIRST_CLIP {
                format!("{FIRST_CLIP}.001")
            } else {
                FIRST_CLIP.to_string()
            };
            self.clips = Clips {
                active: 0,
                all: vec![Clip::of(&first, &self.timeline)],
            };
            // The played clip's slot holds only its name.
            let only = &mut self.clips.all[0];
            only.keys.clear();
            only.shapes.clear();
            only.weights.clear();
            only.length = 0;
        }
        let tl = &self.timeline;
        let clip = if copy {
            Clip::of(name, tl)
        } else {
            let names = tl.scene().nodes().iter().map(|n| n.name.clone());
            Clip {
                name: name.to_string(),
                fps: tl.fps(),
                length: tl.length(),
                keys: vec![(0, names.zip(tl.rest().iter().copied()).collect())],
                shapes: Vec::new(),
                weights: tl
                    .keyframe(0)
                    .map(|k| {
                        tl.scene()
                            .nodes()
                            .iter()
                            .enumerate()
                            .filter(|(i, _)| !k.weights(*i).is_empty())
                            .map(|(i, n)| (0, n.name.clone(), k.weights(i).to_vec()))
                            .collect()
                    })
                    .unwrap_or_default(),
            }
        };
        self.clips.all.push(clip);
        self.play_clip(name)
    }

    /// Renames clip `from` to `to` (a name no other clip has).
    pub fn rename_clip(&mut self, from: &str, to: &str) -> Result<(), ClipError> {
        let i = self.clip_index(from)?;
        if from == to {
            return Ok(());
        }
        self.check_new_name(to)?;
        self.clips.all[i].name = to.to_string();
        Ok(())
    }

    /// Deletes clip `name`; where it is the one playing, the clip after it
    /// plays (or the one before, for the last). The last clip of a document
    /// stays: a document has an animation.
    pub fn delete_clip(&mut self, name: &str) -> Result<(), ClipError> {
        let i = self.clip_index(name)?;
        if self.clips.all.len() == 1 {
            return Err(ClipError::LastClip(name.to_string()));
        }
        if i == self.clips.active {
            let next = if i + 1 < self.clips.all.len() {
                i + 1
            } else {
                i - 1
            };
            let next = self.clips.all[next].name.clone();
            self.play_clip(&next)?;
        }
        self.clips.all.remove(i);
        if self.clips.active > i {
            self.clips.active -= 1;
        }
        Ok(())
    }

    fn clip_index(&self, name: &str) -> Result<usize, ClipError> {
        self.clips
            .all
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| ClipError::NoClip {
                wanted: name.to_string(),
                available: self.clip_names(),
            })
    }

    /// A clip's new name: not empty, and no other clip's.
    fn check_new_name(&self, name: &str) -> Result<(), ClipError> {
        if name.trim().is_empty() {
            return Err(ClipError::EmptyName);
        }
        if self.clips.all.iter().any(|c| c.name == name) {
            return Err(ClipError::NameTaken(name.to_string()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::fixtures::{moved, timeline};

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
}
