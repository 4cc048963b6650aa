//! The graph editor driven frame by frame as the window drives it: real
//! egui input events in, the commands it asks for and the shapes it paints
//! out. Here the harness; beside it what is drawn (`draw.rs`), what the
//! pointer and the keys do to the keys (`input.rs`) and to the view
//! (`view.rs`).

mod draw;
mod input;
mod view;

use std::collections::BTreeSet;

use egui::{Color32, Event, Modifiers, PointerButton, Pos2, RawInput, Rect, Stroke, Vec2};

use super::draw::{grid_step, label, sample_frames};
use super::view::{KEY_RADIUS, framing};
use super::*;
use crate::anim::Channel;
use crate::app::editor::{Edit, KeyDrag};
use crate::app::ui::tree::KEY_PRESETS;

fn rect() -> Rect {
    Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(632.0, 232.0))
}

/// The graph editor alone in an 800x300 screen, frame by frame.
struct Harness {
    ctx: egui::Context,
    st: GraphState,
    editor: Editor,
    time: f64,
    mods: Modifiers,
}

impl Harness {
    /// The demo with its elbow selected (a node keyed on several frames).
    fn new() -> Harness {
        let mut editor = Editor::new(crate::anim::Document::demo(), None, 16.0 / 9.0);
        let tl = &editor.doc().timeline;
        let node = (0..tl.scene().len())
            .max_by_key(|&n| tl.node_frames(n).len())
            .unwrap();
        editor.apply(Command::Select(Some(node)));
        let mut h = Harness {
            ctx: egui::Context::default(),
            st: GraphState::default(),
            editor,
            time: 0.0,
            mods: Modifiers::NONE,
        };
        h.run(vec![]);
        h.run(vec![]);
        h
    }

    fn node(&self) -> usize {
        self.editor.selected().unwrap()
    }

    /// One frame with these events; what the panel asked for, and what
    /// it painted.
    fn run(&mut self, events: Vec<Event>) -> (Vec<Command>, Vec<egui::Shape>) {
        self.time += 1.0 / 30.0;
        let mut all = vec![Event::ModifiersChanged(self.mods)];
        all.extend(events);
        let input = RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, Vec2::new(800.0, 300.0))),
            time: Some(self.time),
            events: all,
            ..Default::default()
        };
        let mut out = Vec::new();
        let (editor, st) = (&self.editor, &mut self.st);
        let mut full = self.ctx.run_ui(input, |ui| {
            graph_editor(ui, editor, st, &mut out);
        });
        full.textures_delta.clear();
        let shapes = full.shapes.into_iter().map(|c| c.shape).collect();
        // As the window does: the editor takes what the panel asked.
        for c in &out {
            self.editor.apply(c.clone());
        }
        (out, shapes)
    }

    fn view(&self) -> (Rect, GraphView) {
        self.st.shown.expect("a plot")
    }

    /// The frames the shown node has keys at.
    fn frames(&self) -> Vec<u32> {
        self.editor
            .channel_keys(self.node())
            .iter()
            .map(|k| k.0)
            .collect()
    }

    /// Where key `k` of the shown node is drawn.
    fn at(&self, k: KeyId) -> Pos2 {
        let (rect, view) = self.view();
        let keys = self.editor.channel_keys(self.node());
        let vals = keys.iter().find(|key| key.0 == k.0).unwrap().1;
        view.point(rect, k.0 as f32, vals[k.1.index()])
    }

    fn mv(&mut self, p: Pos2) -> Vec<Command> {
        self.run(vec![Event::PointerMoved(p)]).0
    }

    fn button(&mut self, p: Pos2, button: PointerButton, pressed: bool) -> Vec<Command> {
        let e = Event::PointerButton {
            pos: p,
            button,
            pressed,
            modifiers: self.mods,
        };
        self.run(vec![Event::PointerMoved(p), e]).0
    }

    /// Press at `from`, move to `to` in steps, release: every command.
    fn drag(&mut self, from: Pos2, to: Pos2, button: PointerButton) -> Vec<Command> {
        let mut out = self.mv(from);
        out.extend(self.button(from, button, true));
        for k in 1..=4 {
            out.extend(self.mv(from + (to - from) * (k as f32 / 4.0)));
        }
        out.extend(self.button(to, button, false));
        out.extend(self.run(vec![]).0);
        out
    }

    fn click(&mut self, p: Pos2) -> Vec<Command> {
        let mut out = self.mv(p);
        out.extend(self.button(p, PointerButton::Primary, true));
        out.extend(self.button(p, PointerButton::Primary, false));
        out
    }

    fn key(&mut self, key: egui::Key, mods: Modifiers) {
        let e = |pressed| Event::Key {
            key,
            physical_key: None,
            pressed,
            repeat: false,
            modifiers: mods,
        };
        self.mods = mods;
        self.run(vec![e(true), e(false)]);
        self.mods = Modifiers::NONE;
        self.run(vec![]);
    }

    /// The curves drawn (line shapes inside the plot) and the key
    /// diamonds' mesh.
    fn painted(&mut self) -> (Vec<Vec<Pos2>>, Option<egui::Mesh>) {
        let (_, shapes) = self.run(vec![]);
        let mut lines = Vec::new();
        let mut mesh = None;
        let mut visit = |s: &egui::Shape| match s {
            egui::Shape::Path(p) if p.points.len() > 8 => lines.push(p.points.clone()),
            egui::Shape::Mesh(m)
                if !m.vertices.is_empty()
                    && m.texture_id == egui::TextureId::default()
                    && m.indices.len() % 6 == 0
                    && m.vertices.len() % 8 == 0 =>
            {
                mesh = Some((**m).clone())
            }
            _ => {}
        };
        each(&shapes, &mut visit);
        (lines, mesh)
    }
}

/// Every shape, nested ones too.
fn each(shapes: &[egui::Shape], f: &mut dyn FnMut(&egui::Shape)) {
    for s in shapes {
        match s {
            egui::Shape::Vec(v) => each(v, f),
            s => f(s),
        }
    }
}

/// The second key (a key after frame 0) on the given channel.
fn second(h: &Harness, c: usize) -> KeyId {
    (h.editor.channel_keys(h.node())[1].0, Channel::ALL[c])
}
