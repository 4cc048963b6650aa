//! The graph editor's channels: each one's colour (x red, y green, z
//! blue, as the handles; rotation lighter and scale darker than
//! translation), and the channel list beside the plot: a toggle per curve
//! with its value under the cursor (or at the current frame).

use egui::{Color32, Pos2, Rect};

use super::state::Plot;
use crate::anim::{Channel, Property};
use crate::app::editor::Editor;

/// Each channel's colour: x red, y green, z blue, as the handles; rotation
/// lighter and scale darker than translation.
pub(super) fn color(c: Channel) -> Color32 {
    let base = [[235, 80, 80], [110, 215, 90], [90, 140, 255]][c.axis];
    let mix = |v: u8| -> u8 {
        match c.property {
            Property::Translation => v,
            Property::Rotation => (v as u16 + (255 - v as u16) / 2) as u8,
            Property::Scale => (v as u16 * 3 / 5) as u8,
        }
    };
    Color32::from_rgb(mix(base[0]), mix(base[1]), mix(base[2]))
}

/// The channel list in `list`: the node and the frame its values are of
/// (the one under `on_plot`, the pointer on the plot, or the current
/// frame), then a toggle per channel with its value; a toggle shows or
/// hides its curve in `hidden`.
pub(super) fn channel_list(
    ui: &mut egui::Ui,
    editor: &Editor,
    node: usize,
    list: Rect,
    plot: &Plot,
    on_plot: Option<Pos2>,
    hidden: &mut [bool; 9],
) {
    let under = on_plot
        .map(|p| plot.view.frame_at(plot.rect, p.x).round().max(0.0) as u32)
        .unwrap_or(editor.frame());
    let values = editor.channel_curves(node, &[under]);
    let mut list_ui = ui.new_child(egui::UiBuilder::new().max_rect(list.shrink(2.0)));
    list_ui.spacing_mut().item_spacing.y = 0.0;
    list_ui.label(
        egui::RichText::new(format!("{} · frame {under}", editor.node_name(node)))
            .size(11.0)
            .color(Color32::from_gray(200)),
    );
    for c in Channel::ALL {
        let mut shown = !hidden[c.index()];
        let label = egui::RichText::new(format!("{}  {:.3}", c.name(), values[0][c.index()]))
            .size(11.0)
            .color(color(c));
        if list_ui.checkbox(&mut shown, label).changed() {
            hidden[c.index()] = !shown;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn each_axis_has_its_colour_and_each_property_its_shade() {
        let c = |i: usize| color(Channel::ALL[i]);
        let all: Vec<Color32> = (0..9).map(c).collect();
        for i in 0..9 {
            for j in 0..i {
                assert_ne!(all[i], all[j], "{i} and {j}");
            }
        }
        assert!(c(0).r() > c(0).g() && c(1).g() > c(1).r() && c(2).b() > c(2).r());
        assert!(c(3).g() > c(0).g() && c(6).r() < c(0).r());
    }

    #[test]
    fn rotation_is_the_lighter_shade_and_scale_the_darker() {
        let ch = |property, axis| color(Channel { property, axis });
        assert_eq!(ch(Property::Translation, 0), Color32::from_rgb(235, 80, 80));
        assert_eq!(ch(Property::Rotation, 0), Color32::from_rgb(245, 167, 167));
        assert_eq!(ch(Property::Scale, 0), Color32::from_rgb(141, 48, 48));
        assert_eq!(ch(Property::Rotation, 2), Color32::from_rgb(172, 197, 255));
        assert_eq!(ch(Property::Scale, 1), Color32::from_rgb(66, 129, 54));
    }
}
