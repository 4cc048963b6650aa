//! The right-hand panel: the scene tree (only its visible rows are laid out,
//! so a 5,000-node scene costs what a screenful does; drag a row onto
//! another to reparent, right-click for add, duplicate, rename, delete) and,
//! in its own scroll area below, the inspector of the selected node: name,
//! transform (marked when unkeyed or on a keyframe), shader and parameters.

use std::collections::HashSet;

use egui::{Color32, RichText, Sense, Vec2};

use crate::anim::{KeyShape, Transform};
use crate::app::editor::{Command, Edit, Editor};
use crate::common::material::{Alpha, ParamKind, Shader, Shape};

const ROW: f32 = 20.0;

#[derive(Default)]
pub struct TreeState {
    /// Collapsed nodes, by name (names survive hierarchy edits; indices do not).
    collapsed: HashSet<String>,
    /// The selection the tree last scrolled to.
    shown: Option<usize>,
    /// The node being renamed and the text typed so far.
    renaming: Option<(usize, String)>,
    /// Reparenting by drag keeps the world pose (else the local values).
    pub keep_world: bool,
}

impl TreeState {
    pub fn new() -> TreeState {
        TreeState {
            keep_world: true,
            ..Default::default()
        }
    }
}

/// One visible row: node and depth.
fn visible_rows(editor: &Editor, collapsed: &HashSet<String>) -> Vec<(usize, usize)> {
    let scene = editor.doc().timeline.scene();
    let mut rows = Vec::new();
    let mut stack: Vec<(usize, usize)> = scene.children(None).map(|c| (c, 0)).collect();
    stack.reverse();
    while let Some((n, depth)) = stack.pop() {
        rows.push((n, depth));
        if !collapsed.contains(&scene.nodes()[n].name) {
            let first = stack.len();
            stack.extend(scene.children(Some(n)).map(|c| (c, depth + 1)));
            stack[first..].reverse();
        }
    }
    rows
}

pub fn scene_panel(ui: &mut egui::Ui, editor: &Editor, st: &mut TreeState, out: &mut Vec<Command>) {
    let selected = editor.selected();
    ui.horizontal(|ui| {
        ui.heading("Scene");
        ui.menu_button("Add", |ui| add_menu(ui, selected, out));
        if ui
            .add_enabled(selected.is_some(), egui::Button::new("Duplicate"))
            .on_hover_text("Shift+D")
            .clicked()
            && let Some(n) = selected
        {
            out.push(Command::Edit(Edit::DuplicateNode(n)));
        }
        if ui
            .add_enabled(selected.is_some(), egui::Button::new("Delete"))
            .on_hover_text("X")
            .clicked()
            && let Some(n) = selected
        {
            out.push(Command::Edit(Edit::DeleteNode(n)));
        }
    });
    ui.checkbox(&mut st.keep_world, "Keep world transform when reparenting")
        .on_hover_text("Drag a node onto another to make it its child");

    // Selected from the viewport: open the way to it and scroll it in.
    let scene = editor.doc().timeline.scene();
    if selected != st.shown
        && let Some(n) = selected
    {
        for a in scene.ancestors(n) {
            st.collapsed.remove(&scene.nodes()[a].name);
        }
    }
    let rows = visible_rows(editor, &st.collapsed);
    let scroll_to = match selected {
        Some(n) if selected != st.shown => rows.iter().position(|r| r.0 == n),
        _ => None,
    };
    st.shown = selected;
    let height = (ui.available_height() * 0.45).max(120.0);
    let mut area = egui::ScrollArea::vertical()
        .id_salt("tree")
        .max_height(height)
        .auto_shrink([false, true]);
    if let Some(i) = scroll_to {
        area = area.vertical_scroll_offset(
            (i as f32 * (ROW + ui.spacing().item_spacing.y) - height * 0.4).max(0.0),
        );
    }
    area.show_rows(ui, ROW, rows.len(), |ui, range| {
        for &(n, depth) in &rows[range] {
            row(ui, editor, st, n, depth, out);
        }
    });
    // Dropping below the rows makes the node a root.
    let (rest, response) =
        ui.allocate_exact_size(Vec2::new(ui.available_width(), 16.0), Sense::hover());
    if let Some(node) = response.dnd_release_payload::<usize>() {
        out.push(Command::Edit(Edit::Reparent {
            node: *node,
            parent: None,
            keep_world: st.keep_world,
        }));
    }
    if response.dnd_hover_payload::<usize>().is_some() {
        ui.painter().rect_stroke(
            rest,
            2.0,
            (1.0, Color32::LIGHT_BLUE),
            egui::StrokeKind::Inside,
        );
    }
}

