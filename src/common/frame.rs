//! What one frame is: the draws, the camera, the light, the sky and what
//! the renderer does with them. Plain data without Vulkan in it, the
//! contract between the middle layer (the framer, the editor) and
//! [`crate::render`], which draws it.

use glam::{Mat4, Vec3};

use crate::common::material::{Material, ShapeRef};

/// One mesh to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draw {
    /// Model space to world. For a skinned draw, the box that holds its
    /// deformed vertices (what culling and level of detail look at): its
    /// joints place the vertices.
    pub model: Mat4,
    pub mesh: ShapeRef,
    pub material: Material,
    pub mark: Mark,
    /// A skinned or morphed mesh: where its joint matrices start in
    /// [`FrameParams::joints`] (as many as its skin has joints; one, its
    /// model matrix, for a mesh with morph targets and no skin).
    pub skin: Option<u32>,
    /// A mesh with morph targets: the slot of [`FrameParams::joints`]
    /// whose 16 floats start its weights (one per target, in order,
    /// running on into the next slots).
    pub morph: Option<u32>,
}

/// How the editor marks a draw; renders have none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mark {
    #[default]
    None = 0,
    /// Under the cursor.
    Hover = 1,
    Selected = 2,
    /// An onion-skin copy at another keyframe.
    Ghost = 3,
}

/// The point light: where, and its colour times its intensity (linear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub position: Vec3,
    pub color: Vec3,
}

/// The sky's colours (linear): straight up, at the horizon, below it; and
/// the height of an endless floor in the ground's colour, if there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Vec3,
    pub horizon: Vec3,
    pub ground: Vec3,
    pub floor: Option<f32>,
}

/// Everything one frame needs besides the target: its shot, its shader
/// time and what it draws.
#[derive(Clone, Copy, Debug)]
pub struct FrameParams<'a> {
    pub shot: Shot,
    /// Shader time in seconds.
    pub time: f32,
    pub draws: &'a [Draw],
    /// The joint matrices of the skinned draws: each takes a mesh's model
    /// space (its normalised vertices) to the world; and the morphed
    /// draws' weights, 16 to a slot.
    pub joints: &'a [Mat4],
}

/// A frame but for its draws and its shader time: the camera, the light,
/// the sky, the bounds, the background. What stays put while only the
/// clock runs; compared to tell a frame that changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shot {
    pub view: Mat4,
    pub proj: Mat4,
    pub eye: Vec3,
    pub light: Light,
    pub sky: Sky,
    /// The scene's bounds over the whole animation: the shadow map is aimed
    /// at them, and fog starts beyond them.
    pub bounds: (Vec3, Vec3),
    /// The background when the sky is off (linear RGBA).
    pub clear: [f32; 4],
}

/// A copy of a frame's draws and joint matrices, kept to tell whether a
/// later frame draws the same (its allocations are reused).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contents {
    draws: Vec<Draw>,
    joints: Vec<Mat4>,
}

impl Contents {
    /// Whether `f` draws exactly what was remembered.
    pub fn same(&self, f: &FrameParams) -> bool {
        self.draws == f.draws && self.joints == f.joints
    }

    pub fn remember(&mut self, f: &FrameParams) {
        self.draws.clear();
        self.draws.extend_from_slice(f.draws);
        self.joints.clear();
        self.joints.extend_from_slice(f.joints);
    }
}

/// What the renderer does; each switch is one feature, for measuring what
/// it costs. [`Settings::PLAIN`] is the first renderer: one sample, straight
/// into the sRGB output, a flat background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// MSAA samples asked for; the device's best at or below it is used.
    pub samples: u32,
    /// Render in floating point and tone-map (else straight into the output).
    pub hdr: bool,
    pub shadows: bool,
    /// Needs `hdr`.
    pub bloom: bool,
    /// A gradient sky behind the scene (else a flat colour).
    pub sky: bool,
    pub exposure: f32,
    pub bloom_strength: f32,
    /// Dither the tone-mapped picture (against banding in gradients).
    pub dither: bool,
    /// Skip draws whose bounding sphere is outside the view (or, for the
    /// shadow map, outside the light's view): the same picture, cheaper.
    pub cull: bool,
    /// Draw curved shapes that are small on screen with fewer segments, at
    /// most [`crate::render::lod::LOD_MAX_ERROR_PX`] off their true outline.
    pub lod: bool,
    /// Draw runs of lambert nodes (and shadow casters) that share a mesh as
    /// one instanced draw, their model matrices and parameters read from the
    /// frame's instance buffer: the same picture, far fewer draws.
    pub instancing: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            samples: 4,
            hdr: true,
            shadows: true,
            bloom: true,
            sky: true,
            exposure: 1.0,
            bloom_strength: 0.08,
            dither: true,
            cull: true,
            lod: true,
            instancing: true,
        }
    }
}

