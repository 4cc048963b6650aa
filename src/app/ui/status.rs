//! The status line under the timeline: the last message, readable on a
//! backdrop of its own; on the right, the viewport's internal size and
//! frame rate while it is lowered, or how far a still picture drawn band
//! by band got.

use egui::Color32;

use crate::app::editor::Editor;

/// What the viewport drew: its frame rate, the scene's internal size when
/// Adaptive or Fast lowered it, and how far a still picture drawn band by
/// band got (bands drawn, bands).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drawn {
    pub lowered: Option<(u32, u32)>,
    pub fps: Option<f64>,
    pub refining: Option<(u32, u32)>,
}

/// The status line: the last message, readable on a backdrop of its own;
/// on the right, the viewport's internal size and frame rate while it is
/// lowered.
pub(super) fn status(ui: &mut egui::Ui, editor: &Editor, drawn: &Drawn) {
    // One row whatever it holds: the view's size must not change with the
    // note (a still view would lower itself again).
    ui.horizontal_centered(|ui| {
        match &editor.prompts().message {
            Some(m) => {
                let color = if m.error {
                    Color32::from_rgb(255, 120, 110)
                } else {
                    Color32::from_gray(225)
                };
                ui.colored_label(color, &m.text);
            }
            None => {
                ui.weak("Click a mesh to select it; H lists the shortcuts.");
            }
        }
        if let Some(note) = lowered_note(drawn) {
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.weak(note)
                    .on_hover_text("View > Quality: the picture is drawn smaller while it moves");
            });
        } else if let Some((done, of)) = drawn.refining {
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.weak(format!("refining {done}/{of}")).on_hover_text(
                    "View > Quality: the full picture is drawn band by band while it is still",
                );
            });
        }
    });
}

/// "640x360 · 31 fps" while the viewport is lowered.
fn lowered_note(drawn: &Drawn) -> Option<String> {
    let (w, h) = drawn.lowered?;
    Some(match drawn.fps {
        Some(fps) => format!("{w}x{h} · {fps:.0} fps"),
        None => format!("{w}x{h}"),
    })
}
