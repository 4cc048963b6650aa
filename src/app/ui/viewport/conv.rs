//! egui's points and glam's vectors, one into the other: the viewport's
//! maths is glam's ([`crate::app::gizmo`], picking), its drawing egui's.

use egui::Pos2;
use glam::Vec2 as V2;

pub(super) fn v2(p: Pos2) -> V2 {
    V2::new(p.x, p.y)
}

pub(super) fn pos(v: V2) -> Pos2 {
    Pos2::new(v.x, v.y)
}
