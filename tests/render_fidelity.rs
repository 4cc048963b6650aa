//! What the viewport lowers and what the renderer keeps: a frame drawn at a
//! lower internal resolution (scaled up by the tone map) or without bloom
//! and shadows, a frame that repeats the last one (only the tone map runs),
//! a shadow map kept while its casters and light stand still, and a still
//! picture drawn band by band over frames. All on lavapipe with validation.

mod support;

use glam::{Mat4, Vec3};
use inbetween::common::frame::Fidelity;
use inbetween::common::material::{Shader, Shape};
use inbetween::render::output::Band;
use inbetween::render::volume_scale::{upsampled_rows, volume_divisor};
use inbetween::render::{FrameParams, Settings};
use support::*;

const W: u32 = 160;
const H: u32 = 96;

/// Every feature, the sky and floor too.
fn everything() -> Settings {
    Settings::default()
}

/// A lit sphere over a box, a fire sphere, above the floor.
fn scene() -> Vec<inbetween::render::Draw> {
    let mut a = sphere(Shader::Lambert);
    a.model =
        Mat4::from_translation(Vec3::new(-0.6, 0.0, 0.0)) * Mat4::from_scale(Vec3::splat(0.5));
    let mut b = sphere(Shader::Fire);
    b.model = Mat4::from_translation(Vec3::new(0.6, 0.2, 0.0)) * Mat4::from_scale(Vec3::splat(0.4));
    let mut c = sphere(Shader::Lambert);
    c.mesh = Shape::Cube.into();
    c.model =
        Mat4::from_translation(Vec3::new(0.0, -0.7, -0.5)) * Mat4::from_scale(Vec3::splat(0.3));
    vec![a, b, c]
}

fn with_floor(f: inbetween::render::FrameParams) -> inbetween::render::FrameParams {
    let mut f = f;
    f.shot.sky.floor = Some(-1.0);
    f.shot.light.position = Vec3::new(1.0, 3.0, 2.0);
    f
}

fn mean_abs(a: &[u8], b: &[u8]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| f64::from(x.abs_diff(y)))
        .sum::<f64>()
        / a.len() as f64
}

#[test]
fn a_lowered_frame_is_the_picture_scaled_up_and_full_fidelity_is_unchanged() {
    let draws = scene();
    let frame = with_floor(frame(&draws, Vec3::ONE, 0.5, W as f32 / H as f32));
    let mut gpu = gpu_with(W, H, everything());
    let full = gpu.still(&frame).unwrap();
    for scale in [0.5, 0.25] {
        gpu.set_fidelity(Fidelity {
            scale,
            bloom: false,
            shadows: true,
            bands: 1,
        });
        let low = gpu.still(&frame).unwrap();
        assert_eq!(low.len(), full.len());
        let d = mean_abs(&full, &low);
        // The same picture, softer: close on average, but not the same.
        assert!(d > 0.05, "scale {scale}: {d}");
        assert!(d < 12.0, "scale {scale}: {d}");
    }
    // Without shadows: the floor under the objects is lit.
    gpu.set_fidelity(Fidelity {
        shadows: false,
        ..Fidelity::FULL
    });
    let unshadowed = gpu.still(&frame).unwrap();
    assert_ne!(unshadowed, full);
    // Back to full fidelity: the full picture again, byte for byte.
    gpu.set_fidelity(Fidelity::FULL);
    assert_eq!(gpu.still(&frame).unwrap(), full);
    assert_clean(gpu);
}

#[test]
fn the_same_frame_again_runs_only_the_tone_map_and_is_the_same_picture() {
    let draws = scene();
    let frame = with_floor(frame(&draws, Vec3::ONE, 0.5, W as f32 / H as f32));
    let mut gpu = gpu_with(W, H, everything());
    gpu.enable_profiling().unwrap();
    let first = gpu.still(&frame).unwrap();
    let again = gpu.still(&frame).unwrap();
    assert_eq!(first, again);
    let t = gpu.pass_times().unwrap();
    let runs = |name: &str| t.passes.iter().find(|p| p.0 == name).map_or(0, |p| p.2);
    assert_eq!(runs("scene"), 1, "{t:?}");
    assert_eq!(runs("bloom"), 1, "{t:?}");
    assert_eq!(runs("tone map"), 2, "{t:?}");
    // Another shader time is another picture (the fire moves).
    let later = gpu
        .still(&inbetween::render::FrameParams { time: 2.0, ..frame })
        .unwrap();
    assert_ne!(later, first);
    assert_clean(gpu);
}

