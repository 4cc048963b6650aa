//! The render farm: shard arithmetic and the scheduler's environment, shards
//! rendered as processes and stitched, resuming a killed run, and stitch's
//! list of missing frames. Vulkan runs are on lavapipe with --validate.

mod support;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use inbetween::cli::shard::{Shard, ShardError, choose};
use support::{asset, inbetween};

fn scratch(name: &str) -> PathBuf {
    support::scratch("farm", name)
}

// ---- arithmetic and environment ---------------------------------------------

#[test]
fn shards_are_contiguous_balanced_and_cover_every_frame_once() {
    for first in [0u32, 7] {
        for frames in [1u32, 2, 5, 150, 10_000] {
            let last = first + frames - 1;
            for count in [1u32, 2, 3, 4, 7, 8, 100] {
                let slices: Vec<Option<(u32, u32)>> = (0..count)
                    .map(|k| Shard::new(k, count).unwrap().slice(first, last))
                    .collect();
                let mut next = first;
                let (mut small, mut big) = (u32::MAX, 0);
                for s in &slices {
                    let len = match s {
                        Some((a, b)) => {
                            assert_eq!(*a, next, "{frames} frames in {count}: {slices:?}");
                            next = b + 1;
                            b - a + 1
                        }
                        None => 0,
                    };
                    small = small.min(len);
                    big = big.max(len);
                }
                assert_eq!(next, last + 1, "{frames} frames in {count}: {slices:?}");
                assert!(big - small <= 1, "{frames} frames in {count}: {slices:?}");
            }
        }
    }
    // The README's example: 10,000 frames on 8 tasks, 1,250 each.
    assert_eq!(Shard::new(3, 8).unwrap().slice(0, 9999), Some((3750, 4999)));
    // 150 in 4: floor(k * 150 / 4) = 0, 37, 75, 112.
    let four: Vec<_> = (0..4)
        .map(|k| Shard::new(k, 4).unwrap().slice(0, 149))
        .collect();
    assert_eq!(
        four,
        [
            Some((0, 36)),
            Some((37, 74)),
            Some((75, 111)),
            Some((112, 149))
        ]
    );
    // More shards than frames: some have none.
    assert_eq!(Shard::new(0, 3).unwrap().slice(5, 5), None);
    assert_eq!(Shard::new(2, 3).unwrap().slice(5, 5), Some((5, 5)));
}

#[test]
fn bad_shards_are_clear_errors() {
    assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
    assert_eq!(" 0 / 1 ".parse::<Shard>(), Ok(Shard { index: 0, count: 1 }));
    assert_eq!(
        "4/4".parse::<Shard>(),
        Err(ShardError::IndexTooBig { index: 4, count: 4 })
    );
    assert_eq!("0/0".parse::<Shard>(), Err(ShardError::NoShards));
    for bad in ["3", "a/4", "1/b", "-1/4", "1/4/2", "", "1.5/4"] {
        let e = bad.parse::<Shard>().unwrap_err();
        assert_eq!(e, ShardError::Syntax(bad.into()), "{bad}");
        assert!(e.to_string().contains("K counts from 0"), "{e}");
    }
    let msg = ShardError::IndexTooBig { index: 4, count: 4 }.to_string();
    assert!(msg.contains("4/4") && msg.contains("below 4"), "{msg}");
}

fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
    let map: HashMap<&str, &str> = vars.iter().copied().collect();
    move |k| map.get(k).map(|v| v.to_string())
}

