//! The strip track under the keyframe strip, a simple NLA as Blender's: a
//! lane of strips, each a clip played from its start frame until the next
//! starts, its fade drawn as a ramp at its start. Drag a strip to move it
//! (whole frames); click it for its fade and Delete (or right-click); Add strip
//! puts a clip after the others. Every change is one undo step that
//! bakes the track into the clip `Strips` and plays it.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Vec2};

use crate::anim::strips::{STRIPS_CLIP, Strip};
use crate::app::editor::{Command, Edit, Editor, StripEdit};

/// The lane's height, in points.
const HEIGHT: f32 = 26.0;
/// Points kept clear at either end of the lane.
const PAD: f32 = 10.0;

/// What the track keeps between frames: the strip being dragged.
#[derive(Default)]
pub struct TrackState {
    drag: Option<Drag>,
    /// The strip clicked last, by its place: its fade and Delete show.
    selected: Option<usize>,
}

/// Strip `index`, which started at frame `from`, dragged `dx` points.
struct Drag {
    index: usize,
    from: u32,
    dx: f32,
}

/// Where the track is on screen, for the window's report: the lane, the
/// frame at its right end, the Add strip button and the selected strip's
/// fade field.
#[derive(Clone, Copy, Debug)]
pub struct TrackLayout {
    pub lane: Rect,
    pub last: f32,
    pub add: Rect,
    pub fade: Option<Rect>,
}

/// The lane's view of time: frames 0 to `last` across `rect`.
struct Lane {
    rect: Rect,
    last: f32,
}

impl Lane {
    fn points_per_frame(&self) -> f32 {
        (self.rect.width() - 2.0 * PAD).max(1.0) / self.last
    }

    fn x(&self, frame: f32) -> f32 {
        self.rect.left() + PAD + frame * self.points_per_frame()
    }
}

