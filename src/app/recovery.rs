//! When the session ends without the user's say: the window destroyed from
//! outside (`xdotool windowclose`), the X connection broken (`xdotool
//! windowkill`, the server gone), the GPU lost. Unsaved changes then go to a
//! recovery file beside the document ([`recovery_path`]), written
//! atomically, and the program ends with one line that says where.
//!
//! Two things stand in the way, and this module deals with both:
//! - winit's X11 backend unwraps X's replies, so asking about a window that
//!   is gone panics (`GetGeometry` in `inner_size`, which egui-winit calls
//!   every frame). [`guard`] runs a step of the event loop, and tells such a
//!   panic from a bug by asking X again afterwards.
//! - Xlib ends the process (exit 1, "X connection ... broken") when the
//!   connection breaks inside one of its calls, which winit makes while it
//!   waits for events. [`on_x_connection_lost`] installs an I/O error handler
//!   that keeps the unsaved changes [`remember`]ed last and says so first.

use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

use crate::anim::Document;
use crate::common::material::ShaderRegistry;
use crate::formats::keyframe::{self, FileError};

/// Recovery files tried for one document before giving up.
const MAX_RECOVERY_FILES: usize = 1000;

/// Where the unsaved changes of the document at `doc_path` go: beside it,
/// `anim.recovered.json` for `anim.json`; for a document never saved (the
/// embedded demo), `untitled.recovered.json` in the current folder. An
/// existing recovery file is never replaced: the first of
/// `anim.recovered-2.json`, `-3`, ... that does not exist is taken.
pub fn recovery_path(doc_path: Option<&Path>) -> Option<PathBuf> {
    let (dir, stem) = match doc_path {
        Some(p) => (
            p.parent().map(Path::to_path_buf).unwrap_or_default(),
            p.file_stem()
                .map_or("untitled".into(), |s| s.to_string_lossy().into_owned()),
        ),
        None => (PathBuf::new(), "untitled".to_string()),
    };
    (1..=MAX_RECOVERY_FILES)
        .map(|i| match i {
            1 => dir.join(format!("{stem}.recovered.json")),
            i => dir.join(format!("{stem}.recovered-{i}.json")),
        })
        .find(|p| std::fs::symlink_metadata(p).is_err())
}

/// Writes `doc` to its recovery file and says, for the closing line, where:
/// "unsaved changes kept in P (open it, check it, and save it over F)".
pub fn keep(doc: &Document, doc_path: Option<&Path>, tables: &ShaderRegistry) -> String {
    let Some(path) = recovery_path(doc_path) else {
        return format!(
            "unsaved changes could not be kept: {MAX_RECOVERY_FILES} recovery files are in the way"
        );
    };
    match keyframe::save_in(doc, &path, tables) {
        Ok(()) => {
            let over =
                doc_path.map_or("where you want it".to_string(), |p| p.display().to_string());
            format!(
                "unsaved changes kept in {} (open it, check it, and save it as {over})",
                path.display()
            )
        }
        Err(FileError { problem, .. }) => {
            format!(
                "unsaved changes could not be kept in {}: {problem}",
                path.display()
            )
        }
    }
}

/// The last unsaved document, with where it was loaded from, for the X I/O
/// error handler (which cannot reach the editor); None when nothing is unsaved.
type Pending = Option<(u64, Document, Option<PathBuf>, ShaderRegistry)>;
static PENDING: Mutex<Pending> = Mutex::new(None);
/// The session's closing line once it is decided, so that the handler,
/// should Xlib fail after that (closing a broken connection), prints it and
/// nothing else.
static CLOSING: Mutex<Option<String>> = Mutex::new(None);

/// Notes the document for the I/O error handler: `id` changes whenever the
/// document does, so this clones it (cheaply: its parts are shared) only then.
pub fn remember(
    id: u64,
    dirty: bool,
    doc: &Document,
    path: Option<&Path>,
    tables: &ShaderRegistry,
) {
    let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    match (&*pending, dirty) {
        (Some((seen, .., kept)), true) if *seen == id && kept == tables => {}
        (_, true) => {
            *pending = Some((id, doc.clone(), path.map(Path::to_path_buf), tables.clone()))
        }
        (_, false) => *pending = None,
    }
}