#[test]
fn the_slice_comes_from_slurm_or_kubernetes() {
    let pick = |flag, shards, vars: &[(&str, &str)]| {
        choose(flag, shards, env(vars)).map(|c| c.map(|c| (c.shard.index, c.shard.count, c.from)))
    };
    // Nothing: the whole range.
    assert_eq!(pick(None, None, &[]), Ok(None));
    // --shard wins over the environment.
    let flag = Some(Shard::new(1, 2).unwrap());
    assert_eq!(
        pick(flag, None, &[("SLURM_ARRAY_TASK_ID", "3")]),
        Ok(Some((1, 2, "--shard".into())))
    );
    // Slurm: --array=0-3.
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_MIN", "0"),
        ("SLURM_ARRAY_TASK_MAX", "3"),
    ];
    let (k, n, from) = pick(None, None, &slurm).unwrap().unwrap();
    assert_eq!((k, n), (2, 4));
    assert!(from.contains("SLURM_ARRAY_TASK_ID=2"), "{from}");
    // --array=1-4: the index counts from MIN.
    let one_based = [
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
    ];
    assert_eq!(pick(None, None, &one_based).unwrap().unwrap().0, 0);
    // MIN and MAX without COUNT.
    let min_max = [
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_MAX", "9"),
    ];
    assert_eq!(pick(None, None, &min_max).unwrap().unwrap().0, 2);
    assert_eq!(pick(None, None, &min_max).unwrap().unwrap().1, 5);
    // Kubernetes: the index, and --shards for the completions.
    let (k, n, from) = pick(None, Some(10), &[("JOB_COMPLETION_INDEX", "9")])
        .unwrap()
        .unwrap();
    assert_eq!((k, n), (9, 10));
    assert!(from.contains("JOB_COMPLETION_INDEX=9"), "{from}");

    // And what is wrong, said.
    let err = |flag, shards, vars: &[(&str, &str)]| choose(flag, shards, env(vars)).unwrap_err();
    assert_eq!(
        err(None, None, &[("JOB_COMPLETION_INDEX", "1")]),
        ShardError::KubernetesWithoutCount
    );
    assert_eq!(
        err(None, Some(4), &[("JOB_COMPLETION_INDEX", "4")]),
        ShardError::IndexTooBig { index: 4, count: 4 }
    );
    assert_eq!(
        err(None, Some(0), &[("JOB_COMPLETION_INDEX", "0")]),
        ShardError::NoShards
    );
    assert_eq!(
        err(None, None, &[("JOB_COMPLETION_INDEX", "two")]),
        ShardError::NotANumber {
            name: "JOB_COMPLETION_INDEX".into(),
            value: "two".into()
        }
    );
    assert_eq!(
        err(None, None, &[("SLURM_ARRAY_TASK_ID", "1")]),
        ShardError::SlurmWithoutCount
    );
    assert_eq!(
        err(
            None,
            None,
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "x")
            ]
        ),
        ShardError::NotANumber {
            name: "SLURM_ARRAY_TASK_COUNT".into(),
            value: "x".into()
        }
    );
    assert_eq!(
        err(
            None,
            None,
            &[
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4")
            ]
        ),
        ShardError::IndexTooBig { index: 4, count: 4 }
    );
    assert_eq!(
        err(
            None,
            Some(3),
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "4")
            ]
        ),
        ShardError::CountsDisagree {
            flag: 3,
            name: "SLURM_ARRAY_TASK_COUNT",
            value: 4
        }
    );
    assert_eq!(
        err(
            None,
            None,
            &[("SLURM_ARRAY_TASK_ID", "1"), ("JOB_COMPLETION_INDEX", "1")]
        ),
        ShardError::TwoSchedulers
    );
    assert_eq!(err(None, Some(4), &[]), ShardError::NoIndex(4));
}

// ---- processes ----------------------------------------------------------------

/// `render` with validation and extra environment; panics unless it succeeded.
fn render(args: &[&str], env: &[(&str, &str)]) -> String {
    let mut all = vec!["render", "--validate"];
    all.extend(args);
    let o = inbetween(&all, env);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "render {all:?} failed:\n{err}");
    assert!(
        !err.contains("vulkan error") && !err.contains("vulkan warning"),
        "{err}"
    );
    err
}

fn fails(args: &[&str], env: &[(&str, &str)]) -> String {
    let o = inbetween(args, env);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// The frame_NNNNN.png files of `dir` with their bytes.
fn frames(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with("frame_") && n.ends_with(".png")
        })
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

fn names(list: &[(String, Vec<u8>)]) -> Vec<&str> {
    list.iter().map(|(n, _)| n.as_str()).collect()
}

