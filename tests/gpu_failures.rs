//! How `render` ends when the GPU side fails or complains: a lost device
//! or exhausted memory (injected with INBETWEEN_FAULT, see
//! src/render/error.rs) ends the run at once with one clear line, never a
//! panic or a hang; and `--validate` with the validation layer also forced on
//! from outside (VK_LOADER_LAYERS_ENABLE, as CI images and debugging setups
//! do) does not count the loader's "forced enabled" warnings, while the
//! layer's messages still count (src/render/debug.rs).

mod support;

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary; a run that takes longer than `limit` is killed and fails the test.
pub fn run_within(limit: Duration, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(args)
        .envs(env.iter().copied())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inbetween");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("inbetween {args:?} hung for {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_lost_device_or_exhausted_memory_ends_render_with_one_line() {
    let dir = support::scratch("gpu_failures", "lost");
    let out = dir.display().to_string();
    for (fault, line) in [
        (
            "DEVICE_LOST@submitting a frame#2",
            "inbetween: submitting a frame: the Vulkan device was lost (the driver reset or \
             crashed); inbetween cannot go on with it",
        ),
        (
            "DEVICE_LOST@waiting for a frame#3",
            "inbetween: waiting for a frame: the Vulkan device was lost (the driver reset or \
             crashed); inbetween cannot go on with it",
        ),
        (
            "OUT_OF_DEVICE_MEMORY@creating image noise volume",
            "inbetween: creating image noise volume: out of GPU memory",
        ),
    ] {
        let o = run_within(
            Duration::from_secs(60),
            &[
                "render", "--frames", "0..9", "--size", "64x48", "--out", &out,
            ],
            &[("INBETWEEN_FAULT", fault)],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{fault}: {err}");
        assert_eq!(err.trim_end(), line, "{fault}");
    }
}

#[test]
fn render_validates_with_the_layer_forced_on_from_outside() {
    let dir = support::scratch("validation_forced", "render");
    let out = dir.display().to_string();
    let o = support::inbetween(
        &[
            "render",
            "--validate",
            "--frames",
            "0..1",
            "--size",
            "64x48",
            "--out",
            &out,
        ],
        &[("VK_LOADER_LAYERS_ENABLE", "*validation*")],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // The loader did say it; the run printed it as the loader's.
    assert!(
        err.contains(
            "vulkan loader warning (GENERAL): Layer \"VK_LAYER_KHRONOS_validation\" forced enabled"
        ),
        "{err}"
    );
    assert!(
        !err.contains("vulkan warning") && !err.contains("vulkan error"),
        "{err}"
    );
    assert!(dir.join("frame_00001.png").exists());
}
