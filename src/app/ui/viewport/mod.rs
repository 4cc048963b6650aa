//! The 3D view's interaction and overlays: click to select (a ray cast
//! against the meshes), hover highlight, the manipulator of the selected node
//! (drawn with egui's painter, dragged into transform edits), the camera
//! (orbit, pan, zoom), the selected node's motion path, and the tool bar.
//!
//! Here the frame's orchestration; beside it `handles.rs` (the
//! manipulator), `camera.rs` (the mouse's camera), `pick.rs` (what a click
//! selects), `overlays.rs` (bones, motion path, shader errors),
//! `toolbar.rs` and `conv.rs` (egui points to glam vectors).

mod camera;
mod conv;
mod handles;
mod overlays;
mod pick;
mod toolbar;

use egui::{Rect, Sense, Vec2};
use glam::Vec2 as V2;

use crate::app::editor::{Command, Editor, Tool};
use crate::app::gizmo::{Gizmo, ScreenView};
use conv::v2;
use handles::HandleDrag;
use overlays::MotionPath;

/// What the viewport keeps between frames.
#[derive(Default)]
pub struct ViewportState {
    /// The handle being dragged.
    held: Option<HandleDrag>,
    /// The motion path and what it was computed from.
    path: Option<MotionPath>,
}

impl ViewportState {
    /// A handle is being dragged.
    pub fn dragging(&self) -> bool {
        self.held.is_some()
    }
}

/// The 3D view in `ui`'s whole rectangle; returns it.
pub fn viewport(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut ViewportState,
    out: &mut Vec<Command>,
) -> Rect {
    let rect = ui.max_rect();
    // Keep clear of the panels' resize handles at the right and bottom edges.
    let mut active = rect;
    active.max -= Vec2::splat(10.0);
    let response = ui.interact(active, ui.id().with("viewport"), Sense::click_and_drag());
    let aspect = rect.width() / rect.height().max(1.0);
    let view = ScreenView {
        camera: editor.camera_for(aspect),
        min: v2(rect.min),
        size: V2::new(rect.width(), rect.height()),
    };
    let selected = editor.selected();
    let gizmo = selected
        .filter(|_| editor.view().tool != Tool::Select)
        .map(|n| {
            Gizmo::new(
                editor.view().tool,
                editor.view().space,
                editor.parent_world(n),
                &editor.transform(n),
                &view,
            )
        });
    let cursor = response
        .hover_pos()
        .or(ui.input(|i| i.pointer.latest_pos()));

    // A handle being dragged; else a new drag of a handle, else of the
    // camera, and what a click selects.
    let hot = if st.dragging() {
        handles::follow(ui, &mut st.held, editor, &view, cursor, out)
    } else if let Some((held, handle)) =
        handles::grab(ui, &response, editor, gizmo, &view, cursor, out)
    {
        st.held = Some(held);
        Some(handle)
    } else {
        camera::camera(ui, &response, active, out);
        let hot = match (gizmo, cursor) {
            (Some(g), Some(c)) if response.hovered() => g.hit(&view, v2(c)),
            _ => None,
        };
        pick::select_and_hover(ui, &response, editor, &view, cursor, hot, out);
        hot
    };

    let painter = ui.painter_at(rect);
    if editor.view().bones {
        overlays::bones(&painter, editor, &view, selected);
    }
    if let (Some(node), true) = (selected, editor.view().motion_path) {
        overlays::motion_path(&painter, editor, &mut st.path, &view, node);
    }
    if let Some(g) = gizmo {
        handles::draw_gizmo(&painter, &g.shapes(&view), hot);
    }
    toolbar::toolbar(ui, rect, editor, out);
    if let Some(error) = &editor.prompts().shader_error {
        overlays::shader_error(ui, rect, error);
    }
    rect
}
