//! The 3D view's interaction and overlays: click to select (a ray cast
//! against the meshes), hover highlight, the manipulator of the selected node
//! (drawn with egui's painter, dragged into transform edits), the camera
//! (orbit, pan, zoom), the selected node's motion path, and the tool bar.

use egui::{Align2, Color32, FontId, Key, PointerButton, Pos2, Rect, Sense, Stroke, Vec2};
use glam::{Vec2 as V2, Vec3};

use crate::app::editor::{CameraState, Command, Edit, Editor, Space, Tool, ViewCamera};
use crate::app::gizmo::{Drag, Gizmo, Handle, HandleShape, Outline, ScreenView};
use crate::view::pick::pick;

/// What the viewport keeps between frames.
#[derive(Default)]
pub struct ViewportState {
    drag: Option<Drag>,
    /// A move drag that poses by IK: the dragged node's parent's world
    /// matrix when it began (the handle's frame).
    ik: Option<glam::Mat4>,
    /// The motion path and what it was computed from.
    path: Option<(PathKey, Vec<Vec3>)>,
}

#[derive(Clone, PartialEq)]
struct PathKey {
    doc: u64,
    node: usize,
    mode: crate::anim::Interpolation,
    frame: u32,
    overrides: crate::anim::Overrides,
}

impl ViewportState {
    /// A handle is being dragged.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }
}

const AXIS: [Color32; 4] = [
    Color32::from_rgb(235, 75, 75),
    Color32::from_rgb(120, 205, 80),
    Color32::from_rgb(80, 140, 245),
    Color32::from_rgb(225, 225, 225),
];
const ACTIVE: Color32 = Color32::from_rgb(255, 215, 70);

fn v2(p: Pos2) -> V2 {
    V2::new(p.x, p.y)
}

fn pos(v: V2) -> Pos2 {
    Pos2::new(v.x, v.y)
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
    let pose = editor.pose();
    let selected = editor.selected();
    let tool = editor.view().tool;
    let gizmo = selected.filter(|_| tool != Tool::Select).map(|n| {
        Gizmo::new(
            tool,
            editor.view().space,
            editor.parent_world(n),
            &editor.transform(n),
            &view,
        )
    });
    let (ctrl, escape, right_press) = ui.input(|i| {
        (
            i.modifiers.command,
            i.key_pressed(Key::Escape),
            i.pointer.button_pressed(PointerButton::Secondary),
        )
    });
    let cursor = response
        .hover_pos()
        .or(ui.input(|i| i.pointer.latest_pos()));
    let mut hot: Option<Handle> = None;

    // ---- a handle being dragged
    if let Some(drag) = st.drag.as_mut() {
        hot = Some(drag.handle);
        let node = selected;
        if escape || right_press || node.is_none() {
            out.push(Command::CancelGesture);
            st.drag = None;
            st.ik = None;
        } else if ui.input(|i| i.pointer.primary_down()) {
            if let (Some(c), Some(node)) = (cursor, node) {
                let transform = drag.update(&view, v2(c), ctrl);
                match st.ik {
                    Some(parent) => {
                        let target = parent.transform_point3(transform.translation);
                        out.push(Command::Edit(Edit::PoseIk { node, target }));
                    }
                    None if transform != editor.transform(node) => {
                        out.push(Command::Edit(Edit::SetTransform { node, transform }));
                    }
                    None => {}
                }
            }
        } else {
            out.push(Command::EndGesture);
            st.drag = None;
            st.ik = None;
        }
    } else {
        // ---- a new drag: of a handle, else of the camera
        let origin = ui.input(|i| i.pointer.press_origin());

        let grabbed = match (gizmo, origin) {
            (Some(g), Some(o)) if response.drag_started_by(PointerButton::Primary) => {
                g.hit(&view, v2(o)).map(|h| (g, h, o))
            }
            _ => None,
        };
        if let (Some((g, handle, o)), Some(node)) = (grabbed, selected) {
            let mut drag = Drag::begin(g, handle, v2(o), editor.transform(node));
            // IK mode or Alt: the move handle drags the node by its chain.
            let alt = ui.input(|i| i.modifiers.alt);
            let by_ik = tool == Tool::Translate
                && (editor.view().ik || alt)
                && !editor.ik_chain(node).is_empty();
            st.ik = by_ik.then(|| editor.parent_world(node));
            if let Some(c) = cursor {
                let transform = drag.update(&view, v2(c), ctrl);
                out.push(Command::Edit(match st.ik {
                    Some(parent) => Edit::PoseIk {
                        node,
                        target: parent.transform_point3(transform.translation),
                    },
                    None => Edit::SetTransform { node, transform },
                }));
            }
            hot = Some(handle);
            st.drag = Some(drag);
        } else {
            camera(ui, &response, active, out);
            if let (Some(g), Some(c)) = (gizmo, cursor)
                && response.hovered()
            {
                hot = g.hit(&view, v2(c));
            }
            // What a click there selects: a bone's dot, else the joint that
            // moves the mesh under the cursor (Alt: the mesh itself).
            let alt = ui.input(|i| i.modifiers.alt);
            let scene = editor.doc().timeline.scene();
            let under = |c: Pos2| {
                joint_under(editor, &view, c).or_else(|| {
                    pick(&pose, &view.ray(v2(c))).map(|h| {
                        if alt {
                            h.node
                        } else {
                            scene.joint_of(h.node).unwrap_or(h.node)
                        }
                    })
                })
            };
            if response.clicked_by(PointerButton::Primary)
                && let Some(c) = response.interact_pointer_pos()
            {
                out.push(Command::Select(under(c)));
            }
            // Hover: what a click would select, unless a handle is under the cursor.
            let hover = match cursor {
                Some(c) if response.hovered() && hot.is_none() => under(c),
                _ => None,
            };
            if hover != editor.hovered() {
                out.push(Command::Hover(hover));
            }
        }
    }

    let painter = ui.painter_at(rect);
    if editor.view().bones {
        bones(&painter, editor, &view, selected);
    }
    if let (Some(node), true) = (selected, editor.view().motion_path) {
        motion_path(&painter, editor, st, &view, node);
    }
    if let Some(g) = gizmo {
        draw_gizmo(&painter, &g.shapes(&view), hot);
    }
    toolbar(ui, rect, editor, out);
    if let Some(error) = &editor.prompts().shader_error {
        shader_error(ui, rect, error);
    }
    rect
}

