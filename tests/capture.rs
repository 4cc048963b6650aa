//! Where the window's capture goes, without a window: PNG frames or a video
//! file, chosen through editor commands as the panel's control does, and
//! the window capturing a video of its view (under a display, validated).

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use inbetween::app::editor::{Command as Cmd, Editor};
use inbetween::sink::{Target, VideoFormat};

fn editor() -> Editor {
    let demo = inbetween::anim::Document::demo();
    Editor::new(demo, None, 16.0 / 9.0)
}

#[test]
fn targets_switch_between_frames_and_video_in_the_same_folder() {
    let frames = Target::Frames(PathBuf::from("out"));
    let mp4 = frames.with_format(Some(VideoFormat::Mp4));
    assert_eq!(
        mp4,
        Target::Video(PathBuf::from("out/capture.mp4"), VideoFormat::Mp4)
    );
    let gif = Target::video(Path::new("out/walk.mp4"))
        .unwrap()
        .with_format(Some(VideoFormat::Gif));
    assert_eq!(
        gif,
        Target::Video(PathBuf::from("out/walk.gif"), VideoFormat::Gif)
    );
    assert_eq!(gif.with_format(None), frames);
    assert_eq!(gif.folder(), Path::new("out"));
    assert_eq!(
        gif.in_folder(Path::new("/elsewhere")),
        Target::Video(PathBuf::from("/elsewhere/walk.gif"), VideoFormat::Gif)
    );
    assert_eq!(
        Target::guess(Path::new("a/b.WebM")).format(),
        Some(VideoFormat::WebM)
    );
    assert_eq!(
        Target::guess(Path::new("a/b")),
        Target::Frames(PathBuf::from("a/b"))
    );
    assert!(Target::video(Path::new("clip.mov")).is_err());
    assert_eq!(
        Target::Video(PathBuf::from("clip.gif"), VideoFormat::Gif).folder(),
        Path::new(".")
    );
}

#[test]
fn the_editor_captures_to_the_target_chosen_and_keeps_it_across_open() {
    let dir = support::scratch("capture", "editor");
    let mut e = editor();
    e.apply(Cmd::SetCaptureDir(dir.clone()));
    let video = e.capture().target.with_format(Some(VideoFormat::Mp4));
    e.apply(Cmd::SetCaptureTo(video.clone()));
    assert_eq!(
        e.capture().target,
        Target::Video(dir.join("capture.mp4"), VideoFormat::Mp4)
    );
    e.apply(Cmd::SetCapture(true));
    e.apply(Cmd::TogglePlay);
    assert!(e.capture().capturing);
    // While capturing, the target stays where the frames so far went.
    e.apply(Cmd::SetCaptureTo(Target::Frames(dir.join("other"))));
    e.apply(Cmd::SetCaptureDir(dir.join("other")));
    assert_eq!(e.capture().target, video);
    assert!(
        e.prompts()
            .message
            .clone()
            .unwrap()
            .text
            .contains("stop it first")
    );
    e.apply(Cmd::Stop);
    // A new folder keeps the video's name.
    e.apply(Cmd::SetCaptureDir(dir.join("other")));
    assert_eq!(
        e.capture().target,
        Target::Video(dir.join("other/capture.mp4"), VideoFormat::Mp4)
    );
    // Opening another file disarms the capture and keeps the target.
    e.apply(Cmd::Open(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/orbits.json"),
    ));
    assert!(!e.capture().enabled);
    assert_eq!(
        e.capture().target,
        Target::Video(dir.join("other/capture.mp4"), VideoFormat::Mp4)
    );
    // The window reports an output that failed: capture and playback stop.
    e.apply(Cmd::SetCapture(true));
    e.apply(Cmd::TogglePlay);
    assert!(e.capture().capturing);
    e.apply(Cmd::CaptureFailed("writing x.mp4 needs ffmpeg".into()));
    assert!(!e.capture().capturing && !e.playback().playing);
    let said = e.prompts().message.clone().unwrap();
    assert!(said.error && said.text.contains("needs ffmpeg"), "{said:?}");
}

fn probe(path: &Path) -> String {
    let o = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-show_entries"])
        .args([
            "stream=width,height,r_frame_rate,nb_read_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(path)
        .output()
        .expect("ffprobe (Debian: apt-get install ffmpeg)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn the_window_captures_a_video_of_its_view() {
    assert!(
        std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some(),
        "the window tests need a display: run them under `xvfb-run -a cargo test`"
    );
    let dir = support::scratch("capture", "window");
    for name in ["clip.mp4", "clip.gif"] {
        let path = dir.join(name);
        let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .args([
                "play",
                "--validate",
                "--play",
                "--exit-after",
                "16",
                "--size",
                "800x500",
            ])
            .arg("--capture")
            .arg(&path)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{log}");
        assert!(
            !log.contains("vulkan error") && !log.contains("vulkan warning"),
            "{log}"
        );
        // "captured N frames at WxH to PATH (...)"
        let said = log
            .lines()
            .find_map(|l| l.strip_prefix("captured "))
            .unwrap_or_else(|| panic!("{log}"));
        let mut words = said.split_whitespace();
        let frames: u32 = words.next().unwrap().parse().unwrap();
        let size = said
            .split(" at ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap();
        let (w, h) = size.split_once('x').unwrap();
        let (w, h): (u32, u32) = (w.parse().unwrap(), h.parse().unwrap());
        assert!(frames >= 8, "{log}");
        // The view, not the window: the panels take their share.
        assert!(w < 800 - 150 && h < 500 - 40, "{w}x{h}");
        if name.ends_with(".mp4") {
            // H.264 wants even sizes: an odd view loses its last column or row.
            assert_eq!(probe(&path), format!("{},{},30/1,{frames}", w & !1, h & !1));
        } else {
            use image::AnimationDecoder;
            let file = std::fs::File::open(&path).unwrap();
            let decoded = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(file))
                .unwrap()
                .into_frames()
                .collect_frames()
                .unwrap();
            assert_eq!(decoded.len() as u32, frames);
            assert_eq!(decoded[0].buffer().dimensions(), (w, h));
        }
    }
}

#[test]
fn a_capture_that_cannot_be_written_stops_with_a_message_not_the_window() {
    let dir = support::scratch("capture", "no_ffmpeg");
    let bin = dir.join("bin"); // a PATH without ffmpeg
    std::fs::create_dir_all(&bin).unwrap();
    let clip = dir.join("clip.mp4");
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args([
            "play",
            "--validate",
            "--play",
            "--exit-after",
            "6",
            "--size",
            "480x300",
        ])
        .arg("--capture")
        .arg(&clip)
        .env("PATH", &bin)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("Debian package `ffmpeg`"), "{log}");
    assert!(!log.contains("panicked"), "{log}");
    assert!(!clip.exists());
}
