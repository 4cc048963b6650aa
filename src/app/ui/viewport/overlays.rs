//! What the view draws over the picture: the skeletons (View > Bones), the
//! selected node's motion path, and a shader's compile error.

use egui::{Color32, Pos2, Rect, Stroke, Vec2};
use glam::Vec3;

use super::conv::pos;
use crate::anim::{Interpolation, Overrides};
use crate::app::editor::Editor;
use crate::app::gizmo::ScreenView;

/// The motion path drawn last, and what it was computed from.
pub(super) struct MotionPath {
    of: PathKey,
    points: Vec<Vec3>,
}

/// What a motion path is computed from: the document, the node, the
/// interpolation, the frame and the unkeyed edits.
#[derive(Clone, PartialEq)]
struct PathKey {
    doc: u64,
    node: usize,
    mode: Interpolation,
    frame: u32,
    overrides: Overrides,
}

/// A shader that did not compile: glslang's messages over the view, until
/// it compiles (the old shader keeps drawing meanwhile).
pub(super) fn shader_error(ui: &mut egui::Ui, rect: Rect, error: &str) {
    let area = Rect::from_min_size(
        rect.left_top() + Vec2::new(8.0, 44.0),
        Vec2::new((rect.width() - 16.0).max(100.0), 120.0),
    );
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(area));
    egui::Frame::popup(child.style())
        .fill(Color32::from_rgb(60, 16, 16))
        .show(&mut child, |ui| {
            ui.colored_label(
                Color32::from_rgb(255, 150, 140),
                "Shader error (the last good shader keeps drawing)",
            );
            for line in error.lines().take(6) {
                ui.monospace(line);
            }
        });
}

/// The skeletons over the picture: a line from each joint to its parent
/// joint, a dot on each joint (the selected one larger and blue).
pub(super) fn bones(
    painter: &egui::Painter,
    editor: &Editor,
    view: &ScreenView,
    selected: Option<usize>,
) {
    let bone = Stroke::new(2.0, Color32::from_rgba_unmultiplied(255, 150, 40, 200));
    let joints = editor.bones();
    for &(_, head, parent) in &joints {
        if let (Some(a), Some(b)) = (parent.and_then(|p| view.project(p)), view.project(head)) {
            painter.line_segment([pos(a), pos(b)], bone);
        }
    }
    for &(node, head, _) in &joints {
        let Some(p) = view.project(head).map(pos) else {
            continue;
        };
        if Some(node) == selected {
            painter.circle(
                p,
                5.0,
                Color32::from_rgb(90, 170, 255),
                Stroke::new(1.0, Color32::BLACK),
            );
        } else {
            painter.circle(
                p,
                3.5,
                Color32::from_rgb(255, 150, 40),
                Stroke::new(1.0, Color32::BLACK),
            );
        }
    }
}

/// The selected node's world position at every frame: a line, a dot per
/// frame, a diamond per keyframe, a ring at the current frame.
pub(super) fn motion_path(
    painter: &egui::Painter,
    editor: &Editor,
    cache: &mut Option<MotionPath>,
    view: &ScreenView,
    node: usize,
) {
    let key = PathKey {
        doc: editor.history().current().doc_id(),
        node,
        mode: editor.mode(),
        frame: editor.frame(),
        overrides: editor.overrides().clone(),
    };
    if cache.as_ref().is_none_or(|c| c.of != key) {
        *cache = Some(MotionPath {
            points: editor.motion_path(node),
            of: key,
        });
    }
    let Some(MotionPath { points: path, .. }) = cache else {
        return;
    };
    let points: Vec<Option<Pos2>> = path.iter().map(|p| view.project(*p).map(pos)).collect();
    let line = Color32::from_rgba_unmultiplied(255, 255, 255, 110);
    for w in points.windows(2) {
        if let [Some(a), Some(b)] = w {
            painter.line_segment([*a, *b], Stroke::new(1.5, line));
        }
    }
    // A diamond where the node has a key of its own.
    let keys = editor.doc().timeline.node_frames(node);
    for (f, p) in points.iter().enumerate() {
        let Some(p) = *p else { continue };
        let f = f as u32;
        if keys.binary_search(&f).is_ok() {
            let r = 5.0;
            painter.add(egui::Shape::convex_polygon(
                vec![
                    p + Vec2::new(0.0, -r),
                    p + Vec2::new(r, 0.0),
                    p + Vec2::new(0.0, r),
                    p + Vec2::new(-r, 0.0),
                ],
                Color32::from_rgb(255, 205, 60),
                Stroke::new(1.0, Color32::BLACK),
            ));
        } else {
            painter.circle_filled(p, 1.8, Color32::from_rgb(235, 235, 235));
        }
        if f == editor.frame() {
            painter.circle_stroke(p, 6.0, Stroke::new(2.0, Color32::from_rgb(90, 170, 255)));
        }
    }
}
