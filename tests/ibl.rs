//! Image-based light from the sky (src/render/environment, glsl/ibl.glsl)
//! on lavapipe with validation: a white furnace (a white sky comes back
//! from the prefiltered specular and the SH diffuse at every roughness),
//! the split sum's lookup table against an f64 integration written here
//! from the glTF BRDF, the irradiance of a known sky against its analytic
//! projection on spherical harmonics, and the cube drawn once per sky. No
//! Vulkan device is a failure, not a skip.

mod support;

use std::f64::consts::PI;

use glam::Vec3;
use inbetween::render::environment::probe::{Answer, Question};
use inbetween::render::environment::{CUBE_SIZE, LUT_SIZE, SPECULAR_LEVELS};
use inbetween::render::headless::Headless;
use inbetween::render::{FrameParams, Settings, Sky};
use support::brdf::{d_ggx, split_sum, v_smith};
use support::*;

const W: u32 = 64;
const H: u32 = 48;

/// A frame with this sky and a black light (no glow): nothing drawn.
fn sky_frame(sky: Sky) -> FrameParams<'static> {
    let mut f = frame(&[], Vec3::new(1.0, 3.0, 2.0), 0.0, W as f32 / H as f32);
    f.shot.sky = sky;
    f.shot.light.color = Vec3::ZERO;
    f
}

/// A renderer with every feature on, after one frame of `sky`.
fn drawn(sky: Sky) -> Headless {
    let mut gpu = gpu_with(W, H, Settings::default());
    gpu.still(&sky_frame(sky)).unwrap();
    gpu
}

fn ask(gpu: &Headless, questions: &[Question]) -> Vec<Answer> {
    gpu.renderer().probe_ibl(&gpu.ctx, questions).unwrap()
}

/// Unit directions spread over the sphere (a Fibonacci spiral).
fn directions(count: usize) -> Vec<Vec3> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - y * y).sqrt();
            let a = golden * i as f64;
            Vec3::new((r * a.cos()) as f32, y as f32, (r * a.sin()) as f32)
        })
        .collect()
}

/// A unit vector at `angle` (radians) from `n`.
fn tilted(n: Vec3, angle: f32) -> Vec3 {
    let side = n.any_orthonormal_vector();
    (n * angle.cos() + side * angle.sin()).normalize()
}

// ---- the glTF BRDF in f64, from glTF 2.0 Appendix B ----

