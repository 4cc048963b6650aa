//! Which keys the pointer picks: the key under a point (the nearest drawn
//! one within reach of its diamond), the keys inside a box, and what a
//! click does to the selection (Shift toggles).

use std::collections::BTreeSet;

use egui::{Pos2, Rect};

use super::keys::KeyId;
use super::state::Plot;
use super::view::KEY_RADIUS;

/// Which key is under a point: the nearest drawn one within reach.
pub(super) fn key_at(plot: &Plot, p: Pos2) -> Option<KeyId> {
    let mut best: Option<(f32, KeyId)> = None;
    for (f, vals) in plot.keys {
        for c in plot.visible() {
            let d = plot.at(*f, vals, c).distance(p);
            if d <= KEY_RADIUS + 3.0 && best.is_none_or(|b| d < b.0) {
                best = Some((d, (*f, c)));
            }
        }
    }
    best.map(|b| b.1)
}

/// The drawn keys inside `area`.
pub(super) fn keys_in(plot: &Plot, area: Rect) -> Vec<KeyId> {
    let mut inside = Vec::new();
    for (f, vals) in plot.keys {
        for c in plot.visible() {
            if area.contains(plot.at(*f, vals, c)) {
                inside.push((*f, c));
            }
        }
    }
    inside
}

/// A click on key `hit` (None: on empty space): it alone is selected, or
/// with Shift it is toggled; empty space clears the selection (with Shift
/// it keeps it).
pub(super) fn click(selected: &mut BTreeSet<KeyId>, hit: Option<KeyId>, shift: bool) {
    match hit {
        // Shift+click toggles a key.
        Some(k) if shift && !selected.remove(&k) => {
            selected.insert(k);
        }
        Some(_) if shift => {}
        Some(k) => *selected = BTreeSet::from([k]),
        None if !shift => selected.clear(),
        None => {}
    }
}

/// A press on key `k` to drag it: an unselected key is selected alone, or
/// with Shift added; a selected one keeps the selection as it is.
pub(super) fn grab(selected: &mut BTreeSet<KeyId>, k: KeyId, shift: bool) {
    if !selected.contains(&k) {
        if !shift {
            selected.clear();
        }
        selected.insert(k);
    }
}
