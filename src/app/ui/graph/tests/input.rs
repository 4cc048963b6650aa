//! What the pointer does to the keys: drags in value and in time (a
//! command each step, one undo step), clicks, boxes, presses within reach,
//! and the right-click menu of ease presets.

use super::*;

#[test]
fn dragging_a_key_up_changes_its_value_by_the_distance_times_the_scale() {
    let mut h = Harness::new();
    let k = second(&h, 1);
    let from = h.at(k);
    let (_, view) = h.view();
    let out = h.drag(from, from - Vec2::new(0.0, 40.0), PointerButton::Primary);
    let drags: Vec<&KeyDrag> = out
        .iter()
        .filter_map(|c| match c {
            Command::Edit(Edit::DragKeys(d)) => Some(d),
            _ => None,
        })
        .collect();
    assert!(drags.len() >= 2, "{out:?}");
    let last = drags.last().unwrap();
    assert_eq!(last.node, h.node());
    assert_eq!(last.keys, vec![k]);
    assert_eq!(last.frames, 0);
    assert!(
        (last.value - 40.0 * view.values_per_point).abs() < 1e-4,
        "{}",
        last.value
    );
    // Values grow as it goes: the drag is counted from where it began.
    assert!(drags[0].value < last.value);
    assert!(out.ends_with(&[Command::EndGesture]) || out.contains(&Command::EndGesture));
    assert_eq!(h.st.selected, BTreeSet::from([k]));
}

#[test]
fn a_last_move_that_comes_with_the_release_still_counts() {
    let mut h = Harness::new();
    let k = second(&h, 1);
    let from = h.at(k);
    let (_, view) = h.view();
    h.mv(from);
    h.button(from, PointerButton::Primary, true);
    h.mv(from - Vec2::new(0.0, 10.0));
    h.mv(from - Vec2::new(0.0, 20.0));
    // The pointer jumps to 40 up and the button comes up, one frame.
    let out = h.button(from - Vec2::new(0.0, 40.0), PointerButton::Primary, false);
    let last = out
        .iter()
        .rev()
        .find_map(|c| match c {
            Command::Edit(Edit::DragKeys(d)) => Some(d.clone()),
            _ => None,
        })
        .expect("the release's own step");
    assert!(
        (last.value - 40.0 * view.values_per_point).abs() < 1e-4,
        "{}",
        last.value
    );
    assert!(out.contains(&Command::EndGesture));
}

#[test]
fn a_release_where_the_last_step_was_asks_for_nothing_again() {
    // Ctrl+Z can land in the frame the button comes up in: the drag
    // must not be asked for again after it.
    let mut h = Harness::new();
    let k = second(&h, 1);
    let from = h.at(k);
    h.mv(from);
    h.button(from, PointerButton::Primary, true);
    let to = from - Vec2::new(0.0, 30.0);
    h.mv(from - Vec2::new(0.0, 10.0));
    h.mv(to);
    h.editor.apply(Command::EndGesture);
    h.editor.apply(Command::Undo);
    let out = h.button(to, PointerButton::Primary, false);
    assert!(
        out.iter().all(|c| !matches!(c, Command::Edit(_))),
        "{out:?}"
    );
    assert!(h.editor.history().undo_label().is_none(), "still undone");
}

#[test]
fn dragging_a_key_sideways_moves_it_in_time_and_the_selection_follows() {
    let mut h = Harness::new();
    let k = second(&h, 0);
    let from = h.at(k);
    let (_, view) = h.view();
    let dx = 6.0 / view.frames_per_point;
    let out = h.drag(from, from + Vec2::new(dx, 0.0), PointerButton::Primary);
    let last = out
        .iter()
        .rev()
        .find_map(|c| match c {
            Command::Edit(Edit::DragKeys(d)) => Some(d.clone()),
            _ => None,
        })
        .unwrap();
    assert_eq!(last.frames, 6);
    assert!(last.value.abs() < 1e-4);
    // Every step of the drag carries the key (by where it began).
    assert!(
        out.iter().all(|c| match c {
            Command::Edit(Edit::DragKeys(d)) => d.keys == vec![k],
            _ => true,
        }),
        "{out:?}"
    );
    assert_eq!(h.st.selected, BTreeSet::from([(k.0 + 6, k.1)]));
    let frames = h.frames();
    assert!(
        frames.contains(&(k.0 + 6)) && !frames.contains(&k.0),
        "{frames:?}"
    );
    // One undo step puts it back.
    h.editor.apply(Command::Undo);
    assert!(h.editor.history().undo_label().is_none());
    let frames = h.frames();
    assert!(
        frames.contains(&k.0) && !frames.contains(&(k.0 + 6)),
        "{frames:?}"
    );
}

#[test]
fn clicks_select_keys_and_shift_toggles_them() {
    let mut h = Harness::new();
    let (a, b) = (second(&h, 0), second(&h, 1));
    h.click(h.at(a));
    assert_eq!(h.st.selected, BTreeSet::from([a]));
    h.click(h.at(b));
    assert_eq!(h.st.selected, BTreeSet::from([b]));
    h.mods = Modifiers::SHIFT;
    h.click(h.at(a));
    assert_eq!(h.st.selected, BTreeSet::from([a, b]));
    h.click(h.at(a));
    assert_eq!(h.st.selected, BTreeSet::from([b]));
    // Shift and an empty spot: nothing changes; without: all go.
    let (rect, _) = h.view();
    let empty = Pos2::new(rect.right() - 3.0, rect.top() + 3.0);
    h.click(empty);
    assert_eq!(h.st.selected, BTreeSet::from([b]));
    h.mods = Modifiers::NONE;
    h.click(empty);
    assert!(h.st.selected.is_empty());
}

