//! glTF's animation curves as a viewer evaluates them (glTF 2.0 §3.11 and
//! Appendix C): STEP, LINEAR (slerp for rotations) and CUBICSPLINE (cubic
//! Hermite with tangents scaled by the segment's duration; rotations
//! normalised after). Before the first key and after the last the curve
//! holds the end value. The importer fits our keyframes to these.

use glam::{Quat, Vec3, Vec4};

use crate::anim::rotation::slerp;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interp {
    Step,
    Linear,
    CubicSpline,
}

/// One channel's sampler: key times in seconds (strictly increasing), and
/// per key one value, or (in-tangent, value, out-tangent) for CUBICSPLINE.
/// Vectors are held in the first three lanes of a `Vec4`.
#[derive(Clone, Debug)]
pub struct Track {
    pub times: Vec<f32>,
    pub values: Vec<Vec4>,
    pub interp: Interp,
    pub rotation: bool,
}

impl Track {
    fn key(&self, k: usize) -> Vec4 {
        match self.interp {
            Interp::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    fn finish(&self, v: Vec4) -> Vec4 {
        if self.rotation {
            v.try_normalize().unwrap_or(Vec4::W)
        } else {
            v
        }
    }

    /// The value at time `t` (seconds).
    pub fn at(&self, t: f32) -> Vec4 {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.finish(self.key(0));
        }
        if t >= self.times[n - 1] {
            return self.finish(self.key(n - 1));
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let td = self.times[k + 1] - self.times[k];
        let s = (t - self.times[k]) / td;
        if s == 0.0 {
            // On a key (every frame of a BVH file's motion): every
            // interpolation gives the key itself.
            return self.finish(self.key(k));
        }
        match self.interp {
            Interp::Step => self.finish(self.key(k)),
            Interp::Linear if self.rotation => {
                let q = slerp(
                    Quat::from_vec4(self.key(k)),
                    Quat::from_vec4(self.key(k + 1)),
                    s,
                );
                Vec4::from(q)
            }
            Interp::Linear => self.key(k).lerp(self.key(k + 1), s),
            Interp::CubicSpline => {
                let (v0, b0) = (self.values[3 * k + 1], self.values[3 * k + 2]);
                let (a1, v1) = (self.values[3 * k + 3], self.values[3 * k + 4]);
                let (s2, s3) = (s * s, s * s * s);
                let v = v0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                    + b0 * (td * (s3 - 2.0 * s2 + s))
                    + v1 * (-2.0 * s3 + 3.0 * s2)
                    + a1 * (td * (s3 - s2));
                self.finish(v)
            }
        }
    }

    /// The last key time.
    pub fn end(&self) -> f32 {
        *self.times.last().expect("a track has keys")
    }
}

/// A node property over time: a track, or the node's own constant value.
#[derive(Clone, Debug)]
pub enum Channel {
    Fixed(Vec4),
    Track(Track),
}

impl Channel {
    pub fn at(&self, t: f32) -> Vec4 {
        match self {
            Channel::Fixed(v) => *v,
            Channel::Track(track) => track.at(t),
        }
    }
}

/// A node's translation, rotation and scale over time, and the weights of
/// its mesh's morph targets (one scalar channel per target, in lane 0;
/// none for a node without).
#[derive(Clone, Debug)]
pub struct NodeCurves {
    pub translation: Channel,
    pub rotation: Channel,
    pub scale: Channel,
    pub weights: Vec<Channel>,
}

impl NodeCurves {
    /// Constant: the node's own TRS.
    pub fn fixed(translation: Vec3, rotation: Quat, scale: Vec3) -> Self {
        NodeCurves {
            translation: Channel::Fixed(translation.extend(0.0)),
            rotation: Channel::Fixed(Vec4::from(rotation)),
            scale: Channel::Fixed(scale.extend(0.0)),
            weights: Vec::new(),
        }
    }

    /// (translation, rotation, scale) at time `t`.
    pub fn at(&self, t: f32) -> (Vec3, Quat, Vec3) {
        (
            self.translation.at(t).truncate(),
            Quat::from_vec4(self.rotation.at(t)),
            self.scale.at(t).truncate(),
        )
    }

    /// The morph target weights at time `t`.
    pub fn weights_at(&self, t: f32) -> Vec<f32> {
        self.weights.iter().map(|c| c.at(t).x).collect()
    }

    /// Key times of every track.
    pub fn times(&self) -> impl Iterator<Item = f32> + '_ {
        [&self.translation, &self.rotation, &self.scale]
            .into_iter()
            .chain(&self.weights)
            .flat_map(|c| match c {
                Channel::Track(t) => t.times.as_slice(),
                Channel::Fixed(_) => &[],
            })
            .copied()
    }
}
