//! Checks of the numbers a file gives that serde's types do not make:
//! finite vectors, and the still camera, the light and the sky.

use glam::Vec3;

use super::error::Problem;
use crate::anim::stage_spec::{CameraSpec, LightSpec, SkySpec};

/// `v` as a vector, if every part is finite; `what` names it in the error.
pub(super) fn finite_vec3(v: [f32; 3], what: impl Fn() -> String) -> Result<Vec3, Problem> {
    let v = Vec3::from(v);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Problem::NotFinite {
            what: what(),
            value: v,
        })
    }
}

/// The still camera, the light and the sky, as far as the file gives them.
pub(super) fn check_stage(
    camera: Option<&CameraSpec>,
    light: Option<&LightSpec>,
    sky: Option<&SkySpec>,
) -> Result<(), Problem> {
    if let Some(c) = camera {
        let eye = finite_vec3(c.eye, || "camera eye".into())?;
        let target = finite_vec3(c.target, || "camera target".into())?;
        if eye == target {
            return Err(Problem::CameraEyeIsTarget);
        }
        if !(c.fov_deg > 1.0 && c.fov_deg < 170.0) {
            return Err(Problem::BadFov(c.fov_deg));
        }
    }
    if let Some(l) = light {
        finite_vec3(l.position, || "light position".into())?;
        let c = finite_vec3(l.color, || "light color".into())?;
        if c.min_element() < 0.0 {
            return Err(Problem::NegativeColor {
                what: "light color",
                value: c,
            });
        }
        if !(l.intensity.is_finite() && l.intensity >= 0.0) {
            return Err(Problem::BadIntensity(l.intensity));
        }
    }
    if let Some(s) = sky {
        for (what, c) in [
            ("sky zenith", s.zenith),
            ("sky horizon", s.horizon),
            ("sky ground", s.ground),
        ] {
            let c = finite_vec3(c, || what.into())?;
            if c.min_element() < 0.0 {
                return Err(Problem::NegativeColor { what, value: c });
            }
        }
    }
    Ok(())
}
