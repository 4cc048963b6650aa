//! Frame sinks: where rendered frames go. One small trait, [`FrameSink`],
//! with a PNG sequence (a folder of `frame_NNNNN.png`), video through
//! `ffmpeg` (MP4 H.264, WebM VP9) and GIF (no ffmpeg). `inbetween render`,
//! `inbetween stitch` and the window's capture write through it alike.
//!
//! No sink leaves a file that looks complete unless it is: every output is
//! written under a temporary name beside its final path and renamed once it
//! is whole. A sink dropped without [`FrameSink::finish`] removes what it
//! started.

mod gif;
pub mod png;
mod video;

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

pub use png::{PngSequence, frame_path, write_png};

/// Takes frames in order and turns them into files.
pub trait FrameSink {
    /// Takes frame `frame`: RGBA8, rows top to bottom, `width * height * 4`
    /// bytes. May block while the encoder is behind; returns the first
    /// encoding error as soon as there is one.
    fn write(&mut self, frame: u32, width: u32, height: u32, rgba: &[u8]) -> Result<(), SinkError>;

    /// Waits for every frame taken and closes the output: what was written,
    /// or the first error (and then no output file).
    fn finish(self: Box<Self>) -> Result<WriteReport, SinkError>;
}

/// The formats a video file can have, told by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VideoFormat {
    /// `.mp4`: H.264, yuv420p, `+faststart` so browsers play it while it loads.
    Mp4,
    /// `.webm`: VP9.
    WebM,
    /// `.gif`: the image crate's encoder, a palette per frame; no ffmpeg.
    Gif,
}

impl VideoFormat {
    pub const ALL: [VideoFormat; 3] = [VideoFormat::Mp4, VideoFormat::WebM, VideoFormat::Gif];

    /// The format of `path`, from its extension (any case).
    pub fn of(path: &Path) -> Result<VideoFormat, SinkError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("mp4") => Ok(VideoFormat::Mp4),
            Some("webm") => Ok(VideoFormat::WebM),
            Some("gif") => Ok(VideoFormat::Gif),
            _ => Err(SinkError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "mp4",
            VideoFormat::WebM => "webm",
            VideoFormat::Gif => "gif",
        }
    }

    /// What it is, for messages and the panel.
    pub fn label(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "MP4 (H.264)",
            VideoFormat::WebM => "WebM (VP9)",
            VideoFormat::Gif => "GIF",
        }
    }
}

/// Where frames go: a folder of PNGs or one video file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// `DIR/frame_NNNNN.png`, one file per frame, named by frame number.
    Frames(PathBuf),
    /// One file; its format is its extension's.
    Video(PathBuf, VideoFormat),
}

/// What a sink needs to know before the first frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    pub width: u32,
    pub height: u32,
    /// Frames per second (the animation's); sets a video's timing.
    pub fps: f32,
}

impl Target {
    /// A video file, its format from the extension.
    pub fn video(path: &Path) -> Result<Target, SinkError> {
        Ok(Target::Video(path.to_path_buf(), VideoFormat::of(path)?))
    }

    /// A video when `path` ends in a video extension, else a folder of frames.
    pub fn guess(path: &Path) -> Target {
        Target::video(path).unwrap_or_else(|_| Target::Frames(path.to_path_buf()))
    }

    pub fn format(&self) -> Option<VideoFormat> {
        match self {
            Target::Frames(_) => None,
            Target::Video(_, f) => Some(*f),
        }
    }

    /// The folder the output goes into.
    pub fn folder(&self) -> &Path {
        match self {
            Target::Frames(dir) => dir,
            Target::Video(path, _) => match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            },
        }
    }

    /// The same output in another folder (a video keeps its file name).
    pub fn in_folder(&self, dir: &Path) -> Target {
        match self {
            Target::Frames(_) => Target::Frames(dir.to_path_buf()),
            Target::Video(path, f) => {
                let name = path.file_name().map_or_else(
                    || PathBuf::from(format!("capture.{}", f.extension())),
                    PathBuf::from,
                );
                Target::Video(dir.join(name), *f)
            }
        }
    }

    /// The same folder with another format (None: PNG frames). A new video
    /// is `capture.EXT`; a video keeps its name with the new extension.
    pub fn with_format(&self, format: Option<VideoFormat>) -> Target {
        let dir = self.folder().to_path_buf();
        match (self, format) {
            (_, None) => Target::Frames(dir),
            (Target::Video(path, _), Some(f)) => {
                Target::Video(path.with_extension(f.extension()), f)
            }
            (Target::Frames(_), Some(f)) => {
                Target::Video(dir.join(format!("capture.{}", f.extension())), f)
            }
        }
    }

    /// Opens the sink. Checks what can be checked before any rendering: the
    /// folder can be written, ffmpeg is there.
    pub fn open(&self, spec: Spec) -> Result<Box<dyn FrameSink>, SinkError> {
        match self {
            Target::Frames(dir) => {
                let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
                Ok(Box::new(PngSequence::new(dir, threads)?))
            }
            Target::Video(path, VideoFormat::Gif) => {
                let sink = gif::GifFile::new(path, spec)?;
                remove_leftovers(path);
                Ok(Box::new(sink))
            }
            Target::Video(path, f) => {
                let sink = video::Ffmpeg::new(path, *f, spec)?;
                remove_leftovers(path);
                Ok(Box::new(sink))
            }
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Frames(dir) => write!(f, "{}", dir.join("frame_NNNNN.png").display()),
            Target::Video(path, _) => write!(f, "{}", path.display()),
        }
    }
}

