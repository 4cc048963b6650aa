//! What the keys and the pointer do to the view: F and Shift+F, the
//! wheel, the middle button; and a new node's own view.

use super::*;

#[test]
fn f_frames_everything_shift_f_the_selection_and_the_wheel_zooms() {
    let mut h = Harness::new();
    let (rect, all) = h.view();
    let k = second(&h, 2);
    h.st.selected = BTreeSet::from([k]);
    h.mv(rect.center());
    h.key(egui::Key::F, Modifiers::SHIFT);
    let (_, sel) = h.view();
    assert_eq!(
        sel,
        framing(&h.editor, h.node(), &[false; 9], Some(&h.st.selected), rect)
    );
    h.key(egui::Key::F, Modifiers::NONE);
    assert_eq!(h.view().1, all);
    // Outside the plot (on the channel list), F does nothing.
    h.st.view = Some(sel);
    h.run(vec![]);
    h.mv(Pos2::new(20.0, 50.0));
    h.key(egui::Key::F, Modifiers::NONE);
    assert_eq!(h.view().1, sel);
    h.st.view = Some(all);
    h.run(vec![]);
    // The wheel: time about the cursor; Ctrl values; Shift pans.
    let p = rect.center();
    h.mv(p);
    let wheel = |h: &mut Harness, mods| {
        h.mods = mods;
        h.run(vec![Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: Vec2::new(0.0, 50.0),
            phase: egui::TouchPhase::Move,
            modifiers: mods,
        }]);
        for _ in 0..30 {
            h.run(vec![]);
        }
        h.mods = Modifiers::NONE;
        h.view().1
    };
    let z = wheel(&mut h, Modifiers::NONE);
    assert!(z.frames_per_point < all.frames_per_point, "zoomed in time");
    // 50 points of wheel zoom by e^(-50 * 0.003).
    let rate = z.frames_per_point / all.frames_per_point;
    assert!((rate - (-0.15f32).exp()).abs() < 1e-3, "{rate}");
    assert_eq!(z.values_per_point, all.values_per_point);
    assert!((z.frame_at(rect, p.x) - all.frame_at(rect, p.x)).abs() < 0.05);
    let v = wheel(&mut h, Modifiers::CTRL);
    assert!(v.values_per_point < z.values_per_point, "zoomed in value");
    assert_eq!(v.frames_per_point, z.frames_per_point);
    let s = wheel(&mut h, Modifiers::SHIFT);
    // 50 points of pan: 50 points' worth of frames back in time.
    let pan = (v.start - s.start) / v.frames_per_point;
    assert!((pan - 50.0).abs() < 0.5, "panned back in time: {pan}");
    assert_eq!(
        (s.frames_per_point, s.values_per_point),
        (v.frames_per_point, v.values_per_point)
    );
}

#[test]
fn a_selection_ten_frames_wide_is_framed_as_it_is() {
    let mut h = Harness::new();
    let node = h.node();
    let free = (1..200)
        .find(|&f| {
            let fr = h.frames();
            !fr.contains(&f) && !fr.contains(&(f + 10))
        })
        .unwrap();
    for f in [free, free + 10] {
        h.editor.apply(Command::JumpTo(f));
        h.editor.apply(Command::Edit(Edit::KeySelected));
    }
    assert!(h.frames().contains(&free) && h.frames().contains(&(free + 10)));
    let c = Channel::ALL[0];
    let sel = BTreeSet::from([(free, c), (free + 10, c)]);
    let keys = h.editor.channel_keys(node);
    let value = |f: u32| keys.iter().find(|k| k.0 == f).unwrap().1[0];
    let (a, b) = (value(free), value(free + 10));
    let r = rect();
    assert_eq!(
        framing(&h.editor, node, &[false; 9], Some(&sel), r),
        GraphView::fit(r, (free as f32, free as f32 + 10.0), (a.min(b), a.max(b)))
    );
}

#[test]
fn another_node_starts_with_no_keys_selected_and_its_own_view() {
    let mut h = Harness::new();
    let first = h.node();
    h.click(h.at((0, Channel::ALL[0])));
    assert_eq!(h.st.selected, BTreeSet::from([(0, Channel::ALL[0])]));
    let other = (0..h.editor.doc().timeline.scene().len())
        .find(|&n| n != first && h.editor.channel_keys(n).len() >= 2)
        .unwrap();
    h.editor.apply(Command::Select(Some(other)));
    h.run(vec![]);
    // Frame 0 is keyed on every node: only a new node's reset empties it.
    assert!(h.st.selected.is_empty());
    let (rect, view) = h.view();
    assert_eq!(view, framing(&h.editor, other, &[false; 9], None, rect));
}

#[test]
fn the_middle_button_pans() {
    let mut h = Harness::new();
    let (rect, before) = h.view();
    let out = h.drag(
        rect.center(),
        rect.center() + Vec2::new(-50.0, 20.0),
        PointerButton::Middle,
    );
    assert!(
        out.iter().all(|c| !matches!(c, Command::Edit(_))),
        "{out:?}"
    );
    let after = h.view().1;
    let dx = (after.start - before.start) / before.frames_per_point;
    let dy = (after.top - before.top) / before.values_per_point;
    assert!(
        (dx - 50.0).abs() < 12.0 && (dy - 20.0).abs() < 8.0,
        "{dx} {dy}"
    );
    assert!(dx > 40.0 && dy > 0.0);
}
