//! The Animation panel (egui). It only draws the editor's state and returns
//! [`Command`]s; it never changes the editor, the timeline or anything Vulkan.

use std::path::PathBuf;

use egui::{Color32, Key, Modifiers, Rect, Sense, Stroke, Vec2};
use egui_file_dialog::FileDialog;

use super::editor::{Answer, Command, Edit, Editor, Pending};
use crate::anim::{Interpolation, Transform};
use crate::material::{ParamKind, Shader};

/// What a file dialog was opened for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Purpose {
    Open,
    SaveAs,
    CaptureDir,
}

/// UI-only state: the file dialog and the frame text field.
pub struct PanelState {
    dialog: FileDialog,
    purpose: Option<Purpose>,
}

impl Default for PanelState {
    fn default() -> Self {
        PanelState {
            dialog: FileDialog::new()
                .add_file_filter_extensions("Keyframe files (*.json)", vec!["json"])
                .default_size([640.0, 420.0]),
            purpose: None,
        }
    }
}

/// The panel's output for one frame.
pub struct PanelOutput {
    pub commands: Vec<Command>,
    /// Where the 3D view is, in points (the rest is panel).
    pub scene_rect: Rect,
}

pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "Play! / stop"),
    ("K", "Keyframe it"),
    ("Left / Right", "previous / next frame"),
    ("Home / End", "first / last frame"),
    ("Delete", "remove the selected keyframe"),
    ("F", "frame the scene"),
    ("Ctrl+O / Ctrl+S", "open / save"),
    ("H or F1", "this help"),
    ("Esc", "dismiss the message"),
    (
        "Left drag / right drag / wheel",
        "orbit / pan / zoom the camera",
    ),
];

pub fn panel(root: &mut egui::Ui, editor: &Editor, st: &mut PanelState) -> PanelOutput {
    let ctx = root.ctx().clone();
    let mut out = Vec::new();
    shortcuts(&ctx, editor, st, &mut out);

    egui::Panel::top("menu").show(root, |ui| {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…").clicked() {
                    st.open_dialog(Purpose::Open);
                }
                if ui
                    .add_enabled(editor.path().is_some(), egui::Button::new("Save"))
                    .clicked()
                {
                    out.push(Command::Save);
                }
                if ui.button("Save As…").clicked() {
                    st.open_dialog(Purpose::SaveAs);
                }
                ui.separator();
                if ui.button("Quit").clicked() {
                    out.push(Command::Quit);
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Frame the scene (F)").clicked() {
                    out.push(Command::FrameScene);
                }
                if ui.button("Keyboard shortcuts (H)").clicked() {
                    out.push(Command::ToggleHelp);
                }
            });
            let name = editor
                .path()
                .and_then(|p| p.file_name())
                .map_or("embedded demo".to_string(), |n| {
                    n.to_string_lossy().into_owned()
                });
            ui.label(format!(
                "{name}{}",
                if editor.is_dirty() { " (unsaved)" } else { "" }
            ));
        });
    });

    egui::Panel::right("animation")
        .resizable(true)
        .default_size(330.0)
        .show(root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| animation_panel(ui, editor, st, &mut out));
        });

    let central = egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(root, |ui| {
            let rect = ui.max_rect();
            let response = ui.interact(rect, ui.id().with("scene"), Sense::click_and_drag());
            let d = response.drag_delta();
            if response.dragged_by(egui::PointerButton::Primary) && d != Vec2::ZERO {
                out.push(Command::Orbit {
                    yaw: -d.x * 0.008,
                    pitch: d.y * 0.008,
                });
            }
            if (response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle))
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
            if let Some(m) = &editor.prompts().message {
                let color = if m.error {
                    Color32::from_rgb(255, 120, 110)
                } else {
                    Color32::from_gray(220)
                };
                ui.painter().text(
                    rect.left_bottom() + Vec2::new(10.0, -10.0),
                    egui::Align2::LEFT_BOTTOM,
                    &m.text,
                    egui::FontId::proportional(15.0),
                    color,
                );
            }
            rect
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

    if let Some(pending) = &editor.prompts().pending {
        egui::Modal::new(egui::Id::new("discard")).show(&ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(match pending {
                Pending::Quit => "Quit and lose the unsaved changes?".to_string(),
                Pending::Open(p) => format!("Open {} and lose the unsaved changes?", p.display()),
            });
            ui.horizontal(|ui| {
                if ui.button("Discard changes").clicked() {
                    out.push(Command::Answer(Answer::Discard));
                }
                if ui.button("Cancel").clicked() {
                    out.push(Command::Answer(Answer::Cancel));
                }
            });
        });
    }

    st.dialog.update(&ctx);
    if let Some(path) = st.dialog.take_picked() {
        match st.purpose.take() {
            Some(Purpose::Open) => out.push(Command::Open(path)),
            Some(Purpose::SaveAs) => out.push(Command::SaveAs(with_json(path))),
            Some(Purpose::CaptureDir) => out.push(Command::SetCaptureDir(path)),
            None => {}
        }
    }

    PanelOutput {
        commands: out,
        scene_rect: central.inner,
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
        }
    }
}

