//! Euler angles, quaternions and slerp, written out per the spec (§2.2.4)
//! rather than taken from glam: glam stores the quaternion, we do the maths.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::{Quat, Vec3, Vec4};

/// Euler angles (a, b, c) in radians to the quaternion q = qz * qy * qx, where
/// qx = <cos(a/2), sin(a/2)(1,0,0)> and likewise for y and z (spec §2.2.4).
///
/// The product is expanded by hand; `tests::euler_matches_the_spec_product`
/// checks it against the three axis quaternions multiplied out.
pub fn euler_to_quat(euler: Vec3) -> Quat {
    let (sx, cx) = (euler.x * 0.5).sin_cos();
    let (sy, cy) = (euler.y * 0.5).sin_cos();
    let (sz, cz) = (euler.z * 0.5).sin_cos();
    Quat::from_xyzw(
        sx * cy * cz - cx * sy * sz,
        cx * sy * cz + sx * cy * sz,
        cx * cy * sz - sx * sy * cz,
        cx * cy * cz + sx * sy * sz,
    )
}

/// |sin b| above which the pitch is treated as exactly ±90° (within about 0.08°).
const GIMBAL_LOCK: f32 = 1.0 - 1e-6;

/// Quaternion <w, x, y, z> to Euler angles (a, b, c) in radians by the spec's
/// formula. The asin argument is clamped to [-1, 1] so that rounding at
/// ±90° pitch gives ±π/2 instead of NaN.
///
/// At ±90° pitch (gimbal lock) only a − c (or a + c) is defined and both
/// atan2 calls of the formula divide noise by noise. There we return c = 0 and
/// a = 2 atan2(x, w), which expands q = qz qy qx with c = 0 back exactly, so the
/// angles still describe the same rotation.
pub fn quat_to_euler(q: Quat) -> Vec3 {
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    let sin_b = pitch_sine(w, x, y, z);
    if sin_b.abs() >= GIMBAL_LOCK {
        let a = 2.0 * x.atan2(w);
        let a = (a + PI).rem_euclid(2.0 * PI) - PI;
        return Vec3::new(a, FRAC_PI_2.copysign(sin_b), 0.0);
    }
    Vec3::new(roll(w, x, y, z), sin_b.asin(), yaw(w, x, y, z))
}

/// [`quat_to_euler`] in degrees: the `rotation_deg` of a quaternion, as a
/// sample between keys, a matrix's transform and [`euler_near`] give it.
#[inline]
pub fn quat_to_euler_deg(q: Quat) -> Vec3 {
    quat_to_euler(q) * (180.0 / PI)
}

/// The spec's formula of [`quat_to_euler`] evaluated in f64, on `q`
/// normalised in f64, and without the gimbal-lock rule: near ±90° pitch,
/// where f32 cannot tell a from c, f64 still can (the glTF import's fit
/// takes these where they give the rotation back more closely).
pub fn quat_to_euler_f64(q: Quat) -> Vec3 {
    let (w, x, y, z) = (q.w as f64, q.x as f64, q.y as f64, q.z as f64);
    let n = (w * w + x * x + y * y + z * z).sqrt();
    let (w, x, y, z) = (w / n, x / n, y / n, z / n);
    Vec3::new(
        roll(w, x, y, z) as f32,
        pitch_sine(w, x, y, z).asin() as f32,
        yaw(w, x, y, z) as f32,
    )
}

/// The float widths the spec's Euler formula is evaluated in: f32 for the
/// timeline, f64 for [`quat_to_euler_f64`]. One formula, the same
/// operations in the same order in each width.
trait EulerFloat:
    Copy + std::ops::Add<Output = Self> + std::ops::Sub<Output = Self> + std::ops::Mul<Output = Self>
{
    const ONE: Self;
    const TWO: Self;
    fn atan2(self, other: Self) -> Self;
    fn clamp_unit(self) -> Self;
}

