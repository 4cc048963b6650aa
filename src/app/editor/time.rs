//! Time: playing, the current frame, capture of played frames.

use super::Editor;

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

    pub(super) fn stop(&mut self) {
        self.playback.playing = false;
        self.capture.capturing = false;
    }
}