#[test]
fn shards_from_flags_and_environment_equal_one_run_and_stitch() {
    let (whole, parts) = (scratch("whole"), scratch("parts"));
    let file = asset("pendulum-chain.json");
    let common = ["--frames", "3..12", "--size", "96x54", "--interp", "cubic"];
    let with = |dir: &Path, extra: &[&str]| -> Vec<String> {
        let dir = dir.display().to_string();
        let mut a = vec![file.clone()];
        a.extend(common.iter().map(|s| s.to_string()));
        a.extend(["--out".to_string(), dir]);
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let strs = |v: &[String]| -> Vec<String> { v.to_vec() };
    let run = |v: Vec<String>, env: &[(&str, &str)]| {
        let refs: Vec<&str> = v.iter().map(String::as_str).collect();
        render(&refs, env)
    };
    run(strs(&with(&whole, &[])), &[]);
    // Four shards, each its own way: the flag, Slurm (two ways), Kubernetes.
    let log = run(with(&parts, &["--shard", "0/4"]), &[]);
    assert!(
        log.contains("shard 0/4 (--shard): frames 3..4 of 3..12"),
        "{log}"
    );
    let log = run(
        with(&parts, &[]),
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    );
    assert!(
        log.contains("shard 1/4 (SLURM_ARRAY_TASK_ID=1, SLURM_ARRAY_TASK_COUNT=4): frames 5..7"),
        "{log}"
    );
    run(
        with(&parts, &[]),
        &[
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_MAX", "13"),
        ],
    );
    let log = run(
        with(&parts, &["--shards", "4"]),
        &[("JOB_COMPLETION_INDEX", "3")],
    );
    assert!(log.contains("frames 10..12"), "{log}");
    let (a, b) = (frames(&whole), frames(&parts));
    assert_eq!(names(&a), names(&b));
    assert_eq!(a.len(), 10);
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs between one run and four shards");
    }

    // Stitched, the shards make the GIF that one render makes, byte for byte.
    let (direct, stitched) = (whole.join("direct.gif"), parts.join("stitched.gif"));
    let mut args = vec![file.clone()];
    args.extend(common.iter().map(|s| s.to_string()));
    args.extend(["--video".into(), direct.display().to_string()]);
    run(args, &[]);
    let o = inbetween(
        &[
            "stitch",
            &parts.display().to_string(),
            "--video",
            &stitched.display().to_string(),
        ],
        &[],
    );
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("wrote 10 frames at 96x54"), "{log}");
    assert!(std::fs::read(&direct).unwrap() == std::fs::read(&stitched).unwrap());
    // and to MP4, at the file's rate
    let mp4 = parts.join("stitched.mp4");
    let o = inbetween(
        &[
            "stitch",
            &parts.display().to_string(),
            "--video",
            &mp4.display().to_string(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-show_entries",
            "stream=nb_read_frames,r_frame_rate",
        ])
        .args(["-of", "csv=p=0", &mp4.display().to_string()])
        .output()
        .expect("ffprobe (Debian: apt-get install ffmpeg)");
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "30/1,10");
}

