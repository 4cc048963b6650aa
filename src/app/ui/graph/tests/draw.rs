//! What the graph editor paints: the curves and keys, the grid, the
//! playhead and the end, the channel list and the cursor's readout.

use super::*;

#[test]
fn without_a_selection_it_says_what_to_do_and_draws_no_plot() {
    let mut h = Harness::new();
    h.editor.apply(Command::Select(None));
    let (out, shapes) = h.run(vec![]);
    assert!(out.is_empty() && h.st.shown.is_none());
    let mut text = String::new();
    each(&shapes, &mut |s| {
        if let egui::Shape::Text(t) = s {
            text.push_str(&t.galley.job.text);
        }
    });
    assert!(text.contains("select a node"), "{text}");
}

#[test]
fn it_frames_the_curves_and_draws_them_from_playback_with_keys_on_them() {
    let mut h = Harness::new();
    let (rect, view) = h.view();
    assert_eq!(view, framing(&h.editor, h.node(), &[false; 9], None, rect));
    assert!(rect.left() >= LIST && rect.height() == HEIGHT, "{rect:?}");
    let (lines, mesh) = h.painted();
    assert_eq!(lines.len(), 9, "a curve per channel");
    let frames = sample_frames(&view, rect, h.editor.doc().timeline.length());
    let curves = h.editor.channel_curves(h.node(), &frames);
    for (c, line) in Channel::ALL.iter().zip(&lines) {
        let want: Vec<Pos2> = frames
            .iter()
            .zip(&curves)
            .map(|(&f, v)| view.point(rect, f as f32, v[c.index()]))
            .collect();
        assert_eq!(line, &want, "{c:?}");
    }
    // Two diamonds (outline, fill) a key a channel.
    let keys = h.editor.channel_keys(h.node()).len();
    let mesh = mesh.expect("the keys");
    assert_eq!(mesh.vertices.len(), keys * 9 * 2 * 4);
    let k = second(&h, 0);
    let at = h.at(k);
    assert!(
        mesh.vertices
            .iter()
            .any(|v| (v.pos - (at - Vec2::new(0.0, KEY_RADIUS + 1.5))).length() < 1e-3)
    );
    // A hidden channel is neither drawn nor keyed.
    h.st.hidden[0] = true;
    let (lines, mesh) = h.painted();
    assert_eq!(lines.len(), 8);
    assert_eq!(mesh.unwrap().vertices.len(), keys * 8 * 2 * 4);
}

#[test]
fn the_plot_starts_beside_the_channel_list() {
    let h = Harness::new();
    let (rect, _) = h.view();
    // The panel starts at egui's window margin, the list is LIST wide.
    assert!(
        rect.left() >= LIST + 4.0 && rect.left() <= LIST + 4.0 + 16.0,
        "{rect:?}"
    );
    assert!(rect.width() > 800.0 - LIST - 40.0, "{rect:?}");
}

#[test]
fn the_list_toggles_channels_and_shows_values_under_the_cursor() {
    let mut h = Harness::new();
    let (rect, view) = h.view();
    // Values at the current frame while the pointer is off the plot.
    let text = |shapes: &[egui::Shape]| {
        let mut t = String::new();
        each(shapes, &mut |s| {
            if let egui::Shape::Text(x) = s {
                t.push_str(&x.galley.job.text);
                t.push('|');
            }
        });
        t
    };
    let (_, shapes) = h.run(vec![]);
    let now = h.editor.channel_curves(h.node(), &[h.editor.frame()])[0];
    let t = text(&shapes);
    assert!(t.contains(&format!("frame {}", h.editor.frame())), "{t}");
    assert!(
        t.contains(&format!("{}  {:.3}", Channel::ALL[4].name(), now[4])),
        "{t}"
    );
    // On the plot: the frame under the pointer, and the point's value.
    let p = Pos2::new(view.x(rect, 12.0), rect.center().y);
    h.mv(p);
    let (_, shapes) = h.run(vec![]);
    let t = text(&shapes);
    assert!(t.contains("· frame 12"), "{t}");
    assert!(
        t.contains(&format!(
            "frame {:.1} · {:.3}",
            view.frame_at(rect, p.x),
            view.value_at(rect, p.y)
        )),
        "{t}"
    );
    let at12 = h.editor.channel_curves(h.node(), &[12])[0];
    assert!(
        t.contains(&format!("{}  {:.3}", Channel::ALL[0].name(), at12[0])),
        "{t}"
    );
    // A click on the first channel's box hides its curve.
    let lines = h.painted().0.len();
    let (_, shapes) = h.run(vec![]);
    let mut boxes: Vec<Rect> = Vec::new();
    each(&shapes, &mut |s| {
        if let egui::Shape::Rect(r) = s
            && r.rect.right() < LIST
            && r.rect.width() < 20.0
            && r.rect.width() > 6.0
        {
            boxes.push(r.rect);
        }
    });
    assert!(boxes.len() >= 9, "{boxes:?}");
    h.click(boxes[0].center());
    assert!(h.st.hidden[0]);
    assert_eq!(h.painted().0.len(), lines - 1);
    h.click(boxes[0].center());
    assert!(!h.st.hidden[0]);
}

