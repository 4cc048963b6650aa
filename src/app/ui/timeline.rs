//! The timeline along the bottom, as animation tools have it: the
//! Animation panel's controls (jump to frame, Keyframe it, Play!, Loop,
//! Cubic spline interpolation, Capture to file) with auto-key, fps and
//! length, and the keyframe strip: a diamond per keyframe that can be
//! selected, dragged to another frame or removed, a playhead to scrub, and
//! zoom (wheel) and pan (Shift+wheel or middle drag).

use egui::{Align2, Color32, FontId, PointerButton, Pos2, Sense, Stroke, Vec2};

use super::Purpose;
use crate::anim::{Interpolation, RotationCurve};
use crate::app::editor::{Command, Edit, Editor};
use crate::sink::VideoFormat;

/// The strip's view of time, and a keyframe being dragged.
#[derive(Default)]
pub struct StripState {
    /// First frame at the left edge, and frames per point; None fits the animation.
    view: Option<(f32, f32)>,
    /// The keyframe being dragged, and the frame it would land on.
    moving: Option<(u32, u32)>,
}

pub fn timeline(
    ui: &mut egui::Ui,
    editor: &Editor,
    strip: &mut StripState,
    open_dialog: &mut Option<Purpose>,
    out: &mut Vec<Command>,
) {
    let last = editor.last_frame();
    let fps = editor.doc().timeline.fps();
    let playback = editor.playback();
    ui.horizontal_wrapped(|ui| {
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
        ui.separator();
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
        ui.separator();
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
        let clips = editor.doc().clip_names();
        if !clips.is_empty() {
            ui.separator();
            room_for(ui, 200.0);
            let playing = editor.doc().active_clip().unwrap_or_default().to_string();
            egui::ComboBox::from_label("clip")
                .selected_text(&playing)
                .show_ui(ui, |ui| {
                    for name in &clips {
                        if ui.selectable_label(*name == playing, name).clicked() && *name != playing
                        {
                            out.push(Command::Edit(Edit::PlayClip(name.clone())));
                        }
                    }
                })
                .response
                .on_hover_text("The file's animations of this scene: a walk, an idle, ...");
        }
        ui.separator();
        room_for(ui, 90.0);
        ui.label("fps");
        let mut f = fps;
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
    });
    keyframe_strip(ui, editor, strip, out);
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

const PAD: f32 = 10.0;

fn keyframe_strip(ui: &mut egui::Ui, editor: &Editor, st: &mut StripState, out: &mut Vec<Command>) {
    // Up to frame `length`, where a keyframe closes a loop.
    let last = editor.doc().timeline.length().max(1) as f32;
    let (rect, response) = ui.allocate_exact_size(
        Vec2::new(ui.available_width(), 44.0),
        Sense::click_and_drag(),
    );
    let width = (rect.width() - 2.0 * PAD).max(10.0);
    let (mut start, mut per_point) = st.view.unwrap_or((0.0, last / width));
    // Zoom about the cursor with the wheel; pan with Shift+wheel, a
    // horizontal wheel or a middle drag.
    if response.hovered() {
        let (scroll, shift, pointer) = ui.input(|i| {
            (
                i.smooth_scroll_delta,
                i.modifiers.shift,
                i.pointer.hover_pos(),
            )
        });
        let pan = if shift { scroll.y + scroll.x } else { scroll.x };
        if pan != 0.0 {
            start -= pan * per_point;
        }
        if !shift
            && scroll.y != 0.0
            && let Some(p) = pointer
        {
            let at = start + (p.x - rect.left() - PAD) * per_point;
            per_point =
                (per_point * (-scroll.y * 0.003).exp()).clamp(0.02, last.max(1.0) / 50.0 * 4.0);
            start = at - (p.x - rect.left() - PAD) * per_point;
        }
    }
    if response.dragged_by(PointerButton::Middle) {
        start -= response.drag_delta().x * per_point;
    }
    start = start.clamp(-width * per_point * 0.5, last);
    if st.view.is_some() || start != 0.0 || (per_point - last / width).abs() > 1e-6 {
        st.view = Some((start, per_point));
    }
    let x_of = |f: f32| rect.left() + PAD + (f - start) / per_point;
    let frame_at = |x: f32| {
        (start + (x - rect.left() - PAD) * per_point)
            .round()
            .clamp(0.0, editor.last_frame() as f32) as u32
    };
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
    // A ruler: ticks at a step that leaves room for the labels.
    let step = [
        1u32, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000,
    ]
    .into_iter()
    .find(|s| *s as f32 / per_point >= 48.0)
    .unwrap_or(20_000);
    let first = (start.max(0.0) as u32 / step) * step;
    let mut f = first;
    while (f as f32) <= last && x_of(f as f32) <= rect.right() {
        let x = x_of(f as f32);
        painter.line_segment(
            [Pos2::new(x, rect.top()), Pos2::new(x, rect.top() + 6.0)],
            Stroke::new(1.0, Color32::from_gray(110)),
        );
        painter.text(
            Pos2::new(x + 2.0, rect.top() + 4.0),
            Align2::LEFT_TOP,
            f.to_string(),
            FontId::proportional(10.0),
            Color32::from_gray(140),
        );
        f += step;
    }
    // The end of the animation.
    let end = x_of(editor.last_frame() as f32);
    painter.line_segment(
        [Pos2::new(end, rect.top()), Pos2::new(end, rect.bottom())],
        Stroke::new(1.0, Color32::from_gray(90)),
    );

    let pointer = response.hover_pos();
    let y = rect.center().y + 6.0;
    let near_key = |p: Pos2| {
        editor
            .doc()
            .timeline
            .frames()
            .iter()
            .copied()
            .filter(|&k| (p.x - x_of(k as f32)).abs() < 6.0 && (p.y - y).abs() < 12.0)
            .min_by_key(|&k| ((p.x - x_of(k as f32)).abs() * 100.0) as u32)
    };
    let hovered_key = pointer.and_then(near_key);

    // Dragging a diamond moves that keyframe; dragging elsewhere scrubs.
    if response.drag_started_by(PointerButton::Primary) {
        let origin = ui.input(|i| i.pointer.press_origin());
        if let Some(k) = origin.and_then(near_key).filter(|&k| k != 0) {
            st.moving = Some((k, k));
            out.push(Command::SelectKeyframe(Some(k)));
        }
    }
    if response.dragged_by(PointerButton::Primary)
        && let Some(p) = response.interact_pointer_pos()
    {
        match &mut st.moving {
            Some((_, to)) => *to = frame_at(p.x).max(1),
            None => {
                if frame_at(p.x) != editor.frame() {
                    out.push(Command::JumpTo(frame_at(p.x)));
                }
            }
        }
    }
    if response.drag_stopped()
        && let Some((from, to)) = st.moving.take()
        && from != to
    {
        // The editor moves the selection with the key if the move is taken.
        out.push(Command::Edit(Edit::MoveKeyframe { from, to }));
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

    // The playhead, then the diamonds over it.
    let px = x_of(editor.frame() as f32);
    painter.line_segment(
        [Pos2::new(px, rect.top()), Pos2::new(px, rect.bottom())],
        Stroke::new(2.0, Color32::from_rgb(90, 170, 255)),
    );
    // With a node selected, a keyframe that does not key it is drawn hollow.
    let tl = &editor.doc().timeline;
    let keys_it = |k: u32| {
        editor
            .selected()
            .is_none_or(|n| tl.keyframe(k).is_some_and(|key| key.holds(n)))
    };
    for &k in tl.frames() {
        let (at, ghost) = match st.moving {
            Some((from, to)) if from == k => (to, true),
            _ => (k, false),
        };
        let c = Pos2::new(x_of(at as f32), y);
        if !rect.expand(8.0).contains(c) {
            continue;
        }
        let selected = editor.selection().key == Some(k);
        let color = if selected {
            Color32::from_rgb(255, 200, 60)
        } else if hovered_key == Some(k) {
            Color32::WHITE
        } else {
            Color32::from_gray(190)
        };
        let r = if selected { 7.0 } else { 5.5 };
        let color = if ghost {
            color.gamma_multiply(0.6)
        } else {
            color
        };
        let (fill, stroke) = if keys_it(k) {
            (color, Stroke::new(1.0, Color32::BLACK))
        } else {
            (Color32::TRANSPARENT, Stroke::new(1.5, color))
        };
        painter.add(egui::Shape::convex_polygon(
            vec![
                c + Vec2::new(0.0, -r),
                c + Vec2::new(r, 0.0),
                c + Vec2::new(0.0, r),
                c + Vec2::new(-r, 0.0),
            ],
            fill,
            stroke,
        ));
        if ghost {
            painter.text(
                c + Vec2::new(0.0, -10.0),
                Align2::CENTER_BOTTOM,
                at.to_string(),
                FontId::proportional(11.0),
                Color32::WHITE,
            );
        }
    }
    let hint = if per_point < last / width * 0.999 {
        ""
    } else {
        "wheel: zoom, Shift+wheel: pan"
    };
    painter.text(
        rect.right_bottom() - Vec2::new(6.0, 3.0),
        Align2::RIGHT_BOTTOM,
        hint,
        FontId::proportional(10.0),
        Color32::from_gray(100),
    );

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
                    k != 0 && keys_it(k),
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
