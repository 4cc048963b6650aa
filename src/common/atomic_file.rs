//! Files written so that a failure never leaves a half-written file
//! behind, and read whole within a size limit.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io;
use std::os::unix::fs::MetadataExt as _;
use std::path::{Path, PathBuf};

/// Symbolic links followed before giving up, as Linux does (ELOOP).
const MAX_LINKS: usize = 40;

/// Writes `path` through `write`, into a temporary file in the same folder
/// that is synced and then renamed over `path`. On any failure the temporary
/// file is removed and `path` is left as it was. The error says which step
/// failed ("creating a temporary file: ...", "writing: ...").
///
/// As text editors do: when `path` is a symbolic link, the file it points to
/// is replaced and the link stays; a file that is replaced keeps its
/// permissions (and, where allowed, its owner and group).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> io::Result<()> {
    fn step(what: &'static str) -> impl Fn(io::Error) -> io::Error {
        move |e| io::Error::new(e.kind(), format!("{what}: {e}"))
    }
    if path.as_os_str().as_encoded_bytes().ends_with(b"/") {
        return Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "the path names a folder, not a file",
        ));
    }
    let path = &link_target(path).map_err(step("following the symbolic link"))?;
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    let old = match fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                "the path names a folder, not a file",
            ));
        }
        Ok(m) => Some(m),
        Err(_) => None,
    };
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
        if let Some(old) = &old {
            // Owner first: changing it may clear set-id bits, which the mode then restores.
            // Only root may give a file away, so for others this keeps what it can.
            let _ = std::os::unix::fs::fchown(&f, Some(old.uid()), Some(old.gid()));
            f.set_permissions(old.permissions())
                .map_err(step("keeping the file's permissions"))?;
        }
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

