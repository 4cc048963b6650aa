//! Animated GIF with the image crate's encoder, on a thread of its own so it
//! runs beside rendering. The file is written through
//! [`crate::common::atomic_file::write_atomically`]: the encoding runs inside it, and a sink
//! dropped before `finish` makes it fail, so the temporary file goes.
//!
//! A palette per frame (the image crate's `GifEncoder` quantises each frame
//! with NeuQuant): the shaders' colours change over time (fire, clouds), so
//! one palette taken from the first frames would band the later ones, and a
//! global palette would need every frame before the first is written. The
//! cost is 768 bytes of palette per frame, nothing beside the pixels.

use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

use super::{FrameSink, SinkError, Spec, Target, VideoFormat, WriteReport, check_frame};

/// NeuQuant's sampling: 1 looks at every pixel (about 5x slower), 30 at a
/// thirtieth of them; 10 is the usual balance.
const SPEED: i32 = 10;

enum Msg {
    Frame(RgbaImage, Delay),
    /// Everything was sent: close the file and keep it.
    Done,
}

pub struct GifFile {
    path: PathBuf,
    spec: Spec,
    frames: Option<SyncSender<Msg>>,
    encoder: Option<JoinHandle<Result<(), SinkError>>>,
    taken: u64,
    range: Option<(u32, u32)>,
}

impl GifFile {
    pub fn new(path: &Path, spec: Spec) -> Result<GifFile, SinkError> {
        if spec.width > u16::MAX as u32 || spec.height > u16::MAX as u32 {
            return Err(SinkError::TooBig {
                path: path.to_path_buf(),
                width: spec.width,
                height: spec.height,
            });
        }
        let dir = Target::Video(path.to_path_buf(), VideoFormat::Gif)
            .folder()
            .to_path_buf();
        std::fs::create_dir_all(&dir).map_err(|source| SinkError::CreateFolder {
            dir: dir.clone(),
            source,
        })?;
        let (frames, inbox) = sync_channel::<Msg>(2);
        let out = path.to_path_buf();
        let encoder = std::thread::Builder::new()
            .name("gif".into())
            .spawn(move || {
                let mut gif_error = None;
                let written = crate::common::atomic_file::write_atomically(&out, |file| {
                    let mut buf = BufWriter::with_capacity(1 << 20, file);
                    let mut enc = GifEncoder::new_with_speed(&mut buf, SPEED);
                    let encoded = (|| {
                        enc.set_repeat(Repeat::Infinite)?;
                        for msg in inbox.iter() {
                            match msg {
                                Msg::Frame(img, delay) => {
                                    enc.encode_frame(Frame::from_parts(img, 0, 0, delay))?
                                }
                                Msg::Done => return Ok(true),
                            }
                        }
                        Ok(false)
                    })();
                    drop(enc); // writes the trailer
                    match encoded {
                        Ok(true) => io::Write::flush(&mut buf),
                        Ok(false) => Err(io::Error::new(
                            io::ErrorKind::Interrupted,
                            "stopped before the last frame",
                        )),
                        Err(e) => {
                            gif_error = Some(e);
                            Err(io::Error::other("encoding failed"))
                        }
                    }
                });
                match (written, gif_error) {
                    (_, Some(source)) => Err(SinkError::Gif { path: out, source }),
                    (Err(source), None) => Err(SinkError::Write { path: out, source }),
                    (Ok(()), None) => Ok(()),
                }
            })
            .expect("spawn the GIF encoder thread");
        Ok(GifFile {
            path: path.to_path_buf(),
            spec,
            frames: Some(frames),
            encoder: Some(encoder),
            taken: 0,
            range: None,
        })
    }

    /// Ends the encoder thread; its error, if it had one.
    fn join(&mut self) -> Result<(), SinkError> {
        self.frames.take();
        match self.encoder.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(SinkError::Write {
                path: self.path.clone(),
                source: io::Error::other("the GIF encoder thread panicked"),
            }),
            None => Ok(()),
        }
    }
}

/// GIF delays are whole hundredths of a second: frame `i` ends at
/// `round((i + 1) * 100 / fps)` hundredths, so 30 fps alternates 3 and 4
/// (3, 4, 3, 3, 4, 3, ...) and keeps the animation's length instead of
/// running 11% fast at 3 each.
pub fn delay_centis(i: u64, fps: f32) -> u32 {
    let end = |n: u64| (n as f64 * 100.0 / fps as f64).round() as u64;
    (end(i + 1) - end(i)).max(1) as u32
}

impl FrameSink for GifFile {
    fn write(&mut self, frame: u32, width: u32, height: u32, rgba: &[u8]) -> Result<(), SinkError> {
        check_frame(&self.path, self.spec, frame, width, height, rgba)?;
        let img = RgbaImage::from_raw(width, height, rgba.to_vec()).expect("checked size");
        let delay = Delay::from_numer_denom_ms(delay_centis(self.taken, self.spec.fps) * 10, 1);
        let sent = self
            .frames
            .as_ref()
            .map(|tx| tx.send(Msg::Frame(img, delay)));
        if !matches!(sent, Some(Ok(()))) {
            return Err(self.join().err().unwrap_or_else(|| SinkError::Write {
                path: self.path.clone(),
                source: io::Error::other("the GIF encoder stopped"),
            }));
        }
        self.taken += 1;
        self.range = Some(self.range.map_or((frame, frame), |(a, _)| (a, frame)));
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<WriteReport, SinkError> {
        if self.taken == 0 {
            return Err(SinkError::NoFrames {
                path: self.path.clone(),
            }); // dropping closes the channel: the encoder removes its file
        }
        if let Some(tx) = &self.frames {
            let _ = tx.send(Msg::Done);
        }
        self.join()?;
        Ok(WriteReport {
            target: Target::Video(self.path.clone(), VideoFormat::Gif),
            frames: self.taken,
            range: self.range,
            size: Some((self.spec.width, self.spec.height)),
            bytes: std::fs::metadata(&self.path).ok().map(|m| m.len()),
            note: None,
        })
    }
}

impl Drop for GifFile {
    fn drop(&mut self) {
        let _ = self.join(); // without Done: the temporary file is removed
    }
}
