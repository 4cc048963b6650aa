//! The graph editor's view: the mapping between frames and values on one
//! side and points of the plot on the other, its zoom about a point, and
//! the framing of every visible curve (F) or of the selected keys
//! (Shift+F).

use std::collections::BTreeSet;

use egui::{Pos2, Rect};

use super::keys::KeyId;
use crate::anim::Channel;
use crate::app::editor::Editor;

/// The plot's mapping between frames and values and points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraphView {
    /// The frame at the plot's left edge, and frames per point.
    pub start: f32,
    pub frames_per_point: f32,
    /// The value at the plot's top edge, and value per point (up is more).
    pub top: f32,
    pub values_per_point: f32,
}

/// Points kept clear around what [`GraphView::fit`] frames.
pub(super) const MARGIN: f32 = 16.0;

/// A key's diamond's radius on the plot, in points (a selected key's is a
/// point more); a press within 3 points of it takes the key.
pub(super) const KEY_RADIUS: f32 = 4.0;

impl GraphView {
    /// The view that shows frames `frames` and values `values` in `rect`,
    /// with a margin; a flat range of values gets a unit of height.
    pub fn fit(rect: Rect, frames: (f32, f32), values: (f32, f32)) -> GraphView {
        let (mut lo, mut hi) = values;
        if hi - lo < 1e-3 {
            lo -= 0.5;
            hi += 0.5;
        }
        let (f0, f1) = (frames.0, frames.1.max(frames.0 + 1.0));
        let w = (rect.width() - 2.0 * MARGIN).max(10.0);
        let h = (rect.height() - 2.0 * MARGIN).max(10.0);
        let frames_per_point = (f1 - f0) / w;
        let values_per_point = (hi - lo) / h;
        GraphView {
            start: f0 - MARGIN * frames_per_point,
            frames_per_point,
            top: hi + MARGIN * values_per_point,
            values_per_point,
        }
    }

    pub fn x(&self, rect: Rect, frame: f32) -> f32 {
        rect.left() + (frame - self.start) / self.frames_per_point
    }

    pub fn y(&self, rect: Rect, value: f32) -> f32 {
        rect.top() + (self.top - value) / self.values_per_point
    }

    pub fn point(&self, rect: Rect, frame: f32, value: f32) -> Pos2 {
        Pos2::new(self.x(rect, frame), self.y(rect, value))
    }

    pub fn frame_at(&self, rect: Rect, x: f32) -> f32 {
        self.start + (x - rect.left()) * self.frames_per_point
    }

    pub fn value_at(&self, rect: Rect, y: f32) -> f32 {
        self.top - (y - rect.top()) * self.values_per_point
    }

    /// Zooms by `factor` (< 1 zooms in) in time, values or both, keeping
    /// the frame and value under `about` where they are.
    pub fn zoom(&mut self, rect: Rect, about: Pos2, time: f32, value: f32) {
        let (f, v) = (self.frame_at(rect, about.x), self.value_at(rect, about.y));
        self.frames_per_point *= time;
        self.values_per_point *= value;
        self.start = f - (about.x - rect.left()) * self.frames_per_point;
        self.top = v + (about.y - rect.top()) * self.values_per_point;
    }
}

/// The view framing every visible channel's curve (or the selected keys).
pub(super) fn framing(
    editor: &Editor,
    node: usize,
    hidden: &[bool; 9],
    only: Option<&BTreeSet<KeyId>>,
    rect: Rect,
) -> GraphView {
    let last = editor.doc().timeline.length().max(1);
    let (frames, (lo, hi)) = match only.filter(|s| !s.is_empty()) {
        Some(sel) => selected_range(editor, node, sel),
        None => (
            (0.0, last as f32),
            visible_range(editor, node, hidden, last),
        ),
    };
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    GraphView::fit(rect, frames, (lo, hi))
}