/// Reads the whole of `path` if it holds at most `limit` bytes; otherwise
/// `Ok(Err(size))` with the size it claims or, for a file that grows while
/// read or whose size is not known ahead (a pipe, /proc), the bytes it gave
/// before reading stopped, which is more than `limit`.
pub fn read_limited(path: &Path, limit: u64) -> io::Result<Result<Vec<u8>, u64>> {
    use std::io::Read as _;
    let file = File::open(path)?;
    let size = file.metadata()?.len();
    if size > limit {
        return Ok(Err(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Ok(Err(bytes.len() as u64));
    }
    Ok(Ok(bytes))
}

/// The path a chain of symbolic links at `path` ends at (`path` itself when
/// it is no link). The last link may point at nothing yet: that is where the
/// file is created, as `cat > link` would. A relative target is relative to
/// the folder of the link that names it.
fn link_target(path: &Path) -> io::Result<PathBuf> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&at)?;
                at = match at.parent() {
                    Some(dir) => dir.join(target),
                    None => target,
                };
            }
            _ => return Ok(at),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("more than {MAX_LINKS} links in a chain (a loop?)"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::{PermissionsExt as _, symlink};

    /// A fresh, empty folder for one test, removed when the test passes.
    struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            if !std::thread::panicking() {
                let _ = fs::remove_dir_all(&self.0);
            }
        }
    }

    fn scratch(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!(
            "inbetween-atomic-file-{}-{name}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn write(path: &Path, text: &str) -> io::Result<()> {
        write_atomically(path, |f| io::Write::write_all(f, text.as_bytes()))
    }

    fn mode(path: &Path) -> u32 {
        fs::metadata(path).unwrap().permissions().mode() & 0o7777
    }

    /// The folder's entries, sorted: no temporary file may stay behind.
    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_new_file_is_written_whole() {
        let dir = scratch("new");
        let path = dir.join("a.json");
        write(&path, "hello").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "hello");
        assert_eq!(entries(&dir), ["a.json"]);
    }

    #[test]
    fn a_replaced_file_keeps_its_mode() {
        let dir = scratch("mode");
        for m in [0o600, 0o640, 0o755, 0o444] {
            let path = dir.join(format!("f{m:o}"));
            fs::write(&path, "old").unwrap();
            fs::set_permissions(&path, fs::Permissions::from_mode(m)).unwrap();
            write(&path, "new").unwrap();
            assert_eq!(fs::read_to_string(&path).unwrap(), "new");
            assert_eq!(mode(&path), m, "{m:o}");
        }
        assert_eq!(entries(&dir).len(), 4);
    }

    #[test]
    fn a_replaced_file_keeps_its_owner_and_group() {
        let dir = scratch("owner");
        let path = dir.join("f");
        fs::write(&path, "old").unwrap();
        let before = fs::metadata(&path).unwrap();
        // As root, give the file to someone else first, to see it kept.
        let _ = std::os::unix::fs::chown(&path, Some(12345), Some(12346));
        let owner = fs::metadata(&path).unwrap();
        write(&path, "new").unwrap();
        let after = fs::metadata(&path).unwrap();
        assert_eq!((after.uid(), after.gid()), (owner.uid(), owner.gid()));
        assert_ne!(
            after.ino(),
            before.ino(),
            "replaced, not rewritten in place"
        );
    }

    #[test]
    fn saving_through_a_symlink_writes_its_target_and_keeps_the_link() {
        let dir = scratch("symlink");
        fs::create_dir(dir.join("real")).unwrap();
        let target = dir.join("real/anim.json");
        fs::write(&target, "old").unwrap();
        fs::set_permissions(&target, fs::Permissions::from_mode(0o600)).unwrap();
        // A relative link, and a link to that link.
        symlink("real/anim.json", dir.join("link.json")).unwrap();
        symlink(dir.join("link.json"), dir.join("link2.json")).unwrap();
        write(&dir.join("link2.json"), "new").unwrap();
        for link in ["link.json", "link2.json"] {
            let m = fs::symlink_metadata(dir.join(link)).unwrap();
            assert!(m.file_type().is_symlink(), "{link} is still a link");
        }
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(mode(&target), 0o600);
        assert_eq!(entries(&dir), ["link.json", "link2.json", "real"]);
        assert_eq!(entries(&dir.join("real")), ["anim.json"]);
    }

    #[test]
    fn a_dangling_symlink_gets_its_target_created() {
        let dir = scratch("dangling");
        symlink("made.json", dir.join("link.json")).unwrap();
        write(&dir.join("link.json"), "new").unwrap();
        assert!(
            fs::symlink_metadata(dir.join("link.json"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(dir.join("made.json")).unwrap(), "new");
    }

    #[test]
    fn a_symlink_loop_is_an_error_that_changes_nothing() {
        let dir = scratch("loop");
        symlink("b", dir.join("a")).unwrap();
        symlink("a", dir.join("b")).unwrap();
        let e = write(&dir.join("a"), "new").unwrap_err();
        assert_eq!(
            e.to_string(),
            "following the symbolic link: more than 40 links in a chain (a loop?)"
        );
        assert_eq!(entries(&dir), ["a", "b"]);
    }

    #[test]
    fn a_folder_is_refused_by_name() {
        let dir = scratch("folder");
        fs::create_dir(dir.join("sub")).unwrap();
        for path in [dir.join("sub"), dir.join("sub/"), dir.join("nothing/")] {
            let e = write(&path, "x").unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::IsADirectory, "{}", path.display());
            assert_eq!(e.to_string(), "the path names a folder, not a file");
        }
        assert_eq!(entries(&dir), ["sub"]);
        assert!(entries(&dir.join("sub")).is_empty());
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_says_which_step_failed() {
        let dir = scratch("failed");
        let path = dir.join("f");
        fs::write(&path, "old").unwrap();
        let e = write_atomically(&path, |f| {
            io::Write::write_all(f, b"half")?;
            Err(io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "writing: disk on fire");
        assert_eq!(e.kind(), io::ErrorKind::Other);
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(&dir), ["f"]);
        let e = write(&dir.join("no/such/f"), "x").unwrap_err();
        assert!(
            e.to_string().starts_with("creating a temporary file: "),
            "{e}"
        );
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
    }

    #[test]
    fn a_file_is_read_whole_up_to_the_limit_and_refused_past_it() {
        let dir = scratch("limited");
        let path = dir.join("ten");
        fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_limited(&path, 10).unwrap(), Ok(b"0123456789".to_vec()));
        assert_eq!(read_limited(&path, 9).unwrap(), Err(10));
        let e = read_limited(&dir.join("none"), 10).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
    }

    /// A file whose size is not known ahead (procfs says 0) is refused by
    /// what it gives: one byte past the limit is read, no more.
    #[test]
    fn a_file_without_a_known_size_is_refused_by_what_it_gives() {
        let path = Path::new("/proc/self/status");
        assert_eq!(fs::metadata(path).unwrap().len(), 0);
        assert_eq!(read_limited(path, 16).unwrap(), Err(17));
        let all = read_limited(path, 1 << 20).unwrap().unwrap();
        assert!(
            all.starts_with(b"Name:"),
            "{}",
            String::from_utf8_lossy(&all)
        );
    }
}
