//! The menu bar: File, Edit, Pose and View (with View > Quality), then the
//! document's name, marked while it has unsaved work.

use super::dialogs::Purpose;
use crate::app::adaptive::Quality;
use crate::app::editor::{Command, Edit, Editor, ViewCamera};

/// The menus of the bar in `ui`, and the document's name after them.
pub(super) fn menus(
    ui: &mut egui::Ui,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    ui.menu_button("File", |ui| file_menu(ui, editor, open_dialog, out));
    ui.menu_button("Edit", |ui| edit_menu(ui, editor, out));
    ui.menu_button("Pose", |ui| pose_menu(ui, editor, out));
    ui.menu_button("View", |ui| view_menu(ui, editor, out));
    ui.label(format!(
        "{}{}",
        editor.name(),
        if editor.has_unsaved_work() {
            " (unsaved)"
        } else {
            ""
        }
    ));
}

fn file_menu(
    ui: &mut egui::Ui,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    if ui.button("New  (Ctrl+N)").clicked() {
        out.push(Command::New);
    }
    if ui.button("Open…  (Ctrl+O)").clicked() {
        *open_dialog = Some(Purpose::Open);
    }
    if ui
        .button("Import…")
        .on_hover_text("A glTF (.gltf, .glb) or OBJ model, or BVH motion capture; Save writes a keyframe file beside it")
        .clicked()
    {
        *open_dialog = Some(Purpose::Import);
    }
    if ui
        .add_enabled(editor.path().is_some(), egui::Button::new("Save  (Ctrl+S)"))
        .clicked()
    {
        out.push(Command::Save);
    }
    if ui.button("Save As…  (Ctrl+Shift+S)").clicked() {
        *open_dialog = Some(Purpose::SaveAs);
    }
    if ui.button("Export glTF…").clicked() {
        *open_dialog = Some(Purpose::ExportGltf);
    }
    ui.separator();
    if ui.button("Quit  (Ctrl+Q)").clicked() {
        out.push(Command::Quit);
    }
}

/// Copy and paste a pose (as it was, or mirrored onto the other side),
/// reset to rest, select the other side's joint: for the selected node and
/// everything under it, or the whole scene with nothing selected.
fn pose_menu(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let of = match editor.selected() {
        Some(n) => format!("of {} and below", editor.node_name(n)),
        None => "of every node".to_string(),
    };
    if ui
        .button("Copy pose")
        .on_hover_text(format!("The pose at this frame {of}"))
        .clicked()
    {
        out.push(Command::CopyPose);
    }
    let copied = editor.pose_copied() > 0;
    if ui
        .add_enabled(copied, egui::Button::new("Paste pose"))
        .on_disabled_hover_text("Copy a pose first")
        .clicked()
    {
        out.push(Command::Edit(Edit::PastePose { mirrored: false }));
    }
    if ui
        .add_enabled(copied, egui::Button::new("Paste mirrored"))
        .on_hover_text("Onto the other side's joints (hand.L onto hand.R, LeftArm onto RightArm), across the character's mirror plane")
        .on_disabled_hover_text("Copy a pose first")
        .clicked()
    {
        out.push(Command::Edit(Edit::PastePose { mirrored: true }));
    }
    ui.separator();
    if ui
        .button("Reset to rest")
        .on_hover_text(format!("The rest pose {of} (a skin's bind pose)"))
        .clicked()
    {
        out.push(Command::Edit(Edit::ResetPose));
    }
    if ui
        .add_enabled(
            editor.selected().is_some(),
            egui::Button::new("Select other side"),
        )
        .clicked()
    {
        out.push(Command::SelectMirror);
    }
}

fn edit_menu(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    undo_redo(ui, editor, out);
    ui.separator();
    if ui.button("Keyframe it  (Shift+K)").clicked() {
        out.push(Command::Edit(Edit::KeyframeIt));
    }
    if ui
        .add_enabled(
            editor.selected().is_some(),
            egui::Button::new("Key selected  (K)"),
        )
        .clicked()
    {
        out.push(Command::Edit(Edit::KeySelected));
    }
    let key = editor.selection().key;
    let remove = ui
        .add_enabled(
            key.is_some_and(|k| k != 0),
            egui::Button::new("Remove Keyframe  (Delete)"),
        )
        .on_disabled_hover_text(if key == Some(0) {
            "Frame 0 is the first keyframe and cannot be removed"
        } else {
            "Select a keyframe in the strip first"
        });
    if remove.clicked()
        && let Some(k) = key
    {
        out.push(Command::Edit(Edit::RemoveKeyframe(k)));
    }
    ui.separator();
    let sel = editor.selected();
    if ui
        .add_enabled(
            sel.is_some(),
            egui::Button::new("Duplicate node  (Shift+D)"),
        )
        .clicked()
        && let Some(n) = sel
    {
        out.push(Command::Edit(Edit::DuplicateNode(n)));
    }
    if ui
        .add_enabled(sel.is_some(), egui::Button::new("Delete node  (X)"))
        .clicked()
        && let Some(n) = sel
    {
        out.push(Command::Edit(Edit::DeleteNode(n)));
    }
}

