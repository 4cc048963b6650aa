//! Volumes (the flame): ray-marched inside their node's box, clipped by the
//! scene's depth, which they sample, and added onto the resolved picture.
//! At divisor 1 (without HDR) straight onto it, a pixel each; else marched
//! at that fraction of the scene's resolution into the targets' volume
//! image and added by the depth-aware upsample
//! (glsl/volume_upsample.frag; the numbers in `render::volume_scale`).

use ash::vk;

use super::{AS_COLOR, Recorder};
use crate::render::drawlist::Item;
use crate::render::memory::Use;
use crate::render::output::Output;
use crate::render::targets::SceneTargets;
use crate::render::volume_scale::{volume_rect, volume_viewport};

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Sampled by a fragment shader.
const AS_READ: Use = (
    P::FRAGMENT_SHADER,
    A::SHADER_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);

/// Where a frame's volumes go.
#[derive(Clone, Copy, Debug)]
pub struct VolumeDesc {
    /// Where in the targets the scene was drawn.
    pub rect: vk::Rect2D,
    /// The part of `rect` the volumes are added to this frame (all of it,
    /// or the rows of a band).
    pub area: vk::Rect2D,
    /// Drawn at 1 / `divisor` of the scene's resolution.
    pub divisor: u32,
}

/// Records the volumes onto the scene pass's picture, within `desc.area`.
pub fn record(
    r: &Recorder,
    targets: &SceneTargets,
    out: &Output,
    desc: &VolumeDesc,
    items: &[Item],
) {
    targets.sampled_depth().transition(r.ctx, r.cmd, AS_READ);
    if desc.divisor > 1 && targets.has_hdr {
        record_lowered(r, targets, desc, items);
        r.stamp("volume");
        return;
    }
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
    begin(r, targets.resolved_view(out), desc.area, false);
    r.viewport(desc.rect);
    r.scissor(desc.area);
    r.bind_sets(&[r.frame_set, targets.set]);
    r.draw_items(items);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    r.stamp("volume");
}

/// The volumes marched into the volume image (cleared first, in the part
/// the upsample reads), then added onto the HDR picture by the upsample.
fn record_lowered(r: &Recorder, targets: &SceneTargets, desc: &VolumeDesc, items: &[Item]) {
    let d = desc.divisor;
    let image = &targets.volume;
    let small = volume_rect(
        desc.area,
        d,
        vk::Extent2D {
            width: image.extent.width,
            height: image.extent.height,
        },
    );
    image.discard();
    image.transition(r.ctx, r.cmd, AS_COLOR);
    begin(r, image.view, small, true);
    // SAFETY: recording inside the rendering begun above.
    unsafe {
        r.ctx
            .device
            .cmd_set_viewport(r.cmd, 0, &[volume_viewport(desc.rect, d)])
    };
    r.scissor(small);
    r.bind_sets(&[r.frame_set, targets.set]);
    r.draw_items(items);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    image.transition(r.ctx, r.cmd, AS_READ);
    targets.hdr.transition(r.ctx, r.cmd, AS_COLOR);
    begin(r, targets.hdr.view, desc.area, false);
    r.viewport(desc.rect);
    r.scissor(desc.area);
    r.bind_sets(&[r.frame_set, targets.set]);
    r.fullscreen(r.pipelines.volume_upsample);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
}

/// Begins a rendering into `view` over `area`, cleared to nothing (the
/// volumes add light to it) or loaded.
fn begin(r: &Recorder, view: vk::ImageView, area: vk::Rect2D, clear: bool) {
    let colors = [vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(if clear {
            vk::AttachmentLoadOp::CLEAR
        } else {
            vk::AttachmentLoadOp::LOAD
        })
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: [0.0; 4] },
        })];
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colors);
    // SAFETY: recording; the view is the targets' or the output's, both outliving the
    // submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
}
