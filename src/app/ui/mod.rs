//! The panel (egui). It only reads the editor and returns [`Command`]s; it
//! never changes the editor, the timeline or anything Vulkan.
//!
//! Layout: the menu bar on top; the timeline (the Animation panel's
//! controls and the keyframe strip) along the bottom with a status line
//! under it; the scene tree and the inspector on the right, each scrolling
//! on its own; the 3D view in the middle.
//!
//! Here the frame's orchestration; each part in a room of its own:
//! `menus.rs`, `shortcuts.rs` (and the help window), `status.rs`,
//! `timeline.rs` (the controls) over `strip/` (the keyframe strip) over
//! `track.rs` (the strip track),
//! `graph/` (the graph editor), `tree.rs` (scene tree and inspector),
//! `viewport/` (the 3D view's interaction and overlays), `question.rs`
//! (unsaved changes) and `dialogs.rs` (the file dialogs).

mod dialogs;
pub mod graph;
mod menus;
mod question;
mod shortcuts;
mod status;
mod strip;
mod timeline;
mod track;
mod tree;
mod viewport;

pub use dialogs::Purpose;
pub use shortcuts::SHORTCUTS;
pub use status::Drawn;
pub use track::TrackLayout;

use egui::{Color32, Rect};

use super::editor::{Command, Editor};
use dialogs::Dialogs;

/// UI-only state: dialogs, the tree, the strip, the viewport's drag.
pub struct PanelState {
    dialogs: Dialogs,
    tree: tree::TreeState,
    strip: strip::StripState,
    track: track::TrackState,
    graph: graph::GraphState,
    view: viewport::ViewportState,
    styled: bool,
    /// What the window's viewport drew last (set by the window before each
    /// frame's panel): shown on the status line while it is lowered.
    pub drawn: Drawn,
}

impl Default for PanelState {
    fn default() -> Self {
        PanelState {
            dialogs: Dialogs::default(),
            tree: tree::TreeState::new(),
            strip: Default::default(),
            track: Default::default(),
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
    /// The strip track's lane and the frame at its right end, when shown.
    pub track: Option<track::TrackLayout>,
    /// The whole window, in points.
    pub screen_rect: Rect,
    /// A menu (or another popup) is open at the end of the frame: the next
    /// Esc closes it and does nothing else.
    pub menu_open: bool,
}

pub fn panel(root: &mut egui::Ui, editor: &Editor, st: &mut PanelState) -> PanelOutput {
    let ctx = root.ctx().clone();
    if !st.styled {
        // Panel edges easy to grab.
        ctx.all_styles_mut(|s| s.interaction.resize_grab_radius_side = 8.0);
        st.styled = true;
    }
    let mut out = Vec::new();
    let mut open_dialog = None;
    let (dialog_open, dragging) = (st.dialogs.any_open(), st.view.dragging());
    shortcuts::shortcuts(
        &ctx,
        editor,
        dialog_open,
        dragging,
        &mut open_dialog,
        &mut out,
    );

    egui::Panel::top("menu").show(root, |ui| {
        egui::MenuBar::new().ui(ui, |ui| {
            menus::menus(ui, editor, &mut open_dialog, &mut out)
        });
    });
    egui::Panel::bottom("status")
        .exact_size(24.0)
        .frame(egui::Frame::side_top_panel(&ctx.global_style()).fill(Color32::from_gray(22)))
        .show(root, |ui| status::status(ui, editor, &st.drawn));
    let (timeline_rect, track) = egui::Panel::bottom("timeline")
        .resizable(false)
        .show(root, |ui| {
            st.graph.shown = None;
            if editor.view().graph {
                graph::graph_editor(ui, editor, &mut st.graph, &mut out);
            }
            timeline::timeline(ui, editor, &mut st.strip, &mut open_dialog, &mut out);
            let track = track::track(ui, editor, &mut st.track, &mut out);
            (ui.min_rect(), track)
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

    shortcuts::help(&ctx, editor, &mut out);
    question::unsaved_question(&ctx, editor, &mut open_dialog, &mut out);
    if let Some(purpose) = open_dialog {
        st.dialogs.open(purpose);
    }
    st.dialogs.update(&ctx, editor, &mut out);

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
        track,
        screen_rect: ctx.content_rect(),
        menu_open: egui::Popup::is_any_open(&ctx),
    }
}
