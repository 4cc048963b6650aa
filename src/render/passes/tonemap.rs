//! Tone mapping (glsl/tonemap.frag): the HDR picture with exposure and the
//! bloom added, through PBR Neutral, into the sRGB output.

use ash::vk;

use super::Recorder;
use super::scene::AS_COLOR;
use crate::frame::CLEAR;
use crate::render::renderer::Output;
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Records the tone map into `out` (which it clears around the viewport),
/// scaling the scene up when it was drawn smaller (through
/// `targets.lowered`). The bloom chain is read (times this frame's
/// strength, which may be 0) at the view's size.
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
    let lowered = out.scene_rect() != out.viewport;
    if lowered {
        // Tone-map at the scene's size, then scale that up into the view:
        // the full-size pass is one lookup a pixel.
        let small = &targets.lowered;
        small.discard();
        small.transition(r.ctx, r.cmd, AS_COLOR);
        let rect = out.scene_rect();
        render_into(r, targets, small.view, rect, rect, r.pipelines.tonemap);
        small.transition(
            r.ctx,
            r.cmd,
            (
                P::FRAGMENT_SHADER,
                A::SHADER_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
    }
    let into_view = if lowered {
        r.pipelines.upscale
    } else {
        r.pipelines.tonemap
    };
    let whole = vk::Rect2D::default().extent(out.extent);
    render_into(r, targets, out.view, whole, out.viewport, into_view);
    r.stamp("tone map");
}

/// A full-screen pass with `pipeline` into `view`, clearing `area`, drawn
/// in `viewport`.
fn render_into(
    r: &Recorder,
    targets: &SceneTargets,
    view: vk::ImageView,
    area: vk::Rect2D,
    viewport: vk::Rect2D,
    pipeline: vk::Pipeline,
) {
    let colors = [vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: CLEAR },
        })];
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colors);
    // SAFETY: recording; the view is the targets' or the caller's output, which outlive the
    // submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    r.viewport(viewport);
    r.bind_sets(&[r.frame_set, targets.set]);
    r.fullscreen(pipeline);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
}
