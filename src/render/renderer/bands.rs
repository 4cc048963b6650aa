//! A full picture drawn band by band over frames ([`Fidelity::bands`]):
//! which band a frame draws, how far the picture got, and the last lowered
//! picture that banded frames show where their bands are not drawn yet.
//!
//! [`Fidelity::bands`]: crate::common::frame::Fidelity::bands

use ash::vk;

use super::Renderer;
use super::reuse::PictureKey;
use crate::common::frame::FrameParams;
use crate::render::output::{Band, Output};
use crate::render::targets::SceneTargets;

/// A full picture drawn over frames: of which frame (as [`PictureKey`]
/// keys it) and how many of its bands are in the targets.
#[derive(Debug)]
pub struct Progress {
    pub of: PictureKey,
    pub bands: u32,
    pub done: u32,
}

/// The last lowered picture in `SceneTargets::lowered`: which targets, for
/// which viewport, in which rectangle.
#[derive(Clone, Copy, Debug)]
pub struct KeptLowered {
    pub targets: u64,
    pub viewport: vk::Rect2D,
    pub rect: vk::Rect2D,
}

impl Renderer {
    /// The band a banded frame draws: the next of the picture in progress
    /// when this frame is that picture, else the first of a new one (the
    /// targets' earlier bands are of another picture).
    pub(super) fn next_band(
        &mut self,
        frame: &FrameParams,
        out: &Output,
        targets: &SceneTargets,
    ) -> Band {
        let s = &self.settings;
        let going = self
            .progress
            .take()
            .filter(|p| p.of.matches(frame, out, targets, s) && p.done < p.bands);
        let mut p = going.unwrap_or_else(|| {
            let mut of = None;
            PictureKey::remember(&mut of, frame, out, targets, s);
            Progress {
                of: of.expect("remembered"),
                bands: out.fidelity.bands,
                done: 0,
            }
        });
        let band = Band {
            index: p.done,
            of: p.bands,
        };
        p.done += 1;
        // The targets hold part of a picture: not the last one shown.
        self.last_picture = None;
        self.progress = Some(p);
        band
    }

    /// The last lowered picture's rectangle, if it is in these targets for
    /// this viewport.
    pub(super) fn kept_lowered(&self, targets: &SceneTargets, out: &Output) -> Option<vk::Rect2D> {
        self.lowered_kept
            .filter(|k| k.targets == targets.id && k.viewport == out.viewport)
            .map(|k| k.rect)
    }
}