#[test]
fn the_playhead_and_the_end_are_drawn_where_they_are() {
    let mut h = Harness::new();
    h.editor.apply(Command::JumpTo(20));
    let (_, shapes) = h.run(vec![]);
    let (rect, view) = h.view();
    let mut verticals: Vec<(f32, f32)> = Vec::new();
    each(&shapes, &mut |s| {
        if let egui::Shape::LineSegment { points, stroke } = s
            && points[0].x == points[1].x
            && (points[0].y - rect.top()).abs() < 1e-3
        {
            verticals.push((points[0].x, stroke.width));
        }
    });
    let near = |x: f32, w: f32| verticals.iter().any(|v| (v.0 - x).abs() < 1e-3 && v.1 == w);
    assert!(near(view.x(rect, 20.0), 2.0), "the playhead: {verticals:?}");
    let length = h.editor.doc().timeline.length() as f32;
    assert!(near(view.x(rect, length), 1.0), "the end: {verticals:?}");
    // Grid lines at round frames, labelled.
    let step = grid_step(rect.width() * view.frames_per_point)
        .max(1.0)
        .round();
    let first = (view.frame_at(rect, rect.left()) / step).ceil() * step;
    assert!(near(view.x(rect, first), 1.0) && near(view.x(rect, first + step), 1.0));
}

/// Every round frame and value in the plot gets a grid line with its
/// label just inside it (frames along the bottom, values on the left),
/// and no line is drawn off the plot; as framed and panned.
#[test]
fn grid_lines_cover_the_plot_at_round_steps_with_their_labels_beside() {
    let mut h = Harness::new();
    let grid = Stroke::new(1.0, Color32::from_gray(45));
    // Panned by steps and a fraction each way, so that the plot's
    // edges lie past whole steps of either sign.
    let (rect, framed) = h.view();
    let fs0 = grid_step(rect.width() * framed.frames_per_point)
        .max(1.0)
        .round();
    let vs0 = grid_step(rect.height() * framed.values_per_point);
    for pan in [(0.0, 0.0), (2.37, 1.63), (-2.37, -1.63)] {
        let mut v = framed;
        v.start -= pan.0 * fs0;
        v.top += pan.1 * vs0;
        h.st.view = Some(v);
        let (_, shapes) = h.run(vec![]);
        let (rect, view) = h.view();
        let (mut xs, mut ys, mut texts) = (Vec::new(), Vec::new(), Vec::new());
        each(&shapes, &mut |s| match s {
            egui::Shape::LineSegment { points, stroke } if *stroke == grid => {
                if points[0].x == points[1].x {
                    xs.push(points[0].x);
                } else {
                    ys.push(points[0].y);
                }
            }
            egui::Shape::Text(t) => {
                texts.push((t.pos, t.galley.rect.size(), t.galley.job.text.clone()))
            }
            _ => {}
        });
        let labelled = |want: &str, left: f32, bottom: f32| {
            texts.iter().any(|(p, size, t)| {
                t == want && (p.x - left).abs() < 0.5 && (p.y + size.y - bottom).abs() < 0.5
            })
        };
        // Frames: round steps across the whole width, one step apart.
        let fs = grid_step(rect.width() * view.frames_per_point)
            .max(1.0)
            .round();
        assert!(xs.len() >= 3, "{pan:?}: {xs:?}");
        for (i, &x) in xs.iter().enumerate() {
            assert!(x >= rect.left() && x < rect.right(), "{x} off {rect:?}");
            let f = view.frame_at(rect, x);
            assert!(
                (f / fs - (f / fs).round()).abs() < 1e-3,
                "frame {f}, step {fs}"
            );
            if i > 0 {
                assert!((f - view.frame_at(rect, xs[i - 1]) - fs).abs() < 1e-2);
            }
            let l = label(f, fs);
            assert!(
                labelled(&l, x + 2.0, rect.bottom() - 2.0),
                "`{l}` at {x}: {texts:?}"
            );
        }
        let (first, last) = (
            view.frame_at(rect, xs[0]),
            view.frame_at(rect, xs[xs.len() - 1]),
        );
        assert!(
            view.x(rect, first - fs) < rect.left(),
            "{pan:?}: none missed on the left"
        );
        assert!(
            view.x(rect, last + fs) >= rect.right(),
            "{pan:?}: none missed on the right"
        );
        // Values: round steps up the whole height.
        let vs = grid_step(rect.height() * view.values_per_point);
        assert!(ys.len() >= 3, "{pan:?}: {ys:?}");
        for (i, &y) in ys.iter().enumerate() {
            assert!(y <= rect.bottom() && y > rect.top(), "{y} off {rect:?}");
            let v = view.value_at(rect, y);
            assert!(
                (v / vs - (v / vs).round()).abs() < 1e-3,
                "value {v}, step {vs}"
            );
            if i > 0 {
                assert!((v - view.value_at(rect, ys[i - 1]) - vs).abs() < 1e-4 * vs.max(1.0));
            }
            let l = label(v, vs);
            assert!(
                labelled(&l, rect.left() + 2.0, y - 1.0),
                "`{l}` at {y}: {texts:?}"
            );
        }
        let (low, high) = (
            view.value_at(rect, ys[0]),
            view.value_at(rect, ys[ys.len() - 1]),
        );
        assert!(
            view.y(rect, low - vs) > rect.bottom(),
            "{pan:?}: none missed below"
        );
        assert!(
            view.y(rect, high + vs) <= rect.top(),
            "{pan:?}: none missed above"
        );
    }
}