impl EulerFloat for f32 {
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    #[inline]
    fn atan2(self, other: Self) -> Self {
        f32::atan2(self, other)
    }
    #[inline]
    fn clamp_unit(self) -> Self {
        self.clamp(-1.0, 1.0)
    }
}

impl EulerFloat for f64 {
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    #[inline]
    fn atan2(self, other: Self) -> Self {
        f64::atan2(self, other)
    }
    #[inline]
    fn clamp_unit(self) -> Self {
        self.clamp(-1.0, 1.0)
    }
}

/// The spec's a (about x): atan2(2(wx + yz), 1 − 2(x² + y²)).
#[inline]
fn roll<F: EulerFloat>(w: F, x: F, y: F, z: F) -> F {
    (F::TWO * (w * x + y * z)).atan2(F::ONE - F::TWO * (x * x + y * y))
}

/// sin b (about y) of the spec: 2(wy − zx), clamped to [-1, 1].
#[inline]
fn pitch_sine<F: EulerFloat>(w: F, x: F, y: F, z: F) -> F {
    (F::TWO * (w * y - z * x)).clamp_unit()
}

/// The spec's c (about z): atan2(2(wz + xy), 1 − 2(y² + z²)).
#[inline]
fn yaw<F: EulerFloat>(w: F, x: F, y: F, z: F) -> F {
    (F::TWO * (w * z + x * y)).atan2(F::ONE - F::TWO * (y * y + z * z))
}

/// Euler angles in degrees for `q` that are nearest to `reference`: of the
/// two Euler triples that give every rotation, (a, b, c) and
/// (a + 180°, 180° − b, c + 180°), each angle shifted by whole turns toward
/// the reference. A manipulator drag uses it so that angles run on past
/// ±180° instead of jumping.
pub fn euler_near(q: Quat, reference: Vec3) -> Vec3 {
    let e = quat_to_euler_deg(q);
    let a = turned_toward(e, reference);
    let b = turned_toward(Vec3::new(e.x + 180.0, 180.0 - e.y, e.z + 180.0), reference);
    let dist = |c: Vec3| (c - reference).abs().element_sum();
    if dist(b) < dist(a) { b } else { a }
}

/// Euler degrees `e`, each angle shifted by whole turns to within half a
/// turn of `reference`'s: the same rotation.
pub(crate) fn turned_toward(e: Vec3, reference: Vec3) -> Vec3 {
    e + 360.0 * ((reference - e) / 360.0).round()
}

/// Above this |cos θ| (θ is the arc between the quaternions, half the angle
/// between the rotations) the two rotations are within about 3.6° of each
/// other (2·acos(0.9995) ≈ 3.62°), where sin θ is too small to divide by
/// safely: slerp falls back to a normalised linear blend, which differs from
/// the true arc by under 1e-6 there.
pub const SLERP_LINEAR_THRESHOLD: f32 = 0.9995;

/// Our Euler angles (radians) for `q`, giving `q` back to within f32
/// rounding at every pitch. [`quat_to_euler`] takes pitches within about
/// 0.08° of ±90° for exactly ±90° (where f32 cannot tell a from c), which
/// costs up to 1.4e-3 rad there; an import meets such rotations among
/// thousands of keys, so there the spec's formula is evaluated in f64 on
/// the quaternion normalised in f64 ([`quat_to_euler_f64`]), where it holds.
pub fn euler_of(q: Quat) -> Vec3 {
    let e = quat_to_euler(q);
    let miss = angle_between(euler_to_quat(e), q);
    if miss <= 1e-6 {
        return e;
    }
    let exact = quat_to_euler_f64(q);
    if angle_between(euler_to_quat(exact), q) < miss {
        exact
    } else {
        e
    }
}

