//! `render --video` as a process on lavapipe with --validate: MP4 and WebM
//! as ffprobe sees them, H.264 against the PNG of the same frame, GIF frames
//! and delays, and the failures (no ffmpeg, ffmpeg failing, a killed run).
//! Needs ffmpeg and ffprobe (Debian: ffmpeg); without them they fail.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use support::{asset, inbetween};

fn scratch(name: &str) -> PathBuf {
    support::scratch("video", name)
}

/// `render` with validation; panics with stderr unless it succeeded.
fn render(file: Option<&str>, frames: &str, size: &str, out: &[&str]) -> String {
    let mut args = vec!["render"];
    args.extend(file);
    args.extend(["--frames", frames, "--size", size, "--validate"]);
    args.extend(out);
    let o = inbetween(&args, &[]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "render {args:?} failed:\n{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
    err
}

fn tool(name: &str, args: &[&str]) -> Output {
    Command::new(name).args(args).output().unwrap_or_else(|e| {
        panic!("this test needs {name} (on Debian: apt-get install ffmpeg): {e}")
    })
}

/// What ffprobe says of the first video stream, frames counted by decoding.
#[derive(Debug, PartialEq)]
struct Probe {
    codec: String,
    width: u64,
    height: u64,
    rate: String,
    frames: u64,
    pix_fmt: String,
}

fn probe(path: &Path) -> Probe {
    let o = tool(
        "ffprobe",
        &[
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=codec_name,width,height,r_frame_rate,nb_read_frames,pix_fmt",
            "-of",
            "json",
            &path.display().to_string(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["streams"][0];
    let text = |k: &str| s[k].as_str().unwrap_or_default().to_string();
    Probe {
        codec: text("codec_name"),
        width: s["width"].as_u64().unwrap(),
        height: s["height"].as_u64().unwrap(),
        rate: text("r_frame_rate"),
        frames: text("nb_read_frames").parse().unwrap(),
        pix_fmt: text("pix_fmt"),
    }
}

/// Files in `dir`, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Whether a process runs with an argument that ends in `name` (Linux's
/// /proc: each process's command line, its arguments apart by NULs).
fn running_with(name: &str) -> bool {
    let procs = std::fs::read_dir("/proc").expect("/proc, to see which processes run");
    procs.flatten().any(|p| {
        std::fs::read(p.path().join("cmdline")).is_ok_and(|line| {
            line.split(|&b| b == 0)
                .any(|arg| arg.ends_with(name.as_bytes()))
        })
    })
}

#[test]
fn mp4_and_webm_have_the_frames_size_and_rate_of_the_file() {
    let dir = scratch("probe");
    // orbits runs at 24 fps, not the usual 30: the rate comes from the file.
    let orbits = asset("orbits.json");
    for (ext, codec) in [("mp4", "h264"), ("webm", "vp9")] {
        let out = dir.join(format!("orbits.{ext}"));
        let log = render(
            Some(&orbits),
            "10..33",
            "320x180",
            &["--video", &out.display().to_string()],
        );
        assert!(log.contains("wrote 24 frames at 320x180"), "{log}");
        assert_eq!(
            probe(&out),
            Probe {
                codec: codec.into(),
                width: 320,
                height: 180,
                rate: "24/1".into(),
                frames: 24,
                pix_fmt: "yuv420p".into(),
            },
            "{ext}"
        );
    }
    // +faststart: the index (moov) comes before the media data (mdat), so a
    // browser can start playing before the whole file is there.
    let mp4 = std::fs::read(dir.join("orbits.mp4")).unwrap();
    let at = |tag: &[u8]| mp4.windows(4).position(|w| w == tag).unwrap();
    assert!(at(b"moov") < at(b"mdat"), "moov after mdat: not faststart");
    assert_eq!(
        names_in(&dir),
        ["orbits.mp4", "orbits.webm"],
        "no temporary files left"
    );
}

/// Peak signal-to-noise ratio of two RGB8 images, in dB.
fn psnr(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mse = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    10.0 * (255.0f64.powi(2) / mse).log10()
}

#[test]
fn a_decoded_h264_frame_matches_its_png() {
    let dir = scratch("psnr");
    // At the default size: PSNR over RGB is bounded by yuv420p's halved
    // chroma, which costs more at small sizes (36.7 dB at 640x360 even
    // losslessly coded, 38.9 at 1280x720).
    let (frames, png, mp4) = ("20..31", dir.join("png"), dir.join("demo.mp4"));
    render(
        None,
        frames,
        "1280x720",
        &["--out", &png.display().to_string()],
    );
    render(
        None,
        frames,
        "1280x720",
        &["--video", &mp4.display().to_string()],
    );
    for (index, frame) in [(0, 20), (6, 26), (11, 31)] {
        let o = tool(
            "ffmpeg",
            &[
                "-v",
                "error",
                "-i",
                &mp4.display().to_string(),
                "-vf",
                &format!("select=eq(n\\,{index})"),
                "-frames:v",
                "1",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
                "-",
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let want = image::open(png.join(format!("frame_{frame:05}.png")))
            .unwrap()
            .to_rgb8();
        let db = psnr(&o.stdout, want.as_raw());
        eprintln!("frame {frame}: {db:.2} dB");
        assert!(db >= 35.0, "frame {frame}: PSNR {db:.2} dB < 35 dB");
    }
    // and a frame is not just similar to any other frame: the test can fail
    let other = image::open(png.join("frame_00031.png")).unwrap().to_rgb8();
    let first = image::open(png.join("frame_00020.png")).unwrap().to_rgb8();
    assert!(psnr(other.as_raw(), first.as_raw()) < 35.0);
}

#[test]
fn gif_has_every_frame_with_delays_from_the_fps() {
    use image::AnimationDecoder;
    let dir = scratch("gif");
    for (file, fps, n) in [
        ("pendulum-chain.json", 30.0f32, 10u32),
        ("orbits.json", 24.0, 12),
    ] {
        let gif = dir.join(file.replace(".json", ".gif"));
        let png = dir.join(file.replace(".json", ""));
        let frames = format!("0..{}", n - 1);
        let file = asset(file);
        render(
            Some(&file),
            &frames,
            "96x54",
            &["--video", &gif.display().to_string()],
        );
        render(
            Some(&file),
            &frames,
            "96x54",
            &["--out", &png.display().to_string()],
        );
        let bytes = std::fs::read(&gif).unwrap();
        assert!(
            bytes.windows(11).any(|w| w == b"NETSCAPE2.0"),
            "the GIF does not loop"
        );
        let decoded = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes))
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        assert_eq!(decoded.len(), n as usize);
        let centis: Vec<u32> = decoded
            .iter()
            .map(|f| {
                let (num, den) = f.delay().numer_denom_ms();
                num / den / 10
            })
            .collect();
        // Whole hundredths that add up to the animation's length.
        let exact = 100.0 / fps;
        assert!(
            centis
                .iter()
                .all(|&c| c == exact.floor() as u32 || c == exact.ceil() as u32),
            "{centis:?}"
        );
        let total: u32 = centis.iter().sum();
        assert_eq!(total, (n as f32 * exact).round() as u32, "{centis:?}");
        // Each frame is its PNG through a 256-colour palette.
        for (i, f) in decoded.iter().enumerate() {
            let want = image::open(png.join(format!("frame_{i:05}.png")))
                .unwrap()
                .to_rgba8();
            let got = f.buffer();
            assert_eq!(got.dimensions(), want.dimensions());
            let diff = support::mean_abs_diff(got.as_raw(), want.as_raw());
            assert!(diff < 3.0, "frame {i}: mean difference {diff}");
        }
    }
}

/// A folder to put on PATH in place of the real one.
fn fake_path(dir: &Path, ffmpeg: Option<&str>) -> String {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    if let Some(script) = ffmpeg {
        let path = bin.join("ffmpeg");
        std::fs::write(&path, script).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    bin.display().to_string()
}

#[test]
fn without_ffmpeg_mp4_is_a_clear_error_and_gif_still_works() {
    let dir = scratch("no_ffmpeg");
    let path = fake_path(&dir, None);
    let out = dir.join("out");
    for ext in ["mp4", "webm"] {
        let video = out.join(format!("demo.{ext}"));
        let o = inbetween(
            &[
                "render",
                "--frames",
                "0..2",
                "--size",
                "64x36",
                "--video",
                &video.display().to_string(),
            ],
            &[("PATH", &path)],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{err}");
        assert!(
            err.contains("needs ffmpeg") && err.contains("Debian package `ffmpeg`"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    let gif = out.join("demo.gif");
    let o = inbetween(
        &[
            "render",
            "--frames",
            "0..2",
            "--size",
            "64x36",
            "--video",
            &gif.display().to_string(),
        ],
        &[("PATH", &path)],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names_in(&out), ["demo.gif"]);
}

#[test]
fn a_failing_ffmpeg_shows_its_stderr_and_leaves_no_file() {
    let dir = scratch("ffmpeg_fails");
    // Reads a little of the frames, complains and exits: as ffmpeg does on
    // a full disk or a bad option.
    let path = fake_path(
        &dir,
        Some(
            "#!/bin/sh\nhead -c 1000 >/dev/null\necho 'fake ffmpeg: no space left on device' >&2\nexit 3\n",
        ),
    );
    let out = dir.join("out");
    let video = out.join("demo.mp4");
    let o = inbetween(
        &[
            "render",
            "--frames",
            "0..20",
            "--size",
            "64x36",
            "--video",
            &video.display().to_string(),
        ],
        &[("PATH", &path)],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("ffmpeg failed writing"), "{err}");
    assert!(
        err.contains("fake ffmpeg: no space left on device"),
        "{err}"
    );
    assert!(err.contains("exit status: 3"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(names_in(&out).is_empty(), "{:?}", names_in(&out));
}

#[test]
fn a_killed_encode_leaves_no_file_that_looks_complete() {
    let dir = scratch("killed");
    let video = dir.join("demo.mp4");
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args([
            "render",
            "--size",
            "320x180",
            "--video",
            &video.display().to_string(),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Until ffmpeg has started writing its temporary file.
    let started = std::time::Instant::now();
    while names_in(&dir).is_empty() {
        assert!(started.elapsed().as_secs() < 60, "nothing was written");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // ffmpeg sees the pipe close, finishes its file and ends: until then
    // it may still write (the MP4 muxer reopens its output to move the
    // index to the front), so wait for it to end.
    let tmp = names_in(&dir);
    let killed = std::time::Instant::now();
    while tmp.iter().any(|name| running_with(name)) {
        assert!(
            killed.elapsed().as_secs() < 30,
            "ffmpeg still writes {tmp:?}"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(!video.exists(), "a killed render left {}", video.display());
    let names = names_in(&dir);
    assert!(
        names.iter().all(|n| n.starts_with(".demo.mp4.tmp-")),
        "{names:?}"
    );
    // The next render of the same file tidies up what the killed one left.
    render(
        None,
        "0..1",
        "64x36",
        &["--video", &video.display().to_string()],
    );
    assert_eq!(names_in(&dir), ["demo.mp4"]);
}

#[test]
fn odd_sizes_and_unknown_formats() {
    let dir = scratch("odd");
    let mp4 = dir.join("odd.mp4");
    let log = render(
        None,
        "0..3",
        "161x91",
        &["--video", &mp4.display().to_string()],
    );
    assert!(log.contains("cropped to 160x90"), "{log}");
    let p = probe(&mp4);
    assert_eq!((p.width, p.height, p.frames), (160, 90, 4));
    // VP9 takes odd sizes as they are.
    let webm = dir.join("odd.webm");
    render(
        None,
        "0..3",
        "161x91",
        &["--video", &webm.display().to_string()],
    );
    let p = probe(&webm);
    assert_eq!((p.width, p.height), (161, 91));

    let avi = dir.join("film.avi").display().to_string();
    let o = inbetween(&["render", "--video", &avi], &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("film.avi") && err.contains(".mp4") && err.contains(".gif"),
        "{err}"
    );
    // --out or --video is needed, not both.
    let o = inbetween(&["render"], &[]);
    assert!(!o.status.success());
    let both = inbetween(&["render", "--out", "x", "--video", "y.mp4"], &[]);
    assert!(!both.status.success());
}
