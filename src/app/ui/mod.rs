//! The panel (egui). It only reads the editor and returns [`Command`]s; it
//! never changes the editor, the timeline or anything Vulkan.
//!
//! Layout: the menu bar on top; the timeline (the Animation panel's
//! controls and the keyframe strip) along the bottom with a status line
//! under it; the scene tree and the inspector on the right, each scrolling
//! on its own; the 3D view in the middle. The keyframe strip is a folder
//! of its own (`strip/`), as the graph editor is (`graph/`).

pub mod graph;
mod strip;
mod timeline;
mod tree;
mod viewport;

use std::path::PathBuf;

use egui::{Color32, Key, Modifiers, Rect};
use egui_file_dialog::{DialogState, FileDialog};

use super::adaptive::Quality;
use super::editor::{Answer, Command, Edit, Editor, Pending, Space, Tool};

/// The files File > Import… reads (and File > Open also opens).
const MODELS: &str = "Models to import (*.gltf, *.glb, *.obj)";
const MODEL_EXTENSIONS: [&str; 3] = ["gltf", "glb", "obj"];

/// What a file dialog was opened for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Purpose {
    Open,
    /// File > Import…: a glTF or OBJ file, opened as a new document.
    Import,
    SaveAs,
    CaptureDir,
    ExportGltf,
}

/// UI-only state: dialogs, the tree, the strip, the viewport's drag.
pub struct PanelState {
    dialog: FileDialog,
    /// File > Export glTF…: its own dialog, for its own file types.
    export: FileDialog,
    /// File > Import…: the models it reads.
    import: FileDialog,
    purpose: Option<Purpose>,
    tree: tree::TreeState,
    strip: strip::StripState,
    graph: graph::GraphState,
    view: viewport::ViewportState,
    styled: bool,
    /// What the window's viewport drew last (set by the window before each
    /// frame's panel): shown on the status line while it is lowered.
    pub drawn: Drawn,
}

/// What the viewport drew: its frame rate, the scene's internal size when
/// Adaptive or Fast lowered it, and how far a still picture drawn band by
/// band got (bands drawn, bands).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drawn {
    pub lowered: Option<(u32, u32)>,
    pub fps: Option<f64>,
    pub refining: Option<(u32, u32)>,
}

impl Default for PanelState {
    fn default() -> Self {
        PanelState {
            dialog: FileDialog::new()
                .add_file_filter_extensions("Keyframe files (*.json)", vec!["json"])
                .add_file_filter_extensions(MODELS, MODEL_EXTENSIONS.to_vec())
                .default_file_filter("Keyframe files (*.json)")
                .add_save_extension("Keyframe file", "json")
                .default_save_extension("Keyframe file")
                .default_file_name("Untitled.json")
                .default_size([640.0, 420.0]),
            import: FileDialog::new()
                .add_file_filter_extensions(MODELS, MODEL_EXTENSIONS.to_vec())
                .default_file_filter(MODELS)
                .default_size([640.0, 420.0]),
            export: FileDialog::new()
                .add_save_extension("glTF binary", "glb")
                .add_save_extension("glTF JSON", "gltf")
                .default_save_extension("glTF binary")
                .default_file_name("Untitled.glb")
                .default_size([640.0, 420.0]),
            purpose: None,
            tree: tree::TreeState::new(),
            strip: Default::default(),
            graph: Default::default(),
            view: Default::default(),
            styled: false,
            drawn: Drawn::default(),
        }
    }
}

/// The panel's output for one frame.
pub struct PanelOutput {
    pub commands: Vec<Command>,
    /// Where the 3D view is, in points (the rest is panel).
    pub scene_rect: Rect,
    /// What the timeline's controls and keyframe strip take, in points: within
    /// the window at any size (the report shows it to the window tests).
    pub timeline_rect: Rect,
    /// The graph editor's plot and its view, when it is open and shows a node.
    pub graph: Option<(Rect, graph::GraphView)>,
    /// The whole window, in points.
    pub screen_rect: Rect,
}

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