/// Euler degrees for `q` that run on from `previous` (190° after 170°, not
/// −170°), as [`euler_near`] gives them, or by whole turns from
/// [`euler_of`] where that one is nearer the rotation.
pub fn euler_continuing(q: Quat, previous: Vec3) -> Vec3 {
    let near = euler_near(q, previous);
    if angle_between(euler_to_quat(near * (PI / 180.0)), q) <= 1e-6 {
        return near;
    }
    turned_toward(euler_of(q) * (180.0 / PI), previous)
}

/// Spherical linear interpolation from `a` (t = 0) to `b` (t = 1) along the
/// shorter arc, with a unit-length result.
///
/// With cos θ = a·b (negating b when that is negative, since q and −q are the
/// same rotation), slerp is a·sin((1−t)θ)/sin θ + b·sin(tθ)/sin θ. We use
/// sin((1−t)θ) = sin θ cos(tθ) − cos θ sin(tθ) and sin θ = √(1 − cos²θ), so
/// each call needs one acos and one sine and cosine, all of angles in
/// [0, π/2]; there the polynomials below are accurate to about 1e-7, as good
/// as f32 gets, and several times cheaper than the libm calls.
#[inline]
pub fn slerp(a: Quat, b: Quat, t: f32) -> Quat {
    let (wa, wb) = slerp_weights(Vec4::splat(a.dot(b)), t);
    a * wa.x + b * wb.x
}

/// The slerp weights on a and b for four rotation pairs at once, given their
/// dot products `cos` (the sign of the b weight carries the shortest-path flip).
/// Lane-parallel and branch-free: the timeline runs four nodes through it per
/// step, and [`slerp`] one. Above [`SLERP_LINEAR_THRESHOLD`] the weights are
/// 1 − t and t.
///
/// The weights are normalised so that wa·a + wb·b has unit length, using
/// |wa·a + wb·b|² = wa² + wb² + 2·wa·wb·(a·b) for unit a and b; that costs a
/// quarter of a square root per rotation instead of one.
#[inline(always)]
pub(crate) fn slerp_weights(cos: Vec4, t: f32) -> (Vec4, Vec4) {
    let sign = Vec4::ONE.copysign(cos);
    let cos = cos.abs().min(Vec4::ONE);
    let theta = acos_unit(cos);
    let sin = (Vec4::ONE - cos * cos).sqrt();
    let (s, c) = sin_cos_quadrant(theta * t);
    let near = cos.cmpgt(Vec4::splat(SLERP_LINEAR_THRESHOLD));
    // sin may be 0 when near: the quotient is then discarded.
    let wb = Vec4::select(near, Vec4::splat(t), s / sin);
    let wa = Vec4::select(near, Vec4::splat(1.0 - t), c - cos * wb);
    let inv_len = (wa * wa + wb * wb + 2.0 * wa * wb * cos).sqrt().recip();
    (wa * inv_len, wb * (sign * inv_len))
}

/// The angle (radians) of the rotation between a and b, accurate for tiny
/// angles too (acos of a dot product near 1 is not, in f32); q and −q are
/// one rotation.
pub fn angle_between(a: Quat, b: Quat) -> f32 {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    4.0 * (a - b).length().atan2((a + b).length())
}

/// The logarithm of a unit quaternion q = <cos θ, n sin θ>: the vector n θ
/// (half the rotation vector). Used once per key and node to build
/// [`squad_controls`], never per frame, so libm's atan2 is fine here.
pub fn log_unit(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        return Vec3::ZERO;
    }
    v * (s.atan2(q.w) / s)
}

/// The inverse of [`log_unit`]: exp of the pure quaternion <0, v>, which is
/// <cos |v|, v/|v| sin |v|>.
pub fn exp_vec(v: Vec3) -> Quat {
    let a = v.length();
    if a < 1e-12 {
        return Quat::from_xyzw(v.x, v.y, v.z, 1.0).normalize();
    }
    let (s, c) = a.sin_cos();
    let v = v * (s / a);
    Quat::from_xyzw(v.x, v.y, v.z, c)
}

