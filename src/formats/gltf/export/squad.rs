//! Squad (our smooth rotations in cubic mode) for glTF, which has none:
//! glTF's LINEAR slerp through enough of our frames to stay within
//! [`SQUAD_TOLERANCE`] of it.

use glam::Quat;

use super::keys::sign_matched;
use crate::anim::curve::Interpolation;
use crate::anim::rotation::{angle_between, slerp};
use crate::anim::timeline::Timeline;

/// Largest angle (radians) between our squad and the slerp through the
/// frames [`dense_rotations`] keeps, at any frame.
pub const SQUAD_TOLERANCE: f32 = 2e-5;

/// A node's rotation under squad (cubic mode) as frames and quaternions for
/// glTF's LINEAR: every keyframe, and in each segment between keys the
/// fewest evenly spread frames (1, 2, 4, … parts, up to every frame) with
/// which slerp between them stays within [`SQUAD_TOLERANCE`] of our squad at
/// every frame; the quaternions [`sign_matched`].
pub(super) fn dense_rotations(tl: &Timeline, node: usize) -> (Vec<u32>, Vec<Quat>) {
    let at = |f: u32| tl.sample_node(node, f, Interpolation::Cubic).rotation;
    let keys = tl.node_frames(node);
    let mut frames = vec![0];
    for pair in keys.windows(2) {
        let (f0, f1) = (pair[0], pair[1]);
        let ours: Vec<Quat> = (f0..=f1).map(at).collect();
        let gap = f1 - f0;
        let mut parts = 1;
        let pick = |parts: u32| -> Vec<u32> {
            let mut v: Vec<u32> = (0..=parts).map(|j| f0 + (j * gap) / parts).collect();
            v.dedup();
            v
        };
        let fits = |kept: &[u32]| {
            kept.windows(2).all(|w| {
                let (a, b) = (ours[(w[0] - f0) as usize], ours[(w[1] - f0) as usize]);
                (w[0]..=w[1]).all(|f| {
                    let t = (f - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(slerp(a, b, t), ours[(f - f0) as usize]) <= SQUAD_TOLERANCE
                })
            })
        };
        while parts < gap && !fits(&pick(parts)) {
            parts = (parts * 2).min(gap);
        }
        frames.extend(pick(parts).into_iter().skip(1));
    }
    let track = sign_matched(frames.iter().map(|&f| at(f)));
    (frames, track)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::curve::RotationCurve;
    use crate::anim::scene::Transform;
    use glam::Vec3;

    /// Squad through two keys is a slerp: the export keeps only the keys;
    /// through three uneven ones it needs frames between, but not all.
    #[test]
    fn squad_is_written_with_the_fewest_frames_that_keep_it() {
        use crate::anim::scene::Scene;
        let mut scene = Scene::new();
        scene.add("spun", None, None).unwrap();
        let turned = |deg: [f32; 3]| Transform {
            rotation_deg: Vec3::from(deg),
            ..Transform::default()
        };
        let mut tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
        tl.set_length(80);
        tl.set_rotation_curve(RotationCurve::Squad);
        tl.key_nodes(40, &[(0, turned([0.0, 40.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert_eq!(frames, [0, 40]);
        assert_eq!(track.len(), 2);
        // Turning a little faster after frame 40.
        tl.key_nodes(80, &[(0, turned([0.0, 82.0, 0.0]))]).unwrap();
        let (frames, track) = dense_rotations(&tl, 0);
        assert!(frames.len() > 3 && frames.len() < 81, "{frames:?}");
        assert!(frames.contains(&40) && frames.contains(&80));
        // What was kept plays within the tolerance at every frame.
        for (f, q) in frames.windows(2).zip(track.windows(2)) {
            for g in f[0]..=f[1] {
                let t = (g - f[0]) as f32 / (f[1] - f[0]) as f32;
                let ours = tl.sample_node(0, g, Interpolation::Cubic).rotation;
                assert!(angle_between(slerp(q[0], q[1], t), ours) <= SQUAD_TOLERANCE * 1.01);
            }
        }
        // The second segment evenly in a power of two of parts, and the
        // fewest: half as many would leave a frame beyond the tolerance.
        let parts = frames.iter().filter(|&&f| f > 40).count() as u32;
        assert!(parts.is_power_of_two() && parts > 1, "{frames:?}");
        let spread = |parts: u32| (0..=parts).map(move |j| 40 + j * 40 / parts);
        assert!(spread(parts).eq(frames.iter().copied().filter(|&f| f >= 40)));
        let half: Vec<u32> = spread(parts / 2).collect();
        let worst = half
            .windows(2)
            .flat_map(|w| {
                let (a, b) = (
                    tl.sample_node(0, w[0], Interpolation::Cubic).rotation,
                    tl.sample_node(0, w[1], Interpolation::Cubic).rotation,
                );
                let tl = &tl;
                (w[0]..=w[1]).map(move |g| {
                    let t = (g - w[0]) as f32 / (w[1] - w[0]) as f32;
                    angle_between(
                        slerp(a, b, t),
                        tl.sample_node(0, g, Interpolation::Cubic).rotation,
                    )
                })
            })
            .fold(0.0f32, f32::max);
        assert!(worst > SQUAD_TOLERANCE, "{parts} parts: {worst}");
    }
}
