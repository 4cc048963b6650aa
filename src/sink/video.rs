//! MP4 (H.264) and WebM (VP9) through `ffmpeg`: raw RGBA frames go down a
//! pipe into an ffmpeg process, which encodes in parallel with rendering.
//! A feeder thread writes the pipe, so a frame handed over costs the caller
//! one copy, not the wait for ffmpeg to read it. ffmpeg writes a temporary
//! file that is renamed once ffmpeg has exited successfully; its stderr is
//! kept and shown when it fails.

use std::fs;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::{FrameSink, SinkError, Spec, Target, VideoFormat, WriteReport, check_frame, temp_path};

/// H.264: the fastest preset, so that encoding keeps as close to rendering
/// as it can on two cores (interleaved rounds of `cargo bench --bench
/// video`: 0.84x the render-only rate, against 0.69x with `veryfast`), at a
/// CRF that makes up for its simpler coding: frames of the demo at 1280x720
/// decode at 38.3 dB PSNR against their PNGs (yuv420p itself allows 38.9),
/// at 3.6 Mbit/s, where `veryfast` at CRF 20 gives 1.0 Mbit/s and 37.5 dB
/// for twice the encoding time. See docs/output.md for the measurements.
const H264_PRESET: &str = "ultrafast";
const H264_CRF: &str = "23";
/// VP9 in realtime mode: libvpx's default "good" deadline takes 97 ms of CPU
/// a 720p frame here, five times what rendering one takes.
const VP9_CRF: &str = "32";

/// How many frames may wait for the pipe.
const QUEUED: usize = 3;

/// The last part of ffmpeg's stderr that is kept for the error message.
const STDERR_KEPT: usize = 8 * 1024;

pub struct Ffmpeg {
    path: PathBuf,
    tmp: PathBuf,
    format: VideoFormat,
    spec: Spec,
    child: Child,
    frames: Option<SyncSender<Vec<u8>>>,
    spare: Receiver<Vec<u8>>,
    feeder: Option<JoinHandle<io::Result<()>>>,
    stderr: Option<JoinHandle<String>>,
    taken: u64,
    range: Option<(u32, u32)>,
    note: Option<String>,
    done: bool,
}