/// log(a⁻¹ b) the short way round: the rotation from a to b in a's frame,
/// taking −b when a·b < 0 (the same rotation, on the shorter arc).
fn log_between(a: Quat, b: Quat) -> Vec3 {
    let r = a.conjugate() * b;
    log_unit(if r.w < 0.0 { -r } else { r })
}

/// Squad's control quaternion at a key q on the side of the neighbour
/// `toward`, given the neighbour on the other side, `other`; each comes with
/// its frame gap to q. `other` is None at a repeated end point of the spec's
/// control frames (§2.2.3). With `toward` the next key this is the control a
/// of the segment that starts at q; with the previous key, the control b of
/// the segment that ends there.
///
/// The tangent at q in log space (body frame) is Catmull-Rom's:
/// T = ½ (d₊/h₊ − d₋/h₋) per frame with d± = log(q⁻¹ q±), where `time_aware`
/// keeps the real gaps h± and the spec's uniform tangents take both as 1.
/// Squad leaves a key with the body velocity d₊ + 2 log(q⁻¹ a) and arrives
/// with −d₋ − 2 log(q⁻¹ b), per unit segment; setting those to h₊T and h₋T
/// gives
///   a = q exp(−(d₊ + d₋ h₊/h₋) / 4),   b = q exp(−(d₋ + d₊ h₋/h₊) / 4),
/// one formula with the roles swapped, and on even spacing Shoemake's
/// s = q exp(−(d₊ + d₋)/4) for both (K. Shoemake, "Animating rotation with
/// quaternion curves", SIGGRAPH 1985; E. B. Dam, M. Koch, M. Lillholm,
/// "Quaternions, Interpolation and Animation", 1998, §6.2 on continuity).
///
/// At an end point the control is the key itself, so the end segment leaves
/// or reaches it at its chord's constant speed, and a timeline of two keys
/// is exactly slerp.
pub fn squad_control(
    q: Quat,
    toward: (Quat, u32),
    other: Option<(Quat, u32)>,
    time_aware: bool,
) -> Quat {
    // (½ d₊ − ½ r d₋ − d₊)/2 = −(d₊ + r d₋)/4, bit for bit (halving is exact).
    squad_control_shaped(q, toward, other, time_aware, (0.5, 0.5))
}

/// [`squad_control`] with a Kochanek-Bartels shape (see
/// [`crate::anim::curve::KeyShape`]): the key's velocity in log space takes
/// `alpha` of the chord toward the segment's other key and `beta` of the
/// chord on the far side (the outgoing control: the shape's B and A; the
/// incoming one: its C and D). With both ½ it is [`squad_control`]:
/// q exp((α d_toward − β r d_other − d_toward) / 2), r the time-aware ratio.
pub fn squad_control_shaped(
    q: Quat,
    toward: (Quat, u32),
    other: Option<(Quat, u32)>,
    time_aware: bool,
    (alpha, beta): (f32, f32),
) -> Quat {
    let Some((o, h_other)) = other else {
        return q;
    };
    let (t, h_toward) = toward;
    let ratio = if time_aware {
        h_toward as f32 / h_other as f32
    } else {
        1.0
    };
    let d_toward = log_between(q, t);
    let d = d_toward * (alpha - 1.0) - log_between(q, o) * (beta * ratio);
    (q * exp_vec(d * 0.5)).normalize()
}

/// Shoemake's squad from q1 (t = 0) to q2 (t = 1) with the outgoing control
/// `a` of q1 and the incoming control `b` of q2:
/// slerp(slerp(q1, q2, t), slerp(a, b, t), 2t(1 − t)), the short way round
/// from q1 to q2 and unit length. Made ready once per segment (the two inner
/// arcs as a start, a unit direction and an angle), so that a frame costs
/// two sine-cosine pairs and one slerp. q1 itself is not kept (the caller
/// has it in the keyframe), which keeps the timeline's cache of these to 64
/// bytes a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Squad {
    e1: Quat,
    a: Quat,
    e2: Quat,
    theta: [f32; 2],
}

