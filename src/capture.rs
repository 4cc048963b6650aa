//! Frame dumps: PNG encoding on worker threads, fed through a bounded queue so
//! rendering and encoding overlap and memory stays flat. Each PNG is written
//! to a temporary file and renamed, so a folder never holds half a frame.

use std::fs;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

/// `DIR/frame_00042.png`.
pub fn frame_path(dir: &Path, frame: u32) -> PathBuf {
    dir.join(format!("frame_{frame:05}.png"))
}

struct Job {
    frame: u32,
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

/// A pool of PNG writers for one output folder.
pub struct FrameWriter {
    dir: PathBuf,
    jobs: Option<SyncSender<Job>>,
    spare: Receiver<Vec<u8>>,
    workers: Vec<JoinHandle<()>>,
    error: Arc<Mutex<Option<String>>>,
    written: Arc<Mutex<u64>>,
}

impl FrameWriter {
    /// Creates `dir` if needed and checks that it can be written to, so a bad
    /// folder fails before any rendering.
    pub fn new(dir: &Path, threads: usize) -> Result<FrameWriter, String> {
        fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create output folder {}: {e}", dir.display()))?;
        let probe = dir.join(format!(".inbetween-probe-{}", std::process::id()));
        fs::write(&probe, b"probe")
            .map_err(|e| format!("cannot write into output folder {}: {e}", dir.display()))?;
        let _ = fs::remove_file(&probe);

        let threads = threads.max(1);
        // Two frames queued per worker keeps them busy without piling up memory.
        let (jobs, inbox) = sync_channel::<Job>(threads * 2);
        let (give_back, spare) = sync_channel::<Vec<u8>>(threads * 4);
        let inbox = Arc::new(Mutex::new(inbox));
        let error = Arc::new(Mutex::new(None));
        let written = Arc::new(Mutex::new(0));
        let workers = (0..threads)
            .map(|i| {
                let inbox = inbox.clone();
                let give_back = give_back.clone();
                let error = error.clone();
                let written = written.clone();
                let dir = dir.to_path_buf();
                std::thread::Builder::new()
                    .name(format!("png-{i}"))
                    .spawn(move || {
                        loop {
                            let job = match inbox.lock().unwrap_or_else(|e| e.into_inner()).recv() {
                                Ok(job) => job,
                                Err(_) => break, // queue closed: all frames done
                            };
                            let path = frame_path(&dir, job.frame);
                            match encode(&path, &job) {
                                Ok(()) => *written.lock().unwrap_or_else(|e| e.into_inner()) += 1,
                                Err(e) => {
                                    let mut slot = error.lock().unwrap_or_else(|e| e.into_inner());
                                    slot.get_or_insert_with(|| {
                                        format!("cannot write {}: {e}", path.display())
                                    });
                                }
                            }
                            let _ = give_back.try_send(job.pixels);
                        }
                    })
                    .expect("spawn a PNG writer thread")
            })
            .collect();
        Ok(FrameWriter {
            dir: dir.to_path_buf(),
            jobs: Some(jobs),
            spare,
            workers,
            error,
            written,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn failed(&self) -> Option<String> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Queues a frame (RGBA8, rows top to bottom); blocks while the workers
    /// are behind. Returns the first write error as soon as there is one.
    pub fn write(&self, frame: u32, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
        if let Some(e) = self.failed() {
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
        let sent = self.jobs.as_ref().map(|tx| tx.send(job));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self
                .failed()
                .unwrap_or_else(|| "the PNG writers stopped".into())),
        }
    }

    /// Waits for every queued frame; the number written, or the first error.
    pub fn finish(mut self) -> Result<u64, String> {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        match self.failed() {
            Some(e) => Err(e),
            None => Ok(*self.written.lock().unwrap_or_else(|e| e.into_inner())),
        }
    }
}

impl Drop for FrameWriter {
    fn drop(&mut self) {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

fn encode(path: &Path, job: &Job) -> io::Result<()> {
    crate::fsx::write_atomically(path, |file| {
        let mut out = BufWriter::with_capacity(1 << 20, file);
        // Fast compression with the Sub filter: 2.2 ms per 720p demo frame
        // here (release build), against 3.0 ms with the adaptive filter for
        // files 2% smaller, and hundreds of ms at the default level.
        PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
            .write_image(
                &job.pixels,
                job.width,
                job.height,
                image::ExtendedColorType::Rgba8,
            )
            .map_err(io::Error::other)?;
        io::Write::flush(&mut out)
    })
}
