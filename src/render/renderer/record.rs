//! Recording one frame: which passes run (a frame that shows the last
//! picture again runs only the tone map; a banded frame draws one band),
//! the slot's uniforms, instances and joints, the passes themselves, and
//! what the frame leaves for the next ones to reuse.

use ash::vk;

use super::Renderer;
use super::bands::KeptLowered;
use super::reuse::PictureKey;
use super::shadow::ShadowHolds;
use crate::common::frame::{Fidelity, FrameParams};
use crate::common::material::Pass;
use crate::render::context::Context;
use crate::render::environment::look::CubeLook;
use crate::render::inflight::Finished;
use crate::render::output::{Band, Output, rows_of};
use crate::render::passes::{self, Recorder};
use crate::render::targets::SceneTargets;
use crate::render::volume_scale::{overlap, upsampled_rows, volume_divisor, volumes_cover};

/// What a frame records, decided before anything is.
#[derive(Clone, Copy, Debug)]
struct Plan {
    /// The last picture is still in the targets: only the tone map runs.
    shows_last_picture: bool,
    /// The band of a picture drawn band by band this frame draws.
    band: Option<Band>,
    /// The shadow map does not hold these casters from this light.
    redraw_shadow: bool,
}

impl Renderer {
    /// Records one frame into `cmd`: every pass, into `out` through
    /// `targets` (the same size). The slot `finished` names is reused: the
    /// GPU is done with its last frame, so its uniforms, instances and
    /// timestamps are rewritten, and what it was the last to use may go.
    pub fn record(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        finished: Finished,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
    ) {
        let slot = finished.slot();
        self.deletion.begin_frame(ctx, &finished);
        let out = &self.scaled_output(out);
        let shows_last_picture = self.shows_last_picture(frame, out, targets);
        let band = (!shows_last_picture && self.settings.hdr && out.fidelity.banded())
            .then(|| self.next_band(frame, out, targets));
        if band.is_none() {
            self.progress = None;
        }
        let (uniforms, shadow) = self.uniforms(frame, targets, out, band);
        self.slots[slot]
            .uniforms
            .mapped_mut()
            .copy_from_slice(&uniforms.bytes());
        if let Some(p) = &self.profiler {
            p.begin(ctx, cmd, &finished);
        }
        // The sky's environment, drawn anew only when the sky changed.
        let look = CubeLook::of(&frame.shot, self.settings.sky);
        self.environment
            .update(ctx, cmd, &look, self.profiler.as_ref());
        if !shows_last_picture {
            self.build_draws(frame, out, shadow);
            // The batched draws read their instances when the frame runs,
            // after this copy (host writes before the submission are
            // visible to it).
            self.slots[slot].write_draws(&self.draws.instances, frame.joints);
        }
        // SAFETY: this slot's last frame finished (record's contract).
        unsafe { self.slots[slot].bind_meshes(ctx, &self.meshes) };
        // The shadow map holds what these casters cast from this light.
        let redraw_shadow = !shows_last_picture
            && shadow.is_some_and(|m| {
                ShadowHolds::redraw(&mut self.shadow_holds, m, frame.joints, &self.draws)
            });
        let plan = Plan {
            shows_last_picture,
            band,
            redraw_shadow,
        };
        let rec = Recorder {
            ctx,
            cmd,
            layouts: &self.layouts,
            pipelines: &self.pipelines,
            meshes: &self.meshes,
            frame_set: self.slots[slot].set,
            profiler: self.profiler.as_ref(),
        };
        self.record_passes(&rec, targets, out, frame, &plan);
        self.remember_frame(targets, out, frame, &plan);
    }

    /// Only the tone map scales a smaller scene up: without HDR the scene
    /// goes straight into the output, at its full size.
    fn scaled_output(&self, out: &Output) -> Output {
        Output {
            fidelity: Fidelity {
                scale: if self.settings.hdr {
                    out.fidelity.scale
                } else {
                    1.0
                },
                ..out.fidelity
            },
            ..*out
        }
    }

    /// The passes `plan` runs: the shadow map, the scene (with the sky),
    /// the volumes, bloom, and the tone map (of the bands drawn so far,
    /// while a banded picture is not done).
    fn record_passes(
        &self,
        rec: &Recorder,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
        plan: &Plan,
    ) {
        let draws = &self.draws;
        let scene_rect = out.scene_rect();
        let band = plan.band;
        let last = band.is_none_or(Band::last);
        // The rows of the targets this frame draws (all of them, unbanded).
        let area = band.map(|b| {
            rows_of(
                vk::Rect2D::default().extent(targets.extent),
                b.rows(targets.extent.height, false),
            )
        });
        if plan.redraw_shadow {
            passes::shadow::record(rec, &self.shadow_map, &draws.shadow);
        }
        if !plan.shows_last_picture {
            let scene = passes::scene::SceneDesc {
                clear: frame.shot.clear,
                sky: self.settings.sky,
                keep_depth: !draws.volume.is_empty(),
                items: &draws.scene,
                blended: &draws.blend,
                rect: scene_rect,
                band: area,
                keep_bands: band.is_some_and(|b| b.index > 0),
            };
            passes::scene::record(rec, targets, out, &scene);
            if !draws.volume.is_empty() {
                let divisor = volume_divisor(&out.fidelity, self.settings.hdr);
                let rows = upsampled_rows(band, targets.extent.height, divisor);
                let volumes = frame
                    .draws
                    .iter()
                    .filter(|d| d.material.shader.pass() == Pass::Volume);
                let cover = volumes_cover(
                    volumes.map(|d| d.model),
                    frame.shot.proj * frame.shot.view,
                    scene_rect,
                    2 * divisor,
                );
                let area = cover.and_then(|c| overlap(rows_of(scene_rect, rows), c));
                if let Some(area) = area {
                    let volume = passes::volume::VolumeDesc {
                        rect: scene_rect,
                        area,
                        divisor,
                    };
                    passes::volume::record(rec, targets, out, &volume, &draws.volume);
                }
            }
            if self.bloom_on(out) && last {
                passes::bloom::record(rec, targets);
            }
        }
        if self.settings.hdr {
            match band.filter(|b| !b.last()) {
                // The bands so far, over the last lowered picture.
                Some(b) => {
                    let done = rows_of(out.viewport, b.rows(targets.extent.height, true));
                    let kept = self.kept_lowered(targets, out).is_some();
                    passes::tonemap::record_partial(rec, targets, out, done, kept);
                }
                None => passes::tonemap::record(rec, targets, out),
            }
        }
    }

    /// What the frame leaves in the targets for the frames after it: the
    /// lowered picture it drew, and the picture it finished (whose inputs
    /// a frame that shows it again matches).
    fn remember_frame(
        &mut self,
        targets: &SceneTargets,
        out: &Output,
        frame: &FrameParams,
        plan: &Plan,
    ) {
        let scene_rect = out.scene_rect();
        if self.settings.hdr && scene_rect != out.viewport {
            self.lowered_kept = Some(KeptLowered {
                targets: targets.id,
                viewport: out.viewport,
                rect: scene_rect,
            });
        }
        if !self.settings.hdr {
            self.last_picture = None;
        } else if !plan.shows_last_picture && plan.band.is_none_or(Band::last) {
            PictureKey::remember(&mut self.last_picture, frame, out, targets, &self.settings);
            self.progress = None;
        }
    }
}
