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
    let mut frames: Vec<u32> = std::fs::read_dir(&capture)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter_map(|n| n.strip_prefix("frame_")?.strip_suffix(".png")?.parse().ok())
        .collect();
    frames.sort();
    assert!(frames.len() >= 30, "{frames:?}");
    assert_eq!(frames, (0..frames.len() as u32).collect::<Vec<_>>());
    let first = image::open(capture.join("frame_00000.png")).unwrap();
    assert_eq!(
        (first.width(), first.height()),
        (1024, 640),
        "captured at the size when capture started"
    );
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
    let saved = inbetween::anim::file::load(&out).unwrap();
    assert_eq!(saved, inbetween::anim::file::load(&orbits).unwrap());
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