fn shortcuts(ctx: &egui::Context, editor: &Editor, st: &mut PanelState, out: &mut Vec<Command>) {
    if ctx.egui_wants_keyboard_input() || editor.prompts().pending.is_some() {
        return; // typing in a field, or a dialog is up
    }
    ctx.input_mut(|i| {
        let mut key = |k: Key| i.consume_key(Modifiers::NONE, k);
        if key(Key::Space) {
            out.push(Command::TogglePlay);
        }
        if key(Key::K) {
            out.push(Command::Edit(Edit::KeyframeIt));
        }
        if key(Key::ArrowLeft) {
            out.push(Command::Step(-1));
        }
        if key(Key::ArrowRight) {
            out.push(Command::Step(1));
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
        if key(Key::H) || key(Key::F1) {
            out.push(Command::ToggleHelp);
        }
        if key(Key::Escape) {
            out.push(Command::DismissMessage);
        }
        if key(Key::Delete)
            && let Some(k) = editor.selection().key
        {
            out.push(Command::Edit(Edit::RemoveKeyframe(k)));
        }
        if i.consume_key(Modifiers::COMMAND, Key::S) {
            out.push(Command::Save);
        }
        if i.consume_key(Modifiers::COMMAND, Key::O) {
            st.open_dialog(Purpose::Open);
        }
    });
}

fn animation_panel(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut PanelState,
    out: &mut Vec<Command>,
) {
    ui.heading("Animation");
    let last = editor.last_frame();
    let fps = editor.doc().timeline.fps();

    // Jump to frame: slider and number field.
    ui.horizontal(|ui| {
        ui.label("Frame");
        let mut frame = editor.frame();
        if ui
            .add(egui::DragValue::new(&mut frame).range(0..=last))
            .changed()
        {
            out.push(Command::JumpTo(frame));
        }
        ui.label(format!(
            "of {last}  ({:.2} s at {fps} fps)",
            editor.frame() as f32 / fps
        ));
    });
    let mut frame = editor.frame();
    ui.spacing_mut().slider_width = ui.available_width() - 12.0;
    if ui
        .add(egui::Slider::new(&mut frame, 0..=last).show_value(false))
        .changed()
    {
        out.push(Command::JumpTo(frame));
    }
    ui.spacing_mut().slider_width = 140.0;
    timeline(ui, editor, out);

    ui.horizontal(|ui| {
        if ui
            .button("Keyframe it")
            .on_hover_text("Make the current pose a keyframe here (K)")
            .clicked()
        {
            out.push(Command::Edit(Edit::KeyframeIt));
        }
        let play = if editor.playback().playing {
            "Stop"
        } else {
            "Play!"
        };
        if ui.button(play).on_hover_text("Space").clicked() {
            out.push(Command::TogglePlay);
        }
        let mut looping = editor.playback().looping;
        if ui.checkbox(&mut looping, "Loop").changed() {
            out.push(Command::SetLoop(looping));
        }
    });
    let mut cubic = editor.mode() == Interpolation::Cubic;
    if ui
        .checkbox(&mut cubic, "Cubic spline interpolation")
        .changed()
    {
        out.push(Command::SetInterpolation(if cubic {
            Interpolation::Cubic
        } else {
            Interpolation::Linear
        }));
    }
    ui.horizontal(|ui| {
        let mut capture = editor.capture().enabled;
        if ui.checkbox(&mut capture, "Capture to file").changed() {
            out.push(Command::SetCapture(capture));
        }
        if ui.button("Folder…").clicked() {
            st.open_dialog(Purpose::CaptureDir);
        }
    });
    ui.small(format!(
        "{}/frame_NNNNN.png",
        editor.capture().dir.display()
    ));
    if editor.capture().capturing {
        ui.colored_label(
            Color32::from_rgb(255, 170, 80),
            format!("capturing frame {}", editor.frame()),
        );
    }

    ui.separator();
    ui.heading("Scene");
    scene_tree(ui, editor, None, out);

    if let Some(node) = editor.selection().node {
        ui.separator();
        let name = &editor.doc().timeline.scene().nodes()[node].name;
        ui.heading(name.as_str());
        transform_editor(ui, node, editor.transform(node), out);
        if let Some((_, material)) = editor.selected_material() {
            ui.separator();
            let mut shader = material.shader;
            egui::ComboBox::from_label("Shader")
                .selected_text(shader.name())
                .show_ui(ui, |ui| {
                    for s in Shader::ALL {
                        ui.selectable_value(&mut shader, s, s.name());
                    }
                });
            if shader != material.shader {
                out.push(Command::Edit(Edit::SetShader { node, shader }));
            }
            for p in material.shader.params() {
                let value = material.get(p.name).expect("own parameter");
                ui.horizontal(|ui| {
                    match p.kind {
                        ParamKind::Color => {
                            let mut rgb = [value[0], value[1], value[2]];
                            if ui.color_edit_button_rgb(&mut rgb).changed() {
                                out.push(Command::Edit(Edit::SetParam {
                                    node,
                                    name: p.name.into(),
                                    value: rgb.to_vec(),
                                }));
                            }
                        }
                        ParamKind::Scalar { min, max } => {
                            let mut v = value[0];
                            if ui.add(egui::Slider::new(&mut v, min..=max)).changed() {
                                out.push(Command::Edit(Edit::SetParam {
                                    node,
                                    name: p.name.into(),
                                    value: vec![v],
                                }));
                            }
                        }
                    }
                    ui.label(p.name).on_hover_text(p.help);
                });
            }
        }
    }
}

/// The keyframe strip: a marker per keyframe. Click a marker to select it,
/// right-click it for "Remove Keyframe"; click elsewhere to jump there.
fn timeline(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let last = editor.last_frame().max(1);
    let (rect, response) =
        ui.allocate_exact_size(Vec2::new(ui.available_width(), 30.0), Sense::click());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
    let x_of = |f: u32| rect.left() + 8.0 + (rect.width() - 16.0) * f as f32 / last as f32;
    let frame_at = |x: f32| {
        (((x - rect.left() - 8.0) / (rect.width() - 16.0)) * last as f32)
            .round()
            .clamp(0.0, last as f32) as u32
    };
    // playhead
    let px = x_of(editor.frame());
    painter.line_segment(
        [egui::pos2(px, rect.top()), egui::pos2(px, rect.bottom())],
        Stroke::new(2.0, Color32::from_rgb(90, 170, 255)),
    );
    let mut hovered_key = None;
    let pointer = response.hover_pos();
    for &k in editor.doc().timeline.frames() {
        let c = egui::pos2(x_of(k), rect.center().y);
        let near = pointer.is_some_and(|p| (p.x - c.x).abs() < 6.0);
        if near {
            hovered_key = Some(k);
        }
        let selected = editor.selection().key == Some(k);
        let color = if selected {
            Color32::from_rgb(255, 200, 60)
        } else if near {
            Color32::WHITE
        } else {
            Color32::from_gray(190)
        };
        let r = if selected { 7.0 } else { 5.5 };
        let diamond = vec![
            c + Vec2::new(0.0, -r),
            c + Vec2::new(r, 0.0),
            c + Vec2::new(0.0, r),
            c + Vec2::new(-r, 0.0),
        ];
        painter.add(egui::Shape::convex_polygon(
            diamond,
            color,
            Stroke::new(1.0, Color32::BLACK),
        ));
    }
    if response.clicked() {
        match (hovered_key, pointer) {
            (Some(k), _) => {
                out.push(Command::SelectKeyframe(Some(k)));
                out.push(Command::JumpTo(k));
            }
            (None, Some(p)) => out.push(Command::JumpTo(frame_at(p.x))),
            _ => {}
        }
    }
    if response.secondary_clicked()
        && let Some(k) = hovered_key
    {
        out.push(Command::SelectKeyframe(Some(k)));
    }
    response.context_menu(|ui| match editor.selection().key {
        Some(k) => {
            ui.label(format!("Keyframe at frame {k}"));
            if ui.button("Remove Keyframe").clicked() {
                out.push(Command::Edit(Edit::RemoveKeyframe(k)));
                ui.close();
            }
        }
        None => {
            ui.label("Right-click a keyframe marker");
        }
    });
}

fn scene_tree(ui: &mut egui::Ui, editor: &Editor, parent: Option<usize>, out: &mut Vec<Command>) {
    let scene = editor.doc().timeline.scene();
    for child in scene.children(parent) {
        let node = &scene.nodes()[child];
        let label = match &node.mesh {
            Some(m) => format!(
                "{}  ({} · {})",
                node.name,
                m.shape.name(),
                m.material.shader.name()
            ),
            None => node.name.clone(),
        };
        let selected = editor.selection().node == Some(child);
        if scene.children(Some(child)).next().is_some() {
            let id = ui.make_persistent_id(("node", child));
            egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, true)
                .show_header(ui, |ui| {
                    if ui.selectable_label(selected, label).clicked() {
                        out.push(Command::Select(Some(child)));
                    }
                })
                .body(|ui| scene_tree(ui, editor, Some(child), out));
        } else if ui.selectable_label(selected, label).clicked() {
            out.push(Command::Select(Some(child)));
        }
    }
}

fn transform_editor(ui: &mut egui::Ui, node: usize, t: Transform, out: &mut Vec<Command>) {
    let mut edited = t;
    let row = |ui: &mut egui::Ui, label: &str, v: &mut glam::Vec3, speed: f64| {
        ui.horizontal(|ui| {
            ui.label(label);
            let mut changed = false;
            for c in 0..3 {
                changed |= ui
                    .add(egui::DragValue::new(&mut v[c]).speed(speed).max_decimals(3))
                    .changed();
            }
            changed
        })
        .inner
    };
    let mut changed = row(ui, "Translate", &mut edited.translation, 0.01);
    changed |= row(ui, "Rotate °", &mut edited.rotation_deg, 0.5);
    changed |= row(ui, "Scale", &mut edited.scale, 0.01);
    if changed {
        out.push(Command::Edit(Edit::SetTransform {
            node,
            transform: edited,
        }));
    }
}