/// The same integral by a plain midpoint rule over the light's hemisphere
/// (theta_l, phi_l), for lobes wide enough to resolve: an oracle that
/// shares nothing with the importance sampling.
fn split_sum_plain(n_dot_v: f64, roughness: f64) -> (f64, f64) {
    let alpha = roughness * roughness;
    let v = [(1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v];
    let (nt, nphi) = (768, 768);
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..nt {
        let theta = 0.5 * PI * (i as f64 + 0.5) / nt as f64;
        let d_area = (0.5 * PI / nt as f64) * (2.0 * PI / nphi as f64) * theta.sin();
        for j in 0..nphi {
            let phi = 2.0 * PI * (j as f64 + 0.5) / nphi as f64;
            let l = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            let hs = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
            let len = (hs[0] * hs[0] + hs[1] * hs[1] + hs[2] * hs[2]).sqrt();
            let h = [hs[0] / len, hs[1] / len, hs[2] / len];
            let v_dot_h = v[0] * h[0] + v[1] * h[1] + v[2] * h[2];
            let f = d_ggx(h[2], alpha) * v_smith(l[2], n_dot_v, alpha);
            let w = f * l[2] * d_area;
            let fc = (1.0 - v_dot_h).powi(5);
            a += (1.0 - fc) * w;
            b += fc * w;
        }
    }
    (a, b)
}

#[test]
fn the_f64_oracles_agree_where_both_resolve_the_lobe() {
    for (nv, r) in [(0.5, 0.6), (0.9, 0.8), (0.2, 1.0), (0.7, 0.45)] {
        let (a, b) = split_sum(nv, r);
        let (pa, pb) = split_sum_plain(nv, r);
        assert!(
            (a - pa).abs() < 2e-3 && (b - pb).abs() < 2e-3,
            "n.v {nv} r {r}: {a} {b} vs {pa} {pb}"
        );
    }
    // A smooth mirror loses nothing: A + B = 1 at any n.v.
    let (a, b) = split_sum(0.6, 0.02);
    assert!((a + b - 1.0).abs() < 1e-3, "{a} + {b}");
}

#[test]
fn the_lookup_table_is_the_split_sum_of_the_gltf_brdf() {
    let gpu = drawn(DIM);
    let lut = gpu.renderer().environment().read_lut(&gpu.ctx).unwrap();
    assert_eq!(lut.size, LUT_SIZE);
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    let mut count = 0;
    for y in 0..LUT_SIZE {
        for x in 0..LUT_SIZE {
            let nv = (f64::from(x) + 0.5) / f64::from(LUT_SIZE);
            let r = (f64::from(y) + 0.5) / f64::from(LUT_SIZE);
            let (a, b) = split_sum(nv, r);
            let got = lut.at(0, x, y);
            let e = (f64::from(got[0]) - a)
                .abs()
                .max((f64::from(got[1]) - b).abs());
            worst = worst.max(e);
            sum += e;
            count += 1;
            assert!(
                e < 0.02,
                "n.v {nv:.3} roughness {r:.3}: got {got:?}, f64 ({a:.4}, {b:.4})"
            );
        }
    }
    let mean = sum / f64::from(count);
    eprintln!("lookup table vs f64: worst {worst:.5}, mean {mean:.5}");
    assert!(mean < 0.003, "mean {mean}");
    assert_clean(gpu);
}

/// An even white sky: zenith, horizon and ground alike.
const WHITE: Sky = Sky {
    zenith: Vec3::ONE,
    horizon: Vec3::ONE,
    ground: Vec3::ONE,
    floor: None,
};

#[test]
fn a_white_furnace_returns_the_sky_at_every_roughness() {
    let gpu = drawn(WHITE);
    let ns = directions(24);
    let mut questions = Vec::new();
    let roughnesses: Vec<f32> = (0..=10).map(|i| i as f32 / 10.0).collect();
    for &roughness in &roughnesses {
        for (i, &n) in ns.iter().enumerate() {
            let v = tilted(n, 0.1 + 1.3 * (i as f32 / ns.len() as f32));
            questions.push(Question {
                n,
                v,
                f0: Vec3::ONE,
                roughness,
            });
        }
    }
    let answers = ask(&gpu, &questions);
    let mut losses = Vec::new();
    for (chunk, &roughness) in answers.chunks(ns.len()).zip(&roughnesses) {
        let mut loss = 0.0;
        for a in chunk {
            // The prefiltered sky and the diffuse are the sky's white.
            for c in [a.radiance, a.diffuse] {
                assert!(
                    (c - Vec3::ONE).abs().max_element() < 0.02,
                    "r {roughness}: {a:?}"
                );
            }
            // With f0 = 1 the specular lobe reflects A + B of it: what the
            // f64 integration says single-scattering GGX keeps.
            // The table holds texel centres and is sampled clamped to them.
            let edge = 0.5 / f64::from(LUT_SIZE);
            let clamp = |x: f32| f64::from(x).clamp(edge, 1.0 - edge);
            let (fa, fb) = split_sum(clamp(a.n_dot_v), clamp(roughness));
            let kept = (fa + fb) as f32;
            assert!(
                (a.specular - Vec3::splat(kept)).abs().max_element() < 0.03,
                "r {roughness}: {a:?} vs {kept}"
            );
            assert!((a.specular.x - (a.lut[0] + a.lut[1])).abs() < 0.01, "{a:?}");
            loss += 1.0 - (a.lut[0] + a.lut[1]);
        }
        losses.push(loss / chunk.len() as f32);
    }
    // What single-scattering GGX loses grows with roughness: nothing at 0,
    // most at 1 (Kulla and Conty, "Revisiting Physically Based Shading at
    // Imageworks", SIGGRAPH 2017, show the same curve: over half at alpha
    // 1). Here, mean over n.v from 0.17 to 0.995: 0.0002 at 0, 0.12 at
    // 0.5, 0.59 at 1.
    eprintln!("single-scattering GGX loss by roughness (mean over n.v): {losses:.4?}");
    assert!(losses[0].abs() < 0.02, "{losses:?}");
    assert!(losses.windows(2).all(|w| w[1] > w[0] - 0.01), "{losses:?}");
    assert!(losses[10] > 0.5 && losses[10] < 0.65, "{losses:?}");
    // A dielectric's f0 scales A only: f0 = 0.04 reflects 0.04 A + B.
    let q = Question {
        n: Vec3::Y,
        v: tilted(Vec3::Y, 0.5),
        f0: Vec3::splat(0.04),
        roughness: 0.5,
    };
    let a = ask(&gpu, &[q])[0];
    let want = 0.04 * a.lut[0] + a.lut[1];
    assert!((a.specular.x - want).abs() < 0.01, "{a:?} vs {want}");
    assert_clean(gpu);
}

/// The sky pow(max(y, 0), 0.55) times this colour, black below.
const TINT: Vec3 = Vec3::new(1.0, 0.5, 0.25);
const P: f64 = 0.55;

/// The analytic projection of max(y, 0)^P on glsl/sh.glsl's nine harmonics
/// (z their pole), convolved with the clamped cosine and over pi. Over
/// the upper hemisphere, y = cos(theta) about the y axis: the integral of
/// y^P is 2 pi / (P + 1), of y^(P + 1) is 2 pi / (P + 2), and of y^P x^2
/// (as of y^P z^2) pi (1 / (P + 1) - 1 / (P + 3)); the rest vanish by
/// symmetry.
fn analytic_irradiance_sh() -> [f64; 9] {
    let i0 = 2.0 * PI / (P + 1.0);
    let i1 = 2.0 * PI / (P + 2.0);
    let i_x2 = PI * (1.0 / (P + 1.0) - 1.0 / (P + 3.0));
    let i_y2 = 2.0 * PI / (P + 3.0);
    let mut c = [0.0; 9];
    c[0] = 0.282_095 * i0;
    c[1] = 0.488_603 * i1;
    c[6] = 0.315_392 * (3.0 * i_x2 - i0);
    c[8] = 0.546_274 * (i_x2 - i_y2);
    // A_l / pi: 1, 2/3, 1/4.
    let band = [
        1.0,
        2.0 / 3.0,
        2.0 / 3.0,
        2.0 / 3.0,
        0.25,
        0.25,
        0.25,
        0.25,
        0.25,
    ];
    for (v, b) in c.iter_mut().zip(band) {
        *v *= b;
    }
    c
}

#[test]
fn the_irradiance_of_a_known_sky_is_its_analytic_projection() {
    let sky = Sky {
        zenith: TINT,
        horizon: Vec3::ZERO,
        ground: Vec3::ZERO,
        floor: None,
    };
    let gpu = drawn(sky);
    let got = gpu
        .renderer()
        .environment()
        .read_irradiance(&gpu.ctx)
        .unwrap();
    let want = analytic_irradiance_sh();
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        for (ch, tint) in TINT.to_array().into_iter().enumerate() {
            let w = w * f64::from(tint);
            let e = (f64::from(g[ch]) - w).abs();
            // 1% of the largest coefficient: the cube's level of 32 texels
            // a face and half floats.
            assert!(
                e < 0.01 * want[0],
                "coefficient {k} channel {ch}: {} vs {w:.5}",
                g[ch]
            );
        }
    }
    // ibl_diffuse straight up: the nine-term irradiance over pi, within 1%
    // of the SH series and 3% of the exact 2 / (P + 2).
    let a = ask(
        &gpu,
        &[Question {
            n: Vec3::Y,
            v: Vec3::Y,
            f0: Vec3::ONE,
            roughness: 0.5,
        }],
    )[0];
    // The harmonics at +y: y[8] = 0.546274 (0 - 1), y[6] = 0.315392 (0 - 1).
    let series =
        want[0] * 0.282_095 + want[1] * 0.488_603 - want[8] * 0.546_274 - want[6] * 0.315_392;
    let exact = 2.0 / (P + 2.0);
    let up = f64::from(a.diffuse.x);
    assert!(
        (up - series).abs() < 0.01 * series,
        "{up} vs series {series}"
    );
    assert!((up - exact).abs() < 0.03 * exact, "{up} vs exact {exact}");
    assert_clean(gpu);
}