/// The frames and values of the selected keys, at least ten frames wide.
fn selected_range(editor: &Editor, node: usize, sel: &BTreeSet<KeyId>) -> ((f32, f32), (f32, f32)) {
    let mut frames = (f32::INFINITY, f32::NEG_INFINITY);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for (f, vals) in &editor.channel_keys(node) {
        for c in Channel::ALL {
            if sel.contains(&(*f, c)) {
                frames = (frames.0.min(*f as f32), frames.1.max(*f as f32));
                lo = lo.min(vals[c.index()]);
                hi = hi.max(vals[c.index()]);
            }
        }
    }
    if frames.1 - frames.0 < 10.0 {
        frames = (frames.0 - 5.0, frames.1 + 5.0);
    }
    (frames, (lo, hi))
}

/// The values the visible channels' curves take over frames 0 to `last`
/// (infinite where none is visible).
fn visible_range(editor: &Editor, node: usize, hidden: &[bool; 9], last: u32) -> (f32, f32) {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let all: Vec<u32> = (0..=last).collect();
    for vals in editor.channel_curves(node, &all) {
        for c in Channel::ALL.into_iter().filter(|c| !hidden[c.index()]) {
            lo = lo.min(vals[c.index()]);
            hi = hi.max(vals[c.index()]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::Channel;
    use egui::Vec2;

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(632.0, 232.0))
    }

    #[test]
    fn the_view_maps_frames_and_values_to_points_and_back() {
        let r = rect();
        let v = GraphView::fit(r, (0.0, 300.0), (-2.0, 4.0));
        // What it frames lies inside the margin, the ends on it.
        assert!((v.x(r, 0.0) - (r.left() + MARGIN)).abs() < 1e-3);
        assert!((v.x(r, 300.0) - (r.right() - MARGIN)).abs() < 1e-3);
        assert!((v.y(r, 4.0) - (r.top() + MARGIN)).abs() < 1e-3);
        assert!((v.y(r, -2.0) - (r.bottom() - MARGIN)).abs() < 1e-3);
        for (f, val) in [(0.0, 0.0), (17.5, 3.25), (299.0, -1.9)] {
            let p = v.point(r, f, val);
            assert!((v.frame_at(r, p.x) - f).abs() < 1e-3);
            assert!((v.value_at(r, p.y) - val).abs() < 1e-4);
        }
        // A flat curve gets a unit of height, centred.
        let flat = GraphView::fit(r, (0.0, 10.0), (2.0, 2.0));
        assert!((flat.value_at(r, r.center().y) - 2.0).abs() < 1e-4);
        assert!(flat.values_per_point > 0.0);
    }

    #[test]
    fn zooming_keeps_what_is_under_the_cursor() {
        let r = rect();
        let mut v = GraphView::fit(r, (0.0, 100.0), (0.0, 1.0));
        let about = Pos2::new(300.0, 120.0);
        let (f, val) = (v.frame_at(r, about.x), v.value_at(r, about.y));
        v.zoom(r, about, 0.5, 2.0);
        assert!((v.frame_at(r, about.x) - f).abs() < 1e-3);
        assert!((v.value_at(r, about.y) - val).abs() < 1e-4);
        assert!((v.frames_per_point - 100.0 / (632.0 - 2.0 * MARGIN) * 0.5).abs() < 1e-5);
    }

    #[test]
    fn fitting_keeps_a_frame_and_a_thousandth_of_value_at_least() {
        let r = rect();
        let w = r.width() - 2.0 * MARGIN;
        let h = r.height() - 2.0 * MARGIN;
        // One frame: a frame wide.
        let one = GraphView::fit(r, (5.0, 5.0), (0.0, 1.0));
        assert!((one.frames_per_point - 1.0 / w).abs() < 1e-7);
        assert!((one.x(r, 5.0) - (r.left() + MARGIN)).abs() < 1e-3);
        // A span of exactly 1e-3 is kept as it is; less gets a unit.
        let thin = GraphView::fit(r, (0.0, 10.0), (0.0, 1e-3));
        assert!((thin.values_per_point - 1e-3 / h).abs() < 1e-9);
        let flat = GraphView::fit(r, (0.0, 10.0), (0.0, 5e-4));
        assert!((flat.values_per_point - 1.0005 / h).abs() < 1e-7);
        assert!((flat.y(r, 0.5005) - (r.top() + MARGIN)).abs() < 1e-2);
        // A plot smaller than its margins still maps something.
        let tiny = Rect::from_min_size(Pos2::ZERO, Vec2::new(20.0, 20.0));
        let v = GraphView::fit(tiny, (0.0, 10.0), (0.0, 1.0));
        assert!((v.frames_per_point - 1.0).abs() < 1e-6 && (v.values_per_point - 0.1).abs() < 1e-6);
    }

    #[test]
    fn zoom_factors_multiply_the_scales() {
        let r = rect();
        let mut v = GraphView::fit(r, (0.0, 100.0), (0.0, 1.0));
        let (f, val) = (v.frames_per_point, v.values_per_point);
        v.zoom(r, r.center(), 3.0, 0.25);
        assert!((v.frames_per_point - 3.0 * f).abs() < 1e-6);
        assert!((v.values_per_point - 0.25 * val).abs() < 1e-7);
    }

    #[test]
    fn framing_shows_the_visible_curves_or_the_selected_keys() {
        let demo = crate::anim::Document::demo();
        let editor = Editor::new(demo, None, 16.0 / 9.0);
        let tl = &editor.doc().timeline;
        let node = (0..tl.scene().len())
            .find(|&n| tl.node_frames(n).len() >= 3)
            .expect("a node with keys");
        let r = rect();
        let keys = editor.channel_keys(node);
        let all: Vec<u32> = (0..=tl.length()).collect();
        let curves = editor.channel_curves(node, &all);
        let range = |hidden: &[bool; 9]| {
            curves
                .iter()
                .flat_map(|v| {
                    Channel::ALL
                        .into_iter()
                        .filter(|c| !hidden[c.index()])
                        .map(move |c| v[c.index()])
                })
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                })
        };
        // Every channel: the frames from 0 to the length, all values.
        let shown = [false; 9];
        let v = framing(&editor, node, &shown, None, r);
        let (lo, hi) = range(&shown);
        assert_eq!(v, GraphView::fit(r, (0.0, tl.length() as f32), (lo, hi)));
        // Only translation x shown: its range alone.
        let mut hidden = [true; 9];
        hidden[0] = false;
        let v = framing(&editor, node, &hidden, None, r);
        assert_eq!(
            v,
            GraphView::fit(r, (0.0, tl.length() as f32), range(&hidden))
        );
        // An empty selection frames everything; a selection its keys,
        // at least ten frames wide.
        assert_eq!(
            framing(&editor, node, &shown, Some(&BTreeSet::new()), r),
            framing(&editor, node, &shown, None, r)
        );
        let (f, vals) = keys[1];
        let c = Channel::ALL[4];
        let one = BTreeSet::from([(f, c)]);
        let v = framing(&editor, node, &shown, Some(&one), r);
        let x = vals[c.index()];
        assert_eq!(
            v,
            GraphView::fit(r, (f as f32 - 5.0, f as f32 + 5.0), (x, x))
        );
        let (g, other) = keys[2];
        let two = BTreeSet::from([(f, c), (g, Channel::ALL[0])]);
        let v = framing(&editor, node, &shown, Some(&two), r);
        let (a, b) = (vals[4].min(other[0]), vals[4].max(other[0]));
        let frames = if g - f < 10 {
            (f as f32 - 5.0, g as f32 + 5.0)
        } else {
            (f as f32, g as f32)
        };
        assert_eq!(v, GraphView::fit(r, frames, (a, b)));
        // Nothing visible: a unit range.
        let none = [true; 9];
        assert_eq!(
            framing(&editor, node, &none, None, r),
            GraphView::fit(r, (0.0, tl.length() as f32), (0.0, 1.0))
        );
    }
}
