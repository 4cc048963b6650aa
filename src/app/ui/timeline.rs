//! The timeline along the bottom, as animation tools have it: the
//! Animation panel's controls (jump to frame, Keyframe it, Play!, Loop,
//! Cubic spline interpolation, Capture to file) with auto-key, fps and
//! length, wrapped to the window's width, and the keyframe strip under
//! them ([`super::strip`]).

use egui::Color32;

use super::dialogs::Purpose;
use super::strip::{StripState, keyframe_strip};
use crate::anim::{Interpolation, RotationCurve};
use crate::app::editor::{Command, Edit, Editor};
use crate::sink::VideoFormat;

/// The controls, wrapped to the width, then the keyframe strip.
pub fn timeline(
    ui: &mut egui::Ui,
    editor: &Editor,
    strip: &mut StripState,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    ui.horizontal_wrapped(|ui| {
        transport(ui, editor, out);
        keying(ui, editor, out);
        ui.separator();
        playback_options(ui, editor, out);
        ui.separator();
        capture(ui, editor, open_dialog, out);
        clips(ui, editor, out);
        ui.separator();
        timing(ui, editor, out);
    });
    keyframe_strip(ui, editor, strip, out);
}

/// First, previous, Play!, next and last frame; the frame to jump to, and
/// where it is in the animation.
fn transport(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let last = editor.last_frame();
    let fps = editor.doc().timeline.fps();
    let playback = editor.playback();
    if ui.button("⏮").on_hover_text("First frame (Home)").clicked() {
        out.push(Command::JumpToStart);
    }
    if ui
        .button("◀")
        .on_hover_text("Previous frame (Left)")
        .clicked()
    {
        out.push(Command::Step(-1));
    }
    let play = if playback.playing { "Stop" } else { "Play!" };
    if ui.button(play).on_hover_text("Space").clicked() {
        out.push(Command::TogglePlay);
    }
    if ui.button("▶").on_hover_text("Next frame (Right)").clicked() {
        out.push(Command::Step(1));
    }
    if ui.button("⏭").on_hover_text("Last frame (End)").clicked() {
        out.push(Command::JumpToEnd);
    }
    ui.label("Frame");
    let mut frame = editor.frame();
    if ui
        .add(egui::DragValue::new(&mut frame).range(0..=last))
        .on_hover_text("Jump to frame: drag or type")
        .changed()
    {
        out.push(Command::JumpTo(frame));
    }
    ui.label(format!("of {last} ({:.2} s)", editor.frame() as f32 / fps));
}

/// Keyframe it, and Key selected.
fn keying(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    if ui
        .button("Keyframe it")
        .on_hover_text("Make the pose on screen a keyframe of every node here (Shift+K)")
        .clicked()
    {
        out.push(Command::Edit(Edit::KeyframeIt));
    }
    if ui
        .add_enabled(
            editor.selected().is_some(),
            egui::Button::new("Key selected"),
        )
        .on_hover_text("Key the selected node here, and no other (K)")
        .on_disabled_hover_text("Select a node to key it alone")
        .clicked()
    {
        out.push(Command::Edit(Edit::KeySelected));
    }
}

/// Loop, Cubic spline interpolation, Smooth rotations and Auto-key.
fn playback_options(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let playback = editor.playback();
    let mut looping = playback.looping;
    if ui.checkbox(&mut looping, "Loop").changed() {
        out.push(Command::SetLoop(looping));
    }
    let mut cubic = playback.mode == Interpolation::Cubic;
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
    let mut smooth = editor.doc().timeline.rotation_curve() == RotationCurve::Squad;
    if ui
        .add_enabled(cubic, egui::Checkbox::new(&mut smooth, "Smooth rotations"))
        .on_hover_text(
            "Squad instead of slerp between rotation keys in cubic mode: \
             no sudden change of angular speed at keys. Saved in the file.",
        )
        .on_disabled_hover_text("Rotations are smoothed in cubic mode only")
        .changed()
    {
        out.push(Command::Edit(Edit::SetRotationCurve(if smooth {
            RotationCurve::Squad
        } else {
            RotationCurve::Slerp
        })));
    }
    let mut auto = playback.auto_key;
    let label = egui::RichText::new("Auto-key").color(if auto {
        Color32::from_rgb(255, 110, 100)
    } else {
        ui.visuals().text_color()
    });
    if ui
        .checkbox(&mut auto, label)
        .on_hover_text("Edits at the current frame become a keyframe at once")
        .changed()
    {
        out.push(Command::SetAutoKey(auto));
    }
}

/// Capture to file, its format and folder, and the frame being captured.
fn capture(
    ui: &mut egui::Ui,
    editor: &Editor,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    room_for(ui, 330.0); // the checkbox, the format's box, Folder…
    let mut capture = editor.capture().enabled;
    let target = &editor.capture().target;
    if ui
        .checkbox(&mut capture, "Capture to file")
        .on_hover_text(format!(
            "While playing, write every frame the view shows to {target}"
        ))
        .changed()
    {
        out.push(Command::SetCapture(capture));
    }
    capture_format(ui, editor, out);
    if ui.button("Folder…").clicked() {
        *open_dialog = Some(Purpose::CaptureDir);
    }
    if editor.capture().capturing {
        ui.colored_label(
            Color32::from_rgb(255, 170, 80),
            format!("capturing frame {}", editor.frame()),
        );
    }
}

