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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::Channel;
    use crate::app::ui::graph::view::GraphView;
    use egui::Vec2;

    fn k(f: u32, c: usize) -> KeyId {
        (f, Channel::ALL[c])
    }

    #[test]
    fn a_click_selects_one_key_and_shift_toggles() {
        let mut sel = BTreeSet::from([k(1, 0), k(2, 0)]);
        click(&mut sel, Some(k(3, 1)), false);
        assert_eq!(sel, BTreeSet::from([k(3, 1)]));
        click(&mut sel, Some(k(4, 1)), true);
        assert_eq!(sel, BTreeSet::from([k(3, 1), k(4, 1)]));
        click(&mut sel, Some(k(3, 1)), true);
        assert_eq!(sel, BTreeSet::from([k(4, 1)]));
        click(&mut sel, None, true);
        assert_eq!(sel, BTreeSet::from([k(4, 1)]));
        click(&mut sel, None, false);
        assert!(sel.is_empty());
    }

    #[test]
    fn grabbing_keeps_a_selection_that_has_the_key() {
        let mut sel = BTreeSet::from([k(1, 0), k(2, 0)]);
        grab(&mut sel, k(2, 0), false);
        assert_eq!(sel, BTreeSet::from([k(1, 0), k(2, 0)]));
        grab(&mut sel, k(5, 2), true);
        assert_eq!(sel, BTreeSet::from([k(1, 0), k(2, 0), k(5, 2)]));
        grab(&mut sel, k(6, 2), false);
        assert_eq!(sel, BTreeSet::from([k(6, 2)]));
    }

    /// Two keys 5 points apart in value on one frame, one channel hidden.
    fn plot(keys: &[(u32, [f32; 9])], hidden: [bool; 9]) -> Plot<'_> {
        let rect = Rect::from_min_size(Pos2::new(0.0, 0.0), Vec2::new(200.0, 100.0));
        Plot {
            rect,
            view: GraphView {
                start: 0.0,
                frames_per_point: 0.1,
                top: 10.0,
                values_per_point: 0.1,
            },
            keys,
            hidden,
        }
    }

    #[test]
    fn the_key_under_a_point_is_the_nearest_visible_one_within_reach() {
        let mut vals = [0.0f32; 9];
        vals[0] = 5.0; // drawn at y 50
        vals[1] = 4.5; // y 55
        vals[2] = 5.0; // y 50, hidden below
        let keys = [(3u32, vals)]; // x 30
        let mut hidden = [true; 9];
        hidden[0] = false;
        hidden[1] = false;
        let p = plot(&keys, hidden);
        assert_eq!(key_at(&p, Pos2::new(30.0, 51.0)), Some(k(3, 0)));
        assert_eq!(key_at(&p, Pos2::new(30.0, 54.0)), Some(k(3, 1)));
        // Reach: the diamond's radius and 3 points.
        assert_eq!(
            key_at(&p, Pos2::new(30.0 + KEY_RADIUS + 2.9, 50.0)),
            Some(k(3, 0))
        );
        assert_eq!(key_at(&p, Pos2::new(30.0 + KEY_RADIUS + 3.1, 50.0)), None);
        // A box takes the visible keys inside it only.
        let area = Rect::from_min_max(Pos2::new(25.0, 45.0), Pos2::new(35.0, 52.0));
        assert_eq!(keys_in(&p, area), [k(3, 0)]);
        let all = Rect::from_min_max(Pos2::new(0.0, 0.0), Pos2::new(200.0, 100.0));
        assert_eq!(keys_in(&p, all), [k(3, 0), k(3, 1)]);
    }
}