#[test]
fn a_box_selects_the_visible_keys_inside_it() {
    let mut h = Harness::new();
    let (rect, view) = h.view();
    let keys = h.editor.channel_keys(h.node());
    let (f0, f1) = (keys[1].0 as f32, keys[2].0 as f32);
    // From left of the second key to right of the third, over the whole height.
    let from = Pos2::new(view.x(rect, f0) - 2.0, rect.top() + 1.0);
    let to = Pos2::new(view.x(rect, f1) + 2.0, rect.bottom() - 1.0);
    h.drag(from, to, PointerButton::Primary);
    let want: BTreeSet<KeyId> = [keys[1].0, keys[2].0]
        .into_iter()
        .flat_map(|f| Channel::ALL.map(|c| (f, c)))
        .filter(|&(f, c)| {
            let vals = keys.iter().find(|k| k.0 == f).unwrap().1;
            rect.contains(view.point(rect, f as f32, vals[c.index()]))
        })
        .collect();
    assert!(!want.is_empty());
    assert_eq!(h.st.selected, want);
    // With a channel hidden, its keys stay out of a new box.
    h.st.hidden[0] = true;
    h.drag(from, to, PointerButton::Primary);
    assert!(h.st.selected.iter().all(|k| k.1 != Channel::ALL[0]));
    assert!(!h.st.selected.is_empty());
    // Shift adds to what was selected.
    h.st.selected = BTreeSet::from([(0, Channel::ALL[5])]);
    h.mods = Modifiers::SHIFT;
    h.drag(from, to, PointerButton::Primary);
    assert!(h.st.selected.contains(&(0, Channel::ALL[5])) && h.st.selected.len() > 1);
}

#[test]
fn a_press_takes_the_nearest_key_within_seven_points() {
    let mut h = Harness::new();
    let (rect, _) = h.view();
    let keys = h.editor.channel_keys(h.node());
    // A key whose neighbours on the plot are all more than 20 points off.
    let all: Vec<KeyId> = keys
        .iter()
        .flat_map(|k| Channel::ALL.map(|c| (k.0, c)))
        .collect();
    let lonely = *all
        .iter()
        .find(|&&k| {
            let p = h.at(k);
            rect.shrink(20.0).contains(p)
                && all.iter().all(|&o| o == k || h.at(o).distance(p) > 20.0)
        })
        .expect("a key apart from the others");
    let p = h.at(lonely);
    h.click(p + Vec2::new(6.5, 0.0));
    assert_eq!(h.st.selected, BTreeSet::from([lonely]), "6.5 points off");
    h.click(p + Vec2::new(0.0, 9.0));
    assert!(
        h.st.selected.is_empty(),
        "9 points off: {:?}",
        h.st.selected
    );
    // Keys a few points apart: the one under the pointer, not another
    // within reach. Squeeze every value at one frame into 3 points.
    let (f, vals) = keys[1];
    let (lo, hi) = vals
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut v = h.view().1;
    v.values_per_point = (hi - lo) / 3.0;
    v.top = hi + (rect.height() / 2.0) * v.values_per_point;
    h.st.view = Some(v);
    h.run(vec![]);
    let unique = Channel::ALL
        .into_iter()
        .filter(|c| {
            let x = vals[c.index()];
            vals.iter().filter(|&&y| y == x).count() == 1 && x > lo
        })
        .collect::<Vec<_>>();
    assert!(!unique.is_empty());
    for c in unique {
        h.click(h.at((f, c)));
        assert_eq!(h.st.selected, BTreeSet::from([(f, c)]));
    }
}

#[test]
fn dragging_an_unselected_key_selects_it_alone_or_with_shift_adds_it() {
    let mut h = Harness::new();
    let (a, b) = (second(&h, 0), second(&h, 1));
    h.click(h.at(a));
    let up = Vec2::new(0.0, -10.0);
    h.drag(h.at(b), h.at(b) + up, PointerButton::Primary);
    assert_eq!(h.st.selected, BTreeSet::from([b]));
    h.editor.apply(Command::Undo);
    h.run(vec![]);
    h.mods = Modifiers::SHIFT;
    h.drag(h.at(a), h.at(a) + up, PointerButton::Primary);
    assert_eq!(h.st.selected, BTreeSet::from([a, b]));
}

#[test]
fn a_right_click_offers_the_ease_presets_for_the_key_under_it() {
    let mut h = Harness::new();
    let k = second(&h, 0);
    let p = h.at(k);
    h.mv(p);
    h.button(p, PointerButton::Secondary, true);
    h.button(p, PointerButton::Secondary, false);
    assert_eq!(h.st.selected, BTreeSet::from([k]));
    // The menu is up: its first preset's button, clicked.
    let (_, shapes) = h.run(vec![]);
    let (label, shape) = KEY_PRESETS[0];
    let mut at = None;
    each(&shapes, &mut |s| {
        if let egui::Shape::Text(t) = s
            && t.galley.job.text == label
        {
            at = Some(t.pos + t.galley.rect.center().to_vec2());
        }
    });
    let at = at.unwrap_or_else(|| panic!("the preset `{label}` is offered"));
    let out = h.click(at);
    assert!(
        out.contains(&Command::Edit(Edit::SetKeyShape {
            node: h.node(),
            frames: vec![k.0],
            shape,
        })),
        "{out:?}"
    );
}
