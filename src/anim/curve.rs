//! Choosing control frames (spec §2.2.3) and the interpolation weights for
//! translation and scale (spec §2.2.2).

use serde::{Deserialize, Serialize};

/// Linear or Catmull-Rom for translation and scale. Rotation uses slerp in
/// both, unless the timeline's [`RotationCurve`] asks for squad in cubic mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    #[default]
    Linear,
    Cubic,
}

/// How rotations are interpolated in cubic mode (linear mode always slerps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationCurve {
    /// The spec: slerp between the two keys around the frame.
    #[default]
    Slerp,
    /// Shoemake's squad with Catmull-Rom-style control quaternions (see
    /// [`crate::anim::rotation::squad_controls`]): C¹, so the angular
    /// velocity does not jump at keys.
    Squad,
}

/// How Catmull-Rom tangents treat keyframe spacing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tangents {
    /// The spec's matrix: tangents 0.5 (P_i - P_{i-2}), whatever the spacing.
    #[default]
    Uniform,
    /// Tangents from the slopes on either side of a key, scaled by the frame
    /// gaps (see [`time_aware_weights`]). Equal to `Uniform` on evenly spaced
    /// keys; on uneven keys the velocity no longer jumps at each key.
    TimeAware,
}

/// Where a frame falls among the keyframes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Span {
    /// Exactly on the keyframe with this index (also: past the last one, or
    /// before the first, which the timeline forbids by keeping frame 0).
    Key(usize),
    /// Between keyframes: indices of x0, x1, x2, x3 (x0 may equal x1 and x3
    /// may equal x2 where fewer than four exist) and t = (x - x1) / (x2 - x1).
    Between { idx: [usize; 4], t: f32 },
}

/// Finds the control keyframes for `frame` in the sorted, unique `frames`
/// (spec §2.2.3, including its corner cases).
pub fn span(frames: &[u32], frame: u32) -> Span {
    debug_assert!(!frames.is_empty());
    match frames.binary_search(&frame) {
        Ok(i) => Span::Key(i),
        Err(0) => Span::Key(0),
        Err(i) if i == frames.len() => Span::Key(i - 1),
        Err(i2) => {
            let i1 = i2 - 1;
            let i0 = i1.saturating_sub(1);
            let i3 = (i2 + 1).min(frames.len() - 1);
            let t = (frame - frames[i1]) as f32 / (frames[i2] - frames[i1]) as f32;
            Span::Between {
                idx: [i0, i1, i2, i3],
                t,
            }
        }
    }
}

/// Weights w such that P(t) = Σ w_k P_k for the control points P_{i-2}..P_{i+1}.
pub type Weights = [f32; 4];

/// Linear interpolation between x1 and x2, as weights on the four control points.
pub fn linear_weights(t: f32) -> Weights {
    [0.0, 1.0 - t, t, 0.0]
}

/// The spec's Catmull-Rom: ½ [1 t t² t³] M with
/// M = [[0,2,0,0], [-1,0,1,0], [2,-5,4,-1], [-1,3,-3,1]].
pub fn catmull_rom_weights(t: f32) -> Weights {
    let (t2, t3) = (t * t, t * t * t);
    [
        0.5 * (-t + 2.0 * t2 - t3),
        0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
        0.5 * (t + 4.0 * t2 - 3.0 * t3),
        0.5 * (-t2 + t3),
    ]
}

/// The frame gaps around the segment x1 → x2 of four control frames:
/// (x1 − x0, x2 − x1, x3 − x2), where a repeated end point (x0 == x1 or
/// x3 == x2) counts as one more gap of the segment's size.
pub fn gaps(x: [u32; 4]) -> (f32, f32, f32) {
    let h = (x[2] - x[1]) as f32;
    let h0 = if x[0] == x[1] {
        h
    } else {
        (x[1] - x[0]) as f32
    };
    let h3 = if x[3] == x[2] {
        h
    } else {
        (x[3] - x[2]) as f32
    };
    (h0, h, h3)
}

