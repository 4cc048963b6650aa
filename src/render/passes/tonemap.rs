//! Tone mapping (glsl/tonemap.frag): the HDR picture with exposure and the
//! bloom added, through PBR Neutral, into the sRGB output.

use ash::vk;

use super::Recorder;
use crate::frame::CLEAR;
use crate::render::renderer::Output;
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Records the tone map into `out` (which it clears around the viewport),
/// scaling the scene up when it was drawn smaller. The bloom chain is read
/// (times this frame's strength, which may be 0) at the view's size.
pub fn record(r: &Recorder, targets: &SceneTargets, out: &Output) {
    targets.hdr.transition(
        r.ctx,
        r.cmd,
        (
            P::FRAGMENT_SHADER,
            A::SHADER_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
    );
    if targets.has_bloom {
        targets.bloom.transition(
            r.ctx,
            r.cmd,
            (P::FRAGMENT_SHADER, A::SHADER_READ, L::GENERAL),
        );
    }
    let colors = [vk::RenderingAttachmentInfo::default()
        .image_view(out.view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: CLEAR },
        })];
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D::default().extent(out.extent))
        .layer_count(1)
        .color_attachments(&colors);
    // SAFETY: recording; the output view is the caller's and outlives the submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    r.viewport(out.viewport);
    r.bind_sets(&[r.frame_set, targets.set]);
    let scaled = out.scene_rect() != out.viewport;
    r.fullscreen(if scaled {
        r.pipelines.upscale
    } else {
        r.pipelines.tonemap
    });
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    r.stamp("tone map");
}
