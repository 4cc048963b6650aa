//! The document: what a keyframe file holds and what the editor changes
//! through undoable edits. Formats (`file.rs` for our JSON, later glTF) read
//! and write it; nothing here knows about files.

use serde::{Deserialize, Serialize};

use super::scene::Transform;
use super::timeline::{Timeline, TimelineError};

/// A camera set in the document; without one the scene's bounds are framed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a camera: { \"eye\": [x, y, z], \"target\": [x, y, z], \"fov_deg\": 40 }"
)]
pub struct CameraSpec {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    #[serde(default = "default_fov")]
    pub fov_deg: f32,
}

fn default_fov() -> f32 {
    40.0
}

impl CameraSpec {
    /// The field of view a camera may have, in degrees (exclusive).
    pub const MIN_FOV: f32 = 1.0;
    pub const MAX_FOV: f32 = 170.0;

    /// What makes it a camera: finite numbers, an eye apart from the target,
    /// a field of view in (1°, 170°).
    pub fn check(&self) -> Result<(), &'static str> {
        let finite = |v: [f32; 3]| v.iter().all(|x| x.is_finite());
        if !finite(self.eye) || !finite(self.target) {
            return Err("eye and target must be finite numbers");
        }
        if self.eye == self.target {
            return Err("eye and target are the same point");
        }
        if !(self.fov_deg > Self::MIN_FOV && self.fov_deg < Self::MAX_FOV) {
            return Err("fov_deg is outside (1, 170)");
        }
        Ok(())
    }
}

/// A point light set in the document; without one it sits above, in front
/// of and to the right of the scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a light: { \"position\": [x, y, z] }"
)]
pub struct LightSpec {
    pub position: [f32; 3],
    /// Linear RGB.
    #[serde(default = "white", skip_serializing_if = "is_white")]
    pub color: [f32; 3],
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub intensity: f32,
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

fn is_white(c: &[f32; 3]) -> bool {
    *c == [1.0; 3]
}

fn one() -> f32 {
    1.0
}

fn is_one(v: &f32) -> bool {
    *v == 1.0
}

/// The background and the ambient light: a gradient sky (linear RGB).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkySpec {
    #[serde(default = "SkySpec::default_zenith")]
    pub zenith: [f32; 3],
    #[serde(default = "SkySpec::default_horizon")]
    pub horizon: [f32; 3],
    #[serde(default = "SkySpec::default_ground")]
    pub ground: [f32; 3],
    /// An endless floor in the ground's colour under the scene's lowest
    /// point, which takes shadows and fades into the horizon.
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub floor: bool,
}

fn yes() -> bool {
    true
}

fn is_yes(v: &bool) -> bool {
    *v
}

impl SkySpec {
    fn default_zenith() -> [f32; 3] {
        [0.16, 0.3, 0.62]
    }

    fn default_horizon() -> [f32; 3] {
        [0.58, 0.64, 0.72]
    }

    fn default_ground() -> [f32; 3] {
        [0.2, 0.18, 0.16]
    }
}

impl Default for SkySpec {
    /// A clear day's blue over a pale horizon, warm grey ground.
    fn default() -> Self {
        SkySpec {
            zenith: SkySpec::default_zenith(),
            horizon: SkySpec::default_horizon(),
            ground: SkySpec::default_ground(),
            floor: true,
        }
    }
}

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
    /// (frame, node name and transform), frames increasing, frame 0 first.
    pub keys: Vec<(u32, Vec<(String, Transform)>)>,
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
                    let t = tl.keyframe(f).expect("listed frame").transforms();
                    (
                        f,
                        names
                            .iter()
                            .map(|n| n.to_string())
                            .zip(t.iter().copied())
                            .collect(),
                    )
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
    /// named clip's keys come into the timeline (a node it does not name
    /// keeps its frame-0 transform; names it has that the scene lost are
    /// dropped). The scene, tangents and rotation curve stay.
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
        let rest = self
            .timeline
            .keyframe(0)
            .expect("frame 0")
            .transforms()
            .to_vec();
        let pose = |named: &[(String, Transform)]| {
            let mut t = rest.clone();
            for (n, tr) in named {
                if let Some(i) = scene.index_of(n) {
                    t[i] = *tr;
                }
            }
            t
        };
        let mut keys = clip.keys.iter();
        let first = keys.next().map_or_else(|| rest.clone(), |(_, k)| pose(k));
        let mut tl = Timeline::new(scene.clone(), first).map_err(fail)?;
        tl.set_fps(clip.fps).map_err(fail)?;
        tl.set_tangents(self.timeline.tangents());
        tl.set_rotation_curve(self.timeline.rotation_curve());
        for (f, k) in keys {
            tl.set_keyframe(*f, pose(k)).map_err(fail)?;
        }
        tl.set_length(clip.length);
        let old = std::mem::replace(&mut self.timeline, tl);
        let leaving = self.clips.active;
        self.clips.all[leaving] = Clip {
            keys: Clip::of(&self.clips.all[leaving].name, &old).keys,
            fps: old.fps(),
            length: old.length(),
            name: self.clips.all[leaving].name.clone(),
        };
        // The played clip's slot holds only its name: the timeline has the rest.
        self.clips.all[want].keys.clear();
        self.clips.all[want].length = 0;
        self.clips.active = want;
        Ok(())
    }
}
