//! A frame's uniform block (`FrameUniforms`, glsl/common.glsl's `Frame`):
//! the camera, the light and whether it casts shadows, the sky, fog and
//! exposure, bloom's strength, and where the scene, the view and the
//! lowered picture lie.

use ash::vk;
use glam::Mat4;

use super::Renderer;
use super::shadow::{SHADOW_SIZE, shadow_matrix};
use crate::common::frame::FrameParams;
use crate::render::environment::look::fog_distances;
use crate::render::layout::FrameUniforms;
use crate::render::output::{Band, Output};
use crate::render::targets::SceneTargets;
use crate::render::volume_scale::volume_divisor;

/// The bloom chain starts at a quarter of the picture's size: the glow
/// the half-size level added (about a fifth of the whole, measured on the
/// reel's bloom picture) is made up by this gain, so `bloom_strength` means
/// what it meant with five levels from half size.
const BLOOM_GAIN: f32 = 1.25;

impl Renderer {
    /// The frame's uniform block, and the shadow map's projection when
    /// this frame casts shadows.
    pub(super) fn uniforms(
        &self,
        frame: &FrameParams,
        targets: &SceneTargets,
        out: &Output,
        band: Option<Band>,
    ) -> (FrameUniforms, Option<Mat4>) {
        let shadow = self
            .shadows_on(out)
            .then(|| shadow_matrix(frame.shot.light.position, frame.shot.bounds))
            .flatten();
        // Fog begins past the far side of the scene and is full a few
        // scene-sizes out: the scene stays clear, the floor's far edge fades.
        let [fog_start, fog_full] = fog_distances(frame.shot.bounds, frame.shot.eye);
        let fog = [
            fog_start,
            fog_full,
            self.settings.exposure,
            // Bloom reads the whole picture: only the last band has it.
            if self.bloom_on(out) && band.is_none_or(Band::last) {
                self.settings.bloom_strength * BLOOM_GAIN
            } else {
                0.0
            },
        ];
        let v = out.scene_rect();
        let o = out.viewport;
        // What the upscale reads: this frame's lowered picture, or (while
        // bands are drawn) the one kept from the last lowered frame.
        let l = match band {
            Some(_) => self.kept_lowered(targets, out).unwrap_or_default(),
            None => v,
        };
        let u = FrameUniforms {
            view: frame.shot.view.to_cols_array(),
            proj: frame.shot.proj.to_cols_array(),
            shadow: shadow.unwrap_or(Mat4::IDENTITY).to_cols_array(),
            inv_view_proj: (frame.shot.proj * frame.shot.view)
                .inverse()
                .to_cols_array(),
            camera_pos: frame
                .shot
                .eye
                .extend(volume_divisor(&out.fidelity, self.settings.hdr) as f32)
                .into(),
            light_pos: frame
                .shot
                .light
                .position
                .extend(if shadow.is_some() { 1.0 } else { 0.0 })
                .into(),
            light_color: frame
                .shot
                .light
                .color
                .extend(if self.settings.dither { 1.0 } else { 0.0 })
                .into(),
            sky_zenith: frame.shot.sky.zenith.extend(1.0).into(),
            sky_horizon: frame
                .shot
                .sky
                .horizon
                .extend(if frame.shot.sky.floor.is_some() {
                    1.0
                } else {
                    0.0
                })
                .into(),
            ground: frame
                .shot
                .sky
                .ground
                .extend(frame.shot.sky.floor.unwrap_or(0.0))
                .into(),
            fog: if self.settings.sky {
                fog
            } else {
                // No sky: no fog toward it.
                [f32::MAX, f32::MAX, fog[2], fog[3]]
            },
            time: [
                frame.time,
                1.0 / SHADOW_SIZE as f32,
                targets.extent.width as f32,
                targets.extent.height as f32,
            ],
            viewport: rect_floats(v),
            output: rect_floats(o),
            lowered: rect_floats(l),
        };
        (u, shadow)
    }
}

/// A rectangle as the shaders read it: x, y, width, height, in pixels.
fn rect_floats(r: vk::Rect2D) -> [f32; 4] {
    [
        r.offset.x as f32,
        r.offset.y as f32,
        r.extent.width as f32,
        r.extent.height as f32,
    ]
}
