//! What the environment cube is drawn from: the sky, the light (the floor's
//! light), the point it is seen from (the middle of the
//! scene's bounds) and whether the endless floor is in it. Two frames with
//! the same [`CubeLook`] share one cube; a frame with another draws it
//! anew. Also the push constants of glsl/env_sky.comp, and the fog
//! distances every surface and the cube fade by.

use glam::Vec3;

use crate::common::frame::{Light, Shot, Sky};

/// Everything the environment cube's pixels depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeLook {
    pub sky: Sky,
    pub light: Light,
    /// Where the cube is seen from: the middle of the scene's bounds.
    pub center: Vec3,
    /// The fog's start and full distance from the centre.
    pub fog: [f32; 2],
    /// The endless floor is drawn (the sky is on and the scene has one).
    pub floor: bool,
}

/// Fog's start and full distance from a point `from`: it begins past the
/// far side of the scene (`bounds`) and is full a few scene-sizes out, so
/// the scene stays clear and the floor's far edge fades.
pub fn fog_distances(bounds: (Vec3, Vec3), from: Vec3) -> [f32; 2] {
    let (lo, hi) = bounds;
    let center = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1.0);
    let to_center = (center - from).length();
    [to_center + radius * 0.6, to_center + radius * 3.0]
}

impl CubeLook {
    /// The cube of `shot`'s sky; its floor only where the sky is drawn
    /// (`sky_drawn`: the settings' sky) and the sky has one.
    pub fn of(shot: &Shot, sky_drawn: bool) -> CubeLook {
        let (lo, hi) = shot.bounds;
        let center = (lo + hi) * 0.5;
        CubeLook {
            sky: shot.sky,
            light: shot.light,
            center,
            fog: fog_distances(shot.bounds, center),
            floor: sky_drawn && shot.sky.floor.is_some(),
        }
    }

    /// The `Look` push constants of glsl/env_sky.comp for a cube `size`
    /// texels wide: seven vec4s.
    pub fn push(&self, size: u32) -> [f32; 28] {
        let s = &self.sky;
        let v = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        let rows = [
            v(s.zenith, size as f32),
            v(s.horizon, if self.floor { 1.0 } else { 0.0 }),
            v(s.ground, s.floor.unwrap_or(0.0)),
            v(self.light.position, 1.0),
            v(self.light.color, 1.0),
            v(self.center, 1.0),
            [self.fog[0], self.fog[1], 0.0, 0.0],
        ];
        let mut out = [0.0; 28];
        for (i, r) in rows.iter().enumerate() {
            out[i * 4..i * 4 + 4].copy_from_slice(r);
        }
        out
    }
}

/// f32s as the bytes a push constant takes.
pub fn push_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::shaders;
    use crate::render::spirv::{BlockKind, spirv_block_offsets};
    use glam::Mat4;

    fn shot(floor: Option<f32>) -> Shot {
        Shot {
            view: Mat4::IDENTITY,
            proj: Mat4::IDENTITY,
            eye: Vec3::new(0.0, 1.0, 9.0),
            light: Light {
                position: Vec3::new(3.0, 5.0, 2.0),
                color: Vec3::new(1.0, 0.9, 0.8),
            },
            sky: Sky {
                zenith: Vec3::new(0.1, 0.2, 0.4),
                horizon: Vec3::new(0.5, 0.55, 0.6),
                ground: Vec3::new(0.3, 0.28, 0.26),
                floor,
            },
            bounds: (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(3.0, 2.0, 1.0)),
            clear: [0.0; 4],
        }
    }

    #[test]
    fn the_cube_is_seen_from_the_middle_with_the_fog_measured_from_there() {
        let look = CubeLook::of(&shot(Some(-0.5)), true);
        assert_eq!(look.center, Vec3::new(1.0, 1.0, 0.0));
        // Radius: half the diagonal of 4 x 2 x 2, sqrt(24) / 2.
        let r = 24f32.sqrt() / 2.0;
        assert!((look.fog[0] - 0.6 * r).abs() < 1e-5, "{:?}", look.fog);
        assert!((look.fog[1] - 3.0 * r).abs() < 1e-5, "{:?}", look.fog);
        assert!(look.floor);
        // From the eye the fog starts beyond the centre's distance.
        let from_eye = fog_distances(shot(None).bounds, Vec3::new(1.0, 1.0, 9.0));
        assert!((from_eye[0] - (9.0 + 0.6 * r)).abs() < 1e-5);
        // A small scene fogs as a unit-radius one.
        let tiny = fog_distances((Vec3::ZERO, Vec3::splat(0.1)), Vec3::splat(0.05));
        assert_eq!(tiny, [0.6, 3.0]);
    }

    #[test]
    fn the_floor_is_in_the_cube_only_where_it_is_drawn() {
        assert!(!CubeLook::of(&shot(Some(-0.5)), false).floor);
        assert!(!CubeLook::of(&shot(None), true).floor);
        // Another sky, light or floor is another cube; the camera is not.
        let a = CubeLook::of(&shot(Some(-0.5)), true);
        let mut moved = shot(Some(-0.5));
        moved.eye = Vec3::new(5.0, 5.0, 5.0);
        moved.view = Mat4::from_translation(Vec3::ONE);
        assert_eq!(CubeLook::of(&moved, true), a);
        let mut lit = shot(Some(-0.5));
        lit.light.color = Vec3::ONE;
        assert_ne!(CubeLook::of(&lit, true), a);
        assert_ne!(CubeLook::of(&shot(Some(-0.25)), true), a);
    }

    #[test]
    fn the_push_constants_are_the_shaders_look_block() {
        let look = CubeLook::of(&shot(Some(-0.5)), true);
        let p = look.push(128);
        assert_eq!(&p[0..4], &[0.1, 0.2, 0.4, 128.0]);
        assert_eq!(&p[4..8], &[0.5, 0.55, 0.6, 1.0]);
        assert_eq!(&p[8..12], &[0.3, 0.28, 0.26, -0.5]);
        assert_eq!(&p[12..15], &[3.0, 5.0, 2.0]);
        assert_eq!(&p[16..19], &[1.0, 0.9, 0.8]);
        assert_eq!(&p[20..23], &[1.0, 1.0, 0.0]);
        assert_eq!(&p[24..26], &look.fog);
        assert_eq!(push_bytes(&p).len(), 112);
        let words = shaders::words(shaders::ENV_SKY_COMP);
        let offsets = spirv_block_offsets(&words, BlockKind::PushConstant).expect("env_sky.comp");
        assert_eq!(offsets, (0..7).map(|i| i * 16).collect::<Vec<u32>>());
        let no_floor = CubeLook::of(&shot(None), true).push(64);
        assert_eq!(&no_floor[4..8], &[0.5, 0.55, 0.6, 0.0]);
        assert_eq!(no_floor[11], 0.0);
    }
}