pub fn panel(root: &mut egui::Ui, editor: &Editor, st: &mut PanelState) -> PanelOutput {
    let ctx = root.ctx().clone();
    if !st.styled {
        // Panel edges easy to grab.
        ctx.all_styles_mut(|s| s.interaction.resize_grab_radius_side = 8.0);
        st.styled = true;
    }
    let mut out = Vec::new();
    let mut open_dialog = None;
    shortcuts(&ctx, editor, st, &mut open_dialog, &mut out);

    egui::Panel::top("menu").show(root, |ui| {
        egui::MenuBar::new().ui(ui, |ui| menus(ui, editor, &mut open_dialog, &mut out));
    });
    egui::Panel::bottom("status")
        .exact_size(24.0)
        .frame(egui::Frame::side_top_panel(&ctx.global_style()).fill(Color32::from_gray(22)))
        .show(root, |ui| status(ui, editor, &st.drawn));
    let timeline_rect = egui::Panel::bottom("timeline")
        .resizable(false)
        .show(root, |ui| {
            st.graph.shown = None;
            if editor.view().graph {
                graph::graph_editor(ui, editor, &mut st.graph, &mut out);
            }
            timeline::timeline(ui, editor, &mut st.strip, &mut open_dialog, &mut out);
            ui.min_rect()
        })
        .inner;
    egui::Panel::right("scene")
        .resizable(true)
        .default_size(340.0)
        .size_range(260.0..=640.0)
        .show(root, |ui| {
            tree::scene_panel(ui, editor, &mut st.tree, &mut out);
            ui.separator();
            egui::ScrollArea::vertical()
                .id_salt("inspector")
                .auto_shrink([false, false])
                .show(ui, |ui| tree::inspector(ui, editor, &mut st.tree, &mut out));
        });
    let central = egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(root, |ui| {
            viewport::viewport(ui, editor, &mut st.view, &mut out)
        });

    if editor.prompts().show_help {
        let mut open = true;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .show(&ctx, |ui| {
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

    // The question, unless its Save is asking where (the dialog must not sit
    // under it, where it takes no clicks).
    if let Some(pending) = editor
        .prompts()
        .pending
        .as_ref()
        .filter(|_| !editor.prompts().choosing_path)
    {
        egui::Modal::new(egui::Id::new("unsaved")).show(&ctx, |ui| {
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
                        open_dialog = Some(Purpose::SaveAs);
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

    if let Some(purpose) = open_dialog {
        st.open_dialog(purpose);
    }
    st.dialog.update(&ctx);
    st.export.update(&ctx);
    st.import.update(&ctx);
    if let Some(path) = st.import.take_picked() {
        st.purpose = None;
        out.push(Command::Open(path));
    }
    if let Some(path) = st.export.take_picked() {
        st.purpose = None;
        out.push(Command::ExportGltf(with_gltf(path)));
    }
    if let Some(path) = st.dialog.take_picked() {
        match st.purpose.take() {
            Some(Purpose::Open) => out.push(Command::Open(path)),
            Some(Purpose::SaveAs) => out.push(Command::SaveAs(with_json(path))),
            Some(Purpose::CaptureDir) => out.push(Command::SetCaptureDir(path)),
            Some(Purpose::ExportGltf | Purpose::Import) | None => {}
        }
    }
    if st.purpose == Some(Purpose::SaveAs) && *st.dialog.state() == DialogState::Cancelled {
        st.purpose = None;
        if editor.prompts().choosing_path {
            out.push(Command::Answer(Answer::NoPath));
        }
    }

    // A gesture (a drag of a field, a slider or a handle, typing in a
    // field) is over once no button is down and no field has focus: the
    // next edit is a new undo step.
    let idle = ctx.input(|i| !i.pointer.any_down()) && ctx.memory(|m| m.focused().is_none());
    if idle && !st.view.dragging() {
        out.push(Command::EndGesture);
    }

    PanelOutput {
        commands: out,
        scene_rect: central.inner,
        timeline_rect,
        graph: st.graph.shown,
        screen_rect: ctx.content_rect(),
    }
}

fn menus(
    ui: &mut egui::Ui,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    ui.menu_button("File", |ui| {
        if ui.button("New  (Ctrl+N)").clicked() {
            out.push(Command::New);
        }
        if ui.button("Open…  (Ctrl+O)").clicked() {
            *open_dialog = Some(Purpose::Open);
        }
        if ui
            .button("Import…")
            .on_hover_text(
                "A glTF (.gltf, .glb) or OBJ model; Save writes a keyframe file beside it",
            )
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
    });
    ui.menu_button("Edit", |ui| {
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
    });
    ui.menu_button("View", |ui| {
        if ui.button("Look through the camera  (F)").clicked() {
            out.push(Command::FrameScene);
        }
        let free = matches!(
            editor.view().camera,
            crate::app::editor::ViewCamera::Free(_)
        );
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
        ui.menu_button("Quality", |ui| {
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
        });
        if ui.button("Keyboard shortcuts  (H)").clicked() {
            out.push(Command::ToggleHelp);
        }
    });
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

/// The status line: the last message, readable on a backdrop of its own;
/// on the right, the viewport's internal size and frame rate while it is
/// lowered.
fn status(ui: &mut egui::Ui, editor: &Editor, drawn: &Drawn) {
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

/// A glTF export's path: .glb unless it says .gltf or .glb.
fn with_gltf(path: PathBuf) -> PathBuf {
    match crate::formats::gltf::Format::of(&path) {
        Some(_) => path,
        None => path.with_extension("glb"),
    }
}

fn with_json(path: PathBuf) -> PathBuf {
    if path.extension().is_none() {
        path.with_extension("json")
    } else {
        path
    }
}

impl PanelState {
    fn open_dialog(&mut self, purpose: Purpose) {
        self.purpose = Some(purpose);
        match purpose {
            Purpose::Open => self.dialog.pick_file(),
            Purpose::SaveAs => self.dialog.save_file(),
            Purpose::CaptureDir => self.dialog.pick_directory(),
            Purpose::ExportGltf => self.export.save_file(),
            Purpose::Import => self.import.pick_file(),
        }
    }
}

fn shortcuts(
    ctx: &egui::Context,
    editor: &Editor,
    st: &mut PanelState,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    let dialog_open = [&st.dialog, &st.export, &st.import]
        .iter()
        .any(|d| *d.state() == DialogState::Open);
    if ctx.egui_wants_keyboard_input() || editor.prompts().pending.is_some() || dialog_open {
        return; // typing in a field, or a dialog is up
    }
    let dragging = st.view.dragging();
    let menu_open = egui::Popup::is_any_open(ctx);
    ctx.input_mut(|i| {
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
    });
}