#[test]
fn the_cube_is_drawn_once_per_sky_and_anew_for_another() {
    let mut gpu = gpu_with(W, H, Settings::default());
    // Before any frame there is no cube to read, and the reader says why;
    // the lookup table is made at start-up.
    let env = gpu.renderer().environment();
    for e in [
        env.read_specular(&gpu.ctx, 0).unwrap_err(),
        env.read_irradiance(&gpu.ctx).unwrap_err(),
    ] {
        assert!(e.to_string().contains("render one first"), "{e}");
    }
    assert!(env.read_lut(&gpu.ctx).is_ok());
    let blue = Sky {
        zenith: Vec3::new(0.1, 0.2, 0.9),
        horizon: Vec3::new(0.1, 0.2, 0.9),
        ground: Vec3::new(0.1, 0.2, 0.9),
        floor: None,
    };
    let f = sky_frame(blue);
    let first = gpu.still(&f).unwrap();
    let mut moved = f;
    moved.shot.eye += Vec3::new(0.5, 0.0, 0.0);
    gpu.still(&moved).unwrap();
    assert_eq!(gpu.renderer().environment().renders(), 1);
    // Level 0 is the sky's colour.
    let level = gpu
        .renderer()
        .environment()
        .read_specular(&gpu.ctx, 0)
        .unwrap();
    let mean: Vec<f32> = (0..3)
        .map(|c| level.texels.iter().map(|t| t[c]).sum::<f32>() / level.texels.len() as f32)
        .collect();
    assert!((mean[2] - 0.9).abs() < 0.01, "{mean:?}");
    let coarse = gpu
        .renderer()
        .environment()
        .read_specular(&gpu.ctx, SPECULAR_LEVELS - 1)
        .unwrap();
    assert_eq!(coarse.size, CUBE_SIZE >> (SPECULAR_LEVELS - 1));
    // Another sky: drawn anew, and the picture (the sky pass's) follows.
    let mut red = f;
    red.shot.sky.zenith = Vec3::new(0.9, 0.1, 0.1);
    red.shot.sky.horizon = Vec3::new(0.9, 0.1, 0.1);
    red.shot.sky.ground = Vec3::new(0.9, 0.1, 0.1);
    let second = gpu.still(&red).unwrap();
    assert_eq!(gpu.renderer().environment().renders(), 2);
    // Pixels: blue then red, everywhere (nothing drawn).
    let (b, r) = (&first[0..4], &second[0..4]);
    assert!(b[2] > b[0] + 100 && r[0] > r[2] + 100, "{b:?} {r:?}");
    assert_clean(gpu);
}

