//! The sky and the endless floor (glsl/sky.frag): a full-screen triangle
//! drawn inside the scene pass after the meshes, at the far plane with a
//! LESS_OR_EQUAL depth test, so it shades only the pixels no mesh covers.

use super::Recorder;

/// Records the sky into the scene pass's rendering.
pub fn record(r: &Recorder) {
    r.fullscreen(r.pipelines.sky);
}
