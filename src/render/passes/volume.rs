//! Volumes (the flame): ray-marched inside their node's box and added onto
//! the resolved picture, one sample, clipped by the scene's depth, which
//! they sample.

use ash::vk;

use super::{AS_COLOR, Recorder};
use crate::render::drawlist::Item;
use crate::render::output::Output;
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Records the volumes onto the scene pass's picture, in `rect` of the
/// targets (where the scene was drawn), within `area` of it (all of it, or
/// the band drawn this frame).
pub fn record(
    r: &Recorder,
    targets: &SceneTargets,
    out: &Output,
    rect: vk::Rect2D,
    area: vk::Rect2D,
    items: &[Item],
) {
    targets.sampled_depth().transition(
        r.ctx,
        r.cmd,
        (
            P::FRAGMENT_SHADER,
            A::SHADER_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
    );
    if targets.has_hdr {
        targets.hdr.transition(r.ctx, r.cmd, AS_COLOR);
    } else {
        // The caller's output, which the scene pass wrote: read and added to.
        let memory = [vk::MemoryBarrier2::default()
            .src_stage_mask(P::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(P::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE)];
        // SAFETY: recording outside a rendering.
        unsafe {
            r.ctx.device.cmd_pipeline_barrier2(
                r.cmd,
                &vk::DependencyInfo::default().memory_barriers(&memory),
            )
        };
    }
    let colors = [vk::RenderingAttachmentInfo::default()
        .image_view(targets.resolved_view(out))
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)];
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colors);
    // SAFETY: recording; the attachment view is the targets' or the output's, both outliving
    // the submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    r.viewport(rect);
    r.scissor(area);
    r.bind_sets(&[r.frame_set, targets.set]);
    r.draw_items(items);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    r.stamp("volume");
}
