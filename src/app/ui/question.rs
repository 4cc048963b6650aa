//! The question about unsaved changes before a quit, an open or a new
//! document: Save (keying an unkeyed pose first), Discard or Cancel.

use super::dialogs::Purpose;
use crate::app::editor::{Answer, Command, Editor, Pending};

/// The question, while one is pending, unless its Save is asking where
/// (the dialog must not sit under it, where it takes no clicks). A Save
/// without a file opens Save As.
pub(super) fn unsaved_question(
    ctx: &egui::Context,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    let Some(pending) = editor
        .prompts()
        .pending
        .as_ref()
        .filter(|_| !editor.prompts().choosing_path)
    else {
        return;
    };
    egui::Modal::new(egui::Id::new("unsaved")).show(ctx, |ui| {
        ui.heading("Unsaved changes");
        let what = if editor.is_dirty() {
            "the changes"
        } else {
            "the pose"
        };
        ui.label(match pending {
            Pending::Quit => format!("Save {what} before quitting?"),
            Pending::Open(p) => format!("Save {what} before opening {}?", p.display()),
            Pending::New => format!("Save {what} before starting a new document?"),
        });
        if editor.has_unkeyed() {
            ui.label(format!(
                "The pose at frame {} is not keyed: Save keys it first.",
                editor.frame()
            ));
        }
        let save = if editor.has_unkeyed() {
            "Key and save"
        } else {
            "Save"
        };
        ui.horizontal(|ui| {
            if ui.button(save).clicked() {
                out.push(Command::Answer(Answer::Save));
                if editor.path().is_none() {
                    *open_dialog = Some(Purpose::SaveAs);
                }
            }
            if ui.button("Discard").clicked() {
                out.push(Command::Answer(Answer::Discard));
            }
            if ui.button("Cancel").clicked() {
                out.push(Command::Answer(Answer::Cancel));
            }
        });
    });
}