impl Squad {
    pub fn new(q1: Quat, a: Quat, b: Quat, q2: Quat) -> Self {
        let (q2, b) = if q1.dot(q2) < 0.0 { (-q2, -b) } else { (q2, b) };
        let (e1, t1) = arc(q1, q2);
        let (e2, t2) = arc(a, b);
        Squad {
            e1,
            a,
            e2,
            theta: [t1, t2],
        }
    }

    /// The rotation at `t` in [0, 1]; `q1` is the first key, as given to [`Self::new`].
    pub fn at(&self, q1: Quat, t: f32) -> Quat {
        let mut out = [Quat::IDENTITY; 1];
        squad_into(|_| q1, std::slice::from_ref(self), t, &mut out);
        out[0]
    }
}

/// The short great arc from a toward b as a cos s + e sin s, s in [0, angle]:
/// returns e (unit, orthogonal to a; zero when a and b are one rotation) and
/// the angle, at most π/2.
fn arc(a: Quat, b: Quat) -> (Quat, f32) {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let c = a.dot(b).min(1.0);
    let perp = b - a * c;
    let len = perp.length();
    if len < 1e-7 {
        return (Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), 0.0);
    }
    (perp * len.recip(), len.atan2(c))
}

/// out[i] = squads[i].at(q1(i), t) for up to [`SQUAD_BLOCK`] squads, four
/// at a time: the sines and cosines of the inner arcs and the outer slerp's
/// weights go lane-parallel, as in the timeline's slerp. The inner arcs of
/// the whole block come first and the outer slerps second, so that the
/// processor overlaps the long dependency chains of neighbouring nodes.
#[inline(always)]
pub(crate) fn squad_into(q1: impl Fn(usize) -> Quat, squads: &[Squad], t: f32, out: &mut [Quat]) {
    debug_assert!(squads.len() <= SQUAD_BLOCK);
    let mut p = [Quat::IDENTITY; SQUAD_BLOCK];
    let mut r = [Quat::IDENTITY; SQUAD_BLOCK];
    let mut cos = [Vec4::ONE; SQUAD_BLOCK / 4];
    for (chunk, segs) in squads.chunks(4).enumerate() {
        let (mut t1, mut t2) = ([0.0f32; 4], [0.0f32; 4]);
        for (k, s) in segs.iter().enumerate() {
            t1[k] = s.theta[0];
            t2[k] = s.theta[1];
        }
        let (s1, c1) = sin_cos_quadrant(Vec4::from_array(t1) * t);
        let (s2, c2) = sin_cos_quadrant(Vec4::from_array(t2) * t);
        for (k, s) in segs.iter().enumerate() {
            let i = 4 * chunk + k;
            p[i] = q1(i) * c1[k] + s.e1 * s1[k];
            r[i] = s.a * c2[k] + s.e2 * s2[k];
            cos[chunk][k] = p[i].dot(r[i]);
        }
    }
    let u = 2.0 * t * (1.0 - t);
    for (chunk, out) in out[..squads.len()].chunks_mut(4).enumerate() {
        let (wa, wb) = slerp_weights(cos[chunk], u);
        for (k, o) in out.iter_mut().enumerate() {
            let i = 4 * chunk + k;
            *o = p[i] * wa[k] + r[i] * wb[k];
        }
    }
}

/// The most squads [`squad_into`] takes at once.
pub(crate) const SQUAD_BLOCK: usize = 64;