/// The document's clips: which one plays (where it has several), and the
/// Clip menu that makes, renames and deletes them.
fn clips(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let clips = editor.doc().clip_names();
    ui.separator();
    room_for(ui, if clips.is_empty() { 60.0 } else { 240.0 });
    let playing = editor.doc().active_clip().map(str::to_string);
    if let Some(playing) = &playing {
        egui::ComboBox::from_label("clip")
            .selected_text(playing)
            .show_ui(ui, |ui| {
                for name in &clips {
                    if ui.selectable_label(name == playing, name).clicked() && name != playing {
                        out.push(Command::Edit(Edit::PlayClip(name.clone())));
                    }
                }
            })
            .response
            .on_hover_text("The file's animations of this scene: a walk, an idle, ...");
    }
    // The menu has a text field: a click in it must not close the menu.
    let config = egui::containers::menu::MenuConfig::new()
        .close_behavior(egui::PopupCloseBehavior::CloseOnClickOutside);
    egui::containers::menu::MenuButton::new("Clip")
        .config(config)
        .ui(ui, |ui| clip_menu(ui, &clips, playing.as_deref(), out))
        .0
        .on_hover_text("Make a clip (empty, or a copy of this one), rename or delete one");
}

/// New (empty or a copy), rename and delete, with the name typed here.
fn clip_menu(ui: &mut egui::Ui, clips: &[String], playing: Option<&str>, out: &mut Vec<Command>) {
    let id = ui.make_persistent_id("clip name");
    let mut name: String = ui
        .data_mut(|d| d.get_temp(id))
        .unwrap_or_else(|| free_clip_name(clips));
    ui.horizontal(|ui| {
        ui.label("Name");
        ui.add(egui::TextEdit::singleline(&mut name).desired_width(140.0));
    });
    ui.data_mut(|d| d.insert_temp(id, name.clone()));
    let taken = clips.contains(&name);
    let usable = !name.trim().is_empty() && !taken;
    let mut pushed = None;
    if ui
        .add_enabled(usable, egui::Button::new("New empty clip"))
        .on_hover_text("This clip's frame-0 pose, keyed there only")
        .clicked()
    {
        pushed = Some(Edit::NewClip {
            name: name.clone(),
            copy: false,
        });
    }
    if ui
        .add_enabled(usable, egui::Button::new("New copy of this clip"))
        .clicked()
    {
        pushed = Some(Edit::NewClip {
            name: name.clone(),
            copy: true,
        });
    }
    if let Some(p) = playing {
        if ui
            .add_enabled(usable, egui::Button::new(format!("Rename {p} to this")))
            .clicked()
        {
            pushed = Some(Edit::RenameClip {
                from: p.to_string(),
                to: name.clone(),
            });
        }
        if ui
            .add_enabled(clips.len() > 1, egui::Button::new(format!("Delete {p}")))
            .clicked()
        {
            pushed = Some(Edit::DeleteClip(p.to_string()));
        }
    }
    if taken {
        ui.weak(format!("there is a clip `{name}` already"));
    }
    if let Some(edit) = pushed {
        // The next time the menu opens, it offers a fresh name.
        ui.data_mut(|d| d.remove::<String>(id));
        out.push(Command::Edit(edit));
        ui.close();
    }
}

/// `Clip`, or the first of `Clip.001`, `Clip.002`, ... no clip has.
fn free_clip_name(clips: &[String]) -> String {
    std::iter::once("Clip".to_string())
        .chain((1..).map(|k| format!("Clip.{k:03}")))
        .find(|n| !clips.contains(n))
        .expect("some number is free")
}

/// The frame rate and the length.
fn timing(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    room_for(ui, 90.0);
    ui.label("fps");
    let mut f = editor.doc().timeline.fps();
    if ui
        .add(egui::DragValue::new(&mut f).range(1.0..=240.0).speed(0.2))
        .changed()
    {
        out.push(Command::Edit(Edit::SetFps(f)));
    }
    room_for(ui, 110.0); // the label with its field, never apart
    ui.label("length");
    let mut length = editor.doc().timeline.length();
    let min = editor.doc().timeline.min_length();
    if ui
        .add(egui::DragValue::new(&mut length).range(min..=1_000_000))
        .on_hover_text(
            "Frames played: 0 to length − 1. A keyframe at frame = length closes \
             a loop: playback wraps onto it, so make it equal frame 0.",
        )
        .changed()
    {
        out.push(Command::Edit(Edit::SetLength(length)));
    }
}

/// Starts a new row of the wrapped controls unless `width` points fit on
/// this one. The wrapping layout breaks before a single widget, but not
/// before a block egui lays out on its own (a combo box, which would run
/// past the window's edge and widen the panel and the strip under it), nor
/// does it keep a label with its field.
fn room_for(ui: &mut egui::Ui, width: f32) {
    // (In a wrapping row, available_width() is the whole row's.)
    if ui.max_rect().right() - ui.cursor().min.x < width {
        ui.end_row();
    }
}

/// Beside "Capture to file": PNG frames or a video file, in the same folder.
fn capture_format(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let capture = editor.capture();
    let name = |f: Option<VideoFormat>| f.map_or("PNG frames", VideoFormat::label);
    let now = capture.target.format();
    ui.add_enabled_ui(!capture.capturing, |ui| {
        egui::ComboBox::from_id_salt("capture format")
            .selected_text(name(now))
            .show_ui(ui, |ui| {
                for f in std::iter::once(None).chain(VideoFormat::ALL.map(Some)) {
                    if ui.selectable_label(now == f, name(f)).clicked() && now != f {
                        out.push(Command::SetCaptureTo(capture.target.with_format(f)));
                    }
                }
            })
            .response
            .on_hover_text("PNG frames (frame_NNNNN.png), or one video: MP4 and WebM through ffmpeg, GIF without");
    });
}
