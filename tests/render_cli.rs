//! `inbetween render` run as a process on lavapipe with --validate: PNGs read
//! back, golden images, stitched ranges, and the error paths.

mod support;

use support::{asset, inbetween};

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    support::scratch("render_cli", name)
}

/// Runs `render` with validation; panics with stderr unless it succeeded.
fn render(file: Option<&str>, frames: &str, size: &str, out: &Path, extra: &[&str]) -> String {
    let out_s = out.display().to_string();
    let mut args = vec!["render"];
    args.extend(file);
    args.extend([
        "--frames",
        frames,
        "--size",
        size,
        "--out",
        &out_s,
        "--validate",
    ]);
    args.extend(extra);
    let o = inbetween(&args, &[]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "render {args:?} failed:\n{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
    err
}

fn load_png(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

#[test]
fn render_writes_numbered_pngs_of_the_requested_size() {
    let out = scratch("numbered");
    let log = render(None, "3..5", "160x90", &out, &[]);
    assert!(log.contains("wrote 3 frames"), "{log}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // and frames.json, which tells `inbetween stitch` what the folder holds
    assert_eq!(
        names,
        [
            "frame_00003.png",
            "frame_00004.png",
            "frame_00005.png",
            "frames.json"
        ]
    );
    let img = load_png(&out.join("frame_00004.png"));
    assert_eq!(img.dimensions(), (160, 90));
    // the demo is on screen: plenty of non-background pixels, several colours
    let lit = img
        .pixels()
        .filter(|p| p.0[0] > 40 || p.0[1] > 40 || p.0[2] > 40)
        .count();
    assert!(lit > 160 * 90 / 10, "{lit} lit pixels");
}

#[test]
fn one_run_equals_two_stitched_runs_byte_for_byte() {
    let whole = scratch("stitch_whole");
    let parts = scratch("stitch_parts");
    let file = asset("pendulum-chain.json");
    render(
        Some(&file),
        "10..17",
        "128x96",
        &whole,
        &["--interp", "cubic"],
    );
    render(
        Some(&file),
        "10..13",
        "128x96",
        &parts,
        &["--interp", "cubic"],
    );
    render(
        Some(&file),
        "14..17",
        "128x96",
        &parts,
        &["--interp", "cubic"],
    );
    for f in 10..=17 {
        let name = format!("frame_{f:05}.png");
        let a = std::fs::read(whole.join(&name)).unwrap();
        let b = std::fs::read(parts.join(&name)).unwrap();
        assert!(a == b, "{name} differs between one run and two");
    }
    // and consecutive frames are not all the same picture
    let a = std::fs::read(whole.join("frame_00010.png")).unwrap();
    let b = std::fs::read(whole.join("frame_00017.png")).unwrap();
    assert_ne!(a, b);
}

/// Golden frames: each example animation and the shader gallery at 256x256,
/// compared with nv-flip. Re-bless after an intended change with
/// `INBETWEEN_BLESS=1 cargo test --test render_cli golden`, then look at the
/// new files in tests/golden/ before committing them.
#[test]
fn golden_frames_match() {
    let cases = [
        ("robot-arm.json", 40, "cubic"),
        ("pendulum-chain.json", 50, "cubic"),
        ("orbits.json", 70, "linear"),
        ("shader-gallery.json", 30, "linear"),
        ("pendulum-chain-smooth.json", 50, "cubic"),
        ("walk-cycle.json", 60, "cubic"),
        ("newtons-cradle.json", 10, "cubic"),
        ("crane.json", 100, "cubic"),
    ];
    let bless = std::env::var("INBETWEEN_BLESS").is_ok_and(|v| v == "1");
    let golden_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let out = scratch("golden");
    let mut failures = Vec::new();
    for (file, frame, interp) in cases {
        let dir = out.join(file.trim_end_matches(".json"));
        std::fs::create_dir_all(&dir).unwrap();
        let range = format!("{frame}..{frame}");
        render(
            Some(&asset(file)),
            &range,
            "256x256",
            &dir,
            &["--interp", interp],
        );
        let got = dir.join(format!("frame_{frame:05}.png"));
        let golden = golden_dir.join(format!("{}-{frame:05}.png", file.trim_end_matches(".json")));
        if bless {
            std::fs::copy(&got, &golden).unwrap();
            continue;
        }
        if !golden.exists() {
            failures.push(format!(
                "{} is missing: bless with INBETWEEN_BLESS=1 cargo test --test render_cli golden",
                golden.display()
            ));
            continue;
        }
        let (a, b) = (load_png(&golden), load_png(&got));
        assert_eq!(a.dimensions(), b.dimensions());
        let rgb = |img: &image::RgbaImage| -> Vec<u8> {
            img.pixels()
                .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
                .collect()
        };
        let (w, h) = a.dimensions();
        let err = nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&a)),
            nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&b)),
            nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        );
        let mut pool = nv_flip::FlipPool::from_image(&err);
        let mean = pool.mean();
        let worst = pool.get_percentile(0.999, false);
        eprintln!("{file} frame {frame}: mean FLIP {mean:.5}, 99.9th percentile {worst:.3}");
        // lavapipe renders bit-identically here (determinism is tested
        // exactly elsewhere); the tolerance allows for another LLVM or Mesa
        // build and for geometry that moves legitimately (a level of detail
        // moves an outline by up to half a pixel), not for another picture:
        // a mean bound, and one on all but the worst 0.1% of pixels (65 of
        // 65,536; the level-of-detail change moved them by 0.2 at most).
        if mean > 0.01 || worst > 0.35 {
            failures.push(format!(
                "{file} frame {frame}: mean FLIP error {mean:.4} (at most 0.01), 99.9th percentile \
                 {worst:.3} (at most 0.35); output in {}",
                got.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn no_driver_or_no_matching_device_is_a_clear_error() {
    let out = scratch("no_device");
    let out_s = out.display().to_string();
    let args = [
        "render", "--frames", "0..0", "--size", "32x32", "--out", &out_s,
    ];
    // A loader that finds no driver.
    let o = inbetween(
        &args,
        &[
            ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
            ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // A device name that matches nothing lists what there is.
    let mut with_device = args.to_vec();
    with_device.extend(["--device", "no-such-gpu"]);
    let o = inbetween(&with_device, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("no Vulkan device matches `no-such-gpu`") && err.contains("llvmpipe"),
        "{err}"
    );
}

#[test]
fn bad_output_folders_and_arguments_are_clear_errors() {
    let out = scratch("bad_out");
    // A frame file that cannot be written: a folder sits where it would go.
    std::fs::create_dir_all(out.join("frame_00001.png")).unwrap();
    let out_s = out.display().to_string();
    let o = inbetween(
        &[
            "render", "--frames", "0..3", "--size", "32x32", "--out", &out_s,
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("frame_00001.png"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // No leftover temporary files.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    for (args, want) in [
        (
            vec![
                "render",
                "--out",
                "/proc/inbetween-frames",
                "--frames",
                "0..0",
            ],
            "cannot create output folder",
        ),
        (
            vec!["render", "--out", &out_s, "--size", "12x"],
            "not a size",
        ),
        (vec!["render", "--out", &out_s, "--size", "0x10"], "outside"),
        (
            vec!["render", "--out", &out_s, "/no/such.json"],
            "/no/such.json",
        ),
    ] {
        let o = inbetween(&args, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn the_reel_makes_every_picture_under_validation() {
    let assets = scratch("reel-assets");
    std::fs::copy(
        asset("newtons-cradle.json"),
        assets.join("newtons-cradle.json"),
    )
    .unwrap();
    let out = scratch("reel");
    let o = support::inbetween(
        &[
            "reel",
            out.to_str().unwrap(),
            "--assets",
            assets.to_str().unwrap(),
            "--validate",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sheet = load_png(&out.join("newtons-cradle.png"));
    assert_eq!(sheet.dimensions(), (4 * 320, 2 * 180));
    for f in ["msaa", "tonemap", "shadows", "sky", "bloom", "flame"] {
        let pair = load_png(&out.join(format!("feature-{f}.png")));
        assert_eq!(pair.dimensions(), (2 * 400 + 4, 225), "{f}");
        // the two halves differ: the feature shows
        let (w, h) = (400, 225);
        let diff: u64 = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let (a, b) = (sheet_px(&pair, x, y), sheet_px(&pair, x + w + 4, y));
                (0..3).map(|k| a[k].abs_diff(b[k]) as u64).sum::<u64>()
            })
            .sum();
        assert!(
            diff > (w * h) as u64 / 4,
            "{f}: the halves are alike ({diff})"
        );
    }
    let gif = std::fs::read(out.join("demo.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
}

fn sheet_px(img: &image::RgbaImage, x: u32, y: u32) -> [u8; 4] {
    img.get_pixel(x, y).0
}
