//! The shadow map: the casters' depth seen from the point light, into a
//! spot shadow map aimed at the scene's bounds (see `shadow_matrix`).

use ash::vk;

use super::Recorder;
use crate::render::drawlist::Item;
use crate::render::memory::{Image, Use};

/// How the scene's shaders read the shadow map.
pub const SAMPLED: Use = (
    vk::PipelineStageFlags2::FRAGMENT_SHADER,
    vk::AccessFlags2::SHADER_READ,
    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
);

/// Depth-tested and written by the pass.
const ATTACHMENT: Use = (
    vk::PipelineStageFlags2::from_raw(
        vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
            | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
    ),
    vk::AccessFlags2::from_raw(
        vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
            | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
    ),
    vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
);

/// Draws `casters` into `map` (square), leaving it ready to be sampled.
pub fn record(r: &Recorder, map: &Image, casters: &[Item]) {
    map.discard();
    map.transition(r.ctx, r.cmd, ATTACHMENT);
    let size = vk::Extent2D {
        width: map.extent.width,
        height: map.extent.height,
    };
    let attachment = vk::RenderingAttachmentInfo::default()
        .image_view(map.view)
        .image_layout(ATTACHMENT.2)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D::default().extent(size))
        .layer_count(1)
        .depth_attachment(&attachment);
    // SAFETY: recording; the map is the renderer's and outlives the submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    r.viewport(vk::Rect2D::default().extent(size));
    r.bind_sets(&[r.frame_set]);
    // Slope-scaled bias against acne; the receivers add a normal offset.
    // SAFETY: recording; the shadow pipeline declares depth bias dynamic.
    unsafe { r.ctx.device.cmd_set_depth_bias(r.cmd, 1.25, 0.0, 2.0) };
    r.draw_items(casters);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    map.transition(r.ctx, r.cmd, SAMPLED);
    r.stamp("shadow");
}