/// The one rule for how a segment's tangents take the chords beyond it: the
/// scales (r0, r3) of the end chords P1 − P0 and P3 − P2 of the segment
/// x1 → x2 (frames `x`). Uniform tangents take each chord as it is, (1, 1);
/// time-aware ones take it as a slope scaled to the segment, (h/h0, h/h3)
/// with the [`gaps`]. A key's tangent weighs the chord before it by A·r0 and
/// the one after by B (Kochanek-Bartels, [`KeyShape::outgoing`]); Catmull-Rom
/// is A = B = ½, so its end shares are a = ½·r0 = h/(2·h0) and b = ½·r3
/// (exactly: halving commutes with rounding). [`time_aware_weights`],
/// [`tcb_weights`] and the glTF export's CUBICSPLINE tangents all take them
/// from here.
#[inline]
pub fn chord_scales(x: [u32; 4], time_aware: bool) -> (f32, f32) {
    if time_aware {
        let (h0, h, h3) = gaps(x);
        (h / h0, h / h3)
    } else {
        (1.0, 1.0)
    }
}

/// Catmull-Rom with time-aware tangents, as cubic Hermite weights on the four
/// control points; `x` are their frames.
///
/// The tangent at a key, in value per frame, is the mean of the slopes of the
/// segments on either side (the three-point finite difference; three.js's
/// `CubicInterpolant` uses the same tangents): m1 = ½((P2−P1)/h + (P1−P0)/h0),
/// m2 = ½((P3−P2)/h3 + (P2−P1)/h), with h = x2−x1, h0 = x1−x0, h3 = x3−x2,
/// scaled by h for the unit segment. So the velocity is continuous across every
/// key, where the uniform form jumps wherever the spacing changes.
///
/// A repeated end point (x0 == x1 or x3 == x2) counts as one segment further
/// out, which keeps the result identical to the uniform form on even spacing,
/// corner cases included.
pub fn time_aware_weights(x: [u32; 4], t: f32) -> Weights {
    // v1 = -a P0 + (a - ½) P1 + ½ P2,  v2 = -½ P1 + (½ - b) P2 + b P3
    let (r0, r3) = chord_scales(x, true);
    let (a, b) = (0.5 * r0, 0.5 * r3);
    let (t2, t3) = (t * t, t * t * t);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    [
        -a * h10,
        h00 + (a - 0.5) * h10 - 0.5 * h11,
        h01 + 0.5 * h10 + (0.5 - b) * h11,
        b * h11,
    ]
}

/// A key's shape in cubic mode (Kochanek-Bartels): tension, continuity and
/// bias, each in [-1, 1], and a hold (the value steps to the next key's). The
/// default, all 0 and no hold, is the spec's Catmull-Rom.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct KeyShape {
    pub tension: f32,
    pub continuity: f32,
    pub bias: f32,
    pub hold: bool,
}

impl KeyShape {
    pub const DEFAULT: KeyShape = KeyShape {
        tension: 0.0,
        continuity: 0.0,
        bias: 0.0,
        hold: false,
    };

    pub fn is_default(&self) -> bool {
        *self == KeyShape::DEFAULT
    }

    /// Whether tension, continuity and bias are all 0 (the spec's tangents).
    pub fn is_smooth(&self) -> bool {
        self.tension == 0.0 && self.continuity == 0.0 && self.bias == 0.0
    }

    /// Whether each of tension, continuity and bias is a number in [-1, 1].
    pub fn is_valid(&self) -> bool {
        [self.tension, self.continuity, self.bias]
            .iter()
            .all(|v| (-1.0..=1.0).contains(v))
    }

    /// The weights of the outgoing tangent on the chords before and after
    /// the key: TS = A (P − P₋) + B (P₊ − P).
    pub fn outgoing(&self) -> (f32, f32) {
        let (t, c, b) = (self.tension, self.continuity, self.bias);
        (
            (1.0 - t) * (1.0 + c) * (1.0 + b) * 0.5,
            (1.0 - t) * (1.0 - c) * (1.0 - b) * 0.5,
        )
    }

