//! What a document sets of its stage: the camera, the light and the sky.
//! Plain values, shared by the document, the timeline (keyed cameras) and
//! the overrides of an unkeyed camera edit.

use serde::{Deserialize, Serialize};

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
