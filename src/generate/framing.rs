//! How a generated scene is shown: the camera it is seen through and the
//! white light it is lit by, with no sky and no clips of its own.

use crate::anim::document::Document;
use crate::anim::stage_spec::{CameraSpec, LightSpec};
use crate::anim::timeline::Timeline;

/// `timeline` as a document seen through `camera` and lit by a white light
/// of intensity 1 at `light_at`.
pub(super) fn framed(timeline: Timeline, camera: CameraSpec, light_at: [f32; 3]) -> Document {
    Document {
        timeline,
        camera: Some(camera),
        light: Some(LightSpec {
            position: light_at,
            color: [1.0; 3],
            intensity: 1.0,
        }),
        sky: None,
        clips: Default::default(),
        strips: Vec::new(),
    }
}
