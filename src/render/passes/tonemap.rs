//! Tone mapping (glsl/tonemap.frag): the HDR picture with exposure and the
//! bloom added, through PBR Neutral, into the sRGB output.

use ash::vk;

use super::{AS_COLOR, Recorder};
use crate::common::frame::CLEAR;
use crate::render::memory::Use;
use crate::render::output::Output;
use crate::render::targets::SceneTargets;

use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};

/// Records the tone map into `out` (which it clears around the viewport),
/// scaling the scene up when it was drawn smaller (through
/// `targets.lowered`). The bloom chain is read (times this frame's
/// strength, which may be 0) at the view's size.
pub fn record(r: &Recorder, targets: &SceneTargets, out: &Output) {
    read_inputs(r, targets);
    let lowered = out.scene_rect() != out.viewport;
    if lowered {
        // Tone-map at the scene's size, then scale that up into the view:
        // the full-size pass is one lookup a pixel.
        let small = &targets.lowered;
        small.discard();
        small.transition(r.ctx, r.cmd, AS_COLOR);
        let rect = out.scene_rect();
        render_into(r, targets, small.view, rect, rect, r.pipelines.tonemap);
        small.transition(r.ctx, r.cmd, AS_READ);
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

/// A frame of a picture drawn band by band, before its last band: the
/// rows `done` of the view tone-mapped (without bloom, which needs the
/// whole picture), over the last lowered picture scaled up when `kept`
/// (else over the background).
pub fn record_partial(
    r: &Recorder,
    targets: &SceneTargets,
    out: &Output,
    done: vk::Rect2D,
    kept: bool,
) {
    read_inputs(r, targets);
    let whole = vk::Rect2D::default().extent(out.extent);
    let any = done.extent.height > 0;
    if kept {
        targets.lowered.transition(r.ctx, r.cmd, AS_READ);
        let under = Pass::clearing(out.view, whole, out.viewport);
        draw(r, targets, &under, Some(r.pipelines.upscale));
        if any {
            let over = Pass {
                load: true,
                scissor: done,
                ..Pass::clearing(out.view, done, out.viewport)
            };
            draw(r, targets, &over, Some(r.pipelines.tonemap));
        }
    } else {
        let pass = Pass {
            scissor: done,
            ..Pass::clearing(out.view, whole, out.viewport)
        };
        draw(r, targets, &pass, any.then_some(r.pipelines.tonemap));
    }
    r.stamp("tone map");
}

const AS_READ: Use = (
    P::FRAGMENT_SHADER,
    A::SHADER_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);

/// The HDR picture and the bloom chain, made ready to be read.
fn read_inputs(r: &Recorder, targets: &SceneTargets) {
    targets.hdr.transition(r.ctx, r.cmd, AS_READ);
    if targets.has_bloom {
        targets.bloom.transition(
            r.ctx,
            r.cmd,
            (P::FRAGMENT_SHADER, A::SHADER_READ, L::GENERAL),
        );
    }
}

/// One full-screen pass into a colour view.
struct Pass {
    view: vk::ImageView,
    /// The rendering's area: cleared, unless `load`.
    area: vk::Rect2D,
    load: bool,
    viewport: vk::Rect2D,
    /// Where it draws, within the viewport.
    scissor: vk::Rect2D,
}

impl Pass {
    /// Clearing `area` of `view`, drawing in all of `viewport`.
    fn clearing(view: vk::ImageView, area: vk::Rect2D, viewport: vk::Rect2D) -> Pass {
        Pass {
            view,
            area,
            load: false,
            viewport,
            scissor: viewport,
        }
    }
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
    draw(
        r,
        targets,
        &Pass::clearing(view, area, viewport),
        Some(pipeline),
    );
}

/// Records `pass`, drawing `pipeline` full-screen when there is one (else
/// only clearing).
fn draw(r: &Recorder, targets: &SceneTargets, pass: &Pass, pipeline: Option<vk::Pipeline>) {
    let colors = [vk::RenderingAttachmentInfo::default()
        .image_view(pass.view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(if pass.load {
            vk::AttachmentLoadOp::LOAD
        } else {
            vk::AttachmentLoadOp::CLEAR
        })
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: CLEAR },
        })];
    let rendering = vk::RenderingInfo::default()
        .render_area(pass.area)
        .layer_count(1)
        .color_attachments(&colors);
    // SAFETY: recording; the view is the targets' or the caller's output, which outlive the
    // submission.
    unsafe { r.ctx.device.cmd_begin_rendering(r.cmd, &rendering) };
    if let Some(pipeline) = pipeline {
        r.viewport(pass.viewport);
        r.scissor(pass.scissor);
        r.bind_sets(&[r.frame_set, targets.set]);
        r.fullscreen(pipeline);
    }
    // SAFETY: recording inside the rendering begun above.
    unsafe { r.ctx.device.cmd_end_rendering(r.cmd) };
}
