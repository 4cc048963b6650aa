//! The manipulator of the selected node: a drag of one of its handles
//! becomes transform edits (or, with the move handle in IK mode or with
//! Alt, a pose of the chain above by IK), Esc or a right-click cancels it;
//! and the handles drawn, the one under the cursor or dragged lit.

use egui::{Color32, Key, PointerButton, Pos2, Rect, Stroke, Vec2};
use glam::Mat4;

use super::conv::{pos, v2};
use crate::anim::Transform;
use crate::app::editor::{Command, Edit, Editor, Tool};
use crate::app::gizmo::{Drag, Gizmo, Handle, HandleShape, Outline, ScreenView};

const AXIS: [Color32; 4] = [
    Color32::from_rgb(235, 75, 75),
    Color32::from_rgb(120, 205, 80),
    Color32::from_rgb(80, 140, 245),
    Color32::from_rgb(225, 225, 225),
];
const ACTIVE: Color32 = Color32::from_rgb(255, 215, 70);

/// A handle being dragged.
pub(super) struct HandleDrag {
    drag: Drag,
    /// A move drag that poses by IK: the dragged node's parent's world
    /// matrix when it began (the handle's frame).
    ik: Option<Mat4>,
}

impl HandleDrag {
    /// The edit that puts node `node` where the drag has it: a pose by IK
    /// (its translation, in its parent's frame when the drag began, is the
    /// target), or the transform.
    fn edit(&self, node: usize, transform: Transform) -> Edit {
        match self.ik {
            Some(parent) => Edit::PoseIk {
                node,
                target: parent.transform_point3(transform.translation),
            },
            None => Edit::SetTransform { node, transform },
        }
    }
}

/// A drag under way in `held`, the cursor at `cursor`: follows it while
/// the button is down (Ctrl snaps), ends it (one undo step) when it comes
/// up, cancels it on Esc, a right press or a lost selection. Returns the
/// dragged handle.
pub(super) fn follow(
    ui: &egui::Ui,
    held: &mut Option<HandleDrag>,
    editor: &Editor,
    view: &ScreenView,
    cursor: Option<Pos2>,
    out: &mut Vec<Command>,
) -> Option<Handle> {
    let h = held.as_mut()?;
    let hot = Some(h.drag.handle);
    let (ctrl, escape, right_press) = ui.input(|i| {
        (
            i.modifiers.command,
            i.key_pressed(Key::Escape),
            i.pointer.button_pressed(PointerButton::Secondary),
        )
    });
    let node = editor.selected();
    if escape || right_press || node.is_none() {
        out.push(Command::CancelGesture);
        *held = None;
    } else if ui.input(|i| i.pointer.primary_down()) {
        if let (Some(c), Some(node)) = (cursor, node) {
            let transform = h.drag.update(view, v2(c), ctrl);
            if h.ik.is_some() || transform != editor.transform(node) {
                out.push(Command::Edit(h.edit(node, transform)));
            }
        }
    } else {
        out.push(Command::EndGesture);
        *held = None;
    }
    hot
}

/// A drag that begins this frame on a handle of `gizmo` (pressed at the
/// drag's origin): the drag, and its first edit where the cursor is.
pub(super) fn grab(
    ui: &egui::Ui,
    response: &egui::Response,
    editor: &Editor,
    gizmo: Option<Gizmo>,
    view: &ScreenView,
    cursor: Option<Pos2>,
    out: &mut Vec<Command>,
) -> Option<(HandleDrag, Handle)> {
    let origin = ui.input(|i| i.pointer.press_origin());
    let (g, handle, o) = match (gizmo, origin) {
        (Some(g), Some(o)) if response.drag_started_by(PointerButton::Primary) => {
            g.hit(view, v2(o)).map(|h| (g, h, o))
        }
        _ => None,
    }?;
    let node = editor.selected()?;
    let drag = Drag::begin(g, handle, v2(o), editor.transform(node));
    // IK mode or Alt: the move handle drags the node by its chain.
    let (ctrl, alt) = ui.input(|i| (i.modifiers.command, i.modifiers.alt));
    let by_ik = editor.view().tool == Tool::Translate
        && (editor.view().ik || alt)
        && !editor.ik_chain(node).is_empty();
    let mut held = HandleDrag {
        drag,
        ik: by_ik.then(|| editor.parent_world(node)),
    };
    if let Some(c) = cursor {
        let transform = held.drag.update(view, v2(c), ctrl);
        out.push(Command::Edit(held.edit(node, transform)));
    }
    Some((held, handle))
}

/// The handles, `hot` lit.
pub(super) fn draw_gizmo(painter: &egui::Painter, shapes: &[HandleShape], hot: Option<Handle>) {
    for s in shapes {
        let lit = hot == Some(s.handle);
        let color = if lit { ACTIVE } else { AXIS[s.axis] };
        match &s.outline {
            Outline::Arrow { from, to, boxed } => {
                let (a, b) = (pos(*from), pos(*to));
                painter.line_segment([a, b], Stroke::new(if lit { 4.0 } else { 2.5 }, color));
                let dir = (b - a).normalized();
                if *boxed {
                    let r = Rect::from_center_size(b, Vec2::splat(9.0));
                    painter.rect_filled(r, 1.0, color);
                } else {
                    let side = Vec2::new(-dir.y, dir.x) * 5.5;
                    let tip = b + dir * 14.0;
                    painter.add(egui::Shape::convex_polygon(
                        vec![tip, b + side, b - side],
                        color,
                        Stroke::NONE,
                    ));
                }
            }
            Outline::Square(corners) => {
                let fill = color.gamma_multiply(if lit { 0.85 } else { 0.4 });
                painter.add(egui::Shape::convex_polygon(
                    corners.iter().map(|c| pos(*c)).collect(),
                    fill,
                    Stroke::new(1.0, color),
                ));
            }
            Outline::Ring(points) => {
                for w in points.windows(2) {
                    let front = w[0].1 && w[1].1;
                    // The far half is dimmed: it reads as behind the node.
                    let (width, c) = if front {
                        (if lit { 4.0 } else { 2.5 }, color)
                    } else {
                        (1.5, color.gamma_multiply(0.3))
                    };
                    painter.line_segment([pos(w[0].0), pos(w[1].0)], Stroke::new(width, c));
                }
            }
            Outline::Circle { center, radius } => {
                painter.circle_stroke(
                    pos(*center),
                    *radius,
                    Stroke::new(if lit { 3.5 } else { 1.5 }, color),
                );
            }
        }
    }
}
