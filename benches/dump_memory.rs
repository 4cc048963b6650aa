//! Resident memory of a 10,000-frame dump: `cargo bench --bench dump_memory`.
//! Runs `inbetween render` on the demo at 320x180 (release build) and samples
//! its VmRSS from /proc twice a second. Prints the samples after the first two
//! seconds (start-up); fails if the last quarter of those uses 10% more than
//! the first quarter.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn rss_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench -- --list` asks harness-less benches for names
    }
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("dump-memory");
    let _ = std::fs::remove_dir_all(&out);
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args([
            "render", "--frames", "0..9999", "--size", "320x180", "--out",
        ])
        .arg(&out)
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start inbetween render");
    let mut samples = Vec::new();
    while child.try_wait().expect("poll").is_none() {
        if let Some(kib) = rss_kib(child.id()) {
            samples.push((started.elapsed().as_secs_f64(), kib));
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    assert!(child.wait().unwrap().success(), "render failed");
    let _ = std::fs::remove_dir_all(&out);
    // Judge the steady state: leave out start-up (loader, LLVM, pipelines).
    samples.retain(|(t, _)| *t >= 2.0);
    assert!(samples.len() >= 8, "run too short to judge: {samples:?}");
    let series: Vec<String> = samples
        .iter()
        .step_by(4)
        .map(|(t, k)| format!("{t:.0}s {}M", k / 1024))
        .collect();
    println!("VmRSS: {}", series.join(", "));
    let quarter = samples.len() / 4;
    let mean = |s: &[(f64, u64)]| s.iter().map(|x| x.1 as f64).sum::<f64>() / s.len() as f64;
    let (first, last) = (
        mean(&samples[..quarter]),
        mean(&samples[samples.len() - quarter..]),
    );
    let (min, max) = samples
        .iter()
        .fold((u64::MAX, 0), |(lo, hi), s| (lo.min(s.1), hi.max(s.1)));
    println!(
        "10,000 frames at 320x180 in {:.1} s; VmRSS min {min} KiB, max {max} KiB; \
         first quarter mean {first:.0} KiB, last quarter mean {last:.0} KiB ({} samples)",
        started.elapsed().as_secs_f64(),
        samples.len()
    );
    assert!(last < first * 1.10, "memory grows over the dump");
}
