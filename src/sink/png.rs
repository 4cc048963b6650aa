//! The PNG sequence: encoding on worker threads, fed through a bounded queue
//! so rendering and encoding overlap and memory stays flat. Each PNG is
//! written to a temporary file and renamed, so a folder never holds half a
//! frame: a `frame_NNNNN.png` that is there is complete (what `render
//! --resume` relies on).

use std::fs;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::{FrameSink, SinkError, Target, WriteReport};

/// `DIR/frame_00042.png`.
pub fn frame_path(dir: &Path, frame: u32) -> PathBuf {
    dir.join(format!("frame_{frame:05}.png"))
}

/// The frame number of a `frame_NNNNN.png` file name.
pub fn frame_number(name: &str) -> Option<u32> {
    let digits = name.strip_prefix("frame_")?.strip_suffix(".png")?;
    if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Writes one PNG (a screenshot, a frame) atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), SinkError> {
    crate::common::atomic_file::write_atomically(path, |file| {
        let mut out = BufWriter::with_capacity(1 << 20, file);
        // Fast compression with the Sub filter: 2.2 ms per 720p demo frame
        // here (release build), against 3.0 ms with the adaptive filter for
        // files 2% smaller, and hundreds of ms at the default level.
        PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
            .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
            .map_err(io::Error::other)?;
        io::Write::flush(&mut out)
    })
    .map_err(|source| SinkError::Write {
        path: path.to_path_buf(),
        source,
    })
}

struct Job {
    frame: u32,
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

/// What the workers share: the first error and what they wrote.
#[derive(Default)]
struct Tally {
    error: Option<SinkError>,
    written: u64,
    range: Option<(u32, u32)>,
    size: Option<(u32, u32)>,
}

/// A pool of PNG writers for one output folder.
pub struct PngSequence {
    dir: PathBuf,
    jobs: Option<SyncSender<Job>>,
    spare: Receiver<Vec<u8>>,
    workers: Vec<JoinHandle<()>>,
    tally: Arc<Mutex<Tally>>,
    /// An error went out through `write`: the sequence is incomplete.
    failed: bool,
}

impl PngSequence {
    /// Creates `dir` if needed and checks that it can be written to, so a bad
    /// folder fails before any rendering.
    pub fn new(dir: &Path, threads: usize) -> Result<PngSequence, SinkError> {
        fs::create_dir_all(dir).map_err(|source| SinkError::CreateFolder {
            dir: dir.to_path_buf(),
            source,
        })?;
        let probe = dir.join(format!(".inbetween-probe-{}", std::process::id()));
        fs::write(&probe, b"probe").map_err(|source| SinkError::FolderNotWritable {
            dir: dir.to_path_buf(),
            source,
        })?;
        let _ = fs::remove_file(&probe);

        let threads = threads.max(1);
        // Two frames queued per worker keeps them busy without piling up memory.
        let (jobs, inbox) = sync_channel::<Job>(threads * 2);
        let (give_back, spare) = sync_channel::<Vec<u8>>(threads * 4);
        let inbox = Arc::new(Mutex::new(inbox));
        let tally = Arc::new(Mutex::new(Tally::default()));
        let workers = (0..threads)
            .map(|i| {
                let inbox = inbox.clone();
                let give_back = give_back.clone();
                let tally = tally.clone();
                let dir = dir.to_path_buf();
                std::thread::Builder::new()
                    .name(format!("png-{i}"))
                    .spawn(move || {
                        loop {
                            let job = match lock(&inbox).recv() {
                                Ok(job) => job,
                                Err(_) => break, // queue closed: all frames done
                            };
                            let path = frame_path(&dir, job.frame);
                            let result = write_png(&path, job.width, job.height, &job.pixels);
                            let mut t = lock(&tally);
                            match result {
                                Ok(()) => {
                                    t.written += 1;
                                    let f = job.frame;
                                    t.range =
                                        Some(t.range.map_or((f, f), |(a, b)| (a.min(f), b.max(f))));
                                    t.size.get_or_insert((job.width, job.height));
                                }
                                Err(e) => {
                                    t.error.get_or_insert(e);
                                }
                            }
                            drop(t);
                            let _ = give_back.try_send(job.pixels);
                        }
                    })
                    .expect("spawn a PNG writer thread")
            })
            .collect();
        Ok(PngSequence {
            dir: dir.to_path_buf(),
            jobs: Some(jobs),
            spare,
            workers,
            tally,
            failed: false,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn take_error(&mut self) -> Option<SinkError> {
        let e = lock(&self.tally).error.take();
        self.failed |= e.is_some();
        e
    }

    fn join(&mut self) {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

impl FrameSink for PngSequence {
    /// Queues a frame; blocks while the workers are behind.
    fn write(&mut self, frame: u32, width: u32, height: u32, rgba: &[u8]) -> Result<(), SinkError> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        let mut pixels = self.spare.try_recv().unwrap_or_default();
        pixels.clear();
        pixels.extend_from_slice(rgba);
        let job = Job {
            frame,
            width,
            height,
            pixels,
        };
        match self.jobs.as_ref().map(|tx| tx.send(job)) {
            Some(Ok(())) => Ok(()),
            _ => {
                self.failed = true;
                Err(self.take_error().unwrap_or(SinkError::WritersStopped))
            }
        }
    }

    fn finish(mut self: Box<Self>) -> Result<WriteReport, SinkError> {
        self.join();
        let mut t = lock(&self.tally);
        match t.error.take() {
            Some(e) => Err(e),
            None if self.failed => Err(SinkError::WritersStopped),
            None => Ok(WriteReport {
                target: Target::Frames(self.dir.clone()),
                frames: t.written,
                range: t.range,
                size: t.size,
                bytes: None,
                note: None,
            }),
        }
    }
}

impl Drop for PngSequence {
    fn drop(&mut self) {
        self.join();
    }
}

/// A poisoned lock only means a worker panicked; the data is still usable.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
