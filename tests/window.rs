//! The playback window under a display (CI runs the tests under xvfb-run),
//! with validation on: it plays, resizes, captures, takes a screenshot of the
//! swapchain image and quits cleanly.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    support::scratch("window", name)
}

fn play(args: &[&str]) -> Output {
    assert!(
        std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some(),
        "the window tests need a display: run them under `xvfb-run -a cargo test`"
    );
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["play", "--validate"])
        .args(args)
        .output()
        .expect("run inbetween")
}

fn assert_ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "inbetween play failed:\n{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
    err
}

fn is_grey(p: &image::Rgba<u8>) -> bool {
    let [r, g, b, _] = p.0;
    r.abs_diff(g) < 6 && g.abs_diff(b) < 6
}

#[test]
fn plays_resizes_captures_and_screenshots_the_window() {
    let dir = scratch("play");
    let shot = dir.join("shot.png");
    let capture = dir.join("capture");
    let (shot_s, capture_s) = (shot.display().to_string(), capture.display().to_string());
    let o = play(&[
        "--play",
        "--exit-after",
        "40",
        "--size",
        "1024x640",
        "--resize",
        "800x600",
        "--resize",
        "1100x700",
        "--resize",
        "960x600",
        "--screenshot",
        &shot_s,
        "--capture",
        &capture_s,
    ]);
    let log = assert_ok(&o);
    assert!(log.contains("captured"), "{log}");

    let img = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (960, 600), "the last resize took effect");
    let (w, h) = img.dimensions();
    // The panel: the right-hand strip is mostly egui's flat grey, with light text.
    let strip: Vec<_> = (h / 10..h - 10)
        .flat_map(|y| (w - 200..w - 20).map(move |x| (x, y)))
        .map(|(x, y)| *img.get_pixel(x, y))
        .collect();
    let grey = strip.iter().filter(|p| is_grey(p)).count() as f32 / strip.len() as f32;
    let text = strip.iter().filter(|p| p.0[0] > 150 && is_grey(p)).count();
    assert!(
        grey > 0.9 && text > 200,
        "panel: {grey:.2} grey, {text} text pixels"
    );
    // The scene: the left part has coloured pixels (the orange arm, the lava).
    let coloured = (0..h)
        .flat_map(|y| (0..w / 2).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let [r, g, b, _] = img.get_pixel(x, y).0;
            r as i32 - b as i32 > 60 && r > 120 && g > 40
        })
        .count();
    assert!(coloured > 2000, "scene: {coloured} coloured pixels");

    // Capture wrote consecutive frames from where playback started.
    let frames = frames_in(&capture);
    assert!(frames.len() >= 30, "{frames:?}");
    assert_eq!(frames, (0..frames.len() as u32).collect::<Vec<_>>());
    // What the view showed when the capture started: the window less the
    // panels, the same size in every frame.
    let size = |f: u32| image::image_dimensions(capture.join(format!("frame_{f:05}.png"))).unwrap();
    let (w0, h0) = size(0);
    assert!(w0 < 1024 - 200 && h0 < 640 - 60, "{w0}x{h0}");
    assert!(frames.iter().all(|&f| size(f) == (w0, h0)));
}

/// Frame numbers of the frame_NNNNN.png files in `dir`, sorted.
fn frames_in(dir: &Path) -> Vec<u32> {
    let mut frames: Vec<u32> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter_map(|n| n.strip_prefix("frame_")?.strip_suffix(".png")?.parse().ok())
        .collect();
    frames.sort();
    frames
}

