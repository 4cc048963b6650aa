//! The graph editor (View > Graph editor): the selected node's channels
//! over time, drawn from the same sampling as playback, its keys as points.
//! Drag a key up and down to change its value, sideways to move it in time
//! (frame 0 stays; a frame where the node has another key is refused);
//! drag on empty space to box-select (Shift adds); F frames every visible
//! curve, Shift+F the selected keys; the wheel zooms time about the cursor,
//! Ctrl+wheel the values, Shift+wheel pans time, a middle drag pans both.
//! The channel list toggles each curve and shows its value under the
//! cursor. Every drag is one undo step.

use std::collections::BTreeSet;

use egui::{Align2, Color32, FontId, PointerButton, Pos2, Rect, Sense, Stroke, Vec2};

use crate::anim::{Channel, Property};
use crate::app::editor::{Command, Edit, Editor, KeyDrag};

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
const MARGIN: f32 = 16.0;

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

/// A key of the shown node: its frame and channel.
pub type KeyId = (u32, Channel);

enum Drag {
    /// Keys being dragged: where the drag began.
    Keys {
        origin: Pos2,
        /// The frames and value last asked for (None: nothing yet).
        sent: Option<(i64, f32)>,
    },
    /// A selection box from here.
    Select {
        origin: Pos2,
    },
    Pan,
}

/// The graph editor's own state: its view, the shown curves, the selected
/// keys and what a drag is doing.
#[derive(Default)]
pub struct GraphState {
    view: Option<GraphView>,
    hidden: [bool; 9],
    /// The node the selection and view belong to.
    node: Option<usize>,
    /// A set: a box can select thousands, and every key drawn asks.
    selected: BTreeSet<KeyId>,
    drag: Option<Drag>,
    /// The view and plot rectangle drawn last (for the window's report).
    pub shown: Option<(Rect, GraphView)>,
}

/// Each channel's colour: x red, y green, z blue, as the handles; rotation
/// lighter and scale darker than translation.
pub fn color(c: Channel) -> Color32 {
    let base = [[235, 80, 80], [110, 215, 90], [90, 140, 255]][c.axis];
    let mix = |v: u8| -> u8 {
        match c.property {
            Property::Translation => v,
            Property::Rotation => (v as u16 + (255 - v as u16) / 2) as u8,
            Property::Scale => (v as u16 * 3 / 5) as u8,
        }
    };
    Color32::from_rgb(mix(base[0]), mix(base[1]), mix(base[2]))
}

const HEIGHT: f32 = 230.0;
const LIST: f32 = 150.0;
const KEY_RADIUS: f32 = 4.0;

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
fn sample_frames(view: &GraphView, rect: Rect, last: u32) -> Vec<u32> {
    let first = view.frame_at(rect, rect.left()).floor().max(0.0) as u32;
    let end = (view.frame_at(rect, rect.right()).ceil().max(0.0) as u32).min(last);
    let step = (view.frames_per_point.ceil() as u32).max(1);
    let mut frames: Vec<u32> = (first..=end).step_by(step as usize).collect();
    if frames.last() != Some(&end) && end >= first {
        frames.push(end);
    }
    frames
}