impl Ffmpeg {
    pub fn new(path: &Path, format: VideoFormat, spec: Spec) -> Result<Ffmpeg, SinkError> {
        let target = Target::Video(path.to_path_buf(), format);
        let dir = target.folder();
        fs::create_dir_all(dir).map_err(|source| SinkError::CreateFolder {
            dir: dir.to_path_buf(),
            source,
        })?;
        let tmp = temp_path(path);
        let (w, h) = (spec.width, spec.height);
        let mut filters = Vec::new();
        let mut note = None;
        if format == VideoFormat::Mp4 && (w % 2 == 1 || h % 2 == 1) {
            let (ew, eh) = (w & !1, h & !1);
            filters.push(format!("crop={ew}:{eh}:0:0"));
            note = Some(format!(
                "cropped to {ew}x{eh}: H.264 in yuv420p needs even sizes"
            ));
        }
        // Rec. 709 in limited range, and tagged so: what browsers and players
        // assume for HD video (ffmpeg's default matrix would be Rec. 601).
        filters.push("scale=out_color_matrix=bt709:out_range=tv".into());
        filters.push("format=yuv420p".into());
        let mut cmd = Command::new("ffmpeg");
        cmd.args(["-hide_banner", "-nostats", "-loglevel", "error"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{w}x{h}")])
            .args(["-framerate", &format!("{}", spec.fps)])
            .args(["-i", "pipe:0"])
            .args(["-vf", &filters.join(",")])
            .args(["-colorspace", "bt709", "-color_primaries", "bt709"])
            .args(["-color_trc", "bt709", "-color_range", "tv"]);
        match format {
            VideoFormat::Mp4 => cmd
                .args(["-c:v", "libx264", "-preset", H264_PRESET, "-crf", H264_CRF])
                .args(["-movflags", "+faststart", "-f", "mp4"]),
            VideoFormat::WebM => cmd
                .args(["-c:v", "libvpx-vp9", "-crf", VP9_CRF, "-b:v", "0"])
                .args(["-deadline", "realtime", "-cpu-used", "8", "-row-mt", "1"])
                .args(["-f", "webm"]),
            VideoFormat::Gif => unreachable!("GIFs are written without ffmpeg"),
        };
        cmd.arg("-y")
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(|source| {
            if source.kind() == io::ErrorKind::NotFound {
                SinkError::FfmpegMissing {
                    path: path.to_path_buf(),
                }
            } else {
                SinkError::FfmpegStart {
                    path: path.to_path_buf(),
                    source,
                }
            }
        })?;
        let mut stdin = child.stdin.take().expect("piped");
        let mut err_pipe = child.stderr.take().expect("piped");
        let (frames, inbox) = sync_channel::<Vec<u8>>(QUEUED);
        let (give_back, spare) = sync_channel::<Vec<u8>>(QUEUED + 2);
        let feeder = std::thread::Builder::new()
            .name("ffmpeg-feed".into())
            .spawn(move || {
                for buf in inbox {
                    stdin.write_all(&buf)?;
                    let _ = give_back.try_send(buf);
                }
                stdin.flush() // and dropping it closes the pipe: the end of the video
            })
            .expect("spawn the ffmpeg feeder thread");
        let stderr = std::thread::Builder::new()
            .name("ffmpeg-stderr".into())
            .spawn(move || {
                let mut all = Vec::new();
                let _ = err_pipe.read_to_end(&mut all);
                let cut = all.len().saturating_sub(STDERR_KEPT);
                String::from_utf8_lossy(&all[cut..]).trim_end().to_string()
            })
            .expect("spawn the ffmpeg stderr thread");
        Ok(Ffmpeg {
            path: path.to_path_buf(),
            tmp,
            format,
            spec,
            child,
            frames: Some(frames),
            spare,
            feeder: Some(feeder),
            stderr: Some(stderr),
            taken: 0,
            range: None,
            note,
            done: false,
        })
    }

    /// Closes the pipe and waits for ffmpeg; its error if it failed.
    fn wait(&mut self) -> Result<(), SinkError> {
        self.frames.take();
        let fed = self.feeder.take().map(|t| t.join());
        let status = self.child.wait();
        let said = self
            .stderr
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default();
        let failed = |status: String| SinkError::Ffmpeg {
            path: self.path.clone(),
            status,
            stderr: if said.is_empty() {
                "(nothing on stderr)".into()
            } else {
                said.clone()
            },
        };
        match status {
            Ok(s) if s.success() => {}
            Ok(s) => return Err(failed(s.to_string())),
            Err(e) => return Err(failed(format!("cannot wait for it: {e}"))),
        }
        match fed {
            Some(Ok(Err(e))) => Err(failed(format!("the pipe to it broke: {e}"))),
            Some(Err(_)) => Err(failed("the feeder thread panicked".into())),
            _ => Ok(()),
        }
    }
}

impl FrameSink for Ffmpeg {
    fn write(&mut self, frame: u32, width: u32, height: u32, rgba: &[u8]) -> Result<(), SinkError> {
        check_frame(&self.path, self.spec, frame, width, height, rgba)?;
        let mut buf = self.spare.try_recv().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(rgba);
        let sent = self.frames.as_ref().map(|tx| tx.send(buf));
        if !matches!(sent, Some(Ok(()))) {
            // The feeder stopped: ffmpeg exited or closed its input.
            self.done = true;
            let e = self.wait().err();
            let _ = fs::remove_file(&self.tmp);
            return Err(e.unwrap_or_else(|| SinkError::Ffmpeg {
                path: self.path.clone(),
                status: "exited before the last frame".into(),
                stderr: "(nothing on stderr)".into(),
            }));
        }
        self.taken += 1;
        self.range = Some(self.range.map_or((frame, frame), |(a, _)| (a, frame)));
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<WriteReport, SinkError> {
        self.done = true;
        let result = self.wait();
        let outcome = result.and_then(|()| {
            if self.taken == 0 {
                return Err(SinkError::NoFrames {
                    path: self.path.clone(),
                });
            }
            // Durable before it gets its real name, as PNG frames are.
            fs::File::open(&self.tmp)
                .and_then(|f| f.sync_all())
                .and_then(|()| fs::rename(&self.tmp, &self.path))
                .map_err(|source| SinkError::Write {
                    path: self.path.clone(),
                    source,
                })
        });
        if outcome.is_err() {
            let _ = fs::remove_file(&self.tmp);
        }
        outcome?;
        Ok(WriteReport {
            target: Target::Video(self.path.clone(), self.format),
            frames: self.taken,
            range: self.range,
            size: Some((self.spec.width, self.spec.height)),
            bytes: fs::metadata(&self.path).ok().map(|m| m.len()),
            note: self.note.take(),
        })
    }
}

impl Drop for Ffmpeg {
    /// Not finished: an error elsewhere or an interrupted capture. Stop
    /// ffmpeg rather than let it finalise a video that would look complete.
    fn drop(&mut self) {
        if self.done {
            return;
        }
        let _ = self.child.kill();
        let _ = self.wait();
        let _ = fs::remove_file(&self.tmp);
    }
}
