//! Checks of the numbers a file gives that serde's types do not make.

use glam::Vec3;

use super::error::Problem;

/// `v` as a vector, if every part is finite; `what` names it in the error.
pub(super) fn vec3(v: [f32; 3], what: impl Fn() -> String) -> Result<Vec3, Problem> {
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