fn add_menu(ui: &mut egui::Ui, parent: Option<usize>, out: &mut Vec<Command>) {
    ui.label(if parent.is_some() {
        "under the selection"
    } else {
        "at the root"
    });
    for shape in Shape::ALL {
        if ui.button(shape.name()).clicked() {
            out.push(Command::Edit(Edit::AddNode {
                parent,
                shape: Some(shape),
            }));
            ui.close();
        }
    }
    ui.separator();
    if ui.button("empty group").clicked() {
        out.push(Command::Edit(Edit::AddNode {
            parent,
            shape: None,
        }));
        ui.close();
    }
}

fn row(
    ui: &mut egui::Ui,
    editor: &Editor,
    st: &mut TreeState,
    n: usize,
    depth: usize,
    out: &mut Vec<Command>,
) {
    let scene = editor.doc().timeline.scene();
    let node = &scene.nodes()[n];
    let has_children = scene.children(Some(n)).next().is_some();
    ui.horizontal(|ui| {
        ui.add_space(depth as f32 * 14.0);
        if has_children {
            let open = !st.collapsed.contains(&node.name);
            if ui
                .add(
                    egui::Button::new(if open { "⏷" } else { "⏵" })
                        .frame(false)
                        .small(),
                )
                .clicked()
            {
                if open {
                    st.collapsed.insert(node.name.clone());
                } else {
                    st.collapsed.remove(&node.name);
                }
            }
        } else {
            ui.add_space(16.0);
        }
        if let Some((r, text)) = &mut st.renaming
            && *r == n
        {
            let edit = ui.add(egui::TextEdit::singleline(text).desired_width(140.0));
            edit.request_focus();
            if edit.lost_focus() {
                if !ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                    out.push(Command::Edit(Edit::RenameNode {
                        node: n,
                        name: text.clone(),
                    }));
                }
                st.renaming = None;
            }
            return;
        }
        let label = match &node.mesh {
            Some(m) => format!(
                "{}  ({} · {})",
                node.name,
                scene.shape_name(m.shape),
                m.material.shader.name()
            ),
            None => node.name.clone(),
        };
        let mut text = RichText::new(label);
        if editor.is_unkeyed(n) {
            text = text.color(Color32::from_rgb(255, 170, 80));
        }
        let selected = editor.selected() == Some(n);
        let response = ui
            .add(egui::Button::selectable(selected, text).sense(Sense::click_and_drag()))
            .on_hover_text(
                "Click to select, drag onto another node to reparent, double-click to rename",
            );
        if response.clicked() {
            out.push(Command::Select(Some(n)));
        }
        if response.double_clicked() {
            st.renaming = Some((n, node.name.clone()));
        }
        response.dnd_set_drag_payload(n);
        if let Some(dragged) = response.dnd_release_payload::<usize>()
            && *dragged != n
        {
            out.push(Command::Edit(Edit::Reparent {
                node: *dragged,
                parent: Some(n),
                keep_world: st.keep_world,
            }));
        }
        if response.dnd_hover_payload::<usize>().is_some() {
            ui.painter().rect_stroke(
                response.rect,
                2.0,
                (1.5, Color32::LIGHT_BLUE),
                egui::StrokeKind::Inside,
            );
        }
        response.context_menu(|ui| {
            ui.label(RichText::new(&node.name).strong());
            ui.menu_button("Add child", |ui| add_menu(ui, Some(n), out));
            if ui.button("Rename").clicked() {
                st.renaming = Some((n, node.name.clone()));
                ui.close();
            }
            if ui.button("Duplicate").clicked() {
                out.push(Command::Edit(Edit::DuplicateNode(n)));
                ui.close();
            }
            if node.parent.is_some() && ui.button("Move to the root").clicked() {
                out.push(Command::Edit(Edit::Reparent {
                    node: n,
                    parent: None,
                    keep_world: st.keep_world,
                }));
                ui.close();
            }
            if ui.button("Delete").clicked() {
                out.push(Command::Edit(Edit::DeleteNode(n)));
                ui.close();
            }
        });
    });
}

