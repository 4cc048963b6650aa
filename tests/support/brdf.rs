//! The glTF BRDF's terms in f64, written from glTF 2.0 Appendix B, and the
//! split sum of its specular lobe (Karis, "Real Shading in Unreal Engine
//! 4", SIGGRAPH 2013): the oracles the image-based light and the pbr
//! shader are measured against.

use std::f64::consts::PI;

/// D = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2).
pub fn d_ggx(n_dot_h: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// V = 0.5 / (n.l sqrt((n.v)^2 (1 - a^2) + a^2) + n.v sqrt((n.l)^2 (1 - a^2) + a^2)).
pub fn v_smith(n_dot_l: f64, n_dot_v: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let s = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt()
        + n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    if s > 0.0 { 0.5 / s } else { 0.0 }
}

/// The split sum's (A, B) at n.v and perceptual roughness: the integral over
/// l of D V (n.l) times (1 - Fc) and Fc, Fc = (1 - v.h)^5, as a midpoint
/// rule over the half vector's (u, phi) on a 1024 x 256 grid, u the GGX
/// distribution's cumulative density of theta_h (Karis 2013's change of
/// variables, here a deterministic grid rather than the shader's 512
/// Hammersley points), so the lobe's peak is resolved at low roughness.
pub fn split_sum(n_dot_v: f64, roughness: f64) -> (f64, f64) {
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    let v = [(1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v];
    let (nu, nphi) = (1024, 256);
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..nu {
        let u = (i as f64 + 0.5) / nu as f64;
        // The cumulative density of cos(theta_h) under D(h) (n.h) inverted.
        let cos_t = ((1.0 - u) / (1.0 + (a2 - 1.0) * u)).sqrt();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        for j in 0..nphi {
            let phi = 2.0 * PI * (j as f64 + 0.5) / nphi as f64;
            let h = [sin_t * phi.cos(), sin_t * phi.sin(), cos_t];
            let v_dot_h = v[0] * h[0] + v[1] * h[1] + v[2] * h[2];
            let n_dot_l = 2.0 * v_dot_h * h[2] - v[2];
            if n_dot_l <= 0.0 || v_dot_h <= 0.0 {
                continue;
            }
            // Each cell of (u, phi) holds the probability 1 / (nu nphi) of h
            // under pdf_h = D (n.h); the integrand over l is
            // f (n.l) = D V (n.l) with dOmega_l = 4 (v.h) dOmega_h, so per
            // cell: D V (n.l) 4 (v.h) / (D (n.h)) / (nu nphi).
            let pdf_h = d_ggx(cos_t, alpha) * cos_t;
            let f = d_ggx(cos_t, alpha) * v_smith(n_dot_l, n_dot_v, alpha) * n_dot_l;
            let w = f * 4.0 * v_dot_h / pdf_h / (nu * nphi) as f64;
            let fc = (1.0 - v_dot_h).powi(5);
            a += (1.0 - fc) * w;
            b += fc * w;
        }
    }
    (a, b)
}
