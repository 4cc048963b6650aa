//! Time: playing, the current frame, capture of played frames.

use std::path::PathBuf;

use super::Editor;
use crate::sink::Target;

/// Why the capture's target cannot change now.
const STILL_CAPTURING: &str = "the capture goes on where it started: stop it first";

impl Editor {
    /// Advances time by `dt` seconds. Returns the frame to capture, if this
    /// tick shows one that must be written.
    pub fn tick(&mut self, dt: f64) -> Option<u32> {
        self.playback.clock += dt;
        if !self.playback.playing {
            return None;
        }
        if self.capture.capturing {
            // Every frame is written, so exactly one frame per tick: the
            // first tick writes the frame playback started from, each later
            // one moves on by one frame and writes that.
            if self.capture.captured_current {
                if self.playback.frame >= self.last_frame() {
                    self.stop();
                    let to = self.capture.target.to_string();
                    let frame = self.playback.frame;
                    self.say(format!("captured up to frame {frame} into {to}"));
                    return None;
                }
                self.go_to(self.playback.frame + 1);
            }
            self.capture.captured_current = true;
            return Some(self.playback.frame);
        }
        self.playback.carry += dt * self.doc().timeline.fps() as f64;
        let steps = self.playback.carry.floor();
        self.playback.carry -= steps;
        if steps >= 1.0 {
            let next = self.playback.frame as u64 + steps as u64;
            let last = self.last_frame() as u64;
            if next > last {
                if self.playback.looping {
                    self.go_to((next % (last + 1)) as u32);
                } else {
                    self.go_to(last as u32);
                    self.playback.playing = false;
                }
            } else {
                self.go_to(next as u32);
            }
        }
        None
    }

    /// Unkeyed edits belong to the frame they were made at: leaving it
    /// discards them, as one undoable step (Ctrl+Z brings them back).
    pub(super) fn go_to(&mut self, frame: u32) {
        let frame = frame.min(self.last_frame());
        if frame != self.playback.frame && !self.overrides().is_empty() {
            let at = self.playback.frame;
            let _ = self.history.edit::<()>(None, |s| {
                s.overrides.clear();
                Ok(format!("Discard unkeyed edits at frame {at}"))
            });
            self.history.seal();
            self.say(format!(
                "unkeyed edits at frame {at} discarded (Ctrl+Z brings them back)"
            ));
        }
        if frame != self.playback.frame {
            self.history.seal();
        }
        self.playback.frame = frame;
    }

    /// Moves by `n` frames, within the animation.
    pub(super) fn step(&mut self, n: i64) {
        let f = (self.playback.frame as i64 + n).clamp(0, self.last_frame() as i64);
        self.go_to(f as u32);
    }

    /// Play! or Stop. Playing from the last frame starts over (not while
    /// capturing); with "Capture to file" on, playing captures.
    pub(super) fn toggle_play(&mut self) {
        if self.playback.playing {
            self.stop();
            return;
        }
        if self.playback.frame >= self.last_frame() && !self.capture.enabled {
            self.go_to(0);
        }
        self.playback.playing = true;
        self.playback.carry = 0.0;
        self.capture.capturing = self.capture.enabled;
        self.capture.captured_current = false;
        if self.capture.capturing
            && let Err(e) = std::fs::create_dir_all(self.capture.target.folder())
        {
            self.stop();
            let dir = self.capture.target.folder().display();
            self.fail(format!("cannot capture into {dir}: {e}"));
        }
    }

    /// "Capture to file": unchecking it ends a capture under way.
    pub(super) fn set_capture(&mut self, on: bool) {
        self.capture.enabled = on;
        if !on {
            self.capture.capturing = false;
        }
    }

    /// Capture into folder `dir`; not while capturing (the frames so far
    /// went to the old target).
    pub(super) fn set_capture_dir(&mut self, dir: PathBuf) {
        if self.capture.capturing {
            self.say(STILL_CAPTURING);
        } else {
            self.capture.target = self.capture.target.in_folder(&dir);
        }
    }

    /// Capture to PNG frames or to a video file; not while capturing.
    pub(super) fn set_capture_to(&mut self, target: Target) {
        if self.capture.capturing {
            self.say(STILL_CAPTURING);
        } else {
            self.capture.target = target;
        }
    }

    /// The capture's output failed (the window says so): stop, and say why.
    pub(super) fn capture_failed(&mut self, why: &str) {
        self.stop();
        self.fail(format!("capture stopped: {why}"));
    }

    pub(super) fn stop(&mut self) {
        self.playback.playing = false;
        self.capture.capturing = false;
    }
}
