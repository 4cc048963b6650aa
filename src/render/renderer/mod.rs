//! One frame, from its [`FrameParams`] to its output. Knows nothing of
//! keyframes: it draws a flat list of [`Draw`]s with a camera, a light, a
//! sky and a shader time. It owns what every frame shares (meshes, noise,
//! pipelines, the shadow map, per-frame uniforms and instances, the
//! deletion queue) and decides, per frame, what to record:
//!
//! 1. the draw list ([`super::drawlist`]): culled and coarsened per pass,
//!    batched;
//! 2. which passes run ([`super::passes`], one file each): shadow (unless
//!    the map already holds these casters from this light), scene with the
//!    sky, volume (when a volume is in view), bloom, tone map; a frame equal
//!    to the last one drawn into the same targets runs only the tone map;
//! 3. at what fidelity ([`crate::common::frame::Fidelity`], per [`Output`]): a
//!    lowered frame draws the scene smaller and the tone map scales it up.
//!
//! This file declares the renderer and its public face; the rooms beside
//! it operate on it: `construct` (making and destroying it), `pipelines`,
//! `slots` (per-frame uniforms, instances, joints, set 0), `deletion` (the
//! deletion queue), `record` (one frame's passes), `uniforms`, `draws` (the
//! frame's draw list), `shadow` (the shadow map's maths and contents),
//! `reuse` (a frame that shows the last picture again) and `bands` (a
//! picture drawn band by band).
//!
//! [`Draw`]: crate::common::frame::Draw
//! [`FrameParams`]: crate::common::frame::FrameParams

mod bands;
mod construct;
mod deletion;
mod draws;
mod pipelines;
mod record;
mod reuse;
mod shadow;
mod slots;
mod uniforms;

use std::sync::Arc;

use ash::vk;

use super::context::Context;
use super::drawlist::FrameDraws;
use super::environment::Environment;
use super::environment::probe::{self, Answer, Question};
use super::error::Result;
use super::inflight::Idle;
use super::memory::Image;
use super::mesh::Meshes;
use super::output::Output;
use super::passes::Pipelines;
use super::pipeline::Layouts;
use super::profile::{PassTimes, Profiler};
use super::sampled::SampledImage;
use super::targets::{SceneTargets, TargetDesc};
use crate::common::frame::Settings;
use crate::common::geometry::CustomMesh;
use bands::{KeptLowered, Progress};
use construct::Samplers;
use deletion::{DeletionQueue, Garbage};
use reuse::PictureKey;
use shadow::ShadowHolds;
use slots::FrameSlot;

pub use shadow::{SHADOW_SIZE, shadow_matrix, shadow_view};

pub struct Renderer {
    meshes: Meshes,
    noise: SampledImage,
    layouts: Layouts,
    pipelines: Pipelines,
    shadow_map: Image,
    /// The sky's environment: what image-based light reads.
    environment: Environment,
    samplers: Samplers,
    /// Where the frame slots' sets come from.
    pool: vk::DescriptorPool,
    slots: Vec<FrameSlot>,
    pub settings: Settings,
    /// The MSAA samples in use.
    pub samples: vk::SampleCountFlags,
    /// The output's format (what the caller's images are).
    pub output_format: vk::Format,
    deletion: DeletionQueue,
    /// The draw list of the frame being recorded (kept: its lists'
    /// allocations are reused frame after frame).
    draws: FrameDraws,
    profiler: Option<Profiler>,
    /// What the last picture was drawn from, when it went through the HDR
    /// picture (still in the targets it names).
    last_picture: Option<PictureKey>,
    /// A full picture being drawn band by band, and how far it got.
    progress: Option<Progress>,
    /// The last lowered picture in `SceneTargets::lowered`. Banded frames
    /// show it where their bands are not drawn yet.
    lowered_kept: Option<KeptLowered>,
    /// What the shadow map holds, once drawn.
    shadow_holds: Option<ShadowHolds>,
}