#[test]
fn bad_shards_on_the_command_line() {
    let dir = scratch("bad").display().to_string();
    let base = [
        "render", "--frames", "0..3", "--size", "32x32", "--out", &dir,
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let check = |args: Vec<String>, env: &[(&str, &str)], want: &str| {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = fails(&refs, env);
        assert!(err.contains(want), "{args:?} {env:?}: {err}");
    };
    check(with(&["--shard", "4/4"]), &[], "below 4");
    check(with(&["--shard", "0/0"]), &[], "at least 1");
    check(with(&["--shard", "x/4"]), &[], "not a shard like 2/8");
    check(
        with(&["--shard", "0/2", "--shards", "2"]),
        &[],
        "cannot be used with",
    );
    check(
        with(&[]),
        &[("SLURM_ARRAY_TASK_ID", "abc")],
        "SLURM_ARRAY_TASK_ID=`abc`",
    );
    check(
        with(&[]),
        &[("JOB_COMPLETION_INDEX", "2")],
        "pass --shards N",
    );
    check(with(&["--shards", "3"]), &[], "JOB_COMPLETION_INDEX");
    // A slice is part of the frames: not a video of its own.
    let never = scratch("bad_video").join("never.mp4");
    let never_s = never.display().to_string();
    let err = fails(&["render", "--shard", "1/2", "--video", &never_s], &[]);
    assert!(err.contains("inbetween stitch"), "{err}");
    let err = fails(
        &["render", "--video", &never_s],
        &[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
    );
    assert!(err.contains("SLURM_ARRAY_TASK_ID=0"), "{err}");
    // --resume is for frames.
    let err = fails(&["render", "--resume", "--video", &never_s], &[]);
    assert!(err.contains("needs --out"), "{err}");
    assert!(!never.exists());
}

/// Starts `render --out dir` of `frames` (with `--resume` when asked) and
/// kills it once more than `after` frame files are there.
fn render_and_kill(dir: &Path, frames: &str, resume: bool, after: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["render", "--frames", frames, "--size", "96x54", "--out"])
        .arg(dir)
        .args(resume.then_some("--resume"))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        // Frames and the temporary files of frames being written.
        let there = std::fs::read_dir(dir)
            .map(|d| {
                d.flatten()
                    .filter(|e| e.file_name().to_string_lossy().contains("frame_"))
                    .count()
            })
            .unwrap_or(0);
        if there > after {
            break;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the render ended ({status}) before it could be killed");
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no frames came"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap(); // SIGKILL: no chance to tidy up
    child.wait().unwrap();
}

#[test]
fn a_killed_run_resumed_gives_the_frames_of_an_uninterrupted_one() {
    let (whole, resumed) = (scratch("resume_whole"), scratch("resumed"));
    let (range, n) = ("0..199", 200);
    render(
        &[
            "--frames",
            range,
            "--size",
            "96x54",
            "--out",
            &whole.display().to_string(),
        ],
        &[],
    );
    let want = frames(&whole);
    assert_eq!(want.len(), n);
    // Killed at different moments: while writing its first frames, then
    // resumed and killed again, twice.
    render_and_kill(&resumed, range, false, 0);
    render_and_kill(&resumed, range, true, 30);
    render_and_kill(&resumed, range, true, 90);
    let before = frames(&resumed).len();
    assert!(before < n, "the kills came too late: {before} frames");
    let log = render(
        &[
            "--frames",
            range,
            "--size",
            "96x54",
            "--out",
            &resumed.display().to_string(),
            "--resume",
        ],
        &[],
    );
    assert!(
        log.contains(&format!("{before} of {n} frames are there already")),
        "{log}"
    );
    let got = frames(&resumed);
    assert_eq!(names(&got), names(&want));
    for ((name, x), (_, y)) in got.iter().zip(&want) {
        assert!(x == y, "{name} differs from the uninterrupted run");
    }
    // The leftovers of the killed runs are gone; frames.json describes the render.
    let left: Vec<String> = std::fs::read_dir(&resumed)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with("frame_"))
        .collect();
    assert_eq!(left, ["frames.json"]);
    // A resume of another render into the same folder is refused.
    let err = fails(
        &[
            "render",
            "--frames",
            range,
            "--size",
            "64x36",
            "--out",
            &resumed.display().to_string(),
            "--resume",
        ],
        &[],
    );
    assert!(err.contains("96x54") && err.contains("64x36"), "{err}");
}

#[test]
fn stitch_lists_the_missing_frames() {
    let dir = scratch("missing");
    let dir_s = dir.display().to_string();
    // Shard 0 of 2 ran, shard 1 never did; and two frames of shard 0 are lost.
    render(
        &[
            "--frames", "0..9", "--size", "32x32", "--out", &dir_s, "--shard", "0/2",
        ],
        &[],
    );
    for f in [1, 2] {
        std::fs::remove_file(dir.join(format!("frame_{f:05}.png"))).unwrap();
    }
    let out = dir.join("all.mp4");
    let err = fails(
        &["stitch", &dir_s, "--video", &out.display().to_string()],
        &[],
    );
    assert!(
        err.contains("is missing 7 of the 10 frames 0..9: 1..2, 5..9"),
        "{err}"
    );
    assert!(!out.exists());
    // With the frames that are there, named by hand.
    let gif = dir.join("some.gif");
    let o = inbetween(
        &[
            "stitch",
            &dir_s,
            "--video",
            &gif.display().to_string(),
            "--frames",
            "3..4",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A folder without frames.json (a window capture) needs --fps.
    std::fs::remove_file(dir.join("frames.json")).unwrap();
    let err = fails(
        &["stitch", &dir_s, "--video", &gif.display().to_string()],
        &[],
    );
    assert!(err.contains("--fps"), "{err}");
    let err = fails(
        &[
            "stitch",
            &dir_s,
            "--video",
            &gif.display().to_string(),
            "--fps",
            "30",
        ],
        &[],
    );
    assert!(
        err.contains("missing 2 of the 5 frames 0..4: 1..2"),
        "{err}"
    );
}