/// Records the session's closing line (see [`CLOSING`]).
pub fn closing(line: &str) {
    *CLOSING.lock().unwrap_or_else(|e| e.into_inner()) = Some(line.to_string());
}

/// Makes a broken X connection end the program as a lost window does: Xlib
/// calls this handler, then exits; we keep the unsaved changes and say so
/// first. Without libX11 (Wayland) there is nothing to do.
pub fn on_x_connection_lost() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if let Ok(xlib) = x11_dl::xlib::Xlib::open() {
            // SAFETY: a plain setter; the handler is a function of ours that
            // lives as long as the program.
            unsafe { (xlib.XSetIOErrorHandler)(Some(x_io_error)) };
        }
    });
}

/// Whether `question` finds the window gone: it panics (held back) or says so.
fn asks_gone(question: impl FnOnce() -> bool) -> bool {
    hold_panics_in_guard();
    let was = GUARDED.replace(true);
    let gone = panic::catch_unwind(AssertUnwindSafe(question)).unwrap_or(true);
    GUARDED.set(was);
    HELD.take();
    gone
}

/// Whether the window is gone (see [`probe`]): for a failure that may have
/// been its going, such as a lost surface.
pub fn window_gone(window: &winit::window::Window) -> bool {
    asks_gone(|| probe(window))
}

/// Asks the window whether it is still there, for [`guard`]'s second
/// question. A broken X connection does not come back from here: the round
/// trip ends the program through the I/O error handler, with the
/// connection's closing line. A window destroyed from outside makes winit
/// panic on asking its size. An answer means it is there.
pub fn probe(window: &winit::window::Window) -> bool {
    use raw_window_handle::{HasDisplayHandle as _, RawDisplayHandle};
    if let Ok(handle) = window.display_handle()
        && let RawDisplayHandle::Xlib(x) = handle.as_raw()
        && let Some(display) = x.display
        && let Ok(xlib) = x11_dl::xlib::Xlib::open()
    {
        // SAFETY: winit's display, open for as long as the window it made.
        unsafe { (xlib.XSync)(display.as_ptr().cast(), 0) };
    }
    let _ = window.inner_size();
    false
}

unsafe extern "C" fn x_io_error(_display: *mut x11_dl::xlib::Display) -> std::os::raw::c_int {
    // try_lock: this runs inside an Xlib call on the main thread, which
    // holds neither lock across one; never wait here.
    let closing = CLOSING.try_lock().ok().and_then(|c| c.clone());
    let line = closing.unwrap_or_else(|| {
        let kept = match PENDING.try_lock().ok().and_then(|p| p.clone()) {
            Some((_, doc, path, tables)) => keep(&doc, path.as_deref(), &tables),
            None => "nothing was unsaved".to_string(),
        };
        format!("{}; {kept}", WHY_CONNECTION)
    });
    eprintln!("inbetween: {line}");
    std::process::exit(1)
}

/// Why the session ended, for the closing line.
pub const WHY_WINDOW: &str = "the window was destroyed from outside (without a request to close)";
pub const WHY_CONNECTION: &str =
    "the connection to the X server broke (this client was killed, or the server went away)";