#[test]
fn a_shadow_map_is_kept_while_casters_and_light_stand_still() {
    let draws = scene();
    let aspect = W as f32 / H as f32;
    let at = |t: f32| with_floor(frame(&draws, Vec3::ONE, t, aspect));
    let mut gpu = gpu_with(W, H, everything());
    gpu.enable_profiling().unwrap();
    let mut shots = Vec::new();
    for t in [0.0, 1.0, 2.0] {
        shots.push(gpu.still(&at(t)).unwrap());
    }
    let times = gpu.pass_times().unwrap();
    let runs = |name: &str| times.passes.iter().find(|p| p.0 == name).map_or(0, |p| p.2);
    assert_eq!(runs("scene"), 3);
    assert_eq!(runs("shadow"), 1, "{times:?}");
    // Each is the picture a fresh renderer makes of that frame.
    let mut fresh = gpu_with(W, H, everything());
    assert_eq!(fresh.still(&at(2.0)).unwrap(), shots[2]);
    // A caster that moves draws the map anew.
    let mut moved = draws.clone();
    moved[0].model = Mat4::from_translation(Vec3::new(0.0, 0.3, 0.0)) * moved[0].model;
    let f = with_floor(frame(&moved, Vec3::ONE, 2.0, aspect));
    let m = gpu.still(&f).unwrap();
    assert_eq!(fresh.still(&f).unwrap(), m, "the moved caster's picture");
    let times = gpu.pass_times().unwrap();
    let runs = |name: &str| times.passes.iter().find(|p| p.0 == name).map_or(0, |p| p.2);
    assert_eq!(runs("shadow"), 2, "{times:?}");
    assert_clean(fresh);
    assert_clean(gpu);
}

/// Rows `[from, to)` of an RGBA picture `W` wide.
fn rows(px: &[u8], from: u32, to: u32) -> &[u8] {
    &px[(from * W * 4) as usize..(to * W * 4) as usize]
}

#[test]
fn a_still_picture_drawn_in_bands_ends_as_the_whole_picture_byte_for_byte() {
    let mut draws = scene();
    let mut flame = sphere(Shader::Flame);
    flame.model =
        Mat4::from_translation(Vec3::new(0.1, 0.2, 0.3)) * Mat4::from_scale(Vec3::splat(0.6));
    draws.push(flame);
    let aspect = W as f32 / H as f32;
    let frame = with_floor(frame(&draws, Vec3::ONE, 0.5, aspect));
    let mut gpu = gpu_with(W, H, everything());
    gpu.enable_profiling().unwrap();
    let whole = gpu.still(&frame).unwrap();
    gpu.set_fidelity(Fidelity {
        bloom: false,
        ..Fidelity::FULL
    });
    let unbloomed = gpu.still(&frame).unwrap();
    assert_ne!(unbloomed, whole, "the test needs bloom to show");
    // Moving: a lowered frame, as the window draws then.
    gpu.set_fidelity(Fidelity {
        scale: 0.5,
        bloom: false,
        shadows: true,
        bands: 1,
    });
    let low = gpu.still(&frame).unwrap();
    // Still: five bands. Before the last, the rows drawn so far are the
    // picture without its bloom (which needs all of it), but for the last
    // few, whose volumes (marched at a lower resolution) wait for the
    // depth of the band below; the rest the lowered picture; the last band
    // makes the whole picture.
    gpu.reset_pass_times();
    let bands = Fidelity::in_bands(5);
    gpu.set_fidelity(bands);
    let d = volume_divisor(&bands, true);
    assert!(d > 1, "the test needs the volumes lowered: {d}");
    for k in 0..5u32 {
        let shot = gpu.still(&frame).unwrap();
        let done = H * (k + 1) / 5;
        let (_, finished) = upsampled_rows(Some(Band { index: k, of: 5 }), H, d);
        if k < 4 {
            assert!(
                finished < done && finished + 2 * d >= done,
                "band {k}: {finished}"
            );
            let (a, b) = (rows(&shot, 0, finished), rows(&unbloomed, 0, finished));
            assert_eq!(a, b, "band {k}");
            assert_eq!(rows(&shot, done, H), rows(&low, done, H), "band {k}");
        } else {
            assert_eq!(shot, whole, "the last band");
        }
    }
    let t = gpu.pass_times().unwrap();
    let runs = |name: &str| t.passes.iter().find(|p| p.0 == name).map_or(0, |p| p.2);
    assert_eq!(runs("scene"), 5, "{t:?}");
    // The volumes run only in the bands their box reaches (here
    // four of the five), and the picture is whole all the same.
    assert_eq!(runs("volume"), 4, "{t:?}");
    assert_eq!(runs("bloom"), 1, "{t:?}");
    // Kept: the same frame again runs the tone map only.
    gpu.reset_pass_times();
    assert_eq!(gpu.still(&frame).unwrap(), whole);
    let t = gpu.pass_times().unwrap();
    let runs = |name: &str| t.passes.iter().find(|p| p.0 == name).map_or(0, |p| p.2);
    assert_eq!(runs("scene"), 0, "{t:?}");

    // A picture that changes between bands starts its bands again: two
    // bands of one, then five of another, which end as that one whole.
    let later = FrameParams { time: 2.0, ..frame };
    gpu.set_fidelity(Fidelity::FULL);
    let later_whole = gpu.still(&later).unwrap();
    gpu.set_fidelity(Fidelity::in_bands(5));
    let _ = gpu.still(&FrameParams { time: 3.0, ..frame }).unwrap();
    let _ = gpu.still(&FrameParams { time: 3.0, ..frame }).unwrap();
    let mut last = Vec::new();
    for _ in 0..5 {
        last = gpu.still(&later).unwrap();
    }
    assert_eq!(last, later_whole);
    assert_clean(gpu);
}
