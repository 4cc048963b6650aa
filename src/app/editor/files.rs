//! The document's file: New, Open, Save, Save As, Export glTF and Quit,
//! and the question about unsaved changes that New, Open and Quit ask
//! first (answered Save, Discard or Cancel).

use std::path::{Path, PathBuf};

use super::{Answer, Edit, Editor, Pending};
use crate::anim::Document;
use crate::formats::{keyframe, open};

impl Editor {
    /// File > New: a scene of one cube; asks first when there is unsaved work.
    pub(super) fn file_new(&mut self) {
        if self.has_unsaved_work() {
            self.prompts.pending = Some(Pending::New);
        } else {
            self.continue_with(Pending::New);
        }
    }

    /// File > Open: asks first when there is unsaved work.
    pub(super) fn file_open(&mut self, path: PathBuf) {
        if self.has_unsaved_work() {
            self.prompts.pending = Some(Pending::Open(path));
        } else {
            self.open(&path);
        }
    }

    /// File > Save: to the document's file, which it must have.
    pub(super) fn file_save(&mut self) {
        match self.path.clone() {
            Some(p) => {
                let _ = self.save_to(&p);
            }
            None => self.fail("no file yet: use File > Save As"),
        }
    }

    pub(super) fn export_gltf(&mut self, path: &Path) {
        match crate::formats::gltf::save(self.doc(), path, self.playback.mode) {
            Ok(()) => self.say(format!("exported {}", path.display())),
            Err(e) => self.fail(format!("not exported: {e}")),
        }
    }

    /// Quits, or asks first when there are unsaved changes.
    pub(super) fn quit(&mut self) {
        if self.has_unsaved_work() {
            self.prompts.pending = Some(Pending::Quit);
        } else {
            self.prompts.quit = true;
        }
    }

    pub(super) fn answer(&mut self, answer: Answer) {
        let Some(pending) = self.prompts.pending.clone() else {
            return;
        };
        self.prompts.choosing_path = false;
        match answer {
            Answer::Cancel => self.prompts.pending = None,
            Answer::Discard => {
                self.prompts.pending = None;
                self.continue_with(pending);
            }
            // Saved: go on. An unkeyed pose is keyed first (the button says
            // so), or the save would not hold it. Without a file the window
            // asks where (Save As), and the pending action goes on after that
            // save; closing that dialog brings the question back.
            Answer::Save => {
                if self.has_unkeyed() {
                    self.edit(Edit::KeyframeIt);
                    self.history.seal();
                    if self.has_unkeyed() {
                        return; // not keyed: the message says why
                    }
                }
                match self.path.clone() {
                    Some(p) => {
                        let _ = self.save_to(&p);
                    }
                    None => {
                        self.prompts.choosing_path = true;
                        self.say("choose where to save it");
                    }
                }
            }
            Answer::NoPath => {}
        }
    }

    pub(super) fn continue_with(&mut self, pending: Pending) {
        match pending {
            Pending::Quit => self.prompts.quit = true,
            Pending::Open(p) => self.open(&p),
            Pending::New => {
                let was_armed = self.replace(Document::new_scene(), None);
                self.unnamed = "untitled";
                self.say(if was_armed {
                    "new document (Capture to file is off again)"
                } else {
                    "new document"
                });
            }
        }
    }

    /// Puts `doc` in place of the document, keeping the session's settings
    /// (interpolation, looping, auto-key, tool, axes, capture target).
    /// Capture is disarmed: the next Play must not write the new scene over
    /// the old one's frames. Returns whether it was armed.
    fn replace(&mut self, doc: Document, path: Option<PathBuf>) -> bool {
        let aspect = self.view.aspect;
        let (mode, looping, auto_key) = (
            self.playback.mode,
            self.playback.looping,
            self.playback.auto_key,
        );
        let (tool, space) = (self.view.tool, self.view.space);
        let target = self.capture.target.clone();
        let was_armed = self.capture.enabled;
        let shaders = std::mem::take(&mut self.shaders);
        *self = Editor::new(doc, path, aspect);
        self.shaders = shaders;
        self.playback.mode = mode;
        self.playback.looping = looping;
        self.playback.auto_key = auto_key;
        self.view.tool = tool;
        self.view.space = space;
        self.capture.target = target;
        was_armed
    }

    /// Replaces the document, or keeps everything as it was and says why not.
    pub(super) fn open(&mut self, path: &Path) {
        match open::open_in(path, &self.shaders) {
            Ok(opened) => {
                let doc = opened.document;
                // An import is saved beside its source, never over it.
                let save_path = match opened.kind {
                    open::Kind::Keyframes => path.to_path_buf(),
                    open::Kind::Imported => open::keyframe_path(path),
                };
                let was_armed = self.replace(doc, Some(save_path.clone()));
                let mut said = match opened.kind {
                    open::Kind::Keyframes => format!("opened {}", path.display()),
                    open::Kind::Imported => format!(
                        "imported {} (Save writes {}){}",
                        path.display(),
                        save_path.display(),
                        match opened.warnings.len() {
                            0 => String::new(),
                            n => format!("; {n} warnings: {}", opened.warnings.join("; ")),
                        }
                    ),
                };
                if was_armed {
                    said.push_str(" (Capture to file is off again)");
                }
                self.say(said);
            }
            Err(e) => self.fail(format!("not opened: {e}")),
        }
    }

    /// Saves as File > Save As does, and says how it went; a scripted run
    /// also gets the error, to fail with.
    pub fn save_to(&mut self, path: &Path) -> Result<(), keyframe::FileError> {
        match keyframe::save_in(self.doc(), path, &self.shaders) {
            Ok(()) => {
                self.path = Some(path.to_path_buf());
                self.history.mark_saved();
                self.prompts.choosing_path = false;
                self.say(format!("saved {}", path.display()));
                if let Some(pending) = self.prompts.pending.take() {
                    self.continue_with(pending);
                }
                Ok(())
            }
            Err(e) => {
                self.prompts.choosing_path = false;
                self.fail(format!("not saved: {e}"));
                Err(e)
            }
        }
    }
}