/// Keys are drawn (two diamonds per shown channel) while they are within
/// 8 points of the plot, so a key half past the edge still shows; keys
/// farther off are left out.
#[test]
fn keys_just_past_the_plot_edges_are_drawn_and_farther_ones_left_out() {
    let mut h = Harness::new();
    let frames = h.frames();
    let k = frames[1];
    for (offset, from_left) in [
        (-12.0, true),
        (-4.0, true),
        (4.0, true),
        (-4.0, false),
        (4.0, false),
        (12.0, false),
    ] {
        let (rect, mut view) = h.view();
        let edge = if from_left { rect.left() } else { rect.right() };
        view.start = k as f32 - (edge + offset - rect.left()) * view.frames_per_point;
        h.st.view = Some(view);
        let (_, mesh) = h.painted();
        let (rect, view) = h.view();
        assert!((view.x(rect, k as f32) - (edge + offset)).abs() < 1e-3);
        let inside = frames
            .iter()
            .filter(|&&f| {
                let x = view.x(rect, f as f32);
                x >= rect.left() - 8.0 && x <= rect.right() + 8.0
            })
            .count();
        let diamonds = mesh.map_or(0, |m| m.vertices.len() / 4);
        assert_eq!(
            diamonds,
            inside * 9 * 2,
            "key {k} at {offset} from the {}",
            if from_left { "left" } else { "right" }
        );
        // (The test's own check: the key lies where it should, inside
        // the band or out of it.)
        let x = view.x(rect, k as f32);
        let k_in = x >= rect.left() - 8.0 && x <= rect.right() + 8.0;
        assert_eq!(k_in, (-8.0..=8.0).contains(&offset));
    }
}

/// A selected key is drawn a point larger than the others (outline
/// included), in the selection's colour.
#[test]
fn a_selected_key_is_drawn_larger() {
    let mut h = Harness::new();
    let a = second(&h, 0);
    let b = (h.frames()[2], Channel::ALL[0]);
    h.st.selected = BTreeSet::from([a]);
    let (_, mesh) = h.painted();
    let mesh = mesh.expect("keys");
    // The sizes of the diamonds centred on a key: the outline's, then
    // the fill's.
    let sizes = |k: KeyId| {
        let at = h.at(k);
        let has = |d: Vec2| {
            mesh.vertices
                .iter()
                .any(|v| (v.pos - (at + d)).length() < 1e-3)
        };
        let mut r: Vec<f32> = mesh
            .vertices
            .iter()
            .map(|v| v.pos - at)
            .filter(|d| d.x.abs() < 1e-3 && d.y < 0.0)
            .map(|d| -d.y)
            .filter(|&r| {
                has(Vec2::new(r, 0.0)) && has(Vec2::new(0.0, r)) && has(Vec2::new(-r, 0.0))
            })
            .collect();
        r.sort_by(|x, y| y.total_cmp(x));
        r.dedup();
        r
    };
    // (Other channels' keys of equal value may lie under the selected
    // one.)
    let (sa, sb) = (sizes(a), sizes(b));
    assert!(
        sa[0] == KEY_RADIUS + 2.5 && sa.contains(&(KEY_RADIUS + 1.0)),
        "{sa:?}"
    );
    assert!(
        sb[0] == KEY_RADIUS + 1.5 && sb.contains(&KEY_RADIUS),
        "{sb:?}"
    );
    let fill = Color32::from_rgb(255, 200, 60);
    let at = h.at(a);
    assert!(
        mesh.vertices
            .iter()
            .any(|v| v.color == fill && (v.pos - at).length() == KEY_RADIUS + 1.0)
    );
}

/// The readout of the point under the cursor sits in the plot's top
/// right corner, inside it.
#[test]
fn the_cursor_readout_sits_inside_the_top_right_corner() {
    let mut h = Harness::new();
    let (rect, view) = h.view();
    h.mv(Pos2::new(view.x(rect, 12.0), rect.center().y));
    let (_, shapes) = h.run(vec![]);
    let mut at = None;
    each(&shapes, &mut |s| {
        if let egui::Shape::Text(t) = s
            && t.galley.job.text.starts_with("frame ")
            && t.galley.job.text.contains('·')
            && !t.galley.job.text.contains("  ")
        {
            at = Some(Rect::from_min_size(t.pos, t.galley.rect.size()));
        }
    });
    let at = at.expect("a readout");
    assert!(
        (at.right() - (rect.right() - 6.0)).abs() < 0.5,
        "{at:?} in {rect:?}"
    );
    assert!(
        (at.top() - (rect.top() + 4.0)).abs() < 0.5,
        "{at:?} in {rect:?}"
    );
}
