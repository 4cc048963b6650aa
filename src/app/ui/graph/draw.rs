//! Drawing the plot: the grid (round frames along the bottom, round values
//! on the left, labelled), the end of the animation and the playhead, the
//! curves from the same sampling as playback, the keys as diamonds in one
//! mesh, the selection box and the readout of the point under the cursor.

use std::collections::BTreeSet;

use egui::{Align2, Color32, FontId, Painter, Pos2, Rect, Stroke, Vec2};

use super::channels::color;
use super::keys::KeyId;
use super::state::{Drag, Plot};
use super::view::{GraphView, KEY_RADIUS};
use crate::app::editor::Editor;

/// The grid: frames along the bottom, values on the left.
pub(super) fn grid(plot: &Painter, p: &Plot) {
    let (rect, view) = (p.rect, p.view);
    let grid = Stroke::new(1.0, Color32::from_gray(45));
    let text = Color32::from_gray(130);
    let fs = grid_step(rect.width() * view.frames_per_point)
        .max(1.0)
        .round();
    let mut f = (view.frame_at(rect, rect.left()) / fs).ceil() * fs;
    while view.x(rect, f) < rect.right() {
        let x = view.x(rect, f);
        plot.line_segment(
            [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
            grid,
        );
        plot.text(
            Pos2::new(x + 2.0, rect.bottom() - 2.0),
            Align2::LEFT_BOTTOM,
            label(f, fs),
            FontId::proportional(10.0),
            text,
        );
        f += fs;
    }
    let vs = grid_step(rect.height() * view.values_per_point);
    let mut v = (view.value_at(rect, rect.bottom()) / vs).ceil() * vs;
    while view.y(rect, v) > rect.top() {
        let y = view.y(rect, v);
        plot.line_segment(
            [Pos2::new(rect.left(), y), Pos2::new(rect.right(), y)],
            grid,
        );
        plot.text(
            Pos2::new(rect.left() + 2.0, y - 1.0),
            Align2::LEFT_BOTTOM,
            label(v, vs),
            FontId::proportional(10.0),
            text,
        );
        v += vs;
    }
}

/// The end of the animation and the playhead.
pub(super) fn end_and_playhead(plot: &Painter, p: &Plot, editor: &Editor) {
    let (rect, view) = (p.rect, p.view);
    let end = view.x(rect, editor.doc().timeline.length() as f32);
    plot.line_segment(
        [Pos2::new(end, rect.top()), Pos2::new(end, rect.bottom())],
        Stroke::new(1.0, Color32::from_gray(90)),
    );
    let px = view.x(rect, editor.frame() as f32);
    plot.line_segment(
        [Pos2::new(px, rect.top()), Pos2::new(px, rect.bottom())],
        Stroke::new(2.0, Color32::from_rgb(90, 170, 255)),
    );
}

/// The visible curves, from the same sampling as playback.
pub(super) fn curves(plot: &Painter, p: &Plot, editor: &Editor, node: usize) {
    let frames = sample_frames(&p.view, p.rect, editor.doc().timeline.length());
    let curves = editor.channel_curves(node, &frames);
    for c in p.visible() {
        let points: Vec<Pos2> = frames
            .iter()
            .zip(&curves)
            .map(|(&f, v)| p.view.point(p.rect, f as f32, v[c.index()]))
            .collect();
        plot.add(egui::Shape::line(points, Stroke::new(1.5, color(c))));
    }
}

/// The keys over the curves, as diamonds in one mesh: a thousand keys cost
/// a thousand quads, not a thousand tessellated circles. Keys off the plot
/// are left out; selected ones are larger, in the selection's colour.
pub(super) fn keys(plot: &Painter, p: &Plot, selected: &BTreeSet<KeyId>) {
    let (rect, view) = (p.rect, p.view);
    let mut mesh = egui::Mesh::default();
    let (left, right) = (rect.left() - 8.0, rect.right() + 8.0);
    for (f, vals) in p.keys {
        let x = view.x(rect, *f as f32);
        if x < left || x > right {
            continue;
        }
        for c in p.visible() {
            let at = Pos2::new(x, view.y(rect, vals[c.index()]));
            let (fill, r) = if selected.contains(&(*f, c)) {
                (Color32::from_rgb(255, 200, 60), KEY_RADIUS + 1.0)
            } else {
                (Color32::from_gray(20), KEY_RADIUS)
            };
            diamond(&mut mesh, at, r + 1.5, color(c));
            diamond(&mut mesh, at, r, fill);
        }
    }
    plot.add(egui::Shape::mesh(mesh));
}

/// The box a drag on empty space draws, to the pointer at `now`.
pub(super) fn selection_box(plot: &Painter, drag: Option<&Drag>, now: Option<Pos2>) {
    if let (Some(Drag::Select { origin }), Some(p)) = (drag, now) {
        plot.rect_stroke(
            Rect::from_two_pos(*origin, p),
            0.0,
            Stroke::new(1.0, Color32::from_gray(200)),
            egui::StrokeKind::Inside,
        );
    }
}

/// The frame and value under the pointer at `at`, in the plot's top right
/// corner.
pub(super) fn readout(plot: &Painter, p: &Plot, at: Pos2) {
    let (rect, view) = (p.rect, p.view);
    plot.text(
        rect.right_top() + Vec2::new(-6.0, 4.0),
        Align2::RIGHT_TOP,
        format!(
            "frame {:.1} · {:.3}",
            view.frame_at(rect, at.x),
            view.value_at(rect, at.y)
        ),
        FontId::proportional(11.0),
        Color32::from_gray(170),
    );
}

/// A filled diamond of radius `r` at `at`, added to `mesh`.
fn diamond(mesh: &mut egui::Mesh, at: Pos2, r: f32, color: Color32) {
    let i = mesh.vertices.len() as u32;
    for d in [
        Vec2::new(0.0, -r),
        Vec2::new(r, 0.0),
        Vec2::new(0.0, r),
        Vec2::new(-r, 0.0),
    ] {
        mesh.colored_vertex(at + d, color);
    }
    mesh.add_triangle(i, i + 1, i + 2);
    mesh.add_triangle(i, i + 2, i + 3);
}

/// The frames sampled to draw curves across the plot: at most one a point.
pub(super) fn sample_frames(view: &GraphView, rect: Rect, last: u32) -> Vec<u32> {
    let first = view.frame_at(rect, rect.left()).floor().max(0.0) as u32;
    let end = (view.frame_at(rect, rect.right()).ceil().max(0.0) as u32).min(last);
    let step = (view.frames_per_point.ceil() as u32).max(1);
    let mut frames: Vec<u32> = (first..=end).step_by(step as usize).collect();
    if frames.last() != Some(&end) && end >= first {
        frames.push(end);
    }
    frames
}

/// A grid line's value, with as many decimals as its step needs (and no
/// "-0").
pub(super) fn label(v: f32, step: f32) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{:.*}", decimals, (v / step).round() * step + 0.0)
}

