//! What the graph editor keeps between frames: its view, the curves shown,
//! the node they are of, the selected keys and what a drag is doing.

use std::collections::BTreeSet;

use egui::{Pos2, Rect};

use super::keys::{KeyId, Keys};
use super::view::GraphView;
use crate::anim::Channel;

pub(super) enum Drag {
    /// Keys being dragged: where the drag began.
    Keys {
        origin: Pos2,
        /// The frames and value last asked for (None: nothing yet).
        sent: Option<(i64, f32)>,
    },
    /// A selection box from here.
    Select {
        origin: Pos2,
    },
    Pan,
}

/// The graph editor's own state: its view, the shown curves, the selected
/// keys and what a drag is doing.
#[derive(Default)]
pub struct GraphState {
    pub(super) view: Option<GraphView>,
    pub(super) hidden: [bool; 9],
    /// The node the selection and view belong to.
    pub(super) node: Option<usize>,
    /// A set: a box can select thousands, and every key drawn asks.
    pub(super) selected: BTreeSet<KeyId>,
    pub(super) drag: Option<Drag>,
    /// The view and plot rectangle drawn last (for the window's report).
    pub shown: Option<(Rect, GraphView)>,
}

impl GraphState {
    /// Shows node `node`: another node starts with nothing selected, its
    /// own view and no drag.
    pub(super) fn show(&mut self, node: usize) {
        if self.node != Some(node) {
            self.node = Some(node);
            self.selected.clear();
            self.view = None;
            self.drag = None;
        }
    }

    /// Keys that no longer exist (a move was refused, an undo) drop out of
    /// the selection; not while they are dragged: the selection names them
    /// by the frames the drag began at, which a drag in time leaves.
    pub(super) fn forget_missing(&mut self, keys: &Keys) {
        if !matches!(self.drag, Some(Drag::Keys { .. })) {
            self.selected
                .retain(|(f, _)| keys.binary_search_by_key(f, |k| k.0).is_ok());
        }
    }
}

/// The plot of one frame: where it is, the view it shows, the shown node's
/// keys and which channels are hidden.
#[derive(Clone, Copy)]
pub(super) struct Plot<'a> {
    pub rect: Rect,
    pub view: GraphView,
    pub keys: &'a Keys,
    pub hidden: [bool; 9],
}

impl Plot<'_> {
    /// The channels drawn.
    pub fn visible(&self) -> impl Iterator<Item = Channel> + '_ {
        Channel::ALL.into_iter().filter(|c| !self.hidden[c.index()])
    }

    /// Where a key's value at `frame` on channel `c` is drawn.
    pub fn at(&self, frame: u32, values: &[f32; 9], c: Channel) -> Pos2 {
        self.view.point(self.rect, frame as f32, values[c.index()])
    }

    pub fn contains(&self, p: Pos2) -> bool {
        self.rect.contains(p)
    }
}
