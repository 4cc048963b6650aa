//! What an edit reads of a history snapshot, and the one write several
//! edits share: a node's transform there (its unkeyed edit, or where the
//! timeline has it), the pose "Keyframe it" stores, and keying the camera.

use crate::anim::{CameraSpec, Interpolation, Transform};
use crate::app::history::Snapshot;

use super::EditError;

/// A node's local transform in a snapshot: its unkeyed edit, or the timeline's.
pub(super) fn transform_in(
    s: &Snapshot,
    node: usize,
    frame: u32,
    mode: Interpolation,
) -> Transform {
    match s.overrides.get(node) {
        Some(t) => *t,
        None => {
            let x = s.doc().timeline.sample_node(node, frame, mode);
            Transform {
                translation: x.translation,
                rotation_deg: x.rotation_deg,
                scale: x.scale,
            }
        }
    }
}

/// Every node's transform as "Keyframe it" stores it: the timeline's pose
/// at `frame` with the unkeyed edits over it.
pub(super) fn keyed_pose(s: &Snapshot, frame: u32, mode: Interpolation) -> Vec<Transform> {
    let mut pose = s.doc().timeline.transforms_at(frame, mode);
    for (n, t) in s.overrides.iter() {
        pose[n] = *t;
    }
    pose
}

/// Keys the camera at `frame` (a keyframe there). The first time, the other
/// keyframes get the camera the document had until now, `still`, and the
/// document's still camera goes: the keyed one wins.
pub(super) fn key_camera(
    s: &mut Snapshot,
    frame: u32,
    camera: CameraSpec,
    still: CameraSpec,
) -> Result<(), EditError> {
    let doc = s.doc_mut();
    let elsewhere = doc.camera.unwrap_or(still);
    doc.timeline.key_camera(frame, camera, elsewhere)?;
    doc.camera = None;
    Ok(())
}
