//! The nine animated values of a node's transform, one curve each in the
//! graph editor: translation, rotation (Euler degrees, as the file and the
//! handles store them) and scale, each x, y and z.

use glam::Vec3;

use super::scene::Transform;

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Property {
    Translation,
    Rotation,
    Scale,
}

/// One of the nine channels: a property and an axis (0 = x, 1 = y, 2 = z).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Channel {
    pub property: Property,
    pub axis: usize,
}

impl Channel {
    /// All nine, translation x first, scale z last.
    pub const ALL: [Channel; 9] = {
        let mut all = [Channel {
            property: Property::Translation,
            axis: 0,
        }; 9];
        let mut i = 0;
        while i < 9 {
            all[i] = Channel {
                property: match i / 3 {
                    0 => Property::Translation,
                    1 => Property::Rotation,
                    _ => Property::Scale,
                },
                axis: i % 3,
            };
            i += 1;
        }
        all
    };

    /// Its place in [`Channel::ALL`].
    pub fn index(self) -> usize {
        let p = match self.property {
            Property::Translation => 0,
            Property::Rotation => 1,
            Property::Scale => 2,
        };
        p * 3 + self.axis
    }

    /// "translation x", "rotation z", ...
    pub fn name(self) -> String {
        let p = match self.property {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
        };
        format!("{p} {}", ["x", "y", "z"][self.axis])
    }

    fn vector(self, t: &Transform) -> Vec3 {
        match self.property {
            Property::Translation => t.translation,
            Property::Rotation => t.rotation_deg,
            Property::Scale => t.scale,
        }
    }

    /// The channel's value in `t`.
    pub fn get(self, t: &Transform) -> f32 {
        self.vector(t)[self.axis]
    }

    /// `t` with the channel's value set to `value`.
    pub fn set(self, t: &Transform, value: f32) -> Transform {
        let mut out = *t;
        let v = match self.property {
            Property::Translation => &mut out.translation,
            Property::Rotation => &mut out.rotation_deg,
            Property::Scale => &mut out.scale,
        };
        v[self.axis] = value;
        out
    }

    /// All nine values of `t`, in the order of [`Channel::ALL`].
    pub fn values(t: &Transform) -> [f32; 9] {
        Channel::ALL.map(|c| c.get(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_reads_and_writes_its_own_value() {
        let t = Transform {
            translation: Vec3::new(1.0, 2.0, 3.0),
            rotation_deg: Vec3::new(4.0, 5.0, 6.0),
            scale: Vec3::new(7.0, 8.0, 9.0),
        };
        assert_eq!(
            Channel::values(&t),
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
        );
        for (i, c) in Channel::ALL.into_iter().enumerate() {
            assert_eq!(c.index(), i);
            let u = c.set(&t, -1.0);
            let mut want = Channel::values(&t);
            want[i] = -1.0;
            assert_eq!(Channel::values(&u), want, "{}", c.name());
        }
        assert_eq!(Channel::ALL[4].name(), "rotation y");
        assert_eq!(Channel::ALL[8].name(), "scale z");
        assert_eq!(Channel::ALL[0].name(), "translation x");
    }
}
