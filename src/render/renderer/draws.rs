//! The frame's draw list ([`crate::render::drawlist`]): the views each
//! pass culls and coarsens by (the camera's; the light's, at the shadow
//! map's resolution and never finer than the camera's), and the passes'
//! lists built through them.

use glam::Mat4;

use super::Renderer;
use super::shadow::{SHADOW_SIZE, shadow_view};
use crate::common::frame::FrameParams;
use crate::render::cull::Frustum;
use crate::render::drawlist::{PassKind, PassView};
use crate::render::lod::LodView;
use crate::render::output::Output;

impl Renderer {
    /// The frame's draw list: the shadow casters seen by the light (when
    /// there is a shadow map), the scene's and the volumes' seen by the camera.
    pub(super) fn build_draws(&mut self, frame: &FrameParams, out: &Output, shadow: Option<Mat4>) {
        let s = self.settings;
        let v = out.scene_rect().extent;
        let camera = PassView {
            frustum: s
                .cull
                .then(|| Frustum::new(frame.shot.proj * frame.shot.view)),
            lod: s.lod.then(|| {
                LodView::new(
                    frame.shot.view,
                    frame.shot.proj,
                    v.width as f32,
                    v.height as f32,
                )
            }),
            no_finer_than: None,
            eye: frame.shot.eye,
        };
        let draws = &mut self.draws;
        draws.clear();
        if let Some(shadow) = shadow {
            // The casters' detail is what the shadow map sees of them, at
            // its own resolution.
            let light_lod = s
                .lod
                .then(|| shadow_view(frame.shot.light.position, frame.shot.bounds))
                .flatten();
            let light = PassView {
                frustum: s.cull.then(|| Frustum::new(shadow)),
                lod: light_lod.map(|(view, proj)| {
                    LodView::new(view, proj, SHADOW_SIZE as f32, SHADOW_SIZE as f32)
                }),
                no_finer_than: camera.lod,
                eye: frame.shot.light.position,
            };
            draws.add_pass(
                PassKind::Shadow,
                frame.draws,
                &self.meshes,
                &light,
                s.instancing,
            );
        }
        draws.add_pass(
            PassKind::Scene,
            frame.draws,
            &self.meshes,
            &camera,
            s.instancing,
        );
        draws.add_pass(
            PassKind::Blend,
            frame.draws,
            &self.meshes,
            &camera,
            s.instancing,
        );
        draws.add_pass(
            PassKind::Volume,
            frame.draws,
            &self.meshes,
            &camera,
            s.instancing,
        );
    }
}
