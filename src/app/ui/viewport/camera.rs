//! The mouse moves the view's camera: left drag orbits, right or middle
//! drag pans, the wheel zooms (each leaves the document's camera for a
//! free orbit).

use egui::{PointerButton, Rect, Vec2};

use crate::app::editor::Command;

/// Left drag orbits, right or middle drag pans, the wheel zooms.
pub(super) fn camera(ui: &egui::Ui, response: &egui::Response, rect: Rect, out: &mut Vec<Command>) {
    let d = response.drag_delta();
    if response.dragged_by(PointerButton::Primary) && d != Vec2::ZERO {
        out.push(Command::Orbit {
            yaw: -d.x * 0.008,
            pitch: d.y * 0.008,
        });
    }
    if (response.dragged_by(PointerButton::Secondary) || response.dragged_by(PointerButton::Middle))
        && d != Vec2::ZERO
    {
        out.push(Command::Pan {
            dx: -d.x / rect.height(),
            dy: d.y / rect.height(),
        });
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            out.push(Command::Zoom((-scroll * 0.002).exp()));
        }
    }
}