/// Undo and Redo, each with what it would undo or redo.
fn undo_redo(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let undo = editor.history().undo_label();
    let label = undo.map_or("Undo".to_string(), |l| format!("Undo {l}"));
    if ui
        .add_enabled(
            undo.is_some(),
            egui::Button::new(format!("{label}  (Ctrl+Z)")),
        )
        .clicked()
    {
        out.push(Command::Undo);
    }
    let redo = editor.history().redo_label();
    let label = redo.map_or("Redo".to_string(), |l| format!("Redo {l}"));
    if ui
        .add_enabled(
            redo.is_some(),
            egui::Button::new(format!("{label}  (Ctrl+Shift+Z)")),
        )
        .clicked()
    {
        out.push(Command::Redo);
    }
}

fn view_menu(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    camera_items(ui, editor, out);
    overlay_items(ui, editor, out);
    ui.menu_button("Quality", |ui| quality_menu(ui, editor, out));
    if ui.button("Keyboard shortcuts  (H)").clicked() {
        out.push(Command::ToggleHelp);
    }
}

/// Looking through the document's camera, moving it to the view, and
/// ending its animation.
fn camera_items(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    if ui.button("Look through the camera  (F)").clicked() {
        out.push(Command::FrameScene);
    }
    let free = matches!(editor.view().camera, ViewCamera::Free(_));
    if ui
        .add_enabled(free, egui::Button::new("Camera to view  (Ctrl+Alt+C)"))
        .on_disabled_hover_text("Orbit away from the camera first (drag, or C)")
        .clicked()
    {
        out.push(Command::Edit(Edit::CameraToView));
    }
    if ui
        .add_enabled(
            editor.doc().timeline.camera_keyed(),
            egui::Button::new("Stop animating the camera"),
        )
        .on_hover_text("The camera stays where it is at this frame, in every frame")
        .clicked()
    {
        out.push(Command::Edit(Edit::StillCamera));
    }
}

/// What the view shows besides the scene: the motion path, the onion
/// skin, the graph editor and the bones.
fn overlay_items(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let mut path = editor.view().motion_path;
    if ui.checkbox(&mut path, "Motion path  (P)").changed() {
        out.push(Command::ToggleMotionPath);
    }
    let mut onion = editor.view().onion_skin;
    if ui.checkbox(&mut onion, "Onion skin  (O)").changed() {
        out.push(Command::ToggleOnionSkin);
    }
    let mut graph = editor.view().graph;
    if ui
        .checkbox(&mut graph, "Graph editor")
        .on_hover_text("The selected node's curves over time, above the keyframe strip")
        .changed()
    {
        out.push(Command::ToggleGraph);
    }
    let mut bones = editor.view().bones;
    if ui
        .checkbox(&mut bones, "Bones  (B)")
        .on_hover_text("The skeletons of skinned meshes: click a joint to select it")
        .changed()
    {
        out.push(Command::ToggleBones);
    }
}

/// View > Quality: Adaptive, Full or Fast, and the frame rate Adaptive
/// holds.
fn quality_menu(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let policy = editor.view().policy;
    for q in Quality::ALL {
        if ui
            .radio(policy.quality == q, q.name())
            .on_hover_text(q.help())
            .clicked()
        {
            out.push(Command::SetQuality(q));
        }
    }
    ui.separator();
    let mut fps = policy.target_fps;
    let field = ui
        .add_enabled(
            policy.quality == Quality::Adaptive,
            egui::DragValue::new(&mut fps)
                .range(1.0..=240.0)
                .speed(1.0)
                .suffix(" frames/s"),
        )
        .on_hover_text("The frame rate Adaptive holds while anything moves");
    if field.changed() {
        out.push(Command::SetTargetFps(fps));
    }
}
