//! The keyframe strip under the timeline's controls: a diamond per
//! keyframe that can be selected, dragged to another frame or removed, a
//! playhead to scrub, and zoom (wheel) and pan (Shift+wheel or middle
//! drag). As the graph editor is: here the frame's orchestration; beside
//! it `view.rs` (the view of time), `state.rs` (what is kept between
//! frames), `input.rs` (drags, clicks, the menu) and `draw.rs`.

mod draw;
mod input;
mod state;
mod view;

pub use state::StripState;

use egui::{Sense, Vec2};

use crate::app::editor::{Command, Editor};
use view::{Strip, StripView};

/// The strip's height, in points.
const HEIGHT: f32 = 44.0;

/// One frame of the keyframe strip, the full width of `ui`.
pub fn keyframe_strip(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut StripState,
    out: &mut Vec<Command>,
) {
    // Up to frame `length`, where a keyframe closes a loop.
    let last = editor.doc().timeline.length().max(1) as f32;
    let (rect, response) = ui.allocate_exact_size(
        Vec2::new(ui.available_width(), HEIGHT),
        Sense::click_and_drag(),
    );
    let fit = StripView::fit(rect, last);
    let view = view::navigate(ui, &response, rect, st.view.unwrap_or(fit), last);
    st.keep(view, fit);
    let strip = Strip::new(rect, view);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
    draw::ruler(&painter, &strip, last);
    draw::end(&painter, &strip, editor);

    let pointer = response.hover_pos();
    let hovered = pointer.and_then(|p| input::key_at(&strip, editor, p));
    // Dragging a diamond moves that keyframe; dragging elsewhere scrubs.
    input::drag(ui, &response, editor, &strip, st, out);
    input::clicks(&response, editor, &strip, hovered, pointer, out);

    // The playhead, then the diamonds over it.
    draw::playhead(&painter, &strip, editor);
    draw::diamonds(&painter, &strip, editor, st.moving, hovered);
    draw::hint(&painter, &strip, last);
    input::keyframe_menu(&response, editor, out);
}