/// acos(x) for x in [0, 1]: √(1−x)·P(x) with the degree-7 polynomial of
/// Abramowitz & Stegun, Handbook of Mathematical Functions, 4.4.46
/// (absolute error ≤ 2e-8).
#[inline(always)]
fn acos_unit(x: Vec4) -> Vec4 {
    const A: [f32; 8] = [
        FRAC_PI_2, // A&S give 1.5707963050: the same f32
        -0.214_598_8,
        0.088_978_99,
        -0.050_174_303,
        0.030_891_88,
        -0.017_088_126,
        0.006_670_09,
        -0.001_262_491_1,
    ];
    let p = horner(x, &A);
    (Vec4::ONE - x).max(Vec4::ZERO).sqrt() * p
}

/// Σ c[k] x^k, innermost first.
#[inline(always)]
fn horner(x: Vec4, c: &[f32]) -> Vec4 {
    c.iter()
        .rev()
        .fold(Vec4::ZERO, |acc, &k| acc * x + Vec4::splat(k))
}

/// (sin x, cos x) for x in [0, π/2] by their Taylor series to x¹¹ and x¹²
/// (truncation error below 6e-8 on that interval).
#[inline(always)]
fn sin_cos_quadrant(x: Vec4) -> (Vec4, Vec4) {
    const S: [f32; 6] = [
        1.0,
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
    ];
    const C: [f32; 7] = [
        1.0,
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
    ];
    let x2 = x * x;
    (x * horner(x2, &S), horner(x2, &C))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    #[test]
    fn euler_angles_of_imported_rotations_give_the_rotation_back() {
        let deg = std::f32::consts::PI / 180.0;
        for pitch in [0.0, 45.0, 89.0, 89.9, 89.97, 89.995, 90.0, -89.97, -90.0] {
            // Angles past 90° on x and z: a whole turn taken the wrong
            // way round would show as a jump of 360° from `prev`.
            let q = euler_to_quat(Vec3::new(117.0, pitch, -133.0) * deg);
            let err = angle_between(euler_to_quat(euler_of(q)), q);
            assert!(err < 2e-6, "pitch {pitch}: {err}");
            let prev = Vec3::new(480.0, pitch, -490.0);
            let c = euler_continuing(q, prev);
            assert!(
                angle_between(euler_to_quat(c * deg), q) < 2e-6,
                "pitch {pitch}"
            );
            assert!(
                (c - prev).abs().max_element() < 180.0,
                "{c} runs on from {prev}"
            );
        }
    }

    /// A pitch that runs on past 90° stays a pitch (0°, 100°, 0° after
    /// 0°, 80°, 0°), not the other triple of the same rotation (180°, 80°,
    /// 180°), which is a jump of half a turn on x and z.
    #[test]
    fn a_pitch_past_a_quarter_turn_runs_on() {
        let deg = std::f32::consts::PI / 180.0;
        let q = euler_to_quat(Vec3::new(0.0, 100.0, 0.0) * deg);
        let c = euler_continuing(q, Vec3::new(0.0, 80.0, 0.0));
        assert!(
            (c - Vec3::new(0.0, 100.0, 0.0)).abs().max_element() < 1e-3,
            "{c}"
        );
    }

    #[test]
    fn the_angle_between_rotations_is_exact_for_small_and_large_turns() {
        let a = Quat::from_rotation_x(0.4);
        for angle in [1e-6f32, 0.3, 2.0, 3.0] {
            let b = a * Quat::from_rotation_y(angle);
            let got = angle_between(a, b);
            assert!(
                (got - angle).abs() < 1e-6 * angle.max(1.0),
                "{angle}: {got}"
            );
            // q and -q are the same rotation.
            assert!((angle_between(a, -b) - angle).abs() < 1e-6 * angle.max(1.0));
        }
        assert_eq!(angle_between(a, a), 0.0);
    }

    /// Shoemake's control through the shaped one at ½, ½ is the formula
    /// q exp(−(d₊ + r d₋)/4) bit for bit (every file keeps its squad).
    #[test]
    fn squad_control_is_shoemakes_bit_for_bit() {
        let q = |a: f32, b: f32, c: f32| euler_to_quat(Vec3::new(a, b, c));
        let keys = [
            q(0.3, -1.1, 2.0),
            q(-0.7, 0.4, 0.1),
            q(2.9, 0.2, -1.4),
            q(0.01, 0.02, 0.0),
        ];
        for &k in &keys {
            for &t in &keys {
                for &o in &keys {
                    for (ht, ho, ta) in [(10, 10, false), (7, 30, true), (30, 7, true)] {
                        let ratio = if ta { ht as f32 / ho as f32 } else { 1.0 };
                        let d = log_between(k, t) + log_between(k, o) * ratio;
                        let want = (k * exp_vec(d * -0.25)).normalize();
                        let got = squad_control(k, (t, ht), Some((o, ho)), ta);
                        assert_eq!(
                            got.to_array().map(f32::to_bits),
                            want.to_array().map(f32::to_bits)
                        );
                    }
                }
            }
        }
    }

    fn axis_product(e: Vec3) -> Quat {
        let qx = Quat::from_xyzw((e.x / 2.0).sin(), 0.0, 0.0, (e.x / 2.0).cos());
        let qy = Quat::from_xyzw(0.0, (e.y / 2.0).sin(), 0.0, (e.y / 2.0).cos());
        let qz = Quat::from_xyzw(0.0, 0.0, (e.z / 2.0).sin(), (e.z / 2.0).cos());
        qz * qy * qx
    }

    #[test]
    fn euler_matches_the_spec_product() {
        for e in [
            Vec3::new(0.3, -1.1, 2.0),
            Vec3::new(-2.9, 0.2, 0.7),
            Vec3::new(1.0, 1.5, -3.0),
        ] {
            let a = euler_to_quat(e);
            let b = axis_product(e);
            assert!((a - b).length() < 1e-6, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn rotation_matrix_is_rz_ry_rx() {
        let e = Vec3::new(0.4, -0.9, 1.3);
        let m = Mat3::from_quat(euler_to_quat(e));
        let r =
            Mat3::from_rotation_z(e.z) * Mat3::from_rotation_y(e.y) * Mat3::from_rotation_x(e.x);
        assert!(m.abs_diff_eq(r, 1e-6), "{m:?} vs {r:?}");
    }

    /// The one formula in each width is the spec's, written out, bit for
    /// bit (the fit of imported rotations and the timeline both rest on it).
    #[test]
    fn euler_in_f32_and_f64_is_the_spec_formula_bit_for_bit() {
        for e in [
            Vec3::new(0.3, -1.1, 2.0),
            Vec3::new(-2.9, 0.2, 0.7),
            Vec3::new(2.0, 1.569, -3.0),
        ] {
            let q = euler_to_quat(e);
            let (w, x, y, z) = (q.w, q.x, q.y, q.z);
            let want = Vec3::new(
                (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
                (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin(),
                (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
            );
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            assert_eq!(bits(quat_to_euler(q)), bits(want));
            assert_eq!(bits(quat_to_euler_deg(q)), bits(want * (180.0 / PI)));
            let (w, x, y, z) = (w as f64, x as f64, y as f64, z as f64);
            let n = (w * w + x * x + y * y + z * z).sqrt();
            let (w, x, y, z) = (w / n, x / n, y / n, z / n);
            let wide = Vec3::new(
                (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)) as f32,
                (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin() as f32,
                (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)) as f32,
            );
            assert_eq!(bits(quat_to_euler_f64(q)), bits(wide));
        }
    }

    #[test]
    fn euler_at_gimbal_lock_is_finite() {
        for pitch in [FRAC_PI_2, -FRAC_PI_2] {
            let e = quat_to_euler(euler_to_quat(Vec3::new(0.3, pitch, 0.2)));
            assert!(e.is_finite(), "{e:?}");
            assert!((e.y.abs() - FRAC_PI_2).abs() < 1e-3, "{e:?}");
            // The rotation survives even though the split between a and c does not.
            let back = euler_to_quat(e);
            assert!(back.dot(euler_to_quat(Vec3::new(0.3, pitch, 0.2))).abs() > 0.9999);
        }
    }

    #[test]
    fn euler_near_continues_past_half_a_turn_and_keeps_the_rotation() {
        let deg = PI / 180.0;
        // 170° and on by 20° about z: 190°, not -170°
        let q = euler_to_quat(Vec3::new(0.0, 0.0, 190.0) * deg);
        let e = euler_near(q, Vec3::new(0.0, 0.0, 170.0));
        assert!(
            (e - Vec3::new(0.0, 0.0, 190.0)).abs().max_element() < 1e-3,
            "{e}"
        );
        // two turns and a bit
        let q = euler_to_quat(Vec3::new(0.0, 0.0, 725.0) * deg);
        let e = euler_near(q, Vec3::new(0.0, 0.0, 719.0));
        assert!((e.z - 725.0).abs() < 1e-3, "{e}");
        // the other triple when it is nearer: pitch past 90°
        let r = Vec3::new(10.0, 100.0, -20.0);
        let q = euler_to_quat(r * deg);
        let e = euler_near(q, Vec3::new(12.0, 98.0, -18.0));
        assert!((e - r).abs().max_element() < 1e-2, "{e}");
        for e in [e, euler_near(q, Vec3::ZERO)] {
            assert!(euler_to_quat(e * deg).dot(q).abs() > 1.0 - 1e-6);
        }
    }

    #[test]
    fn polynomials_match_libm() {
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            assert!(
                (acos_unit(Vec4::splat(x)).x - x.acos()).abs() < 3e-7,
                "acos {x}"
            );
            let a = x * FRAC_PI_2;
            let (s, c) = sin_cos_quadrant(Vec4::splat(a));
            let (s, c) = (s.w, c.w);
            assert!(
                (s - a.sin()).abs() < 2e-7 && (c - a.cos()).abs() < 2e-7,
                "sin_cos {a}"
            );
        }
    }

    #[test]
    fn slerp_matches_the_textbook_formula() {
        let a = euler_to_quat(Vec3::new(0.3, -1.2, 0.8));
        let b = euler_to_quat(Vec3::new(-0.5, 0.4, 2.1));
        let theta = a.dot(b).abs().acos();
        let b = if a.dot(b) < 0.0 { -b } else { b };
        for i in 0..=10 {
            let t = i as f32 / 10.0;
            let want =
                (a * ((1.0 - t) * theta).sin() + b * (t * theta).sin()) * (1.0 / theta.sin());
            assert!((slerp(a, b, t) - want).length() < 1e-6, "t = {t}");
        }
    }

    #[test]
    fn slerp_fallback_for_nearly_equal_rotations() {
        let a = Quat::from_rotation_y(0.5);
        let b = Quat::from_rotation_y(0.5 + 1e-4);
        let q = slerp(a, b, 0.5);
        assert!((q.length() - 1.0).abs() < 1e-6);
        assert!(q.angle_between(Quat::from_rotation_y(0.5 + 5e-5)) < 1e-4);
        assert_eq!(slerp(a, a, 0.3), a);
    }

    #[test]
    fn slerp_takes_the_short_way_round() {
        let a = Quat::from_rotation_z(0.1);
        let b = -Quat::from_rotation_z(0.3); // same rotation as +, dot < 0
        let mid = slerp(a, b, 0.5);
        assert!(mid.angle_between(Quat::from_rotation_z(0.2)) < 1e-5);
        // Opposite ends of a half turn still give unit quaternions.
        let h = slerp(Quat::IDENTITY, Quat::from_rotation_x(PI), 0.5);
        assert!((h.length() - 1.0).abs() < 1e-6);
    }
}
