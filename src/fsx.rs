//! Writing files so that a failure never leaves a half-written file behind.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};

/// Writes `path` through `write`, into a temporary file in the same folder
/// that is synced and then renamed over `path`. On any failure the temporary
/// file is removed and `path` is left as it was. The error says which step
/// failed ("creating a temporary file: ...", "writing: ...").
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> io::Result<()> {
    fn step(what: &'static str) -> impl Fn(io::Error) -> io::Error {
        move |e| io::Error::new(e.kind(), format!("{what}: {e}"))
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp_name = OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = File::create(&tmp).map_err(step("creating a temporary file"))?;
        write(&mut f).map_err(step("writing"))?;
        f.sync_all().map_err(step("syncing"))?;
        drop(f);
        fs::rename(&tmp, path).map_err(step("renaming the temporary file"))?;
        // Make the rename itself durable; not every filesystem lets us open a folder.
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
