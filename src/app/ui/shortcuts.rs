//! The keyboard: the shortcuts (chords with Ctrl or Shift first, then the
//! plain keys), and the window that lists them (H or F1).

use egui::{Key, Modifiers};

use super::dialogs::Purpose;
use crate::app::editor::{Command, Edit, Editor, Space, Tool};

/// Every shortcut and what it does, as the help window lists them.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "Play! / stop"),
    ("K", "key the selected node (nothing selected: Keyframe it)"),
    ("Shift+K", "Keyframe it: key every node"),
    (
        "Alt while dragging the move handle",
        "pose by IK: the chain above follows",
    ),
    ("Left / Right", "previous / next frame"),
    ("Home / End", "first / last frame"),
    ("Delete", "remove the selected keyframe"),
    ("Q / G / R / S", "select / move / rotate / scale tool"),
    ("L", "local or parent axes"),
    (
        "Ctrl while dragging",
        "snap: 0.1 units, 15°, 0.1 of the scale",
    ),
    ("Esc or right-click while dragging", "cancel the drag"),
    ("Shift+D / X", "duplicate / delete the selected node"),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z or Ctrl+Y", "redo"),
    ("F", "look through the document's camera"),
    ("C", "camera view or free orbit"),
    (
        "Ctrl+Alt+C",
        "camera to view (K keys it: an animated camera)",
    ),
    ("P / O", "motion path / onion skin"),
    (
        "Ctrl+N / Ctrl+O / Ctrl+S / Ctrl+Shift+S",
        "new / open / save / save as",
    ),
    ("Ctrl+Q", "quit"),
    ("H or F1", "this help"),
    ("Esc", "dismiss the message, or deselect"),
    (
        "Left drag / right drag / wheel",
        "orbit / pan / zoom the view (leaves the camera view)",
    ),
    (
        "Click / Alt+click",
        "select the joint that moves the mesh under the cursor / the mesh itself",
    ),
    ("[ / ]", "select the parent / the first child"),
];

/// The keyboard's shortcuts, unless a field has the keyboard, or a
/// question or a dialog is up (`dialog_open`). `dragging`: a handle is
/// being dragged (Esc is the viewport's then).
pub(super) fn shortcuts(
    ctx: &egui::Context,
    editor: &Editor,
    dialog_open: bool,
    dragging: bool,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    if ctx.egui_wants_keyboard_input() || editor.prompts().pending.is_some() || dialog_open {
        return; // typing in a field, or a dialog is up
    }
    let menu_open = egui::Popup::is_any_open(ctx);
    ctx.input_mut(|i| {
        chords(i, editor, open_dialog, out);
        plain_keys(i, editor, menu_open, dragging, out);
    });
}

/// Ctrl and Shift chords: undo and redo, the file, the camera, keying.
fn chords(
    i: &mut egui::InputState,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    let shift = Modifiers::SHIFT;
    let ctrl = Modifiers::COMMAND;
    let ctrl_shift = Modifiers::COMMAND | Modifiers::SHIFT;
    // The longer chords first, so that Ctrl+Shift+Z is not taken for Ctrl+Z.
    if i.consume_key(ctrl_shift, Key::Z) || i.consume_key(ctrl, Key::Y) {
        out.push(Command::Redo);
    }
    if i.consume_key(ctrl, Key::Z) {
        out.push(Command::Undo);
    }
    if i.consume_key(ctrl_shift, Key::S) {
        *open_dialog = Some(Purpose::SaveAs);
    }
    if i.consume_key(ctrl, Key::S) {
        out.push(Command::Save);
    }
    if i.consume_key(ctrl, Key::N) {
        out.push(Command::New);
    }
    if i.consume_key(ctrl, Key::O) {
        *open_dialog = Some(Purpose::Open);
    }
    if i.consume_key(ctrl, Key::Q) {
        out.push(Command::Quit);
    }
    if i.consume_key(ctrl | Modifiers::ALT, Key::C) {
        out.push(Command::Edit(Edit::CameraToView));
    }
    if i.consume_key(shift, Key::D)
        && let Some(n) = editor.selected()
    {
        out.push(Command::Edit(Edit::DuplicateNode(n)));
    }
    if i.consume_key(shift, Key::K) {
        out.push(Command::Edit(Edit::KeyframeIt));
    }
}

