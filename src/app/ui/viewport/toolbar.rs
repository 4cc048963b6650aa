//! The tool bar over the view's top-left corner: the tools, the axes,
//! IK, and the camera (look through it or orbit, camera to view, what the
//! camera is); under it the name of the node under the cursor.

use egui::{Align2, Color32, FontId, Rect, Vec2};

use crate::app::editor::{CameraState, Command, Edit, Editor, Space, Tool, ViewCamera};

/// Tool buttons over the top-left corner of the view.
pub(super) fn toolbar(ui: &mut egui::Ui, rect: Rect, editor: &Editor, out: &mut Vec<Command>) {
    let bar = Rect::from_min_size(rect.min + Vec2::new(8.0, 8.0), Vec2::new(760.0, 28.0));
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(bar));
    egui::Frame::popup(child.style())
        .inner_margin(egui::Margin::symmetric(4, 2))
        .show(&mut child, |ui| {
            ui.horizontal(|ui| {
                let now = editor.view().tool;
                for (tool, label, key) in [
                    (Tool::Select, "Select", "Q"),
                    (Tool::Translate, "Move", "G"),
                    (Tool::Rotate, "Rotate", "R"),
                    (Tool::Scale, "Scale", "S"),
                ] {
                    if ui
                        .selectable_label(now == tool, label)
                        .on_hover_text(key)
                        .clicked()
                    {
                        out.push(Command::SetTool(tool));
                    }
                }
                ui.separator();
                let space = editor.view().space;
                let label = match space {
                    Space::Local => "Local axes",
                    Space::Parent => "Parent axes",
                };
                if ui
                    .button(label)
                    .on_hover_text("L: the node's own axes or its parent's (Ctrl snaps)")
                    .clicked()
                {
                    out.push(Command::SetSpace(match space {
                        Space::Local => Space::Parent,
                        Space::Parent => Space::Local,
                    }));
                }
                let ik = editor.view().ik;
                if ui
                    .selectable_label(ik, "IK")
                    .on_hover_text(
                        "The move handle poses by the end of the chain: the joints above \
                         the node turn to follow it (or hold Alt while dragging)",
                    )
                    .clicked()
                {
                    out.push(Command::ToggleIk);
                }
                ui.separator();
                camera_controls(ui, editor, out);
            });
        });
    if let Some(h) = editor.hovered() {
        let name = editor.node_name(h);
        ui.painter_at(rect).text(
            rect.left_top() + Vec2::new(12.0, 44.0),
            Align2::LEFT_TOP,
            name,
            FontId::proportional(13.0),
            Color32::from_gray(230),
        );
    }
}

/// The camera part of the toolbar: look through the document's camera or
/// orbit freely, move the camera to the free view, and what the camera is.
fn camera_controls(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let through = matches!(editor.view().camera, ViewCamera::Stage);
    if ui
        .selectable_label(through, "Camera view")
        .on_hover_text(
            "C: look through the document's camera (what render draws), \
             or orbit freely (dragging also leaves it)",
        )
        .clicked()
    {
        out.push(Command::ToggleCameraView);
    }
    if !through
        && ui
            .button("Camera to view")
            .on_hover_text(
                "Ctrl+Alt+C: put the document's camera where you look from now; \
                 Keyframe it (K) keys it, auto-key keys it at once",
            )
            .clicked()
    {
        out.push(Command::Edit(Edit::CameraToView));
    }
    let (text, color) = match editor.camera_state() {
        CameraState::Unkeyed => ("camera: unkeyed", Color32::from_rgb(255, 190, 90)),
        CameraState::Keyed => ("camera: animated", Color32::from_rgb(120, 200, 255)),
        CameraState::Still => ("camera: still", Color32::from_gray(200)),
        CameraState::Framing => ("camera: framing the scene", Color32::from_gray(170)),
    };
    ui.label(egui::RichText::new(text).color(color));
}