/// The environment's GPU time (`--profile`'s "environment" pass) on a warm
/// renderer, one new sky a frame; printed for the README. It runs in the
/// frames whose sky changed and in no other.
#[test]
fn the_environment_runs_only_when_the_sky_changes_and_is_timed() {
    let mut gpu = gpu_with(1280, 720, Settings::default());
    let mut f = sky_frame(DIM);
    f.shot.sky.floor = Some(-1.0);
    f.shot.light.color = Vec3::ONE;
    gpu.still(&f).unwrap();
    gpu.enable_profiling().unwrap();
    let mut times = Vec::new();
    for i in 0..4 {
        let mut g = f;
        g.shot.sky.zenith = Vec3::new(0.1 + 0.1 * i as f32, 0.3, 0.6);
        gpu.reset_pass_times();
        gpu.still(&g).unwrap();
        gpu.still(&g).unwrap();
        let t = gpu.pass_times().unwrap();
        let env = t.passes.iter().find(|p| p.0 == "environment").copied();
        let (_, ms, count) = env.expect("an environment pass");
        assert_eq!(count, 1, "{t:?}");
        assert_eq!(t.frames(), 2, "{t:?}");
        times.push(ms);
    }
    eprintln!("environment pass (GPU ms, lavapipe), one per new sky: {times:.1?}");
    assert_eq!(gpu.renderer().environment().renders(), 5);
    assert_clean(gpu);
}
