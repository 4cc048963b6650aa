//! What a click in the view selects, and what the cursor highlights: a
//! bone's dot (View > Bones), else the joint that moves the mesh under the
//! cursor (Alt: the mesh itself), by a ray cast against the meshes.

use egui::{PointerButton, Pos2};

use super::conv::{pos, v2};
use crate::anim::Pose;
use crate::app::editor::{Command, Editor};
use crate::app::gizmo::{Handle, ScreenView};
use crate::view::pick::pick;

/// A click selects what is under it; hovering highlights what a click
/// would select, unless a handle (`hot`) is under the cursor.
pub(super) fn select_and_hover(
    ui: &egui::Ui,
    response: &egui::Response,
    editor: &Editor,
    view: &ScreenView,
    cursor: Option<Pos2>,
    hot: Option<Handle>,
    out: &mut Vec<Command>,
) {
    let pose = editor.pose();
    let alt = ui.input(|i| i.modifiers.alt);
    let under = |c: Pos2| node_under(editor, &pose, view, c, alt);
    if response.clicked_by(PointerButton::Primary)
        && let Some(c) = response.interact_pointer_pos()
    {
        out.push(Command::Select(under(c)));
    }
    let hover = match cursor {
        Some(c) if response.hovered() && hot.is_none() => under(c),
        _ => None,
    };
    if hover != editor.hovered() {
        out.push(Command::Hover(hover));
    }
}

/// What a click at `c` selects: a bone's dot, else the joint that moves
/// the mesh under the cursor (with `alt`, the mesh itself).
fn node_under(
    editor: &Editor,
    pose: &Pose,
    view: &ScreenView,
    c: Pos2,
    alt: bool,
) -> Option<usize> {
    let scene = editor.doc().timeline.scene();
    joint_under(editor, view, c).or_else(|| {
        pick(pose, &view.ray(v2(c))).map(|h| {
            if alt {
                h.node
            } else {
                scene.joint_of(h.node).unwrap_or(h.node)
            }
        })
    })
}

/// The joint whose dot (View > Bones) is within 6 points of `at`, nearest
/// first.
fn joint_under(editor: &Editor, view: &ScreenView, at: Pos2) -> Option<usize> {
    if !editor.view().bones {
        return None;
    }
    editor
        .bones()
        .into_iter()
        .filter_map(|(node, head, _)| {
            let d = pos(view.project(head)?).distance(at);
            (d <= 6.0).then_some((d, node))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, node)| node)
}