/// What a finished sink wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct WriteReport {
    pub target: Target,
    pub frames: u64,
    /// The first and last frame numbers taken.
    pub range: Option<(u32, u32)>,
    /// Width and height of the frames.
    pub size: Option<(u32, u32)>,
    /// The size of a video file in bytes.
    pub bytes: Option<u64>,
    /// Set when the encoder could not take the size as it was (H.264 in
    /// yuv420p needs even sizes: the last column or row is dropped).
    pub note: Option<String>,
}

impl fmt::Display for WriteReport {
    /// `150 frames at 1280x720 to out.mp4 (MP4 (H.264), 2.31 MB)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} frames", self.frames)?;
        if let Some((w, h)) = self.size {
            write!(f, " at {w}x{h}")?;
        }
        match (&self.target, self.range) {
            (Target::Frames(dir), Some((a, b))) => write!(
                f,
                " to {} ({} .. {})",
                dir.display(),
                frame_path(dir, a).display(),
                frame_path(dir, b)
                    .file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
            )?,
            (Target::Frames(dir), None) => write!(f, " to {}", dir.display())?,
            (Target::Video(path, format), _) => {
                write!(f, " to {} ({}", path.display(), format.label())?;
                match self.bytes {
                    Some(b) if b >= 1_000_000 => write!(f, ", {:.2} MB", b as f64 / 1e6)?,
                    Some(b) => write!(f, ", {:.1} kB", b as f64 / 1e3)?,
                    None => {}
                }
                write!(f, ")")?;
            }
        }
        if let Some(n) = &self.note {
            write!(f, "; {n}")?;
        }
        Ok(())
    }
}

/// Why frames could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error("cannot create output folder {}: {source}", dir.display())]
    CreateFolder { dir: PathBuf, source: io::Error },
    #[error("cannot write into output folder {}: {source}", dir.display())]
    FolderNotWritable { dir: PathBuf, source: io::Error },
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: io::Error },
    #[error("the PNG writers stopped")]
    WritersStopped,
    #[error(
        "{}: cannot tell the video format from the extension: use .mp4 (H.264), .webm (VP9) or .gif",
        path.display()
    )]
    UnknownFormat { path: PathBuf },
    #[error(
        "writing {} needs ffmpeg, which is not installed (or not on PATH): install the Debian \
         package `ffmpeg` (sudo apt-get install ffmpeg), or write a .gif, which needs no ffmpeg",
        path.display()
    )]
    FfmpegMissing { path: PathBuf },
    #[error("cannot start ffmpeg for {}: {source}", path.display())]
    FfmpegStart { path: PathBuf, source: io::Error },
    #[error("ffmpeg failed writing {} ({status}); it said:\n{stderr}", path.display())]
    Ffmpeg {
        path: PathBuf,
        status: String,
        stderr: String,
    },
    #[error("cannot encode the GIF {}: {source}", path.display())]
    Gif {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error(
        "frame {frame} is {got_w}x{got_h}, but {} is {want_w}x{want_h}",
        target
    )]
    SizeChanged {
        target: String,
        frame: u32,
        got_w: u32,
        got_h: u32,
        want_w: u32,
        want_h: u32,
    },
    #[error("frame {frame} has {len} bytes of pixels; {width}x{height} RGBA8 is {want}")]
    BadFrame {
        frame: u32,
        len: usize,
        width: u32,
        height: u32,
        want: usize,
    },
    #[error("{}: {width}x{height} is too big for a GIF (at most 65535 a side)", path.display())]
    TooBig {
        path: PathBuf,
        width: u32,
        height: u32,
    },
    #[error("no frames were written, so {} was not made", path.display())]
    NoFrames { path: PathBuf },
}

/// A frame of the size the sink was opened for, with its bytes all there.
fn check_frame(
    path: &Path,
    spec: Spec,
    frame: u32,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<(), SinkError> {
    if (width, height) != (spec.width, spec.height) {
        return Err(SinkError::SizeChanged {
            target: path.display().to_string(),
            frame,
            got_w: width,
            got_h: height,
            want_w: spec.width,
            want_h: spec.height,
        });
    }
    let want = width as usize * height as usize * 4;
    if rgba.len() != want {
        return Err(SinkError::BadFrame {
            frame,
            len: rgba.len(),
            width,
            height,
            want,
        });
    }
    Ok(())
}

/// `DIR/.NAME.tmp-PID`: where an output is written before it is renamed to
/// `DIR/NAME`, named as [`crate::common::atomic_file::write_atomically`] names its
/// temporary files, so one pattern finds the leftovers of a killed run.
fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Removes what killed runs left while writing `path` (a Ctrl+C lets
/// ffmpeg close its temporary file, under its temporary name): those of
/// processes that no longer run, so a render writing the same file right
/// now keeps its own.
fn remove_leftovers(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let pid = file
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid
            && !Path::new(&format!("/proc/{pid}")).exists()
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