    /// The weights of the incoming tangent on the chords before and after
    /// the key: TD = C (P − P₋) + D (P₊ − P).
    pub fn incoming(&self) -> (f32, f32) {
        let (t, c, b) = (self.tension, self.continuity, self.bias);
        (
            (1.0 - t) * (1.0 - c) * (1.0 + b) * 0.5,
            (1.0 - t) * (1.0 + c) * (1.0 - b) * 0.5,
        )
    }
}

/// Kochanek-Bartels ("Interpolating splines with local tension, continuity,
/// and bias control", SIGGRAPH 1984) as cubic Hermite weights on the four
/// control points of the segment P1 → P2 (frames `x`): the outgoing tangent
/// of P1 from `from`'s shape, the incoming one of P2 from `to`'s, each
/// chord's share as the shape says, and with `time_aware` each chord taken
/// as a slope scaled to the segment (as [`time_aware_weights`] does). With
/// both shapes 0, 0, 0 the same curve as [`catmull_rom_weights`] or
/// [`time_aware_weights`] (the timeline uses those then, bit for bit).
pub fn tcb_weights(
    x: [u32; 4],
    t: f32,
    from: &KeyShape,
    to: &KeyShape,
    time_aware: bool,
) -> Weights {
    let (r0, r3) = chord_scales(x, time_aware);
    // m1 = A r0 (P1 − P0) + B (P2 − P1),  m2 = C (P2 − P1) + D r3 (P3 − P2)
    let (a, b) = from.outgoing();
    let (c, d) = to.incoming();
    let (t2, t3) = (t * t, t * t * t);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    [
        -a * r0 * h10,
        h00 + (a * r0 - b) * h10 - c * h11,
        h01 + b * h10 + (c - d * r3) * h11,
        d * r3 * h11,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gaps_count_a_repeated_end_as_one_more_segment() {
        assert_eq!(gaps([2, 3, 10, 30]), (1.0, 7.0, 20.0));
        assert_eq!(gaps([3, 3, 6, 6]), (3.0, 3.0, 3.0));
        assert_eq!(gaps([0, 4, 10, 10]), (4.0, 6.0, 6.0));
    }

    /// The end chords' scales, and Catmull-Rom's shares as their halves, bit
    /// for bit the h/(2·h0) and h/(2·h3) the rule is written as.
    #[test]
    fn the_chord_scales_are_the_gap_ratios_and_halve_exactly() {
        assert_eq!(chord_scales([2, 3, 10, 30], true), (7.0, 0.35));
        assert_eq!(chord_scales([2, 3, 10, 30], false), (1.0, 1.0));
        assert_eq!(chord_scales([3, 3, 6, 6], true), (1.0, 1.0));
        for x0 in [0u32, 1, 3, 7] {
            for (h0, h, h3) in [(1u32, 7u32, 20u32), (3, 3, 3), (11, 5, 9), (1000, 1, 777)] {
                let x = [x0, x0 + h0, x0 + h0 + h, x0 + h0 + h + h3];
                let (r0, r3) = chord_scales(x, true);
                let (g0, g, g3) = gaps(x);
                assert_eq!((0.5 * r0).to_bits(), (g / (2.0 * g0)).to_bits(), "{x:?}");
                assert_eq!((0.5 * r3).to_bits(), (g / (2.0 * g3)).to_bits(), "{x:?}");
            }
        }
    }

    #[test]
    fn each_tangent_weight_is_kochanek_bartels() {
        // Kochanek & Bartels 1984, eqs. 8 and 9: with t = 0.5, c = 0.25,
        // b = -0.5 the four chord shares are (1-t)(1±c)(1±b)/2.
        let k = KeyShape {
            tension: 0.5,
            continuity: 0.25,
            bias: -0.5,
            hold: false,
        };
        assert_eq!(k.outgoing(), (0.15625, 0.28125));
        assert_eq!(k.incoming(), (0.09375, 0.46875));
        assert_eq!(KeyShape::DEFAULT.outgoing(), (0.5, 0.5));
        assert_eq!(KeyShape::DEFAULT.incoming(), (0.5, 0.5));
        assert!(KeyShape::DEFAULT.is_default() && KeyShape::DEFAULT.is_smooth());
        let zero = KeyShape::DEFAULT;
        for one in [
            KeyShape {
                tension: 0.5,
                ..zero
            },
            KeyShape {
                continuity: 0.5,
                ..zero
            },
            KeyShape { bias: 0.5, ..zero },
        ] {
            assert!(!one.is_smooth() && !one.is_default(), "{one:?}");
        }
        assert!(!KeyShape { hold: true, ..zero }.is_default());
    }

    #[test]
    fn spans_follow_the_spec_corner_cases() {
        let f = [0, 10, 20];
        assert_eq!(span(&f, 10), Span::Key(1));
        assert_eq!(span(&f, 25), Span::Key(2));
        assert_eq!(
            span(&f, 5),
            Span::Between {
                idx: [0, 0, 1, 2],
                t: 0.5
            }
        );
        assert_eq!(
            span(&f, 15),
            Span::Between {
                idx: [0, 1, 2, 2],
                t: 0.5
            }
        );
        assert_eq!(span(&[0], 7), Span::Key(0));
        assert_eq!(
            span(&[0, 4], 1),
            Span::Between {
                idx: [0, 0, 1, 1],
                t: 0.25
            }
        );
    }

    #[test]
    fn weights_sum_to_one() {
        for i in 0..=10 {
            let t = i as f32 / 10.0;
            for w in [
                linear_weights(t),
                catmull_rom_weights(t),
                time_aware_weights([0, 3, 10, 11], t),
            ] {
                assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn tcb_of_zero_is_the_spec_curve_and_its_weights_sum_to_one() {
        let zero = KeyShape::DEFAULT;
        let shaped = KeyShape {
            tension: 0.4,
            continuity: -0.7,
            bias: 0.3,
            hold: false,
        };
        for x in [[0, 5, 10, 15], [0, 0, 5, 10], [2, 3, 10, 30], [3, 3, 6, 6]] {
            for i in 0..=8 {
                let t = i as f32 / 8.0;
                for (w, want) in [
                    (
                        tcb_weights(x, t, &zero, &zero, false),
                        catmull_rom_weights(t),
                    ),
                    (
                        tcb_weights(x, t, &zero, &zero, true),
                        time_aware_weights(x, t),
                    ),
                ] {
                    for k in 0..4 {
                        assert!(
                            (w[k] - want[k]).abs() < 1e-6,
                            "{x:?} t={t}: {w:?} vs {want:?}"
                        );
                    }
                }
                for ta in [false, true] {
                    let w = tcb_weights(x, t, &shaped, &zero, ta);
                    assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{w:?}");
                }
            }
        }
        // Tension 1 stops at both keys: no tangent, so a smoothstep between.
        let stop = KeyShape {
            tension: 1.0,
            ..zero
        };
        let w = tcb_weights([0, 10, 20, 30], 0.5, &stop, &stop, false);
        assert_eq!(w, [0.0, 0.5, 0.5, 0.0]);
        assert!(shaped.is_valid() && !shaped.is_smooth() && !shaped.is_default());
        assert!(!KeyShape { bias: 1.5, ..zero }.is_valid());
        assert!(KeyShape { hold: true, ..zero }.is_smooth());
    }

    #[test]
    fn time_aware_equals_uniform_on_even_spacing() {
        for x in [[0, 5, 10, 15], [0, 0, 5, 10], [0, 5, 10, 10], [3, 3, 6, 6]] {
            for i in 0..=8 {
                let t = i as f32 / 8.0;
                let a = time_aware_weights(x, t);
                let b = catmull_rom_weights(t);
                for k in 0..4 {
                    assert!((a[k] - b[k]).abs() < 1e-6, "{x:?} t={t}: {a:?} vs {b:?}");
                }
            }
        }
    }
}