/// The selected node: name, transform, shader and parameters.
pub fn inspector(ui: &mut egui::Ui, editor: &Editor, st: &mut TreeState, out: &mut Vec<Command>) {
    let Some(node) = editor.selected() else {
        ui.weak("Click a mesh in the view or a node in the tree to edit it.");
        return;
    };
    let name = editor.node_name(node).to_string();
    ui.horizontal(|ui| {
        ui.label("Name");
        let mut text = match &st.renaming {
            Some((n, t)) if *n == node => t.clone(),
            _ => name.clone(),
        };
        let edit = ui.add(egui::TextEdit::singleline(&mut text).desired_width(160.0));
        if edit.changed() || edit.has_focus() {
            st.renaming = Some((node, text.clone()));
        }
        if edit.lost_focus() {
            if text != name && !ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                out.push(Command::Edit(Edit::RenameNode { node, name: text }));
            }
            st.renaming = None;
        }
    });
    let shape = editor.key_shape(node);
    let (state, color) = if editor.is_unkeyed(node) {
        (
            "unkeyed edit: Key selected (K) keeps it",
            Color32::from_rgb(255, 150, 60),
        )
    } else if shape.is_some() {
        ("on its key", Color32::from_rgb(235, 205, 70))
    } else {
        ("in between its keys", Color32::from_rgb(110, 190, 110))
    };
    ui.horizontal(|ui| {
        let (dot, _) = ui.allocate_exact_size(Vec2::splat(12.0), Sense::hover());
        ui.painter().circle_filled(dot.center(), 4.5, color);
        ui.weak(state);
    });
    transform_fields(ui, node, editor.transform(node), color, out);
    if let Some(shape) = shape {
        key_shape(ui, node, editor.frame(), shape, out);
    }
    morph_weights(ui, node, &editor.morph_weights(node), out);
    let mut root = editor.is_ik_root(node);
    if ui
        .checkbox(&mut root, "IK root")
        .on_hover_text(
            "Posing by IK (the IK button, or Alt-drag the move handle) turns the joints \
             above the dragged node up to here; unmarked, up to the nearest node with \
             three or more branches (children with children), or the scene root",
        )
        .changed()
    {
        out.push(Command::SetIkRoot(node, root));
    }
    if let Some((_, material)) = editor.selected_material() {
        ui.separator();
        let mut shader = material.shader;
        egui::ComboBox::from_label("Shader")
            .selected_text(shader.name())
            .show_ui(ui, |ui| {
                for s in Shader::ALL {
                    ui.selectable_value(&mut shader, s, s.name());
                }
            });
        if shader != material.shader {
            out.push(Command::Edit(Edit::SetShader { node, shader }));
        }
        if material.shader.has_alpha() {
            alpha_mode(ui, node, material.alpha, out);
        }
        for p in editor.shaders().params(material.shader) {
            let value = material
                .get_in(editor.shaders(), &p.name)
                .expect("own parameter");
            ui.horizontal(|ui| {
                match p.kind {
                    ParamKind::Color => {
                        let mut rgb = [value[0], value[1], value[2]];
                        if ui.color_edit_button_rgb(&mut rgb).changed() {
                            out.push(Command::Edit(Edit::SetParam {
                                node,
                                name: p.name.to_string(),
                                value: rgb.to_vec(),
                            }));
                        }
                    }
                    ParamKind::Toggle => {
                        let mut on = value[0] != 0.0;
                        if ui.checkbox(&mut on, "").changed() {
                            out.push(Command::Edit(Edit::SetParam {
                                node,
                                name: p.name.to_string(),
                                value: vec![if on { 1.0 } else { 0.0 }],
                            }));
                        }
                    }
                    ParamKind::Scalar { min, max } => {
                        let mut v = value[0];
                        if ui.add(egui::Slider::new(&mut v, min..=max)).changed() {
                            out.push(Command::Edit(Edit::SetParam {
                                node,
                                name: p.name.to_string(),
                                value: vec![v],
                            }));
                        }
                    }
                }
                ui.label(&*p.name).on_hover_text(&*p.help);
            });
        }
    }
}

