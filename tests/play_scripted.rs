//! Scripted runs of the window (`play ... --exit-after N`) that fail: each
//! exits non-zero with one line on stderr that says what failed, and writes
//! nothing. Runs under a display (CI runs the tests under xvfb-run).

mod support;

use std::process::Output;

fn play(args: &[&str]) -> Output {
    assert!(
        std::env::var_os("DISPLAY").is_some(),
        "the window tests need a display: run them under `xvfb-run -a cargo test`"
    );
    let mut all = vec![
        "play",
        "--validate",
        "--size",
        "320x200",
        "--exit-after",
        "3",
    ];
    all.extend_from_slice(args);
    support::inbetween(&all, &[])
}

/// Exits with status 1 and this one line on stderr.
fn assert_fails_with(o: &Output, line: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.trim_end(), line);
}

#[test]
fn a_failed_save_as_exits_non_zero_with_the_reason() {
    let dir = support::scratch("play_scripted", "save_as");
    let orbits = support::asset("orbits.json");
    // A folder, as the issue's `--save-as /some/dir/`, with and without the slash.
    let folder = format!("{}/", dir.display());
    for target in [folder.clone(), dir.display().to_string()] {
        let o = play(&["--open", &orbits, "--save-as", &target]);
        assert_fails_with(
            &o,
            &format!(
                "inbetween: --save-as: not saved: {target}: cannot save \
                 (the path names a folder, not a file)"
            ),
        );
    }
    // A folder that does not exist.
    let missing = dir.join("no/such/anim.json").display().to_string();
    let o = play(&["--open", &orbits, "--save-as", &missing]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with(&format!(
            "inbetween: --save-as: not saved: {missing}: cannot save (creating a temporary file: "
        )),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
}

/// A script that cannot open its file must not go on to save another
/// document (the one shown before) where it asked.
#[test]
fn a_failed_open_exits_non_zero_before_saving() {
    let dir = support::scratch("play_scripted", "open");
    let missing = dir.join("missing.json").display().to_string();
    let out = dir.join("out.json").display().to_string();
    let o = play(&["--open", &missing, "--save-as", &out]);
    assert_fails_with(
        &o,
        &format!(
            "inbetween: --open: not opened: {missing}: cannot read: No such file or directory \
             (os error 2)"
        ),
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
}

/// A lost device (injected: no driver loses one when asked, see
/// src/render/error.rs) ends the window at once with one line, never a
/// panic or a hang.
#[test]
fn a_lost_device_ends_the_window_with_one_line() {
    let o = support::inbetween(
        &["play", "--size", "320x200", "--exit-after", "50"],
        &[("INBETWEEN_FAULT", "DEVICE_LOST@submitting a window frame#5")],
    );
    assert_fails_with(
        &o,
        "inbetween: submitting a window frame: the Vulkan device was lost (the driver reset or \
         crashed); inbetween cannot go on with it",
    );
}
