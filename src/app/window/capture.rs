//! Capture from the window: the target and the sink opened and closed as
//! the editor starts and stops capturing, each captured frame drawn
//! without the editor's marks and written, and a failed output (no
//! ffmpeg, a full disk) stopping the capture with the reason shown.

use anyhow::Result;
use ash::vk;

use super::App;
use crate::app::editor::Command;
use crate::sink::{SinkError, Spec};
use crate::view::stage::Stage;

impl App {
    /// Writes the frames still in flight and closes the capture's output.
    /// The outer error is the GPU's; the inner one the output's, which the
    /// session survives.
    pub(super) fn finish_capture(&mut self) -> Result<Result<(), SinkError>> {
        let Some(mut sink) = self.sink.take() else {
            return Ok(Ok(()));
        };
        if let Some(gpu) = self.gpu.as_mut() {
            let (w, h) = gpu.capture_extent().map_or((0, 0), |e| (e.width, e.height));
            let mut failed = None;
            gpu.flush_capture(&mut |tag, px| {
                if failed.is_none() {
                    failed = sink.write(tag as u32, w, h, px).err();
                }
            })?;
            gpu.stop_capture();
            if let Some(e) = failed {
                return Ok(Err(e)); // dropping the sink removes its output
            }
        }
        Ok(sink.finish().map(|written| eprintln!("captured {written}")))
    }

    /// The capture's output failed (no ffmpeg, a full disk): capturing
    /// stops and the panel says why; the session goes on.
    fn capture_failed(&mut self, e: SinkError) {
        eprintln!("inbetween: {e}");
        self.editor.apply(Command::CaptureFailed(e.to_string()));
    }

    /// Starts or finishes the capture target and sink as the editor starts
    /// or stops capturing.
    pub(super) fn sync_capture(&mut self, extent: vk::Extent2D) -> Result<()> {
        if self.editor.capture().capturing && self.sink.is_none() {
            let gpu = self.gpu.as_mut().expect("started");
            let spec = Spec {
                width: extent.width,
                height: extent.height,
                fps: self.editor.doc().timeline.fps(),
            };
            match self.editor.capture().target.open(spec) {
                Ok(sink) => {
                    gpu.start_capture(extent.width, extent.height)?;
                    self.sink = Some(sink);
                }
                Err(e) => self.capture_failed(e),
            }
        } else if !self.editor.capture().capturing
            && self.sink.is_some()
            && let Err(e) = self.finish_capture()?
        {
            self.capture_failed(e);
        }
        Ok(())
    }

    /// Writes frame `frame` to the capture, if one is under way: the
    /// picture without the editor's marks, as `render` has it, at the
    /// capture's size. An output that fails stops the capture.
    pub(super) fn capture_frame(&mut self, frame: u32, stage: &Stage, time: f32) -> Result<()> {
        let (Some(sink), Some(gpu)) = (self.sink.as_mut(), self.gpu.as_mut()) else {
            return Ok(());
        };
        let extent = gpu.capture_extent().expect("capture started with the sink");
        let aspect = extent.width as f32 / extent.height as f32;
        let camera = self.editor.camera_for(aspect);
        // The picture without the editor's marks, as `render` has it.
        let params = self.framer.params(&camera, aspect, stage, time, false);
        let mut failed = None;
        gpu.capture(&params, frame as u64, &mut |tag, px| {
            if failed.is_none() {
                failed = sink
                    .write(tag as u32, extent.width, extent.height, px)
                    .err();
            }
        })?;
        if let Some(e) = failed {
            self.sink = None; // removes what it wrote
            gpu.stop_capture();
            self.capture_failed(e);
        }
        Ok(())
    }
}
