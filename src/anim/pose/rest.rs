//! A scene's rest pose: where each node is before any animation moves it.

use glam::Mat4;

use crate::anim::Interpolation;
use crate::anim::timeline::Timeline;

/// Each node's world matrix at rest: a skin's joints as they were bound
/// (their inverse bind matrices), every other node at its frame-0 pose
/// under its parent's rest.
pub fn rest_world(tl: &Timeline) -> Vec<Mat4> {
    let scene = tl.scene();
    let mut bound: Vec<Option<Mat4>> = vec![None; scene.len()];
    for skin in scene.meshes().iter().filter_map(|m| m.skin.as_ref()) {
        for (name, ibm) in skin.joints.iter().zip(&skin.inverse_bind) {
            if let Some(j) = scene.index_of(name) {
                bound[j] = Some(ibm.inverse());
            }
        }
    }
    let first = tl.sample(0, Interpolation::Linear);
    let mut world: Vec<Mat4> = Vec::with_capacity(scene.len());
    for (i, node) in scene.nodes().iter().enumerate() {
        let s = &first[i];
        let local = Mat4::from_scale_rotation_translation(s.scale, s.rotation, s.translation);
        world.push(bound[i].unwrap_or_else(|| node.parent.map_or(local, |p| world[p] * local)));
    }
    world
}
