//! What the pointer does on the keyframe strip: dragging a diamond moves
//! that keyframe (frame 0 stays), dragging elsewhere scrubs; a click
//! selects a keyframe and goes to it, or goes to the frame under it; a
//! right-click selects a keyframe and offers to remove it, or its key of
//! the selected node.

use egui::{PointerButton, Pos2, Response};

use super::state::{Moving, StripState};
use super::view::{Strip, keys_selected};
use crate::app::editor::{Command, Edit, Editor};

/// The keyframe whose diamond is under `p`, the nearest in x.
pub(super) fn key_at(strip: &Strip, editor: &Editor, p: Pos2) -> Option<u32> {
    editor
        .doc()
        .timeline
        .frames()
        .iter()
        .copied()
        .filter(|&k| (p.x - strip.x(k as f32)).abs() < 6.0 && (p.y - strip.keys_y).abs() < 12.0)
        .min_by_key(|&k| ((p.x - strip.x(k as f32)).abs() * 100.0) as u32)
}

/// A drag: of a diamond (not frame 0's), it moves that keyframe, shown
/// where it would land until the button comes up; elsewhere it scrubs.
pub(super) fn drag(
    ui: &egui::Ui,
    response: &Response,
    editor: &Editor,
    strip: &Strip,
    st: &mut StripState,
    out: &mut Vec<Command>,
) {
    let frame_at = |x: f32| strip.view.frame_at(strip.rect, x, editor.last_frame());
    if response.drag_started_by(PointerButton::Primary) {
        let origin = ui.input(|i| i.pointer.press_origin());
        if let Some(k) = origin
            .and_then(|o| key_at(strip, editor, o))
            .filter(|&k| k != 0)
        {
            st.moving = Some(Moving { from: k, to: k });
            out.push(Command::SelectKeyframe(Some(k)));
        }
    }
    if response.dragged_by(PointerButton::Primary)
        && let Some(p) = response.interact_pointer_pos()
    {
        match &mut st.moving {
            Some(m) => m.to = frame_at(p.x).max(1),
            None => {
                if frame_at(p.x) != editor.frame() {
                    out.push(Command::JumpTo(frame_at(p.x)));
                }
            }
        }
    }
    if response.drag_stopped()
        && let Some(Moving { from, to }) = st.moving.take()
        && from != to
    {
        // The editor moves the selection with the key if the move is taken.
        out.push(Command::Edit(Edit::MoveKeyframe { from, to }));
    }
}

/// Clicks: on a diamond (`hovered`) it selects that keyframe and goes
/// there, elsewhere it goes to the frame under the pointer; a right-click
/// on a diamond selects it.
pub(super) fn clicks(
    response: &Response,
    editor: &Editor,
    strip: &Strip,
    hovered: Option<u32>,
    pointer: Option<Pos2>,
    out: &mut Vec<Command>,
) {
    if response.clicked() {
        match (hovered, pointer) {
            (Some(k), _) => {
                out.push(Command::SelectKeyframe(Some(k)));
                out.push(Command::JumpTo(k));
            }
            (None, Some(p)) => out.push(Command::JumpTo(strip.view.frame_at(
                strip.rect,
                p.x,
                editor.last_frame(),
            ))),
            _ => {}
        }
    }
    if response.secondary_clicked()
        && let Some(k) = hovered
    {
        out.push(Command::SelectKeyframe(Some(k)));
    }
}

/// The right-click menu of the selected keyframe: remove it, or remove the
/// selected node's key from it.
pub(super) fn keyframe_menu(response: &Response, editor: &Editor, out: &mut Vec<Command>) {
    response.context_menu(|ui| match editor.selection().key {
        Some(k) => {
            ui.label(format!("Keyframe at frame {k}"));
            let remove = ui.add_enabled(k != 0, egui::Button::new("Remove Keyframe"));
            let remove = remove
                .on_disabled_hover_text("Frame 0 is the first keyframe and cannot be removed");
            if remove.clicked() {
                out.push(Command::Edit(Edit::RemoveKeyframe(k)));
                ui.close();
            }
            if let Some(n) = editor.selected() {
                let name = editor.node_name(n);
                let unkey = ui.add_enabled(
                    k != 0 && keys_selected(editor, k),
                    egui::Button::new(format!("Remove the key of {name}")),
                );
                let why = if k == 0 {
                    "Frame 0 keys every node"
                } else {
                    "This keyframe does not key it"
                };
                if unkey.on_disabled_hover_text(why).clicked() {
                    out.push(Command::Edit(Edit::UnkeySelected(k)));
                    ui.close();
                }
            }
        }
        None => {
            ui.label("Right-click a keyframe diamond");
        }
    });
}