/// A round step near `span / 6`: 1, 2 or 5 times a power of ten.
pub(super) fn grid_step(span: f32) -> f32 {
    let raw = (span / 6.0).max(1e-6);
    let p = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(632.0, 232.0))
    }

    #[test]
    fn curves_are_sampled_at_most_once_a_point_and_end_on_the_last_frame() {
        let r = rect();
        let v = GraphView::fit(r, (0.0, 3000.0), (0.0, 1.0));
        let frames = sample_frames(&v, r, 3000);
        assert_eq!(frames[0], 0);
        assert_eq!(*frames.last().unwrap(), 3000);
        assert!(frames.len() as f32 <= r.width() + 2.0, "{}", frames.len());
        let close = GraphView::fit(r, (10.0, 20.0), (0.0, 1.0));
        let frames = sample_frames(&close, r, 3000);
        assert!(
            frames.windows(2).all(|w| w[1] == w[0] + 1),
            "every frame when zoomed in"
        );
        assert!(frames[0] <= 10 && *frames.last().unwrap() >= 20);
    }

    #[test]
    fn grid_labels_have_the_decimals_their_step_needs() {
        assert_eq!(label(0.19999999, 0.1), "0.2");
        assert_eq!(label(-0.0, 10.0), "0");
        assert_eq!(label(-1e-9, 0.05), "0.00");
        assert_eq!(label(150.0, 50.0), "150");
        assert_eq!(label(-2.5, 0.5), "-2.5");
    }

    #[test]
    fn grid_steps_are_round() {
        assert_eq!(grid_step(60.0), 10.0);
        assert_eq!(grid_step(300.0), 50.0);
        assert_eq!(grid_step(1.2), 0.2);
        assert_eq!(grid_step(7.0), 2.0);
    }

    #[test]
    fn a_key_is_a_diamond_of_two_triangles() {
        let mut mesh = egui::Mesh::default();
        diamond(&mut mesh, Pos2::new(10.0, 20.0), 4.0, Color32::RED);
        diamond(&mut mesh, Pos2::new(0.0, 0.0), 2.0, Color32::BLUE);
        let pos: Vec<Pos2> = mesh.vertices.iter().map(|v| v.pos).collect();
        assert_eq!(
            pos,
            [
                Pos2::new(10.0, 16.0),
                Pos2::new(14.0, 20.0),
                Pos2::new(10.0, 24.0),
                Pos2::new(6.0, 20.0),
                Pos2::new(0.0, -2.0),
                Pos2::new(2.0, 0.0),
                Pos2::new(0.0, 2.0),
                Pos2::new(-2.0, 0.0),
            ]
        );
        assert_eq!(mesh.indices, [0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7]);
        assert!(mesh.vertices[..4].iter().all(|v| v.color == Color32::RED));
        assert!(mesh.vertices[4..].iter().all(|v| v.color == Color32::BLUE));
    }

    #[test]
    fn nothing_is_sampled_past_the_last_frame() {
        let r = rect();
        let later = GraphView::fit(r, (50.0, 80.0), (0.0, 1.0));
        assert!(sample_frames(&later, r, 10).is_empty());
        // The last frame just inside the plot's left edge (frame 9 and a
        // bit there, in the margin): the frames up to it.
        let edge = GraphView::fit(r, (10.0, 40.0), (0.0, 1.0));
        assert_eq!(sample_frames(&edge, r, 10), [9, 10]);
    }
}
