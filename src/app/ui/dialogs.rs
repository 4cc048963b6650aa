//! The panel's file dialogs: File > Open and Save As (and the capture
//! folder) in one, File > Export glTF… and File > Import… each in their
//! own for their own file types; what was picked becomes a command.

use std::path::PathBuf;

use egui_file_dialog::{DialogState, FileDialog};

use crate::app::editor::{Answer, Command, Editor};

/// The files File > Import… reads (and File > Open also opens).
const MODELS: &str = "Models and motion to import (*.gltf, *.glb, *.obj, *.bvh)";
use crate::formats::open::IMPORTED_EXTENSIONS as MODEL_EXTENSIONS;

/// What a file dialog was opened for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Purpose {
    Open,
    /// File > Import…: a glTF, OBJ or BVH file, opened as a new document.
    Import,
    SaveAs,
    CaptureDir,
    ExportGltf,
}

/// The dialogs, and what the open one is for.
pub(super) struct Dialogs {
    /// Keyframe files (and models) to open or save, and the capture folder.
    files: FileDialog,
    /// File > Export glTF…: its own dialog, for its own file types.
    export: FileDialog,
    /// File > Import…: the models it reads.
    import: FileDialog,
    purpose: Option<Purpose>,
}

impl Default for Dialogs {
    fn default() -> Self {
        Dialogs {
            files: FileDialog::new()
                .add_file_filter_extensions("Keyframe files (*.json)", vec!["json"])
                .add_file_filter_extensions(MODELS, MODEL_EXTENSIONS.to_vec())
                .default_file_filter("Keyframe files (*.json)")
                .add_save_extension("Keyframe file", "json")
                .default_save_extension("Keyframe file")
                .default_file_name("Untitled.json")
                .default_size([640.0, 420.0]),
            import: FileDialog::new()
                .add_file_filter_extensions(MODELS, MODEL_EXTENSIONS.to_vec())
                .default_file_filter(MODELS)
                .default_size([640.0, 420.0]),
            export: FileDialog::new()
                .add_save_extension("glTF binary", "glb")
                .add_save_extension("glTF JSON", "gltf")
                .default_save_extension("glTF binary")
                .default_file_name("Untitled.glb")
                .default_size([640.0, 420.0]),
            purpose: None,
        }
    }
}

impl Dialogs {
    /// A dialog is up (the keyboard is its).
    pub fn any_open(&self) -> bool {
        [&self.files, &self.export, &self.import]
            .iter()
            .any(|d| *d.state() == DialogState::Open)
    }

    pub fn open(&mut self, purpose: Purpose) {
        self.purpose = Some(purpose);
        match purpose {
            Purpose::Open => self.files.pick_file(),
            Purpose::SaveAs => self.files.save_file(),
            Purpose::CaptureDir => self.files.pick_directory(),
            Purpose::ExportGltf => self.export.save_file(),
            Purpose::Import => self.import.pick_file(),
        }
    }

    /// Draws the open dialog; what was picked, as a command. A Save As
    /// closed without a file, asked for by the unsaved-changes question,
    /// brings the question back.
    pub fn update(&mut self, ctx: &egui::Context, editor: &Editor, out: &mut Vec<Command>) {
        self.files.update(ctx);
        self.export.update(ctx);
        self.import.update(ctx);
        if let Some(path) = self.import.take_picked() {
            self.purpose = None;
            out.push(Command::Open(path));
        }
        if let Some(path) = self.export.take_picked() {
            self.purpose = None;
            out.push(Command::ExportGltf(with_gltf(path)));
        }
        if let Some(path) = self.files.take_picked() {
            match self.purpose.take() {
                Some(Purpose::Open) => out.push(Command::Open(path)),
                Some(Purpose::SaveAs) => out.push(Command::SaveAs(with_json(path))),
                Some(Purpose::CaptureDir) => out.push(Command::SetCaptureDir(path)),
                Some(Purpose::ExportGltf | Purpose::Import) | None => {}
            }
        }
        if self.purpose == Some(Purpose::SaveAs) && *self.files.state() == DialogState::Cancelled {
            self.purpose = None;
            if editor.prompts().choosing_path {
                out.push(Command::Answer(Answer::NoPath));
            }
        }
    }
}

/// A glTF export's path: .glb unless it says .gltf or .glb.
fn with_gltf(path: PathBuf) -> PathBuf {
    match crate::formats::gltf::Format::of(&path) {
        Some(_) => path,
        None => path.with_extension("glb"),
    }
}

fn with_json(path: PathBuf) -> PathBuf {
    if path.extension().is_none() {
        path.with_extension("json")
    } else {
        path
    }
}
