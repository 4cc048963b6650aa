//! What the panel last laid out, kept for --report: where the timeline,
//! the strip track and the graph editor's plot are, the window's size, and whether a menu is
//! open.

use egui::Rect;

use crate::app::ui::PanelOutput;
use crate::app::ui::graph::GraphView;

/// What the panel last laid out, in points, for the report.
#[derive(Clone, Copy, Debug)]
pub(super) struct PanelLayout {
    /// The timeline's controls and keyframe strip.
    pub timeline: Rect,
    /// The whole window.
    pub screen: Rect,
    /// The graph editor's plot and view, when it shows a node.
    pub graph: Option<(Rect, GraphView)>,
    /// The strip track's lane and the frame at its right end, when shown.
    pub track: Option<crate::app::ui::TrackLayout>,
    /// A menu (or another popup) is open: Esc is its.
    pub menu_open: bool,
}

impl PanelLayout {
    pub fn of(output: &PanelOutput) -> PanelLayout {
        PanelLayout {
            timeline: output.timeline_rect,
            screen: output.screen_rect,
            graph: output.graph,
            track: output.track,
            menu_open: output.menu_open,
        }
    }
}
