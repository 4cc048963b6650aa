//! The graph editor (View > Graph editor): the selected node's channels
//! over time, drawn from the same sampling as playback, its keys as points.
//! Drag a key up and down to change its value, sideways to move it in time
//! (frame 0 stays; a frame where the node has another key is refused);
//! drag on empty space to box-select (Shift adds); F frames every visible
//! curve, Shift+F the selected keys; the wheel zooms time about the cursor,
//! Ctrl+wheel the values, Shift+wheel pans time, a middle drag pans both.
//! The channel list toggles each curve and shows its value under the
//! cursor. Every drag is one undo step.
//!
//! As Blender's `space_graph/` splits it: here the frame's orchestration;
//! beside it `keys.rs` (a key by frame and channel), `view.rs` (the
//! mapping and the framing), `state.rs` (what is
//! kept between frames), `select.rs` (which keys the pointer picks),
//! `input.rs` (keys, wheel, drags and the menu), `draw.rs` (the plot) and
//! `channels.rs` (the colours and the channel list).

mod channels;
mod draw;
mod input;
mod keys;
mod select;
mod state;
mod view;

pub use keys::KeyId;
pub use state::GraphState;
pub use view::GraphView;

use egui::{Color32, Pos2, Rect, Sense, Vec2};

use crate::app::editor::{Command, Editor};
use state::Plot;

/// The graph editor's height, and the channel list's width, in points.
const HEIGHT: f32 = 230.0;
const LIST: f32 = 150.0;

/// One frame of the graph editor, the full width of `ui`: the selected
/// node's curves, what the pointer and the keys do to them (as commands),
/// and the channel list.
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
    st.show(node);
    let keys = editor.channel_keys(node);
    st.forget_missing(&keys);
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
        .get_or_insert_with(|| view::framing(editor, node, &st.hidden, None, rect));
    let mut plot = Plot {
        rect,
        view,
        keys: &keys,
        hidden: st.hidden,
    };
    let pointer = response.hover_pos();
    let on_plot = pointer.filter(|p| plot.contains(*p));

    // Keys: F frames all, Shift+F the selection (with the pointer on the plot).
    if let Some(p) = on_plot {
        input::navigate(ui, editor, node, st, &mut plot, p);
    }
    let shift = ui.input(|i| i.modifiers.shift);
    input::begin_drag(ui, &response, st, &plot, shift);
    let now = response.interact_pointer_pos();
    let moved = input::follow_drag(&response, st, &mut plot, node, now, out);
    if response.drag_stopped() {
        input::end_drag(st, &plot, moved, now.or(pointer), shift, out);
    }
    // Right-click: the ease presets for the selected keys (or the one under
    // the pointer).
    input::key_menu(&response, editor, node, st, &plot, pointer, out);
    if response.clicked()
        && let Some(p) = pointer
    {
        select::click(&mut st.selected, select::key_at(&plot, p), shift);
    }

    let plot_painter = painter.with_clip_rect(rect);
    draw::grid(&plot_painter, &plot);
    draw::end_and_playhead(&plot_painter, &plot, editor);
    draw::curves(&plot_painter, &plot, editor, node);
    draw::keys(&plot_painter, &plot, &st.selected);
    draw::selection_box(&plot_painter, st.drag.as_ref(), now);
    channels::channel_list(ui, editor, node, list, &plot, on_plot, &mut st.hidden);
    if let Some(p) = on_plot {
        draw::readout(&plot_painter, &plot, p);
    }
    st.view = Some(plot.view);
    st.shown = Some((rect, plot.view));
}

#[cfg(test)]
mod tests;
