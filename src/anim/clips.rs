//! A document's clips: its animations of the same scene (a walk, an idle),
//! one played by the timeline, the others kept by node name; playing
//! another, and making, renaming and deleting them.

use super::curve::KeyShape;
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
    #[error("clip `{clip}` plays in the strip track (from frame {start}): delete its strips first")]
    InStrips { clip: String, start: u32 },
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

impl Clips {
    /// The clips' names, in order (none for a document of one animation).
    pub fn names(&self) -> Vec<String> {
        self.all.iter().map(|c| c.name.clone()).collect()
    }

    /// The clip the timeline plays, by name.
    pub fn playing(&self) -> Option<&str> {
        self.all.get(self.active).map(|c| c.name.as_str())
    }

    /// Plays clip `name`: the timeline's keys go back to their clip, and the
    /// named clip's keys come into the timeline (a node its frame 0 does not
    /// name keeps the timeline's frame-0 transform there; a later key keys
    /// the nodes it names; names the scene lost are dropped). The scene,
    /// tangents and rotation curve stay.
    pub fn play(&mut self, timeline: &mut Timeline, name: &str) -> Result<(), ClipError> {
        let Some(want) = self.all.iter().position(|c| c.name == name) else {
            return Err(ClipError::NoClip {
                wanted: name.to_string(),
                available: self.names(),
            });
        };
        if want == self.active {
            return Ok(());
        }
        if timeline.camera_keyed() {
            return Err(ClipError::CameraKeyed);
        }
        let clip = self.all[want].clone();
        let fail = |source| ClipError::Timeline {
            clip: clip.name.clone(),
            source,
        };
        let scene = timeline.scene().clone();
        let named = |named: &[(String, Transform)]| -> Vec<(usize, Transform)> {
            named
                .iter()
                .filter_map(|(n, t)| Some((scene.index_of(n)?, *t)))
                .collect()
        };
        let mut keys = clip.keys.iter();
        let mut first = timeline.rest().to_vec();
        if let Some((_, k)) = keys.next() {
            for (i, t) in named(k) {
                first[i] = t;
            }
        }
        let mut tl = Timeline::new(scene.clone(), first).map_err(fail)?;
        tl.set_fps(clip.fps).map_err(fail)?;
        tl.set_tangents(timeline.tangents());
        tl.set_rotation_curve(timeline.rotation_curve());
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
        let old = std::mem::replace(timeline, tl);
        let leaving = self.active;
        self.all[leaving] = Clip::of(&self.all[leaving].name, &old);
        // The played clip's slot holds only its name: the timeline has the rest.
        self.all[want].keys.clear();
        self.all[want].shapes.clear();
        self.all[want].weights.clear();
        self.all[want].length = 0;
        self.active = want;
        Ok(())
    }

    /// Makes clip `name` and plays it: a copy of the clip playing (`copy`),
    /// or an empty one (the pose of the playing clip's frame 0, keyed there
    /// only, as long and as fast). A document of one animation first makes
    /// that animation a clip, named [`FIRST_CLIP`] (or `Action.001`, ...,
    /// where `name` is that).
    pub fn make(
        &mut self,
        timeline: &mut Timeline,
        name: &str,
        copy: bool,
    ) -> Result<(), ClipError> {
        self.check_new_name(name)?;
        if timeline.camera_keyed() {
            return Err(ClipError::CameraKeyed);
        }
        if self.all.is_empty() {
            let first = if name == FIRST_CLIP {
                format!("{FIRST_CLIP}.001")
            } else {
                FIRST_CLIP.to_string()
            };
            *self = Clips {
                active: 0,
                all: vec![Clip::of(&first, timeline)],
            };
            // The played clip's slot holds only its name.
            let only = &mut self.all[0];
            only.keys.clear();
            only.shapes.clear();
            only.weights.clear();
            only.length = 0;
        }
        let tl = &*timeline;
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
        self.all.push(clip);
        self.play(timeline, name)
    }

    /// Puts `keys` (a timeline of the same scene) in clip `name`, made
    /// where there is none and replaced where there is, and plays it.
    pub fn put(
        &mut self,
        timeline: &mut Timeline,
        name: &str,
        keys: &Timeline,
    ) -> Result<(), ClipError> {
        match self.all.iter().position(|c| c.name == name) {
            Some(i) if i == self.active => *timeline = keys.clone(),
            Some(i) => {
                self.all[i] = Clip::of(name, keys);
                self.play(timeline, name)?;
            }
            None => {
                self.make(timeline, name, false)?;
                *timeline = keys.clone();
            }
        }
        Ok(())
    }

    /// Renames clip `from` to `to` (a name no other clip has).
    pub fn rename(&mut self, from: &str, to: &str) -> Result<(), ClipError> {
        let i = self.clip_index(from)?;
        if from == to {
            return Ok(());
        }
        self.check_new_name(to)?;
        self.all[i].name = to.to_string();
        Ok(())
    }

    /// Deletes clip `name`; where it is the one playing, the clip after it
    /// plays (or the one before, for the last). The last clip of a document
    /// stays: a document has an animation.
    pub fn delete(&mut self, timeline: &mut Timeline, name: &str) -> Result<(), ClipError> {
        let i = self.clip_index(name)?;
        if self.all.len() == 1 {
            return Err(ClipError::LastClip(name.to_string()));
        }
        if i == self.active {
            let next = if i + 1 < self.all.len() { i + 1 } else { i - 1 };
            let next = self.all[next].name.clone();
            self.play(timeline, &next)?;
        }
        self.all.remove(i);
        if self.active > i {
            self.active -= 1;
        }
        Ok(())
    }

    fn clip_index(&self, name: &str) -> Result<usize, ClipError> {
        self.all
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| ClipError::NoClip {
                wanted: name.to_string(),
                available: self.names(),
            })
    }

    /// A clip's new name: not empty, and no other clip's.
    fn check_new_name(&self, name: &str) -> Result<(), ClipError> {
        if name.trim().is_empty() {
            return Err(ClipError::EmptyName);
        }
        if self.all.iter().any(|c| c.name == name) {
            return Err(ClipError::NameTaken(name.to_string()));
        }
        Ok(())
    }
}