/// Keys without a modifier: time, keying, the camera, tools, the tree,
/// overlays, Esc, deleting.
fn plain_keys(
    i: &mut egui::InputState,
    editor: &Editor,
    menu_open: bool,
    dragging: bool,
    out: &mut Vec<Command>,
) {
    // Every press counts: a held arrow's repeats can come several a frame.
    let steps = i.count_and_consume_key(Modifiers::NONE, Key::ArrowRight) as i64
        - i.count_and_consume_key(Modifiers::NONE, Key::ArrowLeft) as i64;
    if steps != 0 {
        out.push(Command::Step(steps));
    }
    let mut key = |k: Key| i.consume_key(Modifiers::NONE, k);
    if key(Key::Space) {
        out.push(Command::TogglePlay);
    }
    if key(Key::K) {
        out.push(Command::Edit(match editor.selected() {
            Some(_) => Edit::KeySelected,
            None => Edit::KeyframeIt,
        }));
    }
    if key(Key::Home) {
        out.push(Command::JumpToStart);
    }
    if key(Key::End) {
        out.push(Command::JumpToEnd);
    }
    if key(Key::F) {
        out.push(Command::FrameScene);
    }
    if key(Key::C) {
        out.push(Command::ToggleCameraView);
    }
    if key(Key::H) || key(Key::F1) {
        out.push(Command::ToggleHelp);
    }
    for (k, tool) in [
        (Key::Q, Tool::Select),
        (Key::G, Tool::Translate),
        (Key::R, Tool::Rotate),
        (Key::S, Tool::Scale),
    ] {
        if key(k) {
            out.push(Command::SetTool(tool));
        }
    }
    if key(Key::L) {
        out.push(Command::SetSpace(match editor.view().space {
            Space::Local => Space::Parent,
            Space::Parent => Space::Local,
        }));
    }
    if key(Key::OpenBracket) {
        out.push(Command::SelectParent);
    }
    if key(Key::CloseBracket) {
        out.push(Command::SelectChild);
    }
    if key(Key::P) {
        out.push(Command::ToggleMotionPath);
    }
    if key(Key::O) {
        out.push(Command::ToggleOnionSkin);
    }
    if key(Key::B) {
        out.push(Command::ToggleBones);
    }
    // Esc with a menu open is the menu's (it closes, nothing else
    // happens: not consumed here); while dragging it cancels the drag
    // (the viewport sees it).
    if !menu_open && !dragging && key(Key::Escape) {
        if editor.prompts().message.is_some() {
            out.push(Command::DismissMessage);
        } else {
            out.push(Command::Select(None));
        }
    }
    if key(Key::X)
        && let Some(n) = editor.selected()
    {
        out.push(Command::Edit(Edit::DeleteNode(n)));
    }
    if key(Key::Delete)
        && let Some(k) = editor.selection().key
    {
        out.push(Command::Edit(Edit::RemoveKeyframe(k)));
    }
}

/// The window of keyboard shortcuts (H or F1) while it is asked for;
/// closing it asks for it no more.
pub(super) fn help(ctx: &egui::Context, editor: &Editor, out: &mut Vec<Command>) {
    if !editor.prompts().show_help {
        return;
    }
    let mut open = true;
    egui::Window::new("Keyboard shortcuts")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            egui::Grid::new("keys")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    for (k, what) in SHORTCUTS {
                        ui.strong(*k);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
        });
    if !open {
        out.push(Command::ToggleHelp);
    }
}