impl Settings {
    pub const PLAIN: Settings = Settings {
        samples: 1,
        hdr: false,
        shadows: false,
        bloom: false,
        sky: false,
        exposure: 1.0,
        bloom_strength: 0.0,
        dither: false,
        cull: true,
        lod: true,
        instancing: true,
    };
}

/// Background when the sky is off, and around the view in the window.
pub const CLEAR: [f32; 4] = [0.02, 0.022, 0.03, 1.0];

/// How much of the full picture one frame draws: what a viewport lowers to
/// hold its frame rate. [`Fidelity::FULL`] is what `render` draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fidelity {
    /// The scene's resolution as a fraction of the view's, in (0, 1]:
    /// below 1 the scene is drawn smaller and the tone map scales it up.
    pub scale: f32,
    /// Bloom, where the settings have it.
    pub bloom: bool,
    /// Shadows, where the settings have them.
    pub shadows: bool,
    /// Over how many frames the full picture may be drawn, a band of rows
    /// each (1: in one frame). Until the last band, a frame shows the
    /// bands drawn over the last lowered picture; the last one makes the
    /// picture `render` draws. Only the full picture (scale 1) is drawn in
    /// bands; the others ignore it.
    pub bands: u32,
}

impl Fidelity {
    pub const FULL: Fidelity = Fidelity {
        scale: 1.0,
        bloom: true,
        shadows: true,
        bands: 1,
    };

    /// The most bands a picture is drawn in.
    pub const MAX_BANDS: u32 = 16;

    /// The full picture, over `bands` frames (at least 1, at most
    /// [`Fidelity::MAX_BANDS`]).
    pub fn in_bands(bands: u32) -> Fidelity {
        Fidelity {
            bands: bands.clamp(1, Fidelity::MAX_BANDS),
            ..Fidelity::FULL
        }
    }

    /// The same picture, drawn in one frame.
    pub fn whole(self) -> Fidelity {
        Fidelity { bands: 1, ..self }
    }

    /// The size the scene is drawn at for a view of `width` x `height`.
    pub fn scene_size(&self, width: u32, height: u32) -> (u32, u32) {
        if self.scale >= 1.0 {
            return (width, height);
        }
        let s = self.scale.max(0.05);
        let at = |n: u32| ((n as f32 * s).round() as u32).clamp(1, n.max(1));
        (at(width), at(height))
    }

    /// Whether it makes the full picture (in one frame or in bands).
    pub fn is_full(&self) -> bool {
        self.whole() == Fidelity::FULL
    }

    /// Whether it is drawn in bands: the full picture, over frames.
    pub fn banded(&self) -> bool {
        self.is_full() && self.bands > 1
    }
}

impl Default for Fidelity {
    fn default() -> Self {
        Fidelity::FULL
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_sizes_scale_round_and_keep_a_pixel() {
        assert_eq!(Fidelity::FULL.scene_size(1280, 720), (1280, 720));
        let half = Fidelity {
            scale: 0.5,
            ..Fidelity::FULL
        };
        assert_eq!(half.scene_size(1280, 720), (640, 360));
        assert_eq!(half.scene_size(3, 7), (2, 4));
        let tiny = Fidelity {
            scale: 0.001,
            ..Fidelity::FULL
        };
        // At least a twentieth, and a pixel.
        assert_eq!(tiny.scene_size(1000, 10), (50, 1));
        assert!(!half.is_full());
        assert!(Fidelity::default().is_full());
        let no_bloom = Fidelity {
            bloom: false,
            ..Fidelity::FULL
        };
        assert!(!no_bloom.is_full());
        assert_eq!(no_bloom.scene_size(9, 9), (9, 9));
        // Bands are the full picture, over frames; only the full one is banded.
        let banded = Fidelity::in_bands(4);
        assert!(banded.is_full() && banded.banded());
        assert_eq!(banded.whole(), Fidelity::FULL);
        assert!(!Fidelity::FULL.banded());
        assert!(!Fidelity { bands: 4, ..half }.banded());
        assert_eq!(Fidelity::in_bands(0).bands, 1);
        assert_eq!(Fidelity::in_bands(99).bands, Fidelity::MAX_BANDS);
    }
}