/// glTF's alphaMode of a material that reads alpha: opaque, cut at the
/// `alpha_cutoff` parameter, or blended over what is behind it.
fn alpha_mode(ui: &mut egui::Ui, node: usize, current: Alpha, out: &mut Vec<Command>) {
    let mut alpha = current;
    egui::ComboBox::from_label("Alpha")
        .selected_text(alpha.gltf_name())
        .show_ui(ui, |ui| {
            for a in Alpha::ALL {
                ui.selectable_value(&mut alpha, a, a.gltf_name());
            }
        })
        .response
        .on_hover_text(
            "OPAQUE ignores alpha; MASK cuts holes where alpha is below alpha_cutoff \
             (in the shadow too); BLEND draws the surface over what is behind it, \
             farthest first, and casts no shadow",
        );
    if alpha != current {
        out.push(Command::Edit(Edit::SetAlpha { node, alpha }));
    }
}

/// A slider per morph target (Blender's shape keys): its weight at this
/// frame, keyed here as it changes (0 to 1 on the slider; typing may go
/// beyond, as glTF allows any weight).
fn morph_weights(
    ui: &mut egui::Ui,
    node: usize,
    targets: &[(String, f32)],
    out: &mut Vec<Command>,
) {
    if targets.is_empty() {
        return;
    }
    ui.separator();
    ui.label("Shape keys").on_hover_text(
        "The mesh's morph targets: each moves the vertices by its own offsets times its \
         weight; a change keys the weights at this frame",
    );
    let mut weights: Vec<f32> = targets.iter().map(|t| t.1).collect();
    let mut changed = false;
    for (i, (name, _)) in targets.iter().enumerate() {
        ui.horizontal(|ui| {
            let slider = egui::Slider::new(&mut weights[i], 0.0..=1.0)
                .clamping(egui::SliderClamping::Edits)
                .max_decimals(3);
            changed |= ui.add(slider).changed();
            ui.label(name);
        });
    }
    if changed {
        out.push(Command::Edit(Edit::SetWeights { node, weights }));
    }
}

/// Translate, rotate and scale as drag fields, tinted by the key state.
fn transform_fields(
    ui: &mut egui::Ui,
    node: usize,
    t: Transform,
    tint: Color32,
    out: &mut Vec<Command>,
) {
    let mut edited = t;
    let mut changed = false;
    egui::Grid::new("transform").num_columns(4).show(ui, |ui| {
        for (label, v, speed) in [
            ("Translate", &mut edited.translation, 0.01),
            ("Rotate °", &mut edited.rotation_deg, 0.5),
            ("Scale", &mut edited.scale, 0.01),
        ] {
            ui.label(label);
            for c in 0..3 {
                ui.scope(|ui| {
                    let w = &mut ui.visuals_mut().widgets;
                    w.inactive.weak_bg_fill = tint.gamma_multiply(0.35);
                    w.inactive.bg_fill = tint.gamma_multiply(0.35);
                    changed |= ui
                        .add(
                            egui::DragValue::new(&mut v[c])
                                .speed(speed)
                                .max_decimals(3)
                                .custom_formatter(field_text),
                        )
                        .changed();
                });
            }
            ui.end_row();
        }
    });
    if changed {
        out.push(Command::Edit(Edit::SetTransform {
            node,
            transform: edited,
        }));
    }
}

