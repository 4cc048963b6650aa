//! Drawing the keyframe strip: a ruler with room for its labels, the end
//! of the animation, the playhead, a diamond per keyframe (the selected
//! one larger, the hovered one white, one that does not key the selected
//! node hollow, one being dragged faded where it would land, with its
//! frame) and the hint for the wheel.

use egui::{Align2, Color32, FontId, Painter, Pos2, Stroke, Vec2};

use super::state::Moving;
use super::view::{Strip, keys_selected, ruler_step};
use crate::app::editor::Editor;

/// Ticks and frame numbers along the top, up to frame `last`.
pub(super) fn ruler(painter: &Painter, strip: &Strip, last: f32) {
    let rect = strip.rect;
    let step = ruler_step(strip.view.frames_per_point);
    let first = (strip.view.start.max(0.0) as u32 / step) * step;
    let mut f = first;
    while (f as f32) <= last && strip.x(f as f32) <= rect.right() {
        let x = strip.x(f as f32);
        painter.line_segment(
            [Pos2::new(x, rect.top()), Pos2::new(x, rect.top() + 6.0)],
            Stroke::new(1.0, Color32::from_gray(110)),
        );
        painter.text(
            Pos2::new(x + 2.0, rect.top() + 4.0),
            Align2::LEFT_TOP,
            f.to_string(),
            FontId::proportional(10.0),
            Color32::from_gray(140),
        );
        f += step;
    }
}

/// A line across the strip at frame `frame`.
fn across(painter: &Painter, strip: &Strip, frame: u32, stroke: Stroke) {
    let x = strip.x(frame as f32);
    painter.line_segment(
        [
            Pos2::new(x, strip.rect.top()),
            Pos2::new(x, strip.rect.bottom()),
        ],
        stroke,
    );
}

/// The end of the animation.
pub(super) fn end(painter: &Painter, strip: &Strip, editor: &Editor) {
    let stroke = Stroke::new(1.0, Color32::from_gray(90));
    across(painter, strip, editor.last_frame(), stroke);
}

/// The playhead.
pub(super) fn playhead(painter: &Painter, strip: &Strip, editor: &Editor) {
    let stroke = Stroke::new(2.0, Color32::from_rgb(90, 170, 255));
    across(painter, strip, editor.frame(), stroke);
}

/// A diamond per keyframe on the strip.
pub(super) fn diamonds(
    painter: &Painter,
    strip: &Strip,
    editor: &Editor,
    moving: Option<Moving>,
    hovered: Option<u32>,
) {
    for &k in editor.doc().timeline.frames() {
        let (at, ghost) = match moving {
            Some(m) if m.from == k => (m.to, true),
            _ => (k, false),
        };
        let c = Pos2::new(strip.x(at as f32), strip.keys_y);
        if !strip.rect.expand(8.0).contains(c) {
            continue;
        }
        let selected = editor.selection().key == Some(k);
        let color = if selected {
            Color32::from_rgb(255, 200, 60)
        } else if hovered == Some(k) {
            Color32::WHITE
        } else {
            Color32::from_gray(190)
        };
        let r = if selected { 7.0 } else { 5.5 };
        let color = if ghost {
            color.gamma_multiply(0.6)
        } else {
            color
        };
        // With a node selected, a keyframe that does not key it is hollow.
        let (fill, stroke) = if keys_selected(editor, k) {
            (color, Stroke::new(1.0, Color32::BLACK))
        } else {
            (Color32::TRANSPARENT, Stroke::new(1.5, color))
        };
        painter.add(egui::Shape::convex_polygon(
            vec![
                c + Vec2::new(0.0, -r),
                c + Vec2::new(r, 0.0),
                c + Vec2::new(0.0, r),
                c + Vec2::new(-r, 0.0),
            ],
            fill,
            stroke,
        ));
        if ghost {
            painter.text(
                c + Vec2::new(0.0, -10.0),
                Align2::CENTER_BOTTOM,
                at.to_string(),
                FontId::proportional(11.0),
                Color32::WHITE,
            );
        }
    }
}

/// The hint for the wheel in the bottom right corner, until zoomed in
/// (the animation up to frame `last`).
pub(super) fn hint(painter: &Painter, strip: &Strip, last: f32) {
    let hint = if strip.view.zoomed_in(strip.rect, last) {
        ""
    } else {
        "wheel: zoom, Shift+wheel: pan"
    };
    painter.text(
        strip.rect.right_bottom() - Vec2::new(6.0, 3.0),
        Align2::RIGHT_BOTTOM,
        hint,
        FontId::proportional(10.0),
        Color32::from_gray(100),
    );
}
