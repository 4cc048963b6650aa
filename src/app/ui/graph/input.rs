//! What the graph editor does with the pointer and the keys: F frames
//! every visible curve and Shift+F the selected keys, the wheel zooms and
//! pans, a middle drag pans; a drag on a key moves the selected keys (a
//! command each step, one undo step in all), a drag on empty space draws a
//! selection box; clicks select, and a right-click offers the ease presets.

use std::collections::BTreeSet;

use egui::{Modifiers, PointerButton, Pos2, Rect, Response};

use super::select;
use super::state::{Drag, GraphState, Plot};
use super::view::framing;
use crate::app::editor::{Command, Edit, Editor, KeyDrag};
use crate::app::ui::tree::KEY_PRESETS;

/// F and Shift+F, and the wheel, with the pointer at `p` on the plot:
/// `plot`'s view as they leave it.
pub(super) fn navigate(
    ui: &mut egui::Ui,
    editor: &Editor,
    node: usize,
    st: &GraphState,
    plot: &mut Plot,
    p: Pos2,
) {
    let rect = plot.rect;
    let view = &mut plot.view;
    let (all, sel) = ui.input_mut(|i| {
        let sel = i.consume_key(Modifiers::SHIFT, egui::Key::F);
        (i.consume_key(Modifiers::NONE, egui::Key::F), sel)
    });
    if all {
        *view = framing(editor, node, &st.hidden, None, rect);
    }
    if sel {
        *view = framing(editor, node, &st.hidden, Some(&st.selected), rect);
    }
    let (scroll, mods, pinch) = ui.input(|i| (i.smooth_scroll_delta, i.modifiers, i.zoom_delta()));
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

/// A drag that begins this frame: the middle button pans; the first drags
/// the key it was pressed on (selecting it first) or draws a box.
pub(super) fn begin_drag(
    ui: &egui::Ui,
    response: &Response,
    st: &mut GraphState,
    plot: &Plot,
    shift: bool,
) {
    if response.drag_started_by(PointerButton::Middle) {
        st.drag = Some(Drag::Pan);
    }
    if response.drag_started_by(PointerButton::Primary)
        && let Some(origin) = ui.input(|i| i.pointer.press_origin())
    {
        st.drag = Some(match select::key_at(plot, origin) {
            Some(k) => {
                select::grab(&mut st.selected, k, shift);
                Drag::Keys { origin, sent: None }
            }
            None => Drag::Select { origin },
        });
    }
}

/// A drag under way, the pointer at `now`: a pan moves the view; a drag of
/// keys asks for them to move by what the drag covers. Returns that (the
/// frames and the value), zero for anything else.
pub(super) fn follow_drag(
    response: &Response,
    st: &mut GraphState,
    plot: &mut Plot,
    node: usize,
    now: Option<Pos2>,
    out: &mut Vec<Command>,
) -> (i64, f32) {
    let view = &mut plot.view;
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
    moved
}

/// The end of a drag: the selection follows keys moved by `moved` (one
/// undo step ends), or takes the keys inside the box drawn to `end` (Shift
/// adds them).
pub(super) fn end_drag(
    st: &mut GraphState,
    plot: &Plot,
    moved: (i64, f32),
    end: Option<Pos2>,
    shift: bool,
    out: &mut Vec<Command>,
) {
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
            if let Some(p) = end {
                if !shift {
                    st.selected.clear();
                }
                st.selected
                    .extend(select::keys_in(plot, Rect::from_two_pos(origin, p)));
            }
        }
        _ => {}
    }
}

/// A right-click selects the key under the pointer (unless it is selected
/// already); the menu then offers the ease presets for the selected keys.
pub(super) fn key_menu(
    response: &Response,
    editor: &Editor,
    node: usize,
    st: &mut GraphState,
    plot: &Plot,
    pointer: Option<Pos2>,
    out: &mut Vec<Command>,
) {
    if response.secondary_clicked()
        && let Some(k) = pointer.and_then(|p| select::key_at(plot, p))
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
        for (label, shape) in KEY_PRESETS {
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
}