thread_local! {
    /// Set while [`guard`] runs a step (and its probe).
    static GUARDED: Cell<bool> = const { Cell::new(false) };
    /// The message of a panic while guarded, held back until we know
    /// whether it was the window going away.
    static HELD: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs (once) a panic hook that holds back the message of a panic
/// inside [`guard`] and hands every other to the hook that was there.
fn hold_panics_in_guard() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if GUARDED.get() {
                let trace = std::backtrace::Backtrace::capture();
                HELD.set(Some(format!("{info}\n{trace}")));
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `step`. When it panics and `window_gone()` then says the window is
/// gone (it panics too, or answers true), returns false: the panic was winit
/// finding the window gone. Any other panic is printed and goes on unwinding.
pub fn guard(step: impl FnOnce(), window_gone: impl FnOnce() -> bool) -> bool {
    hold_panics_in_guard();
    GUARDED.set(true);
    let result = panic::catch_unwind(AssertUnwindSafe(step));
    let message = HELD.take();
    let gone = result.is_err() && asks_gone(window_gone);
    GUARDED.set(false);
    match result {
        Ok(()) => true,
        Err(_) if gone => false,
        Err(payload) => {
            if let Some(message) = message {
                eprintln!("{message}");
            }
            panic::resume_unwind(payload)
        }
    }
}

/// The text of a panic payload (for tests).
#[cfg(test)]
fn text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovery_files_sit_beside_the_document_and_never_replace_one() {
        let dir = std::env::temp_dir().join(format!("inbetween-lost-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let doc = dir.join("anim.json");
        assert_eq!(
            recovery_path(Some(&doc)),
            Some(dir.join("anim.recovered.json"))
        );
        std::fs::write(dir.join("anim.recovered.json"), "older").unwrap();
        assert_eq!(
            recovery_path(Some(&doc)),
            Some(dir.join("anim.recovered-2.json"))
        );
        std::fs::write(dir.join("anim.recovered-2.json"), "older").unwrap();
        assert_eq!(
            recovery_path(Some(&doc)),
            Some(dir.join("anim.recovered-3.json"))
        );
        assert_eq!(
            recovery_path(None),
            Some(PathBuf::from("untitled.recovered.json"))
        );
        assert_eq!(
            recovery_path(Some(Path::new("anim.json"))),
            Some(PathBuf::from("anim.recovered.json"))
        );

        let d = crate::generate::grid(&crate::generate::Spec {
            nodes: 3,
            keys: 2,
            ..Default::default()
        });
        let said = keep(&d, Some(&doc), ShaderRegistry::builtin());
        let kept = dir.join("anim.recovered-3.json");
        assert_eq!(
            said,
            format!(
                "unsaved changes kept in {} (open it, check it, and save it as {})",
                kept.display(),
                doc.display()
            )
        );
        assert_eq!(keyframe::load(&kept).unwrap(), d);
        assert_eq!(
            std::fs::read_to_string(dir.join("anim.recovered.json")).unwrap(),
            "older"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_recovery_that_cannot_be_written_says_why() {
        let d = crate::generate::grid(&crate::generate::Spec {
            nodes: 1,
            keys: 1,
            ..Default::default()
        });
        let said = keep(
            &d,
            Some(Path::new("/nonexistent-dir/anim.json")),
            ShaderRegistry::builtin(),
        );
        assert!(
            said.starts_with(
                "unsaved changes could not be kept in /nonexistent-dir/anim.recovered.json: \
                 cannot save (creating a temporary file: "
            ),
            "{said}"
        );
    }

    #[test]
    fn guard_tells_a_window_gone_from_a_bug() {
        // The step panics and the window is gone: the session ends, quietly.
        assert!(!guard(|| panic!("GetGeometry failed"), || true));
        // The probe itself panics (winit again): gone.
        assert!(!guard(|| panic!("GetGeometry failed"), || panic!("again")));
        // No panic: go on.
        assert!(guard(|| {}, || unreachable!("not asked")));
        // The window is there: a bug, which goes on unwinding as it was.
        let bug = panic::catch_unwind(|| guard(|| panic!("a real bug"), || false)).unwrap_err();
        assert_eq!(text(&*bug), "a real bug");
        // And panics outside a guard are untouched by the hook.
        let outside = panic::catch_unwind(|| panic!("outside")).unwrap_err();
        assert_eq!(text(&*outside), "outside");
    }

    #[test]
    fn remember_keeps_the_last_unsaved_document_only() {
        let d = crate::generate::grid(&crate::generate::Spec {
            nodes: 2,
            keys: 1,
            ..Default::default()
        });
        let held = || PENDING.lock().unwrap().as_ref().map(|(id, ..)| *id);
        remember(7, true, &d, None, ShaderRegistry::builtin());
        assert_eq!(held(), Some(7));
        remember(
            8,
            true,
            &d,
            Some(Path::new("a.json")),
            ShaderRegistry::builtin(),
        );
        assert_eq!(held(), Some(8));
        remember(8, false, &d, None, ShaderRegistry::builtin());
        assert_eq!(held(), None);
    }
}