/// A shader that did not compile: glslang's messages over the view, until
/// it compiles (the old shader keeps drawing meanwhile).
fn shader_error(ui: &mut egui::Ui, rect: Rect, error: &str) {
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

/// Left drag orbits, right or middle drag pans, the wheel zooms.
fn camera(ui: &egui::Ui, response: &egui::Response, rect: Rect, out: &mut Vec<Command>) {
    let d = response.drag_delta();
    if response.dragged_by(PointerButton::Primary) && d != Vec2::ZERO {
        out.push(Command::Orbit {
            yaw: -d.x * 0.008,
            pitch: d.y * 0.008,
        });
    }
    if (response.dragged_by(PointerButton::Secondary) || response.dragged_by(PointerButton::Middle))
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
}

fn draw_gizmo(painter: &egui::Painter, shapes: &[HandleShape], hot: Option<Handle>) {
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

/// The skeletons over the picture: a line from each joint to its parent
/// joint, a dot on each joint (the selected one larger and blue).
fn bones(painter: &egui::Painter, editor: &Editor, view: &ScreenView, selected: Option<usize>) {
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
fn motion_path(
    painter: &egui::Painter,
    editor: &Editor,
    st: &mut ViewportState,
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
    if st.path.as_ref().is_none_or(|(k, _)| *k != key) {
        st.path = Some((key.clone(), editor.motion_path(node)));
    }
    let Some((_, path)) = &st.path else { return };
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

/// Tool buttons over the top-left corner of the view.
fn toolbar(ui: &mut egui::Ui, rect: Rect, editor: &Editor, out: &mut Vec<Command>) {
    let bar = Rect::from_min_size(rect.min + Vec2::new(8.0, 8.0), Vec2::new(760.0, 28.0));
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(bar));
    egui::Frame::popup(child.style())
        .inner_margin(egui::Margin::symmetric(4, 2))
        .show(&mut child, |ui| {
            ui.horizontal(|ui| {
                let now = editor.view().tool;
                for (tool, label, key) in [
                    (Tool::Select, "Select", "Q"),
                    (Tool::Translate, "Move", "G"),
                    (Tool::Rotate, "Rotate", "R"),
                    (Tool::Scale, "Scale", "S"),
                ] {
                    if ui
                        .selectable_label(now == tool, label)
                        .on_hover_text(key)
                        .clicked()
                    {
                        out.push(Command::SetTool(tool));
                    }
                }
                ui.separator();
                let space = editor.view().space;
                let label = match space {
                    Space::Local => "Local axes",
                    Space::Parent => "Parent axes",
                };
                if ui
                    .button(label)
                    .on_hover_text("L: the node's own axes or its parent's (Ctrl snaps)")
                    .clicked()
                {
                    out.push(Command::SetSpace(match space {
                        Space::Local => Space::Parent,
                        Space::Parent => Space::Local,
                    }));
                }
                let ik = editor.view().ik;
                if ui
                    .selectable_label(ik, "IK")
                    .on_hover_text(
                        "The move handle poses by the end of the chain: the joints above \
                         the node turn to follow it (or hold Alt while dragging)",
                    )
                    .clicked()
                {
                    out.push(Command::ToggleIk);
                }
                ui.separator();
                camera_controls(ui, editor, out);
            });
        });
    if let Some(h) = editor.hovered() {
        let name = editor.node_name(h);
        ui.painter_at(rect).text(
            rect.left_top() + Vec2::new(12.0, 44.0),
            Align2::LEFT_TOP,
            name,
            FontId::proportional(13.0),
            Color32::from_gray(230),
        );
    }
}

/// The camera part of the toolbar: look through the document's camera or
/// orbit freely, move the camera to the free view, and what the camera is.
fn camera_controls(ui: &mut egui::Ui, editor: &Editor, out: &mut Vec<Command>) {
    let through = matches!(editor.view().camera, ViewCamera::Stage);
    if ui
        .selectable_label(through, "Camera view")
        .on_hover_text(
            "C: look through the document's camera (what render draws), \
             or orbit freely (dragging also leaves it)",
        )
        .clicked()
    {
        out.push(Command::ToggleCameraView);
    }
    if !through
        && ui
            .button("Camera to view")
            .on_hover_text(
                "Ctrl+Alt+C: put the document's camera where you look from now; \
                 Keyframe it (K) keys it, auto-key keys it at once",
            )
            .clicked()
    {
        out.push(Command::Edit(Edit::CameraToView));
    }
    let (text, color) = match editor.camera_state() {
        CameraState::Unkeyed => ("camera: unkeyed", Color32::from_rgb(255, 190, 90)),
        CameraState::Keyed => ("camera: animated", Color32::from_rgb(120, 200, 255)),
        CameraState::Still => ("camera: still", Color32::from_gray(200)),
        CameraState::Framing => ("camera: framing the scene", Color32::from_gray(170)),
    };
    ui.label(egui::RichText::new(text).color(color));
}