/// A number field's text: egui's own, except that a value shown as zero has
/// no sign. A drag back to zero, or a rotation decomposed to -1e-7, would
/// otherwise read "-0" or "-0.000".
fn field_text(value: f64, decimals: std::ops::RangeInclusive<usize>) -> String {
    unsigned_zero(egui::emath::format_with_decimals_in_range(value, decimals))
}

fn unsigned_zero(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// The key's shape at this frame: tension, continuity and bias (cubic
/// mode), a hold, and presets.
fn key_shape(ui: &mut egui::Ui, node: usize, frame: u32, shape: KeyShape, out: &mut Vec<Command>) {
    let mut next = shape;
    ui.horizontal(|ui| {
        ui.label("Key").on_hover_text(
            "This key's shape in cubic mode (Kochanek-Bartels): 0, 0, 0 is the spec's Catmull-Rom",
        );
        for (v, name, tip) in [
            (
                &mut next.tension,
                "T",
                "Tension: 1 stops at the key (eases in and out), -1 rounds it",
            ),
            (
                &mut next.continuity,
                "C",
                "Continuity: -1 makes a corner (linear in and out), 1 bulges",
            ),
            (
                &mut next.bias,
                "B",
                "Bias: 1 follows the way in (overshoots), -1 the way out",
            ),
        ] {
            ui.add(
                egui::DragValue::new(v)
                    .range(-1.0..=1.0)
                    .speed(0.01)
                    .max_decimals(2)
                    .prefix(format!("{name} ")),
            )
            .on_hover_text(tip);
        }
        ui.checkbox(&mut next.hold, "Hold")
            .on_hover_text("Keep this value until the next key (a step)");
        ui.menu_button("Ease", |ui| {
            for (label, preset) in KEY_PRESETS {
                if ui.button(*label).clicked() {
                    next = *preset;
                    ui.close();
                }
            }
        });
    });
    if next != shape {
        out.push(Command::Edit(Edit::SetKeyShape {
            node,
            frames: vec![frame],
            shape: next,
        }));
    }
}

/// The ease presets of the inspector and the graph editor, as key shapes.
pub const KEY_PRESETS: &[(&str, KeyShape)] = &[
    ("Smooth (Catmull-Rom)", KeyShape::DEFAULT),
    (
        "Ease in and out (T = 1)",
        KeyShape {
            tension: 1.0,
            continuity: 0.0,
            bias: 0.0,
            hold: false,
        },
    ),
    (
        "Linear in and out (C = -1)",
        KeyShape {
            tension: 0.0,
            continuity: -1.0,
            bias: 0.0,
            hold: false,
        },
    ),
    (
        "Overshoot (B = 1)",
        KeyShape {
            tension: 0.0,
            continuity: 0.0,
            bias: 1.0,
            hold: false,
        },
    ),
    (
        "Hold",
        KeyShape {
            tension: 0.0,
            continuity: 0.0,
            bias: 0.0,
            hold: true,
        },
    ),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_shows_without_a_sign() {
        assert_eq!(field_text(-0.0, 0..=3), "0");
        assert_eq!(field_text(-0.0001, 1..=3), "0.000");
        assert_eq!(field_text(0.0, 0..=3), "0");
    }

    #[test]
    fn other_numbers_keep_their_sign() {
        assert_eq!(field_text(-0.5, 1..=3), "-0.5");
        assert_eq!(field_text(-10.0, 0..=3), "-10");
        assert_eq!(field_text(0.25, 0..=3), "0.25");
    }
}