/// The window draws what `render` draws: the camera, light and pose of the
/// document it has open (also after File > Open of another one), sampled from
/// the timeline's quaternions as `render` samples them.
#[test]
fn captured_frames_equal_render_pixel_for_pixel() {
    let pendulum = support::asset("pendulum-chain.json");
    let mocap = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/bvh/cmu_style.bvh")
        .display()
        .to_string();
    // The embedded demo as it starts, then another file (its own camera and
    // light) opened over it, then a BVH file (imported, its bones skinned).
    for (name, open) in [
        ("demo", None),
        ("opened", Some(pendulum.as_str())),
        ("mocap", Some(mocap.as_str())),
    ] {
        let dir = scratch(&format!("same_{name}"));
        let (window, rendered) = (dir.join("window"), dir.join("render"));
        let window_s = window.display().to_string();
        let mut args = vec![
            "--no-panel",
            "--play",
            "--cubic",
            "--exit-after",
            "12",
            "--size",
            "320x200",
            "--capture",
            &window_s,
        ];
        if let Some(f) = open {
            args.extend(["--open", f]);
        }
        assert_ok(&play(&args));
        let captured = frames_in(&window);
        assert!(captured.len() >= 8, "{captured:?}");
        let range = format!("0..{}", captured.last().unwrap());
        let rendered_s = rendered.display().to_string();
        let mut args = vec!["render"];
        args.extend(open);
        args.extend([
            "--frames",
            &range,
            "--size",
            "320x200",
            "--interp",
            "cubic",
            "--out",
            &rendered_s,
        ]);
        let o = support::inbetween(&args, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for f in captured {
            let file = format!("frame_{f:05}.png");
            let a = image::open(window.join(&file)).unwrap().to_rgba8();
            let b = image::open(rendered.join(&file)).unwrap().to_rgba8();
            assert_eq!(a.dimensions(), b.dimensions());
            let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
            assert_eq!(
                differ, 0,
                "{name}: {file}: {differ} pixels differ from render"
            );
        }
    }
}

#[test]
fn opens_and_saves_through_the_editor() {
    let dir = scratch("files");
    let out = dir.join("saved.json");
    let orbits = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/orbits.json");
    let (orbits_s, out_s) = (orbits.display().to_string(), out.display().to_string());
    let o = play(&[
        "--exit-after",
        "5",
        "--open",
        &orbits_s,
        "--save-as",
        &out_s,
        "--size",
        "640x400",
    ]);
    assert_ok(&o);
    let saved = inbetween::formats::keyframe::load(&out).unwrap();
    assert_eq!(saved, inbetween::formats::keyframe::load(&orbits).unwrap());
}

#[test]
fn without_a_display_it_points_to_render() {
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .args(["play", "--exit-after", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("inbetween render"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// View > Quality: playing, Adaptive draws smaller (and says so in --stats)
/// while Full never does; a still window refines to the full picture band
/// by band, so Adaptive's still screenshot is Full's, pixel for pixel.
#[test]
fn adaptive_quality_lowers_while_playing_and_refines_to_full_when_still() {
    let dir = scratch("quality");
    let lowered = |o: &Output| -> u64 {
        let err = assert_ok(o);
        let line = err
            .lines()
            .find(|l| l.contains("of them lowered"))
            .unwrap_or_else(|| panic!("no lowered count in:\n{err}"));
        line.split_whitespace().next().unwrap().parse().unwrap()
    };
    let common = [
        "--exit-after",
        "12",
        "--size",
        "640x400",
        "--no-vsync",
        "--stats",
    ];
    let playing = |q: &str| play(&[&common[..], &["--play", "--quality", q]].concat());
    assert!(lowered(&playing("adaptive")) >= 8);
    assert_eq!(lowered(&playing("full")), 0);
    assert_eq!(lowered(&playing("fast")), 12);
    let still = |q: &str| {
        let shot = dir.join(format!("{q}.png"));
        let s = shot.display().to_string();
        // 90 frames of a still window last past the 0.15 s it takes
        // to settle even at 200 frames/s (here they take about 1.5 s).
        let o = play(&[
            "--exit-after",
            "90",
            "--size",
            "640x400",
            "--quality",
            q,
            // A budget no software renderer meets for the full picture.
            "--target-fps",
            "240",
            "--stats",
            "--screenshot",
            &s,
        ]);
        let err = assert_ok(&o);
        (image::open(&shot).unwrap().to_rgba8(), err)
    };
    let ((adaptive, said), (full, _)) = (still("adaptive"), still("full"));
    // A full frame costs more than the budget of 1/240 s: the still
    // picture comes band by band, some frames showing it part-drawn (how
    // many depends on the machine).
    let part_drawn: u64 = said
        .split(" of those showing it part-drawn")
        .next()
        .and_then(|s| s.rsplit('(').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no part-drawn count in:\n{said}"));
    assert!(part_drawn >= 1, "{said}");
    assert_eq!(adaptive.dimensions(), full.dimensions());
    assert!(
        adaptive == full,
        "a still Adaptive view is the full picture"
    );
    let (fast, _) = still("fast");
    assert!(fast != full, "Fast stays lowered");
}
