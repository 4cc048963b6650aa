//! Saving: atomic (a failed save leaves the old file and no temporary),
//! through symbolic links with the mode kept, and refused for a hierarchy
//! too deep to load again.

use std::fs;
use std::io::Write;

use inbetween::anim::Document;
use inbetween::anim::{Scene, Timeline, Transform};
use inbetween::formats::keyframe;

use super::{GOOD, parse, scratch};

#[test]
fn a_failed_save_leaves_the_old_file_and_no_temporary() {
    let dir = scratch("failed_save");
    let path = dir.join("anim.json");
    fs::write(&path, GOOD).unwrap();
    // The writer fails halfway through.
    let e = keyframe::atomic_write(&path, |f| {
        f.write_all(b"{ \"format\": \"inbet")?;
        Err(std::io::Error::other("disk on fire"))
    })
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        format!("{}: cannot save (writing: disk on fire)", path.display())
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), GOOD);
    assert_eq!(
        fs::read_dir(&dir).unwrap().count(),
        1,
        "temporary file left behind"
    );

    // The temporary file cannot be created (a folder is in its way).
    let blocker = dir.join(format!(".anim.json.tmp-{}", std::process::id()));
    fs::create_dir(&blocker).unwrap();
    let a = parse(GOOD).unwrap();
    let e = keyframe::save(&a, &path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}: cannot save (creating a temporary file: ",
            path.display()
        )),
        "{e}"
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), GOOD);
    fs::remove_dir(&blocker).unwrap();

    // A folder that does not exist.
    let missing = dir.join("no/such/dir/anim.json");
    let e = keyframe::save(&a, &missing).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: cannot save (creating a temporary file: No such file or directory (os error 2))",
            missing.display()
        )
    );

    // And a save that works replaces the file.
    keyframe::save(&a, &path).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), a);
}

/// A chain of `n` nodes, each the child of the one before, without meshes.
fn chain_document(n: usize) -> Document {
    let mut scene = Scene::new();
    for i in 0..n {
        scene.add(&format!("n{i}"), i.checked_sub(1), None).unwrap();
    }
    Document::from(Timeline::new(scene, vec![Transform::default(); n]).unwrap())
}

/// The editor can build a hierarchy deeper than a file holds; saving it is
/// refused with the reason, since the file would not load again.
#[test]
fn saving_a_hierarchy_too_deep_to_load_is_refused() {
    let dir = scratch("too_deep");
    let path = dir.join("deep.json");
    keyframe::save(&chain_document(63), &path).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), chain_document(63));
    let e = keyframe::save(&chain_document(64), &path).unwrap_err();
    assert!(
        matches!(e.problem, keyframe::Problem::TooDeepToSave(129)),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        format!(
            "{}: the hierarchy nests 129 levels of JSON deep, more than the 127 a keyframe \
             file may hold (the file would not load again); flatten the deepest chain of nodes",
            path.display()
        )
    );
    assert_eq!(
        keyframe::load(&path).unwrap(),
        chain_document(63),
        "untouched"
    );
}

/// Saving as an editor does: a 0600 file stays 0600, and saving to a
/// symbolic link writes the file it points to.
#[test]
fn saving_keeps_the_mode_and_writes_through_symlinks() {
    use std::os::unix::fs::{PermissionsExt as _, symlink};
    let dir = scratch("mode_and_links");
    let a = parse(GOOD).unwrap();
    let real = dir.join("real.json");
    fs::write(&real, "old").unwrap();
    fs::set_permissions(&real, fs::Permissions::from_mode(0o600)).unwrap();
    symlink("real.json", dir.join("link.json")).unwrap();
    keyframe::save(&a, &dir.join("link.json")).unwrap();
    let link = fs::symlink_metadata(dir.join("link.json")).unwrap();
    assert!(link.file_type().is_symlink());
    assert_eq!(keyframe::load(&real).unwrap(), a);
    assert_eq!(
        fs::metadata(&real).unwrap().permissions().mode() & 0o777,
        0o600
    );
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 2, "no temporary left");
    // A folder is refused by name, and nothing changes.
    let e = keyframe::save(&a, &dir).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: cannot save (the path names a folder, not a file)",
            dir.display()
        )
    );
}