/// The view framing every visible channel's curve (or the selected keys).
fn framing(
    editor: &Editor,
    node: usize,
    hidden: &[bool; 9],
    only: Option<&BTreeSet<KeyId>>,
    rect: Rect,
) -> GraphView {
    let last = editor.doc().timeline.length().max(1);
    let keys = editor.channel_keys(node);
    let mut frames = (0.0f32, last as f32);
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    match only.filter(|s| !s.is_empty()) {
        Some(sel) => {
            frames = (f32::INFINITY, f32::NEG_INFINITY);
            for (f, vals) in &keys {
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
        }
        None => {
            let all: Vec<u32> = (0..=last).collect();
            for vals in editor.channel_curves(node, &all) {
                for c in Channel::ALL.into_iter().filter(|c| !hidden[c.index()]) {
                    lo = lo.min(vals[c.index()]);
                    hi = hi.max(vals[c.index()]);
                }
            }
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    GraphView::fit(rect, frames, (lo, hi))
}

/// A grid line's value, with as many decimals as its step needs (and no
/// "-0").
fn label(v: f32, step: f32) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{:.*}", decimals, (v / step).round() * step + 0.0)
}

/// A round step near `span / 6`: 1, 2 or 5 times a power of ten.
fn grid_step(span: f32) -> f32 {
    let raw = (span / 6.0).max(1e-6);
    let p = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

pub fn graph_editor(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut GraphState,
    out: &mut Vec<Command>,
) {
    st.shown = None;
    let Some(node) = editor.selected() else {
        ui.add_sized(
            [ui.available_width(), 40.0],
            egui::Label::new("Graph editor: select a node to see its curves"),
        );
        return;
    };
    if st.node != Some(node) {
        st.node = Some(node);
        st.selected.clear();
        st.view = None;
        st.drag = None;
    }
    let keys = editor.channel_keys(node);
    // Keys that no longer exist (a move was refused, an undo) drop out;
    // not while they are dragged: the selection names them by the frames
    // the drag began at, which a drag in time leaves.
    if !matches!(st.drag, Some(Drag::Keys { .. })) {
        st.selected
            .retain(|(f, _)| keys.binary_search_by_key(f, |k| k.0).is_ok());
    }
    let (whole, response) = ui.allocate_exact_size(
        Vec2::new(ui.available_width(), HEIGHT),
        Sense::click_and_drag(),
    );
    let list = Rect::from_min_max(whole.min, Pos2::new(whole.left() + LIST, whole.bottom()));
    let rect = Rect::from_min_max(Pos2::new(list.right() + 4.0, whole.top()), whole.max);
    let painter = ui.painter_at(whole);
    painter.rect_filled(rect, 2.0, Color32::from_gray(28));
    let view = *st
        .view
        .get_or_insert_with(|| framing(editor, node, &st.hidden, None, rect));
    let mut view = view;
    let pointer = response.hover_pos();
    let in_plot = |p: Pos2| rect.contains(p);

    // Keys: F frames all, Shift+F the selection (with the pointer on the plot).
    if pointer.is_some_and(in_plot) {
        let (all, sel) = ui.input_mut(|i| {
            let sel = i.consume_key(egui::Modifiers::SHIFT, egui::Key::F);
            (i.consume_key(egui::Modifiers::NONE, egui::Key::F), sel)
        });
        if all {
            view = framing(editor, node, &st.hidden, None, rect);
        }
        if sel {
            view = framing(editor, node, &st.hidden, Some(&st.selected), rect);
        }
        let (scroll, mods, pinch) =
            ui.input(|i| (i.smooth_scroll_delta, i.modifiers, i.zoom_delta()));
        let p = pointer.expect("hovered");
        // egui turns Ctrl+wheel into a zoom (as a pinch), not a scroll.
        if pinch != 1.0 {
            view.zoom(rect, p, 1.0, 1.0 / pinch);
        }
        if mods.shift {
            // egui turns Shift+wheel into a sideways scroll.
            let pan = if scroll.x != 0.0 { scroll.x } else { scroll.y };
            view.start -= pan * view.frames_per_point;
        } else if scroll.y != 0.0 {
            let z = (-scroll.y * 0.003).exp();
            if mods.ctrl {
                view.zoom(rect, p, 1.0, z);
            } else {
                view.zoom(rect, p, z, 1.0);
            }
        }
    }

    // Which key is under a point: the nearest drawn one within reach.
    let key_at = |p: Pos2, view: &GraphView, hidden: &[bool; 9]| -> Option<KeyId> {
        let mut best: Option<(f32, KeyId)> = None;
        for (f, vals) in &keys {
            for c in Channel::ALL.into_iter().filter(|c| !hidden[c.index()]) {
                let d = view.point(rect, *f as f32, vals[c.index()]).distance(p);
                if d <= KEY_RADIUS + 3.0 && best.is_none_or(|b| d < b.0) {
                    best = Some((d, (*f, c)));
                }
            }
        }
        best.map(|b| b.1)
    };

    let shift = ui.input(|i| i.modifiers.shift);
    if response.drag_started_by(PointerButton::Middle) {
        st.drag = Some(Drag::Pan);
    }
    if response.drag_started_by(PointerButton::Primary)
        && let Some(origin) = ui.input(|i| i.pointer.press_origin())
    {
        st.drag = Some(match key_at(origin, &view, &st.hidden) {
            Some(k) => {
                if !st.selected.contains(&k) {
                    if !shift {
                        st.selected.clear();
                    }
                    st.selected.insert(k);
                }
                Drag::Keys { origin, sent: None }
            }
            None => Drag::Select { origin },
        });
    }
    let now = response.interact_pointer_pos();
    let mut moved = (0i64, 0.0f32);
    match (&st.drag, now) {
        (Some(Drag::Pan), _) => {
            let d = response.drag_delta();
            view.start -= d.x * view.frames_per_point;
            view.top += d.y * view.values_per_point;
        }
        (Some(Drag::Keys { origin, sent }), Some(p)) => {
            let frames = ((p.x - origin.x) * view.frames_per_point).round() as i64;
            let value = (origin.y - p.y) * view.values_per_point;
            moved = (frames, value);
            // The frame the button comes up in counts too where the pointer
            // moved on since the last step (a last move and the release can
            // arrive together); where it did not, nothing is asked again
            // (an undo in the same frame must not be redone by it).
            let fresh = *sent != Some(moved);
            if response.dragged() || (response.drag_stopped() && fresh) {
                out.push(Command::Edit(Edit::DragKeys(KeyDrag {
                    node,
                    keys: st.selected.iter().copied().collect(),
                    frames,
                    value,
                })));
                let origin = *origin;
                st.drag = Some(Drag::Keys {
                    origin,
                    sent: Some(moved),
                });
            }
        }
        _ => {}
    }
    if response.drag_stopped() {
        match st.drag.take() {
            Some(Drag::Keys { .. }) => {
                // The selection follows the keys (a refused move drops out
                // on the next frame); frame 0 keeps its time.
                let shift = |f: u32| match f {
                    0 => 0,
                    f => (f as i64 + moved.0).max(0) as u32,
                };
                st.selected = st.selected.iter().map(|&(f, c)| (shift(f), c)).collect();
                out.push(Command::EndGesture);
            }
            Some(Drag::Select { origin }) => {
                if let Some(p) = now.or(pointer) {
                    let area = Rect::from_two_pos(origin, p);
                    if !shift {
                        st.selected.clear();
                    }
                    for (f, vals) in &keys {
                        for c in Channel::ALL.into_iter().filter(|c| !st.hidden[c.index()]) {
                            let at = view.point(rect, *f as f32, vals[c.index()]);
                            if area.contains(at) {
                                st.selected.insert((*f, c));
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }
    // Right-click: the ease presets for the selected keys (or the one under
    // the pointer).
    if response.secondary_clicked()
        && let Some(k) = pointer.and_then(|p| key_at(p, &view, &st.hidden))
        && !st.selected.contains(&k)
    {
        st.selected = BTreeSet::from([k]);
    }
    response.context_menu(|ui| {
        let mut frames: Vec<u32> = st.selected.iter().map(|k| k.0).collect();
        frames.sort_unstable();
        frames.dedup();
        if frames.is_empty() {
            ui.label("Right-click a key, or select keys first");
            return;
        }
        ui.label(format!(
            "{} key(s) of {}",
            frames.len(),
            editor.node_name(node)
        ));
        for (label, shape) in super::tree::KEY_PRESETS {
            if ui.button(*label).clicked() {
                out.push(Command::Edit(Edit::SetKeyShape {
                    node,
                    frames: frames.clone(),
                    shape: *shape,
                }));
                ui.close();
            }
        }
    });
    if response.clicked()
        && let Some(p) = pointer
    {
        match key_at(p, &view, &st.hidden) {
            // Shift+click toggles a key.
            Some(k) if shift && !st.selected.remove(&k) => {
                st.selected.insert(k);
            }
            Some(_) if shift => {}
            Some(k) => st.selected = BTreeSet::from([k]),
            None if !shift => st.selected.clear(),
            None => {}
        }
    }

    // The grid: frames along the bottom, values on the left.
    let plot = painter.with_clip_rect(rect);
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
    // The end of the animation and the playhead.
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

    // The curves, from the same sampling as playback.
    let frames = sample_frames(&view, rect, editor.doc().timeline.length());
    let curves = editor.channel_curves(node, &frames);
    for c in Channel::ALL.into_iter().filter(|c| !st.hidden[c.index()]) {
        let points: Vec<Pos2> = frames
            .iter()
            .zip(&curves)
            .map(|(&f, v)| view.point(rect, f as f32, v[c.index()]))
            .collect();
        plot.add(egui::Shape::line(points, Stroke::new(1.5, color(c))));
    }
    // The keys over them, as diamonds in one mesh: a thousand keys cost a
    // thousand quads, not a thousand tessellated circles. Keys off the plot
    // are left out.
    let mut mesh = egui::Mesh::default();
    let (left, right) = (rect.left() - 8.0, rect.right() + 8.0);
    for (f, vals) in &keys {
        let x = view.x(rect, *f as f32);
        if x < left || x > right {
            continue;
        }
        for c in Channel::ALL.into_iter().filter(|c| !st.hidden[c.index()]) {
            let at = Pos2::new(x, view.y(rect, vals[c.index()]));
            let (fill, r) = if st.selected.contains(&(*f, c)) {
                (Color32::from_rgb(255, 200, 60), KEY_RADIUS + 1.0)
            } else {
                (Color32::from_gray(20), KEY_RADIUS)
            };
            diamond(&mut mesh, at, r + 1.5, color(c));
            diamond(&mut mesh, at, r, fill);
        }
    }
    plot.add(egui::Shape::mesh(mesh));
    if let (Some(Drag::Select { origin }), Some(p)) = (&st.drag, now) {
        plot.rect_stroke(
            Rect::from_two_pos(*origin, p),
            0.0,
            Stroke::new(1.0, Color32::from_gray(200)),
            egui::StrokeKind::Inside,
        );
    }

    // The channel list: a toggle per curve, and its value under the cursor
    // (or at the current frame).
    let under = pointer
        .filter(|p| in_plot(*p))
        .map(|p| view.frame_at(rect, p.x).round().max(0.0) as u32)
        .unwrap_or(editor.frame());
    let values = editor.channel_curves(node, &[under]);
    let mut list_ui = ui.new_child(egui::UiBuilder::new().max_rect(list.shrink(2.0)));
    list_ui.spacing_mut().item_spacing.y = 0.0;
    list_ui.label(
        egui::RichText::new(format!("{} · frame {under}", editor.node_name(node)))
            .size(11.0)
            .color(Color32::from_gray(200)),
    );
    for c in Channel::ALL {
        let mut shown = !st.hidden[c.index()];
        let label = egui::RichText::new(format!("{}  {:.3}", c.name(), values[0][c.index()]))
            .size(11.0)
            .color(color(c));
        if list_ui.checkbox(&mut shown, label).changed() {
            st.hidden[c.index()] = !shown;
        }
    }
    if let Some(p) = pointer.filter(|p| in_plot(*p)) {
        plot.text(
            rect.right_top() + Vec2::new(-6.0, 4.0),
            Align2::RIGHT_TOP,
            format!(
                "frame {:.1} · {:.3}",
                view.frame_at(rect, p.x),
                view.value_at(rect, p.y)
            ),
            FontId::proportional(11.0),
            Color32::from_gray(170),
        );
    }
    st.view = Some(view);
    st.shown = Some((rect, view));
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn each_axis_has_its_colour_and_each_property_its_shade() {
        let c = |i: usize| color(Channel::ALL[i]);
        let all: Vec<Color32> = (0..9).map(c).collect();
        for i in 0..9 {
            for j in 0..i {
                assert_ne!(all[i], all[j], "{i} and {j}");
            }
        }
        assert!(c(0).r() > c(0).g() && c(1).g() > c(1).r() && c(2).b() > c(2).r());
        assert!(c(3).g() > c(0).g() && c(6).r() < c(0).r());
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
    fn rotation_is_the_lighter_shade_and_scale_the_darker() {
        let ch = |property, axis| color(Channel { property, axis });
        assert_eq!(ch(Property::Translation, 0), Color32::from_rgb(235, 80, 80));
        assert_eq!(ch(Property::Rotation, 0), Color32::from_rgb(245, 167, 167));
        assert_eq!(ch(Property::Scale, 0), Color32::from_rgb(141, 48, 48));
        assert_eq!(ch(Property::Rotation, 2), Color32::from_rgb(172, 197, 255));
        assert_eq!(ch(Property::Scale, 1), Color32::from_rgb(66, 129, 54));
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

    // ---- the panel driven by input, as the window drives it ----------------

    use crate::app::editor::Command;
    use egui::{Event, Modifiers, PointerButton, RawInput};

    /// The graph editor alone in an 800x300 screen, frame by frame.
    struct Harness {
        ctx: egui::Context,
        st: GraphState,
        editor: Editor,
        time: f64,
        mods: Modifiers,
    }

    impl Harness {
        /// The demo with its elbow selected (a node keyed on several frames).
        fn new() -> Harness {
            let mut editor = Editor::new(crate::anim::Document::demo(), None, 16.0 / 9.0);
            let tl = &editor.doc().timeline;
            let node = (0..tl.scene().len())
                .max_by_key(|&n| tl.node_frames(n).len())
                .unwrap();
            editor.apply(Command::Select(Some(node)));
            let mut h = Harness {
                ctx: egui::Context::default(),
                st: GraphState::default(),
                editor,
                time: 0.0,
                mods: Modifiers::NONE,
            };
            h.run(vec![]);
            h.run(vec![]);
            h
        }

        fn node(&self) -> usize {
            self.editor.selected().unwrap()
        }

        /// One frame with these events; what the panel asked for, and what
        /// it painted.
        fn run(&mut self, events: Vec<Event>) -> (Vec<Command>, Vec<egui::Shape>) {
            self.time += 1.0 / 30.0;
            let mut all = vec![Event::ModifiersChanged(self.mods)];
            all.extend(events);
            let input = RawInput {
                screen_rect: Some(Rect::from_min_size(Pos2::ZERO, Vec2::new(800.0, 300.0))),
                time: Some(self.time),
                events: all,
                ..Default::default()
            };
            let mut out = Vec::new();
            let (editor, st) = (&self.editor, &mut self.st);
            let mut full = self.ctx.run_ui(input, |ui| {
                graph_editor(ui, editor, st, &mut out);
            });
            full.textures_delta.clear();
            let shapes = full.shapes.into_iter().map(|c| c.shape).collect();
            // As the window does: the editor takes what the panel asked.
            for c in &out {
                self.editor.apply(c.clone());
            }
            (out, shapes)
        }

        fn view(&self) -> (Rect, GraphView) {
            self.st.shown.expect("a plot")
        }

        /// The frames the shown node has keys at.
        fn frames(&self) -> Vec<u32> {
            self.editor
                .channel_keys(self.node())
                .iter()
                .map(|k| k.0)
                .collect()
        }

        /// Where key `k` of the shown node is drawn.
        fn at(&self, k: KeyId) -> Pos2 {
            let (rect, view) = self.view();
            let keys = self.editor.channel_keys(self.node());
            let vals = keys.iter().find(|key| key.0 == k.0).unwrap().1;
            view.point(rect, k.0 as f32, vals[k.1.index()])
        }

        fn mv(&mut self, p: Pos2) -> Vec<Command> {
            self.run(vec![Event::PointerMoved(p)]).0
        }

        fn button(&mut self, p: Pos2, button: PointerButton, pressed: bool) -> Vec<Command> {
            let e = Event::PointerButton {
                pos: p,
                button,
                pressed,
                modifiers: self.mods,
            };
            self.run(vec![Event::PointerMoved(p), e]).0
        }

        /// Press at `from`, move to `to` in steps, release: every command.
        fn drag(&mut self, from: Pos2, to: Pos2, button: PointerButton) -> Vec<Command> {
            let mut out = self.mv(from);
            out.extend(self.button(from, button, true));
            for k in 1..=4 {
                out.extend(self.mv(from + (to - from) * (k as f32 / 4.0)));
            }
            out.extend(self.button(to, button, false));
            out.extend(self.run(vec![]).0);
            out
        }

        fn click(&mut self, p: Pos2) -> Vec<Command> {
            let mut out = self.mv(p);
            out.extend(self.button(p, PointerButton::Primary, true));
            out.extend(self.button(p, PointerButton::Primary, false));
            out
        }

        fn key(&mut self, key: egui::Key, mods: Modifiers) {
            let e = |pressed| Event::Key {
                key,
                physical_key: None,
                pressed,
                repeat: false,
                modifiers: mods,
            };
            self.mods = mods;
            self.run(vec![e(true), e(false)]);
            self.mods = Modifiers::NONE;
            self.run(vec![]);
        }

        /// The curves drawn (line shapes inside the plot) and the key
        /// diamonds' mesh.
        fn painted(&mut self) -> (Vec<Vec<Pos2>>, Option<egui::Mesh>) {
            let (_, shapes) = self.run(vec![]);
            let mut lines = Vec::new();
            let mut mesh = None;
            let mut visit = |s: &egui::Shape| match s {
                egui::Shape::Path(p) if p.points.len() > 8 => lines.push(p.points.clone()),
                egui::Shape::Mesh(m)
                    if !m.vertices.is_empty()
                        && m.texture_id == egui::TextureId::default()
                        && m.indices.len() % 6 == 0
                        && m.vertices.len() % 8 == 0 =>
                {
                    mesh = Some((**m).clone())
                }
                _ => {}
            };
            each(&shapes, &mut visit);
            (lines, mesh)
        }
    }

    /// Every shape, nested ones too.
    fn each(shapes: &[egui::Shape], f: &mut dyn FnMut(&egui::Shape)) {
        for s in shapes {
            match s {
                egui::Shape::Vec(v) => each(v, f),
                s => f(s),
            }
        }
    }

    /// The second key (a key after frame 0) on the given channel.
    fn second(h: &Harness, c: usize) -> KeyId {
        (h.editor.channel_keys(h.node())[1].0, Channel::ALL[c])
    }

    #[test]
    fn without_a_selection_it_says_what_to_do_and_draws_no_plot() {
        let mut h = Harness::new();
        h.editor.apply(Command::Select(None));
        let (out, shapes) = h.run(vec![]);
        assert!(out.is_empty() && h.st.shown.is_none());
        let mut text = String::new();
        each(&shapes, &mut |s| {
            if let egui::Shape::Text(t) = s {
                text.push_str(&t.galley.job.text);
            }
        });
        assert!(text.contains("select a node"), "{text}");
    }

    #[test]
    fn it_frames_the_curves_and_draws_them_from_playback_with_keys_on_them() {
        let mut h = Harness::new();
        let (rect, view) = h.view();
        assert_eq!(view, framing(&h.editor, h.node(), &[false; 9], None, rect));
        assert!(rect.left() >= LIST && rect.height() == HEIGHT, "{rect:?}");
        let (lines, mesh) = h.painted();
        assert_eq!(lines.len(), 9, "a curve per channel");
        let frames = sample_frames(&view, rect, h.editor.doc().timeline.length());
        let curves = h.editor.channel_curves(h.node(), &frames);
        for (c, line) in Channel::ALL.iter().zip(&lines) {
            let want: Vec<Pos2> = frames
                .iter()
                .zip(&curves)
                .map(|(&f, v)| view.point(rect, f as f32, v[c.index()]))
                .collect();
            assert_eq!(line, &want, "{c:?}");
        }
        // Two diamonds (outline, fill) a key a channel.
        let keys = h.editor.channel_keys(h.node()).len();
        let mesh = mesh.expect("the keys");
        assert_eq!(mesh.vertices.len(), keys * 9 * 2 * 4);
        let k = second(&h, 0);
        let at = h.at(k);
        assert!(
            mesh.vertices
                .iter()
                .any(|v| (v.pos - (at - Vec2::new(0.0, KEY_RADIUS + 1.5))).length() < 1e-3)
        );
        // A hidden channel is neither drawn nor keyed.
        h.st.hidden[0] = true;
        let (lines, mesh) = h.painted();
        assert_eq!(lines.len(), 8);
        assert_eq!(mesh.unwrap().vertices.len(), keys * 8 * 2 * 4);
    }

    #[test]
    fn dragging_a_key_up_changes_its_value_by_the_distance_times_the_scale() {
        let mut h = Harness::new();
        let k = second(&h, 1);
        let from = h.at(k);
        let (_, view) = h.view();
        let out = h.drag(from, from - Vec2::new(0.0, 40.0), PointerButton::Primary);
        let drags: Vec<&KeyDrag> = out
            .iter()
            .filter_map(|c| match c {
                Command::Edit(Edit::DragKeys(d)) => Some(d),
                _ => None,
            })
            .collect();
        assert!(drags.len() >= 2, "{out:?}");
        let last = drags.last().unwrap();
        assert_eq!(last.node, h.node());
        assert_eq!(last.keys, vec![k]);
        assert_eq!(last.frames, 0);
        assert!(
            (last.value - 40.0 * view.values_per_point).abs() < 1e-4,
            "{}",
            last.value
        );
        // Values grow as it goes: the drag is counted from where it began.
        assert!(drags[0].value < last.value);
        assert!(out.ends_with(&[Command::EndGesture]) || out.contains(&Command::EndGesture));
        assert_eq!(h.st.selected, BTreeSet::from([k]));
    }

    #[test]
    fn a_last_move_that_comes_with_the_release_still_counts() {
        let mut h = Harness::new();
        let k = second(&h, 1);
        let from = h.at(k);
        let (_, view) = h.view();
        h.mv(from);
        h.button(from, PointerButton::Primary, true);
        h.mv(from - Vec2::new(0.0, 10.0));
        h.mv(from - Vec2::new(0.0, 20.0));
        // The pointer jumps to 40 up and the button comes up, one frame.
        let out = h.button(from - Vec2::new(0.0, 40.0), PointerButton::Primary, false);
        let last = out
            .iter()
            .rev()
            .find_map(|c| match c {
                Command::Edit(Edit::DragKeys(d)) => Some(d.clone()),
                _ => None,
            })
            .expect("the release's own step");
        assert!(
            (last.value - 40.0 * view.values_per_point).abs() < 1e-4,
            "{}",
            last.value
        );
        assert!(out.contains(&Command::EndGesture));
    }

    #[test]
    fn a_release_where_the_last_step_was_asks_for_nothing_again() {
        // Ctrl+Z can land in the frame the button comes up in: the drag
        // must not be asked for again after it.
        let mut h = Harness::new();
        let k = second(&h, 1);
        let from = h.at(k);
        h.mv(from);
        h.button(from, PointerButton::Primary, true);
        let to = from - Vec2::new(0.0, 30.0);
        h.mv(from - Vec2::new(0.0, 10.0));
        h.mv(to);
        h.editor.apply(Command::EndGesture);
        h.editor.apply(Command::Undo);
        let out = h.button(to, PointerButton::Primary, false);
        assert!(
            out.iter().all(|c| !matches!(c, Command::Edit(_))),
            "{out:?}"
        );
        assert!(h.editor.history().undo_label().is_none(), "still undone");
    }

    #[test]
    fn dragging_a_key_sideways_moves_it_in_time_and_the_selection_follows() {
        let mut h = Harness::new();
        let k = second(&h, 0);
        let from = h.at(k);
        let (_, view) = h.view();
        let dx = 6.0 / view.frames_per_point;
        let out = h.drag(from, from + Vec2::new(dx, 0.0), PointerButton::Primary);
        let last = out
            .iter()
            .rev()
            .find_map(|c| match c {
                Command::Edit(Edit::DragKeys(d)) => Some(d.clone()),
                _ => None,
            })
            .unwrap();
        assert_eq!(last.frames, 6);
        assert!(last.value.abs() < 1e-4);
        // Every step of the drag carries the key (by where it began).
        assert!(
            out.iter().all(|c| match c {
                Command::Edit(Edit::DragKeys(d)) => d.keys == vec![k],
                _ => true,
            }),
            "{out:?}"
        );
        assert_eq!(h.st.selected, BTreeSet::from([(k.0 + 6, k.1)]));
        let frames = h.frames();
        assert!(
            frames.contains(&(k.0 + 6)) && !frames.contains(&k.0),
            "{frames:?}"
        );
        // One undo step puts it back.
        h.editor.apply(Command::Undo);
        assert!(h.editor.history().undo_label().is_none());
        let frames = h.frames();
        assert!(
            frames.contains(&k.0) && !frames.contains(&(k.0 + 6)),
            "{frames:?}"
        );
    }

    #[test]
    fn clicks_select_keys_and_shift_toggles_them() {
        let mut h = Harness::new();
        let (a, b) = (second(&h, 0), second(&h, 1));
        h.click(h.at(a));
        assert_eq!(h.st.selected, BTreeSet::from([a]));
        h.click(h.at(b));
        assert_eq!(h.st.selected, BTreeSet::from([b]));
        h.mods = Modifiers::SHIFT;
        h.click(h.at(a));
        assert_eq!(h.st.selected, BTreeSet::from([a, b]));
        h.click(h.at(a));
        assert_eq!(h.st.selected, BTreeSet::from([b]));
        // Shift and an empty spot: nothing changes; without: all go.
        let (rect, _) = h.view();
        let empty = Pos2::new(rect.right() - 3.0, rect.top() + 3.0);
        h.click(empty);
        assert_eq!(h.st.selected, BTreeSet::from([b]));
        h.mods = Modifiers::NONE;
        h.click(empty);
        assert!(h.st.selected.is_empty());
    }

    #[test]
    fn a_box_selects_the_visible_keys_inside_it() {
        let mut h = Harness::new();
        let (rect, view) = h.view();
        let keys = h.editor.channel_keys(h.node());
        let (f0, f1) = (keys[1].0 as f32, keys[2].0 as f32);
        // From left of the second key to right of the third, over the whole height.
        let from = Pos2::new(view.x(rect, f0) - 2.0, rect.top() + 1.0);
        let to = Pos2::new(view.x(rect, f1) + 2.0, rect.bottom() - 1.0);
        h.drag(from, to, PointerButton::Primary);
        let want: BTreeSet<KeyId> = [keys[1].0, keys[2].0]
            .into_iter()
            .flat_map(|f| Channel::ALL.map(|c| (f, c)))
            .filter(|&(f, c)| {
                let vals = keys.iter().find(|k| k.0 == f).unwrap().1;
                rect.contains(view.point(rect, f as f32, vals[c.index()]))
            })
            .collect();
        assert!(!want.is_empty());
        assert_eq!(h.st.selected, want);
        // With a channel hidden, its keys stay out of a new box.
        h.st.hidden[0] = true;
        h.drag(from, to, PointerButton::Primary);
        assert!(h.st.selected.iter().all(|k| k.1 != Channel::ALL[0]));
        assert!(!h.st.selected.is_empty());
        // Shift adds to what was selected.
        h.st.selected = BTreeSet::from([(0, Channel::ALL[5])]);
        h.mods = Modifiers::SHIFT;
        h.drag(from, to, PointerButton::Primary);
        assert!(h.st.selected.contains(&(0, Channel::ALL[5])) && h.st.selected.len() > 1);
    }

    #[test]
    fn f_frames_everything_shift_f_the_selection_and_the_wheel_zooms() {
        let mut h = Harness::new();
        let (rect, all) = h.view();
        let k = second(&h, 2);
        h.st.selected = BTreeSet::from([k]);
        h.mv(rect.center());
        h.key(egui::Key::F, Modifiers::SHIFT);
        let (_, sel) = h.view();
        assert_eq!(
            sel,
            framing(&h.editor, h.node(), &[false; 9], Some(&h.st.selected), rect)
        );
        h.key(egui::Key::F, Modifiers::NONE);
        assert_eq!(h.view().1, all);
        // Outside the plot (on the channel list), F does nothing.
        h.st.view = Some(sel);
        h.run(vec![]);
        h.mv(Pos2::new(20.0, 50.0));
        h.key(egui::Key::F, Modifiers::NONE);
        assert_eq!(h.view().1, sel);
        h.st.view = Some(all);
        h.run(vec![]);
        // The wheel: time about the cursor; Ctrl values; Shift pans.
        let p = rect.center();
        h.mv(p);
        let wheel = |h: &mut Harness, mods| {
            h.mods = mods;
            h.run(vec![Event::MouseWheel {
                unit: egui::MouseWheelUnit::Point,
                delta: Vec2::new(0.0, 50.0),
                phase: egui::TouchPhase::Move,
                modifiers: mods,
            }]);
            for _ in 0..30 {
                h.run(vec![]);
            }
            h.mods = Modifiers::NONE;
            h.view().1
        };
        let z = wheel(&mut h, Modifiers::NONE);
        assert!(z.frames_per_point < all.frames_per_point, "zoomed in time");
        // 50 points of wheel zoom by e^(-50 * 0.003).
        let rate = z.frames_per_point / all.frames_per_point;
        assert!((rate - (-0.15f32).exp()).abs() < 1e-3, "{rate}");
        assert_eq!(z.values_per_point, all.values_per_point);
        assert!((z.frame_at(rect, p.x) - all.frame_at(rect, p.x)).abs() < 0.05);
        let v = wheel(&mut h, Modifiers::CTRL);
        assert!(v.values_per_point < z.values_per_point, "zoomed in value");
        assert_eq!(v.frames_per_point, z.frames_per_point);
        let s = wheel(&mut h, Modifiers::SHIFT);
        // 50 points of pan: 50 points' worth of frames back in time.
        let pan = (v.start - s.start) / v.frames_per_point;
        assert!((pan - 50.0).abs() < 0.5, "panned back in time: {pan}");
        assert_eq!(
            (s.frames_per_point, s.values_per_point),
            (v.frames_per_point, v.values_per_point)
        );
    }

    #[test]
    fn a_selection_ten_frames_wide_is_framed_as_it_is() {
        let mut h = Harness::new();
        let node = h.node();
        let free = (1..200)
            .find(|&f| {
                let fr = h.frames();
                !fr.contains(&f) && !fr.contains(&(f + 10))
            })
            .unwrap();
        for f in [free, free + 10] {
            h.editor.apply(Command::JumpTo(f));
            h.editor.apply(Command::Edit(Edit::KeySelected));
        }
        assert!(h.frames().contains(&free) && h.frames().contains(&(free + 10)));
        let c = Channel::ALL[0];
        let sel = BTreeSet::from([(free, c), (free + 10, c)]);
        let keys = h.editor.channel_keys(node);
        let value = |f: u32| keys.iter().find(|k| k.0 == f).unwrap().1[0];
        let (a, b) = (value(free), value(free + 10));
        let r = rect();
        assert_eq!(
            framing(&h.editor, node, &[false; 9], Some(&sel), r),
            GraphView::fit(r, (free as f32, free as f32 + 10.0), (a.min(b), a.max(b)))
        );
    }

    #[test]
    fn another_node_starts_with_no_keys_selected_and_its_own_view() {
        let mut h = Harness::new();
        let first = h.node();
        h.click(h.at((0, Channel::ALL[0])));
        assert_eq!(h.st.selected, BTreeSet::from([(0, Channel::ALL[0])]));
        let other = (0..h.editor.doc().timeline.scene().len())
            .find(|&n| n != first && h.editor.channel_keys(n).len() >= 2)
            .unwrap();
        h.editor.apply(Command::Select(Some(other)));
        h.run(vec![]);
        // Frame 0 is keyed on every node: only a new node's reset empties it.
        assert!(h.st.selected.is_empty());
        let (rect, view) = h.view();
        assert_eq!(view, framing(&h.editor, other, &[false; 9], None, rect));
    }

    #[test]
    fn a_press_takes_the_nearest_key_within_seven_points() {
        let mut h = Harness::new();
        let (rect, _) = h.view();
        let keys = h.editor.channel_keys(h.node());
        // A key whose neighbours on the plot are all more than 20 points off.
        let all: Vec<KeyId> = keys
            .iter()
            .flat_map(|k| Channel::ALL.map(|c| (k.0, c)))
            .collect();
        let lonely = *all
            .iter()
            .find(|&&k| {
                let p = h.at(k);
                rect.shrink(20.0).contains(p)
                    && all.iter().all(|&o| o == k || h.at(o).distance(p) > 20.0)
            })
            .expect("a key apart from the others");
        let p = h.at(lonely);
        h.click(p + Vec2::new(6.5, 0.0));
        assert_eq!(h.st.selected, BTreeSet::from([lonely]), "6.5 points off");
        h.click(p + Vec2::new(0.0, 9.0));
        assert!(
            h.st.selected.is_empty(),
            "9 points off: {:?}",
            h.st.selected
        );
        // Keys a few points apart: the one under the pointer, not another
        // within reach. Squeeze every value at one frame into 3 points.
        let (f, vals) = keys[1];
        let (lo, hi) = vals
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let mut v = h.view().1;
        v.values_per_point = (hi - lo) / 3.0;
        v.top = hi + (rect.height() / 2.0) * v.values_per_point;
        h.st.view = Some(v);
        h.run(vec![]);
        let unique = Channel::ALL
            .into_iter()
            .filter(|c| {
                let x = vals[c.index()];
                vals.iter().filter(|&&y| y == x).count() == 1 && x > lo
            })
            .collect::<Vec<_>>();
        assert!(!unique.is_empty());
        for c in unique {
            h.click(h.at((f, c)));
            assert_eq!(h.st.selected, BTreeSet::from([(f, c)]));
        }
    }

    #[test]
    fn dragging_an_unselected_key_selects_it_alone_or_with_shift_adds_it() {
        let mut h = Harness::new();
        let (a, b) = (second(&h, 0), second(&h, 1));
        h.click(h.at(a));
        let up = Vec2::new(0.0, -10.0);
        h.drag(h.at(b), h.at(b) + up, PointerButton::Primary);
        assert_eq!(h.st.selected, BTreeSet::from([b]));
        h.editor.apply(Command::Undo);
        h.run(vec![]);
        h.mods = Modifiers::SHIFT;
        h.drag(h.at(a), h.at(a) + up, PointerButton::Primary);
        assert_eq!(h.st.selected, BTreeSet::from([a, b]));
    }

    #[test]
    fn the_plot_starts_beside_the_channel_list() {
        let h = Harness::new();
        let (rect, _) = h.view();
        // The panel starts at egui's window margin, the list is LIST wide.
        assert!(
            rect.left() >= LIST + 4.0 && rect.left() <= LIST + 4.0 + 16.0,
            "{rect:?}"
        );
        assert!(rect.width() > 800.0 - LIST - 40.0, "{rect:?}");
    }

    #[test]
    fn the_middle_button_pans() {
        let mut h = Harness::new();
        let (rect, before) = h.view();
        let out = h.drag(
            rect.center(),
            rect.center() + Vec2::new(-50.0, 20.0),
            PointerButton::Middle,
        );
        assert!(
            out.iter().all(|c| !matches!(c, Command::Edit(_))),
            "{out:?}"
        );
        let after = h.view().1;
        let dx = (after.start - before.start) / before.frames_per_point;
        let dy = (after.top - before.top) / before.values_per_point;
        assert!(
            (dx - 50.0).abs() < 12.0 && (dy - 20.0).abs() < 8.0,
            "{dx} {dy}"
        );
        assert!(dx > 40.0 && dy > 0.0);
    }

    #[test]
    fn the_list_toggles_channels_and_shows_values_under_the_cursor() {
        let mut h = Harness::new();
        let (rect, view) = h.view();
        // Values at the current frame while the pointer is off the plot.
        let text = |shapes: &[egui::Shape]| {
            let mut t = String::new();
            each(shapes, &mut |s| {
                if let egui::Shape::Text(x) = s {
                    t.push_str(&x.galley.job.text);
                    t.push('|');
                }
            });
            t
        };
        let (_, shapes) = h.run(vec![]);
        let now = h.editor.channel_curves(h.node(), &[h.editor.frame()])[0];
        let t = text(&shapes);
        assert!(t.contains(&format!("frame {}", h.editor.frame())), "{t}");
        assert!(
            t.contains(&format!("{}  {:.3}", Channel::ALL[4].name(), now[4])),
            "{t}"
        );
        // On the plot: the frame under the pointer, and the point's value.
        let p = Pos2::new(view.x(rect, 12.0), rect.center().y);
        h.mv(p);
        let (_, shapes) = h.run(vec![]);
        let t = text(&shapes);
        assert!(t.contains("· frame 12"), "{t}");
        assert!(
            t.contains(&format!(
                "frame {:.1} · {:.3}",
                view.frame_at(rect, p.x),
                view.value_at(rect, p.y)
            )),
            "{t}"
        );
        let at12 = h.editor.channel_curves(h.node(), &[12])[0];
        assert!(
            t.contains(&format!("{}  {:.3}", Channel::ALL[0].name(), at12[0])),
            "{t}"
        );
        // A click on the first channel's box hides its curve.
        let lines = h.painted().0.len();
        let (_, shapes) = h.run(vec![]);
        let mut boxes: Vec<Rect> = Vec::new();
        each(&shapes, &mut |s| {
            if let egui::Shape::Rect(r) = s
                && r.rect.right() < LIST
                && r.rect.width() < 20.0
                && r.rect.width() > 6.0
            {
                boxes.push(r.rect);
            }
        });
        assert!(boxes.len() >= 9, "{boxes:?}");
        h.click(boxes[0].center());
        assert!(h.st.hidden[0]);
        assert_eq!(h.painted().0.len(), lines - 1);
        h.click(boxes[0].center());
        assert!(!h.st.hidden[0]);
    }

    #[test]
    fn a_right_click_offers_the_ease_presets_for_the_key_under_it() {
        let mut h = Harness::new();
        let k = second(&h, 0);
        let p = h.at(k);
        h.mv(p);
        h.button(p, PointerButton::Secondary, true);
        h.button(p, PointerButton::Secondary, false);
        assert_eq!(h.st.selected, BTreeSet::from([k]));
        // The menu is up: its first preset's button, clicked.
        let (_, shapes) = h.run(vec![]);
        let (label, shape) = super::super::tree::KEY_PRESETS[0];
        let mut at = None;
        each(&shapes, &mut |s| {
            if let egui::Shape::Text(t) = s
                && t.galley.job.text == label
            {
                at = Some(t.pos + t.galley.rect.center().to_vec2());
            }
        });
        let at = at.unwrap_or_else(|| panic!("the preset `{label}` is offered"));
        let out = h.click(at);
        assert!(
            out.contains(&Command::Edit(Edit::SetKeyShape {
                node: h.node(),
                frames: vec![k.0],
                shape,
            })),
            "{out:?}"
        );
    }

    #[test]
    fn the_playhead_and_the_end_are_drawn_where_they_are() {
        let mut h = Harness::new();
        h.editor.apply(Command::JumpTo(20));
        let (_, shapes) = h.run(vec![]);
        let (rect, view) = h.view();
        let mut verticals: Vec<(f32, f32)> = Vec::new();
        each(&shapes, &mut |s| {
            if let egui::Shape::LineSegment { points, stroke } = s
                && points[0].x == points[1].x
                && (points[0].y - rect.top()).abs() < 1e-3
            {
                verticals.push((points[0].x, stroke.width));
            }
        });
        let near = |x: f32, w: f32| verticals.iter().any(|v| (v.0 - x).abs() < 1e-3 && v.1 == w);
        assert!(near(view.x(rect, 20.0), 2.0), "the playhead: {verticals:?}");
        let length = h.editor.doc().timeline.length() as f32;
        assert!(near(view.x(rect, length), 1.0), "the end: {verticals:?}");
        // Grid lines at round frames, labelled.
        let step = grid_step(rect.width() * view.frames_per_point)
            .max(1.0)
            .round();
        let first = (view.frame_at(rect, rect.left()) / step).ceil() * step;
        assert!(near(view.x(rect, first), 1.0) && near(view.x(rect, first + step), 1.0));
    }

    /// Every round frame and value in the plot gets a grid line with its
    /// label just inside it (frames along the bottom, values on the left),
    /// and no line is drawn off the plot; as framed and panned.
    #[test]
    fn grid_lines_cover_the_plot_at_round_steps_with_their_labels_beside() {
        let mut h = Harness::new();
        let grid = Stroke::new(1.0, Color32::from_gray(45));
        // Panned by steps and a fraction each way, so that the plot's
        // edges lie past whole steps of either sign.
        let (rect, framed) = h.view();
        let fs0 = grid_step(rect.width() * framed.frames_per_point)
            .max(1.0)
            .round();
        let vs0 = grid_step(rect.height() * framed.values_per_point);
        for pan in [(0.0, 0.0), (2.37, 1.63), (-2.37, -1.63)] {
            let mut v = framed;
            v.start -= pan.0 * fs0;
            v.top += pan.1 * vs0;
            h.st.view = Some(v);
            let (_, shapes) = h.run(vec![]);
            let (rect, view) = h.view();
            let (mut xs, mut ys, mut texts) = (Vec::new(), Vec::new(), Vec::new());
            each(&shapes, &mut |s| match s {
                egui::Shape::LineSegment { points, stroke } if *stroke == grid => {
                    if points[0].x == points[1].x {
                        xs.push(points[0].x);
                    } else {
                        ys.push(points[0].y);
                    }
                }
                egui::Shape::Text(t) => {
                    texts.push((t.pos, t.galley.rect.size(), t.galley.job.text.clone()))
                }
                _ => {}
            });
            let labelled = |want: &str, left: f32, bottom: f32| {
                texts.iter().any(|(p, size, t)| {
                    t == want && (p.x - left).abs() < 0.5 && (p.y + size.y - bottom).abs() < 0.5
                })
            };
            // Frames: round steps across the whole width, one step apart.
            let fs = grid_step(rect.width() * view.frames_per_point)
                .max(1.0)
                .round();
            assert!(xs.len() >= 3, "{pan:?}: {xs:?}");
            for (i, &x) in xs.iter().enumerate() {
                assert!(x >= rect.left() && x < rect.right(), "{x} off {rect:?}");
                let f = view.frame_at(rect, x);
                assert!(
                    (f / fs - (f / fs).round()).abs() < 1e-3,
                    "frame {f}, step {fs}"
                );
                if i > 0 {
                    assert!((f - view.frame_at(rect, xs[i - 1]) - fs).abs() < 1e-2);
                }
                let l = label(f, fs);
                assert!(
                    labelled(&l, x + 2.0, rect.bottom() - 2.0),
                    "`{l}` at {x}: {texts:?}"
                );
            }
            let (first, last) = (
                view.frame_at(rect, xs[0]),
                view.frame_at(rect, xs[xs.len() - 1]),
            );
            assert!(
                view.x(rect, first - fs) < rect.left(),
                "{pan:?}: none missed on the left"
            );
            assert!(
                view.x(rect, last + fs) >= rect.right(),
                "{pan:?}: none missed on the right"
            );
            // Values: round steps up the whole height.
            let vs = grid_step(rect.height() * view.values_per_point);
            assert!(ys.len() >= 3, "{pan:?}: {ys:?}");
            for (i, &y) in ys.iter().enumerate() {
                assert!(y <= rect.bottom() && y > rect.top(), "{y} off {rect:?}");
                let v = view.value_at(rect, y);
                assert!(
                    (v / vs - (v / vs).round()).abs() < 1e-3,
                    "value {v}, step {vs}"
                );
                if i > 0 {
                    assert!((v - view.value_at(rect, ys[i - 1]) - vs).abs() < 1e-4 * vs.max(1.0));
                }
                let l = label(v, vs);
                assert!(
                    labelled(&l, rect.left() + 2.0, y - 1.0),
                    "`{l}` at {y}: {texts:?}"
                );
            }
            let (low, high) = (
                view.value_at(rect, ys[0]),
                view.value_at(rect, ys[ys.len() - 1]),
            );
            assert!(
                view.y(rect, low - vs) > rect.bottom(),
                "{pan:?}: none missed below"
            );
            assert!(
                view.y(rect, high + vs) <= rect.top(),
                "{pan:?}: none missed above"
            );
        }
    }

    /// Keys are drawn (two diamonds per shown channel) while they are within
    /// 8 points of the plot, so a key half past the edge still shows; keys
    /// farther off are left out.
    #[test]
    fn keys_just_past_the_plot_edges_are_drawn_and_farther_ones_left_out() {
        let mut h = Harness::new();
        let frames = h.frames();
        let k = frames[1];
        for (offset, from_left) in [
            (-12.0, true),
            (-4.0, true),
            (4.0, true),
            (-4.0, false),
            (4.0, false),
            (12.0, false),
        ] {
            let (rect, mut view) = h.view();
            let edge = if from_left { rect.left() } else { rect.right() };
            view.start = k as f32 - (edge + offset - rect.left()) * view.frames_per_point;
            h.st.view = Some(view);
            let (_, mesh) = h.painted();
            let (rect, view) = h.view();
            assert!((view.x(rect, k as f32) - (edge + offset)).abs() < 1e-3);
            let inside = frames
                .iter()
                .filter(|&&f| {
                    let x = view.x(rect, f as f32);
                    x >= rect.left() - 8.0 && x <= rect.right() + 8.0
                })
                .count();
            let diamonds = mesh.map_or(0, |m| m.vertices.len() / 4);
            assert_eq!(
                diamonds,
                inside * 9 * 2,
                "key {k} at {offset} from the {}",
                if from_left { "left" } else { "right" }
            );
            // (The test's own check: the key lies where it should, inside
            // the band or out of it.)
            let x = view.x(rect, k as f32);
            let k_in = x >= rect.left() - 8.0 && x <= rect.right() + 8.0;
            assert_eq!(k_in, (-8.0..=8.0).contains(&offset));
        }
    }

    /// A selected key is drawn a point larger than the others (outline
    /// included), in the selection's colour.
    #[test]
    fn a_selected_key_is_drawn_larger() {
        let mut h = Harness::new();
        let a = second(&h, 0);
        let b = (h.frames()[2], Channel::ALL[0]);
        h.st.selected = BTreeSet::from([a]);
        let (_, mesh) = h.painted();
        let mesh = mesh.expect("keys");
        // The sizes of the diamonds centred on a key: the outline's, then
        // the fill's.
        let sizes = |k: KeyId| {
            let at = h.at(k);
            let has = |d: Vec2| {
                mesh.vertices
                    .iter()
                    .any(|v| (v.pos - (at + d)).length() < 1e-3)
            };
            let mut r: Vec<f32> = mesh
                .vertices
                .iter()
                .map(|v| v.pos - at)
                .filter(|d| d.x.abs() < 1e-3 && d.y < 0.0)
                .map(|d| -d.y)
                .filter(|&r| {
                    has(Vec2::new(r, 0.0)) && has(Vec2::new(0.0, r)) && has(Vec2::new(-r, 0.0))
                })
                .collect();
            r.sort_by(|x, y| y.total_cmp(x));
            r.dedup();
            r
        };
        // (Other channels' keys of equal value may lie under the selected
        // one.)
        let (sa, sb) = (sizes(a), sizes(b));
        assert!(
            sa[0] == KEY_RADIUS + 2.5 && sa.contains(&(KEY_RADIUS + 1.0)),
            "{sa:?}"
        );
        assert!(
            sb[0] == KEY_RADIUS + 1.5 && sb.contains(&KEY_RADIUS),
            "{sb:?}"
        );
        let fill = Color32::from_rgb(255, 200, 60);
        let at = h.at(a);
        assert!(
            mesh.vertices
                .iter()
                .any(|v| v.color == fill && (v.pos - at).length() == KEY_RADIUS + 1.0)
        );
    }

    /// The readout of the point under the cursor sits in the plot's top
    /// right corner, inside it.
    #[test]
    fn the_cursor_readout_sits_inside_the_top_right_corner() {
        let mut h = Harness::new();
        let (rect, view) = h.view();
        h.mv(Pos2::new(view.x(rect, 12.0), rect.center().y));
        let (_, shapes) = h.run(vec![]);
        let mut at = None;
        each(&shapes, &mut |s| {
            if let egui::Shape::Text(t) = s
                && t.galley.job.text.starts_with("frame ")
                && t.galley.job.text.contains('·')
                && !t.galley.job.text.contains("  ")
            {
                at = Some(Rect::from_min_size(t.pos, t.galley.rect.size()));
            }
        });
        let at = at.expect("a readout");
        assert!(
            (at.right() - (rect.right() - 6.0)).abs() < 0.5,
            "{at:?} in {rect:?}"
        );
        assert!(
            (at.top() - (rect.top() + 4.0)).abs() < 0.5,
            "{at:?} in {rect:?}"
        );
    }
}
