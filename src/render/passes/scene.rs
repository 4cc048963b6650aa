//! The scene pass: every mesh of the draw list (push constants or
//! instances: model matrix and parameters), lit with hemisphere ambient and
//! the shadowed light, then the sky behind them, then the blended meshes
//! over both, farthest first, into the multisampled
//! target resolved at the end: into the HDR picture, or straight into the
//! output without HDR. Its depth is resolved (or kept) only when a pass
//! after it reads it.

use ash::vk;

use super::{AS_COLOR, Recorder, sky};
use crate::render::drawlist::Item;
use crate::render::memory::Use;
use crate::render::output::{Output, rows_of};
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// The depth attachment, tested, written, and read by a resolve.
const AS_DEPTH: Use = (
    P::from_raw(
        P::EARLY_FRAGMENT_TESTS.as_raw()
            | P::LATE_FRAGMENT_TESTS.as_raw()
            | P::COLOR_ATTACHMENT_OUTPUT.as_raw(),
    ),
    A::from_raw(
        A::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
            | A::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
            | A::COLOR_ATTACHMENT_READ.as_raw(),
    ),
    L::DEPTH_ATTACHMENT_OPTIMAL,
);

/// The resolved depth: written by the resolve, in the colour output stage.
const AS_DEPTH_RESOLVE: Use = (
    P::COLOR_ATTACHMENT_OUTPUT,
    A::COLOR_ATTACHMENT_WRITE,
    L::DEPTH_ATTACHMENT_OPTIMAL,
);

/// What the scene pass draws besides its meshes.
pub struct SceneDesc<'a> {
    pub clear: [f32; 4],
    pub sky: bool,
    /// A pass after this one samples the depth.
    pub keep_depth: bool,
    pub items: &'a [Item],
    /// Drawn over the meshes and the sky, in their order (farthest first).
    pub blended: &'a [Item],
    /// Where in the targets the scene is drawn ([`Output::scene_rect`]).
    pub rect: vk::Rect2D,
    /// The rows of the targets this frame draws, when the picture is drawn
    /// band by band (else all of them).
    pub band: Option<vk::Rect2D>,
    /// The bands drawn before this one are kept (not the first band).
    pub keep_bands: bool,
}

/// Records the scene pass into `targets` (and `out`, without HDR).
pub fn record(r: &Recorder, targets: &SceneTargets, out: &Output, desc: &SceneDesc) {
    // Whatever the last frame left in the shared targets is discarded.
    if let Some(m) = &targets.msaa_color {
        m.discard();
        m.transition(r.ctx, r.cmd, AS_COLOR);
    }
    if targets.has_hdr {
        if !desc.keep_bands {
            targets.hdr.discard();
        }
        targets.hdr.transition(r.ctx, r.cmd, AS_COLOR);
    }
    // A band after the first keeps the depth the bands before it drew: the
    // volumes' upsample reads a few rows above the band (volume_scale.rs).
    if !desc.keep_bands {
        targets.depth.discard();
    }
    targets.depth.transition(r.ctx, r.cmd, AS_DEPTH);
    let resolve_depth = desc.keep_depth && targets.depth_resolved.is_some();
    if let Some(resolved) = targets.depth_resolved.as_ref().filter(|_| resolve_depth) {
        if !desc.keep_bands {
            resolved.discard();
        }
        resolved.transition(r.ctx, r.cmd, AS_DEPTH_RESOLVE);
    }
    let single = targets.resolved_view(out);
    let mut color = vk::RenderingAttachmentInfo::default()
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue {
                float32: desc.clear,
            },
        });
    color = match &targets.msaa_color {
        Some(m) => color
            .image_view(m.view)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .resolve_mode(vk::ResolveModeFlags::AVERAGE)
            .resolve_image_view(single)
            .resolve_image_layout(L::COLOR_ATTACHMENT_OPTIMAL),
        None => color
            .image_view(single)
            .store_op(vk::AttachmentStoreOp::STORE),
    };
    let mut depth = vk::RenderingAttachmentInfo::default()
        .image_view(targets.depth.view)
        .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
    depth = match targets.depth_resolved.as_ref().filter(|_| resolve_depth) {
        Some(resolved) => depth
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .resolve_mode(vk::ResolveModeFlags::SAMPLE_ZERO)
            .resolve_image_view(resolved.view)
            .resolve_image_layout(L::DEPTH_ATTACHMENT_OPTIMAL),
        None if desc.keep_depth => depth.store_op(vk::AttachmentStoreOp::STORE),
        None => depth.store_op(vk::AttachmentStoreOp::DONT_CARE),
    };
    let colors = [color];
    // A scene drawn at the view's size clears all of the targets (bloom
    // reads around the view); one drawn smaller touches only its rectangle,
    // which is all the passes after it read.
    // A band draws its rows alone (clearing, drawing, resolving).
    let area = if let Some(band) = desc.band {
        band
    } else if desc.rect == out.viewport {
        vk::Rect2D::default().extent(targets.extent)
    } else {
        desc.rect
    };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colors)
        .depth_attachment(&depth);
    // SAFETY: recording; the attachments are the targets' or the caller's output, which
    // outlive the submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    r.viewport(desc.rect);
    if let Some(band) = desc.band {
        r.scissor(rows_of(
            desc.rect,
            (
                band.offset.y as u32,
                band.offset.y as u32 + band.extent.height,
            ),
        ));
    }
    r.bind_sets(&[r.frame_set]);
    r.draw_items(desc.items);
    if desc.sky {
        sky::record(r);
    }
    r.draw_items(desc.blended);
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
    r.stamp("scene");
}
