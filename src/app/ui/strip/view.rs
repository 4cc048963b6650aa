//! The keyframe strip's view of time: which frame sits at the left edge
//! and how many frames a point spans, where a frame is drawn and which
//! frame is under a point; the wheel zooms about the cursor, Shift+wheel,
//! a sideways wheel or a middle drag pan, within reach of the animation.
//! And what it shows of a keyframe: whether it keys the selected node.

use egui::{PointerButton, Rect, Response};

use crate::app::editor::Editor;

/// Points kept clear at either end of the strip.
pub(super) const PAD: f32 = 10.0;

/// The strip's view of time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct StripView {
    /// The frame at the left edge (past the pad).
    pub start: f32,
    pub frames_per_point: f32,
}

impl StripView {
    /// The whole animation, frames 0 to `last`, across `rect`.
    pub fn fit(rect: Rect, last: f32) -> StripView {
        StripView {
            start: 0.0,
            frames_per_point: last / width(rect),
        }
    }

    /// Where frame `f` is drawn.
    pub fn x(&self, rect: Rect, f: f32) -> f32 {
        rect.left() + PAD + (f - self.start) / self.frames_per_point
    }

    /// The frame nearest `x`, within frames 0 to `last_frame`.
    pub fn frame_at(&self, rect: Rect, x: f32, last_frame: u32) -> u32 {
        (self.start + (x - rect.left() - PAD) * self.frames_per_point)
            .round()
            .clamp(0.0, last_frame as f32) as u32
    }

    /// Zoomed in from the fit of the whole animation (up to `last`).
    pub fn zoomed_in(&self, rect: Rect, last: f32) -> bool {
        self.frames_per_point < last / width(rect) * 0.999
    }
}

/// The strip of one frame: where it is, the view it shows and the height
/// its diamonds sit at.
#[derive(Clone, Copy)]
pub(super) struct Strip {
    pub rect: Rect,
    pub view: StripView,
    pub keys_y: f32,
}

impl Strip {
    pub fn new(rect: Rect, view: StripView) -> Strip {
        Strip {
            rect,
            view,
            keys_y: rect.center().y + 6.0,
        }
    }

    /// Where frame `f` is drawn.
    pub fn x(&self, f: f32) -> f32 {
        self.view.x(self.rect, f)
    }
}

/// Whether keyframe `k` keys the selected node (with none selected, every
/// keyframe does).
pub(super) fn keys_selected(editor: &Editor, k: u32) -> bool {
    let tl = &editor.doc().timeline;
    editor
        .selected()
        .is_none_or(|n| tl.keyframe(k).is_some_and(|key| key.holds(n)))
}

/// The width frames take: the strip less its pads.
fn width(rect: Rect) -> f32 {
    (rect.width() - 2.0 * PAD).max(10.0)
}

/// The view after this frame's wheel and middle drag over the strip in
/// `rect` (`response`), the animation up to frame `last`: zoomed about the
/// cursor, panned, and kept from running off the animation.
pub(super) fn navigate(
    ui: &egui::Ui,
    response: &Response,
    rect: Rect,
    view: StripView,
    last: f32,
) -> StripView {
    let (mut start, mut per_point) = (view.start, view.frames_per_point);
    // Zoom about the cursor with the wheel; pan with Shift+wheel, a
    // horizontal wheel or a middle drag.
    if response.hovered() {
        let (scroll, shift, pointer) = ui.input(|i| {
            (
                i.smooth_scroll_delta,
                i.modifiers.shift,
                i.pointer.hover_pos(),
            )
        });
        let pan = if shift { scroll.y + scroll.x } else { scroll.x };
        if pan != 0.0 {
            start -= pan * per_point;
        }
        if !shift
            && scroll.y != 0.0
            && let Some(p) = pointer
        {
            let at = start + (p.x - rect.left() - PAD) * per_point;
            per_point =
                (per_point * (-scroll.y * 0.003).exp()).clamp(0.02, last.max(1.0) / 50.0 * 4.0);
            start = at - (p.x - rect.left() - PAD) * per_point;
        }
    }
    if response.dragged_by(PointerButton::Middle) {
        start -= response.drag_delta().x * per_point;
    }
    start = start.clamp(-width(rect) * per_point * 0.5, last);
    StripView {
        start,
        frames_per_point: per_point,
    }
}

/// The ruler's step in frames: the first round one that leaves 48 points
/// for each label.
pub(super) fn ruler_step(frames_per_point: f32) -> u32 {
    [
        1u32, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000,
    ]
    .into_iter()
    .find(|s| *s as f32 / frames_per_point >= 48.0)
    .unwrap_or(20_000)
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Pos2, Vec2};

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::new(8.0, 500.0), Vec2::new(820.0, 44.0))
    }

    #[test]
    fn the_fit_spans_the_animation_between_the_pads() {
        let r = rect();
        let v = StripView::fit(r, 120.0);
        assert_eq!(v.x(r, 0.0), r.left() + PAD);
        assert!((v.x(r, 120.0) - (r.right() - PAD)).abs() < 1e-3);
        assert!(!v.zoomed_in(r, 120.0));
        // A strip narrower than its pads still spans ten points.
        let narrow = Rect::from_min_size(Pos2::ZERO, Vec2::new(12.0, 44.0));
        assert_eq!(StripView::fit(narrow, 100.0).frames_per_point, 10.0);
    }

    #[test]
    fn the_frame_under_a_point_is_the_nearest_within_the_animation() {
        let r = rect();
        let v = StripView::fit(r, 100.0);
        for f in [0u32, 1, 37, 99, 100] {
            let x = v.x(r, f as f32);
            assert_eq!(v.frame_at(r, x, 100), f);
            assert_eq!(v.frame_at(r, x + 0.3 / v.frames_per_point, 100), f);
        }
        assert_eq!(v.frame_at(r, r.left() - 50.0, 100), 0);
        assert_eq!(v.frame_at(r, r.right() + 50.0, 99), 99);
    }

    #[test]
    fn ruler_steps_leave_room_for_their_labels() {
        assert_eq!(ruler_step(0.01), 1);
        assert_eq!(ruler_step(1.0 / 20.0), 5);
        assert_eq!(ruler_step(1.0), 50);
        assert_eq!(ruler_step(1000.0), 20_000);
        for fpp in [0.01f32, 0.3, 2.0, 40.0] {
            let s = ruler_step(fpp);
            assert!(s as f32 / fpp >= 48.0 || s == 20_000, "{fpp}: {s}");
        }
    }
}
