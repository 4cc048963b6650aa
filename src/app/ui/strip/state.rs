//! What the keyframe strip keeps between frames: its view of time (none:
//! it fits the animation) and the keyframe being dragged.

use super::view::StripView;

/// A keyframe being dragged along the strip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Moving {
    /// The keyframe's frame.
    pub from: u32,
    /// The frame it would land on.
    pub to: u32,
}

/// The strip's view of time, and a keyframe being dragged.
#[derive(Default)]
pub struct StripState {
    /// None fits the animation.
    pub(super) view: Option<StripView>,
    pub(super) moving: Option<Moving>,
}

impl StripState {
    /// Keeps `view` once it is other than `fit` (or once one was kept).
    pub(super) fn keep(&mut self, view: StripView, fit: StripView) {
        if self.view.is_some()
            || view.start != 0.0
            || (view.frames_per_point - fit.frames_per_point).abs() > 1e-6
        {
            self.view = Some(view);
        }
    }
}