impl Renderer {
    /// How many instances the last recorded frame drew in batches (0 when
    /// every draw was a single one).
    pub fn batched_instances(&self) -> usize {
        self.draws.instances.len()
    }

    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// The noise volume, for tests that read it back.
    pub fn noise_image(&self) -> &Image {
        &self.noise.image
    }

    /// The sky's environment (what glsl/ibl.glsl reads), for tests that
    /// read it back.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// Asks glsl/ibl.glsl `questions` about the environment the last
    /// frame drew, through a frame slot's set 0, and waits for the
    /// answers (see [`probe::ask`]). For tests; call between frames.
    pub fn probe_ibl(&self, ctx: &Context, questions: &[Question]) -> Result<Vec<Answer>> {
        if self.environment.holds().is_none() {
            return Err(super::error::RenderError::Other(
                "the environment is drawn by the first frame: render one first".into(),
            ));
        }
        probe::ask(ctx, self.layouts.frame, self.slots[0].set, questions)
    }

    /// The targets a frame of this size is drawn through.
    pub fn targets(&self, ctx: &Context, extent: vk::Extent2D, name: &str) -> Result<SceneTargets> {
        SceneTargets::new(
            ctx,
            &self.layouts,
            (self.samplers.linear, self.samplers.nearest),
            &TargetDesc {
                extent,
                samples: self.samples,
                hdr: self.settings.hdr,
                bloom: self.settings.bloom,
                output_format: self.output_format,
            },
            name,
        )
    }

    /// Uploads the scene's own meshes, when they are not the ones uploaded
    /// already (a pointer compare per mesh when they are). The old buffers
    /// wait in the deletion queue for the frames that use them.
    pub fn set_custom_meshes(&mut self, ctx: &Context, custom: &[Arc<CustomMesh>]) -> Result<()> {
        if self.meshes.holds(custom) {
            return Ok(());
        }
        let meshes = Meshes::new(ctx, custom, self.layouts.texture)?;
        let old = std::mem::replace(&mut self.meshes, meshes);
        self.forget_pictures();
        self.deletion.retire(ctx, Garbage::Meshes(Box::new(old)));
        Ok(())
    }

    /// The shadow map and the last picture were drawn with meshes or
    /// shaders that changed: the next frame draws them anew.
    fn forget_pictures(&mut self) {
        self.last_picture = None;
        self.progress = None;
        self.shadow_holds = None;
    }

    /// The device is idle: every frame has finished.
    pub fn device_idle(&mut self, ctx: &Context, idle: &Idle) {
        self.deletion.device_idle(ctx, idle);
        if let Some(p) = &self.profiler {
            p.read_all(ctx);
        }
    }

    /// Whether this frame casts shadows: the settings have them and the
    /// output's fidelity keeps them.
    fn shadows_on(&self, out: &Output) -> bool {
        self.settings.shadows && out.fidelity.shadows
    }

    /// Whether this frame blooms: the settings have it and the fidelity
    /// keeps it, at full scale (the chain reads the whole picture).
    fn bloom_on(&self, out: &Output) -> bool {
        self.settings.bloom && out.fidelity.bloom && out.fidelity.scale >= 1.0
    }

    /// Turns on GPU timestamps per pass (see [`Renderer::pass_times`]).
    pub fn enable_profiling(&mut self, ctx: &Context) -> Result<()> {
        if self.profiler.is_none() {
            self.profiler = Some(Profiler::new(ctx, self.slots.len())?);
        }
        Ok(())
    }

    /// GPU time per pass of the finished frames, when profiling (frames
    /// still running count once they finish).
    pub fn pass_times(&self, ctx: &Context) -> Option<PassTimes> {
        self.profiler.as_ref().map(|p| {
            p.read_all(ctx);
            p.times()
        })
    }

    /// Forgets the pass times measured so far (e.g. the warm-up frames).
    pub fn reset_pass_times(&self) {
        if let Some(p) = &self.profiler {
            p.reset();
        }
    }

    /// How far the picture being drawn band by band got: (bands drawn,
    /// bands), while one is.
    pub fn refining(&self) -> Option<(u32, u32)> {
        self.progress.as_ref().map(|p| (p.done, p.bands))
    }
}