/// The track's controls and lane, for a document with clips to play: the
/// lane's rect and the frame at its right end.
pub fn track(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut TrackState,
    out: &mut Vec<Command>,
) -> Option<TrackLayout> {
    let doc = editor.doc();
    let clips: Vec<String> = doc
        .clip_names()
        .into_iter()
        .filter(|c| c != STRIPS_CLIP)
        .collect();
    if clips.is_empty() && doc.strips.is_empty() {
        return None;
    }
    let frame = editor.frame();
    let strips = &doc.strips;
    let length = |i: usize| doc.clip_length(&strips[i].clip).unwrap_or(1);
    let end = strips
        .last()
        .map_or(0, |s| s.start + length(strips.len() - 1));
    let (add, fade) = ui
        .horizontal(|ui| {
            ui.label("Strips");
            let add = ui
                .menu_button("Add strip", |ui| {
                    for clip in &clips {
                        if ui.button(clip).clicked() {
                            out.push(Command::Edit(Edit::Strips(StripEdit::Add {
                                clip: clip.clone(),
                                start: end,
                            })));
                            ui.close();
                        }
                    }
                })
                .response
                .on_hover_text(format!(
                    "Play a clip after the others, from frame {end}; drag it to place it"
                ))
                .rect;
            let fade = match st.selected.filter(|&i| i < strips.len()) {
                Some(i) => Some(selected(ui, i, &strips[i], out)),
                None if strips.is_empty() => {
                    ui.weak("clips in sequence, crossfading: add one, then another");
                    None
                }
                None => {
                    ui.weak("click a strip for its fade; drag it to move it");
                    None
                }
            };
            (add, fade)
        })
        .inner;
    let (rect, _) = ui.allocate_exact_size(Vec2::new(ui.available_width(), HEIGHT), Sense::hover());
    let lane = Lane {
        rect,
        last: end.max(doc.timeline.length()).max(1) as f32,
    };
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
    for (i, s) in strips.iter().enumerate() {
        let until = strips.get(i + 1).map_or(s.start + length(i), |n| n.start);
        let shift = match &st.drag {
            Some(d) if d.index == i => d.dx,
            _ => 0.0,
        };
        let r = Rect::from_x_y_ranges(
            lane.x(s.start as f32) + shift..=lane.x(until as f32) + shift,
            rect.top() + 3.0..=rect.bottom() - 3.0,
        );
        let response = ui
            .interact(r, ui.id().with(("strip", i)), Sense::click_and_drag())
            .on_hover_text(describe(s.clip.as_str(), s.start, s.fade));
        let lit = response.hovered() || st.selected == Some(i);
        draw_strip(&painter, &lane, r, i, s, lit);
        if response.clicked() || response.drag_started() {
            st.selected = Some(i);
        }
        if response.drag_started() {
            st.drag = Some(Drag {
                index: i,
                from: s.start,
                dx: 0.0,
            });
        }
        if let Some(d) = st.drag.as_mut().filter(|d| d.index == i) {
            d.dx += response.drag_delta().x;
            if response.drag_stopped() {
                let to = (d.from as f32 + d.dx / lane.points_per_frame())
                    .round()
                    .max(0.0) as u32;
                if to != d.from {
                    out.push(Command::Edit(Edit::Strips(StripEdit::Move {
                        index: i,
                        start: to,
                    })));
                }
                st.drag = None;
            }
        }
        response.context_menu(|ui| {
            if ui.button("Delete strip").clicked() {
                out.push(Command::Edit(Edit::Strips(StripEdit::Delete(i))));
                ui.close();
            }
        });
    }
    let x = lane.x(frame as f32);
    painter.line_segment(
        [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
        Stroke::new(2.0, Color32::from_rgb(90, 170, 255)),
    );
    Some(TrackLayout {
        lane: rect,
        last: lane.last,
        add,
        fade,
    })
}

/// What a strip's tooltip says.
fn describe(clip: &str, start: u32, fade: u32) -> String {
    if fade == 0 {
        format!("{clip} from frame {start}, cut in")
    } else {
        format!("{clip} from frame {start}, fading in over {fade} frames")
    }
}

/// A strip: a box in a colour of its place with its clip's name (cut at
/// its end), the fade a lighter ramp at its start.
fn draw_strip(painter: &egui::Painter, lane: &Lane, r: Rect, i: usize, strip: &Strip, lit: bool) {
    let hue = [
        Color32::from_rgb(70, 110, 160),
        Color32::from_rgb(150, 100, 60),
        Color32::from_rgb(80, 140, 90),
        Color32::from_rgb(130, 80, 140),
    ][i % 4];
    painter.rect_filled(r, 3.0, hue);
    if strip.fade > 0 {
        let ramp = (r.left() + strip.fade as f32 * lane.points_per_frame()).min(r.right());
        let top = Pos2::new(ramp, r.top());
        painter.add(egui::Shape::convex_polygon(
            vec![r.left_bottom(), r.left_top(), top],
            Color32::from_black_alpha(90),
            Stroke::NONE,
        ));
        painter.line_segment([r.left_bottom(), top], Stroke::new(1.5, Color32::WHITE));
    }
    let outline = if lit { 2.0 } else { 1.0 };
    painter.rect_stroke(
        r,
        3.0,
        Stroke::new(outline, Color32::from_gray(200)),
        egui::StrokeKind::Inside,
    );
    painter.with_clip_rect(r.shrink(2.0)).text(
        Pos2::new(r.left() + 6.0, r.center().y),
        Align2::LEFT_CENTER,
        &strip.clip,
        FontId::proportional(12.0),
        Color32::WHITE,
    );
}

/// The selected strip's fade (a drag of it is one undo step) and Delete;
/// where the fade's field is.
fn selected(ui: &mut egui::Ui, index: usize, strip: &Strip, out: &mut Vec<Command>) -> Rect {
    ui.label(format!(
        "{} from frame {}: fade in over",
        strip.clip, strip.start
    ));
    let mut fade = strip.fade;
    let field = ui
        .add_enabled(
            index > 0,
            egui::DragValue::new(&mut fade)
                .range(0..=10_000)
                .speed(0.25)
                .suffix(" frames"),
        )
        .on_hover_text("Frames over which it crossfades from the strip before")
        .on_disabled_hover_text("The first strip has nothing to fade in from");
    if field.changed() {
        out.push(Command::Edit(Edit::Strips(StripEdit::Fade { index, fade })));
    }
    if ui.button("Delete").clicked() {
        out.push(Command::Edit(Edit::Strips(StripEdit::Delete(index))));
    }
    field.rect
}
