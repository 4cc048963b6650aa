//! The stage of an imported document: camera, light and sky from our scene
//! extras, else the file's first perspective camera and first
//! KHR_lights_punctual light, where they are at frame 0.

use glam::{Mat4, Vec3};
use serde_json::Value;

use crate::anim::curve::Interpolation;
use crate::anim::document::Document;
use crate::anim::pose::Pose;
use crate::anim::stage_spec::{CameraSpec, LightSpec, SkySpec};

/// Camera and light: ours from the extras, else the file's first
/// perspective camera and first punctual light, where they are at frame 0.
pub(super) fn stage_from(
    gltf: &gltf::Gltf,
    from_gltf: &[Option<usize>],
    doc: &mut Document,
    extras: Option<&Value>,
) {
    stage_from_extras(doc, extras);
    if doc.camera.is_some() && doc.light.is_some() {
        return;
    }
    let tl = &doc.timeline;
    let mut pose = Pose::new(tl.scene());
    pose.update(tl, 0, Interpolation::Linear);
    let world = |g: usize| from_gltf[g].map(|i| pose.world(i));
    if doc.camera.is_none() {
        doc.camera = first_camera(gltf, world);
    }
    if doc.light.is_none() {
        doc.light = first_light(gltf, world);
    }
}

/// The camera, light and sky of our scene extras, each where it is one
/// that can be drawn.
fn stage_from_extras(doc: &mut Document, extras: Option<&Value>) {
    let get = |key: &str| extras.and_then(|v| v.get(key)).cloned();
    doc.camera = get("camera")
        .and_then(|v| serde_json::from_value::<CameraSpec>(v).ok())
        .filter(|c| {
            let (eye, target) = (Vec3::from(c.eye), Vec3::from(c.target));
            eye.is_finite()
                && target.is_finite()
                && eye != target
                && c.fov_deg > 1.0
                && c.fov_deg < 170.0
        });
    doc.light = get("light")
        .and_then(|v| serde_json::from_value::<LightSpec>(v).ok())
        .filter(|l| {
            Vec3::from(l.position).is_finite()
                && Vec3::from(l.color).is_finite()
                && Vec3::from(l.color).min_element() >= 0.0
                && l.intensity.is_finite()
                && l.intensity >= 0.0
        });
    doc.sky = get("sky")
        .and_then(|v| serde_json::from_value::<SkySpec>(v).ok())
        .filter(|s| {
            [s.zenith, s.horizon, s.ground]
                .iter()
                .all(|c| Vec3::from(*c).is_finite() && Vec3::from(*c).min_element() >= 0.0)
        });
}

/// The first perspective camera on a node in the scene (`world`: a glTF
/// node's world matrix at frame 0, None outside the scene).
fn first_camera(gltf: &gltf::Gltf, world: impl Fn(usize) -> Option<Mat4>) -> Option<CameraSpec> {
    for node in gltf.nodes() {
        let (Some(cam), Some(m)) = (node.camera(), world(node.index())) else {
            continue;
        };
        if let gltf::camera::Projection::Perspective(p) = cam.projection() {
            let eye = m.transform_point3(Vec3::ZERO);
            let forward = m.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
            let distance = eye.length().max(1.0);
            return Some(CameraSpec {
                eye: eye.to_array(),
                target: (eye + forward * distance).to_array(),
                fov_deg: p.yfov().to_degrees().clamp(1.5, 169.0),
            });
        }
    }
    None
}

/// The first punctual light on a node in the scene (`world` as for
/// [`first_camera`]).
fn first_light(gltf: &gltf::Gltf, world: impl Fn(usize) -> Option<Mat4>) -> Option<LightSpec> {
    for node in gltf.nodes() {
        let (Some(light), Some(m)) = (node.light(), world(node.index())) else {
            continue;
        };
        let position = match light.kind() {
            gltf::khr_lights_punctual::Kind::Directional => {
                // Far back along the light's direction (it shines down −Z).
                m.transform_vector3(Vec3::Z).normalize_or(Vec3::Y) * 50.0
            }
            _ => m.transform_point3(Vec3::ZERO),
        };
        return Some(LightSpec {
            position: position.to_array(),
            color: light.color().map(|c| c.max(0.0)),
            intensity: 1.0,
        });
    }
    None
}
