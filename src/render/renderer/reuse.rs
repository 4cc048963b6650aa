//! Frame reuse: what a picture in the targets was drawn from. A frame with
//! the same inputs, into the same targets, would draw the same picture: its
//! HDR picture (and bloom) are still there, and only the tone map runs.

use ash::vk;

use super::Renderer;
use crate::common::frame::{Contents, Fidelity, FrameParams, Settings, Shot};
use crate::render::output::Output;
use crate::render::targets::SceneTargets;

/// What one picture drawn into a set of targets was drawn from: the shot,
/// the shader time, the draws (their contents), the rectangle and fidelity
/// it was drawn at, the settings, and which targets hold it.
#[derive(Debug)]
pub struct PictureKey {
    shot: Shot,
    time: f32,
    contents: Contents,
    scene: vk::Rect2D,
    fidelity: Fidelity,
    settings: Settings,
    targets: u64,
}

impl PictureKey {
    /// Drawing `f` into `out` through `t` with `s` would draw this picture.
    pub fn matches(&self, f: &FrameParams, out: &Output, t: &SceneTargets, s: &Settings) -> bool {
        self.shot == f.shot
            && self.time == f.time
            && self.scene == out.scene_rect()
            && self.fidelity == out.fidelity.whole()
            && self.settings == *s
            && self.targets == t.id
            && self.contents.same(f)
    }

    /// Remembers a frame in `slot`, reusing its lists.
    pub fn remember(
        slot: &mut Option<PictureKey>,
        f: &FrameParams,
        out: &Output,
        t: &SceneTargets,
        s: &Settings,
    ) {
        let mut contents = slot.take().map(|old| old.contents).unwrap_or_default();
        contents.remember(f);
        *slot = Some(PictureKey {
            shot: f.shot,
            time: f.time,
            contents,
            scene: out.scene_rect(),
            fidelity: out.fidelity.whole(),
            settings: *s,
            targets: t.id,
        });
    }
}

impl Renderer {
    /// This frame is the last picture drawn into these targets, whose HDR
    /// picture (and bloom) are still there: only the tone map runs.
    pub(super) fn shows_last_picture(
        &self,
        frame: &FrameParams,
        out: &Output,
        targets: &SceneTargets,
    ) -> bool {
        self.settings.hdr
            && self
                .last_picture
                .as_ref()
                .is_some_and(|s| s.matches(frame, out, targets, &self.settings))
    }
}
