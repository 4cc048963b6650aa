//! The CPU side of `glsl/common.glsl`: the per-draw push constant and the
//! per-frame uniform block. Tests compare these against the offsets glslang
//! put into the compiled SPIR-V (read by [`super::spirv`]).

use glam::Mat4;

use crate::common::material::{MATERIAL_SLOTS, PARAM_SLOTS};

/// The parameter slot that carries the editor's mark; materials stop before it.
pub const MARK_SLOT: usize = PARAM_SLOTS - 1;
const _: () = assert!(MATERIAL_SLOTS <= MARK_SLOT);

/// The model matrix's [3][3] of a deformed (skinned or morphed) draw's
/// push constants.
pub const DEFORMED: f32 = 2.0;

/// Integers a push constant's float carries exactly (2^24): a deformed
/// draw whose indices reach past it is not drawn.
pub const EXACT_INTS: i64 = 1 << 24;

/// A morphed draw's targets: how many, the joint slot where its weights
/// start (16 a slot), what to add to a vertex's index for its first
/// target's record, and the records per target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Morphing {
    pub targets: u32,
    pub first_weights: u32,
    pub record_shift: i64,
    pub stride: u32,
}

/// Per draw, pushed before each draw call.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushConstants {
    pub model: [f32; 16],
    pub params: [f32; PARAM_SLOTS],
}

/// 128 bytes: the minimum every Vulkan device guarantees for push constants.
pub const PUSH_CONSTANTS_SIZE: u32 = std::mem::size_of::<PushConstants>() as u32;
const _: () = assert!(PUSH_CONSTANTS_SIZE == 128);

impl PushConstants {
    /// The model matrix, the material's parameters, and in the last slot
    /// the editor's mark of the draw (`DRAW_MARK` in glsl/shading.glsl).
    pub fn new(model: Mat4, params: &[f32; PARAM_SLOTS], mark: super::Mark) -> Self {
        let mut params = *params;
        params[MARK_SLOT] = mark as u8 as f32;
        PushConstants {
            model: model.to_cols_array(),
            params,
        }
    }

    /// What a deformed (skinned or morphed) draw pushes: its joint
    /// matrices place its vertices, so the model matrix is free to say
    /// where they are (glsl/instance.glsl). Its [3][3] is 2 (no affine
    /// matrix has that); [0][0] the first of its matrices in the frame's
    /// joint buffer; with a skin, [0][2] = 1 and [0][1] what to add to a
    /// vertex's index to find its influence, else joint [0][0] is the model
    /// matrix; with morph targets, [0][3] their count, [1][0] the joint
    /// slot whose 16 floats start the draw's weights, [1][1] what to add to
    /// a vertex's index to find its first target's offsets in the mesh
    /// registry's records and [1][2] the records per target.
    pub fn deformed(
        first_joint: u32,
        skin: Option<i64>,
        morph: Option<Morphing>,
        params: &[f32; PARAM_SLOTS],
        mark: super::Mark,
    ) -> Self {
        let mut p = PushConstants::new(Mat4::ZERO, params, mark);
        p.model[15] = DEFORMED;
        p.model[0] = first_joint as f32;
        if let Some(shift) = skin {
            p.model[1] = shift as f32;
            p.model[2] = 1.0;
        }
        if let Some(m) = morph {
            p.model[3] = m.targets as f32;
            p.model[4] = m.first_weights as f32;
            p.model[5] = m.record_shift as f32;
            p.model[6] = m.stride as f32;
        }
        p
    }

    /// What a batched (instanced) draw pushes: a model matrix of zeros,
    /// whose [3][3] = 0 no node's model matrix has, so the vertex shaders
    /// read each instance's own from the frame's instance buffer
    /// (glsl/instance.glsl), laid out as these push constants are.
    pub fn batched() -> Self {
        PushConstants {
            model: [0.0; 16],
            params: [0.0; PARAM_SLOTS],
        }
    }

    pub fn bytes(&self) -> [u8; PUSH_CONSTANTS_SIZE as usize] {
        let mut out = [0u8; PUSH_CONSTANTS_SIZE as usize];
        for (chunk, f) in out
            .chunks_exact_mut(4)
            .zip(self.model.iter().chain(&self.params))
        {
            chunk.copy_from_slice(&f.to_ne_bytes());
        }
        out
    }
}

/// Per frame, in a uniform buffer (std140: every member is 16-byte aligned).
/// `glsl/common.glsl` declares the same block.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameUniforms {
    pub view: [f32; 16],
    pub proj: [f32; 16],
    /// World to the shadow map's clip space.
    pub shadow: [f32; 16],
    /// Clip space back to world (sky rays, flame depth).
    pub inv_view_proj: [f32; 16],
    pub camera_pos: [f32; 4],
    /// xyz: the point light; w: 1 when the shadow map is valid.
    pub light_pos: [f32; 4],
    /// rgb: light colour times intensity.
    pub light_color: [f32; 4],
    pub sky_zenith: [f32; 4],
    pub sky_horizon: [f32; 4],
    pub ground: [f32; 4],
    /// x, y: distances from the eye where fog starts and is full; z: exposure;
    /// w: bloom strength.
    pub fog: [f32; 4],
    /// x: shader time in seconds; y: 1 / shadow map size; z, w: target size in pixels.
    pub time: [f32; 4],
    /// x, y: where the scene is drawn in the target; z, w: its size, in
    /// pixels (smaller than `output`'s when the viewport lowered it).
    pub viewport: [f32; 4],
    /// x, y: where the view starts in the output; z, w: its size, in pixels.
    pub output: [f32; 4],
    /// x, y, z, w: the rectangle of the lowered picture the upscale reads.
    pub lowered: [f32; 4],
}

impl FrameUniforms {
    pub fn bytes(&self) -> Vec<u8> {
        [
            &self.view[..],
            &self.proj,
            &self.shadow,
            &self.inv_view_proj,
            &self.camera_pos,
            &self.light_pos,
            &self.light_color,
            &self.sky_zenith,
            &self.sky_horizon,
            &self.ground,
            &self.fog,
            &self.time,
            &self.viewport,
            &self.output,
            &self.lowered,
        ]
        .concat()
        .iter()
        .flat_map(|f| f.to_ne_bytes())
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::bindings;
    use crate::render::shaders;
    use crate::render::spirv::{BlockKind, spirv_block_offsets};
    use std::mem::offset_of;

    #[test]
    fn push_constants_match_the_glsl_block() {
        let want = vec![
            offset_of!(PushConstants, model) as u32,
            offset_of!(PushConstants, params) as u32,
        ];
        let words = shaders::words(shaders::MESH_VERT);
        let offsets = spirv_block_offsets(&words, BlockKind::PushConstant).expect("mesh.vert");
        assert_eq!(offsets, want);
        // Fragment shaders read their parameters from mesh.vert (flat, as
        // batched draws need); one that still reads the block (fire, for
        // its model matrix) must see the same layout.
        for spirv in crate::common::material::Shader::ALL.map(shaders::fragment) {
            let words = shaders::words(spirv);
            if let Some(offsets) = spirv_block_offsets(&words, BlockKind::PushConstant) {
                assert_eq!(offsets, want);
            }
        }
        assert_eq!(std::mem::size_of::<PushConstants>(), 128);
    }

    #[test]
    fn frame_uniforms_match_the_glsl_block() {
        let words = shaders::words(shaders::MESH_VERT);
        let offsets = spirv_block_offsets(&words, BlockKind::Uniform(bindings::frame::UNIFORMS))
            .expect("frame uniforms in mesh.vert");
        assert_eq!(
            offsets,
            vec![
                offset_of!(FrameUniforms, view) as u32,
                offset_of!(FrameUniforms, proj) as u32,
                offset_of!(FrameUniforms, shadow) as u32,
                offset_of!(FrameUniforms, inv_view_proj) as u32,
                offset_of!(FrameUniforms, camera_pos) as u32,
                offset_of!(FrameUniforms, light_pos) as u32,
                offset_of!(FrameUniforms, light_color) as u32,
                offset_of!(FrameUniforms, sky_zenith) as u32,
                offset_of!(FrameUniforms, sky_horizon) as u32,
                offset_of!(FrameUniforms, ground) as u32,
                offset_of!(FrameUniforms, fog) as u32,
                offset_of!(FrameUniforms, time) as u32,
                offset_of!(FrameUniforms, viewport) as u32,
                offset_of!(FrameUniforms, output) as u32,
                offset_of!(FrameUniforms, lowered) as u32,
            ]
        );
        let u = FrameUniforms {
            view: [0.0; 16],
            proj: [0.0; 16],
            shadow: [0.0; 16],
            inv_view_proj: [0.0; 16],
            camera_pos: [0.0; 4],
            light_pos: [0.0; 4],
            light_color: [0.0; 4],
            sky_zenith: [0.0; 4],
            sky_horizon: [0.0; 4],
            ground: [0.0; 4],
            fog: [0.0; 4],
            time: [0.0; 4],
            viewport: [0.0; 4],
            output: [0.0; 4],
            lowered: [0.0; 4],
        };
        assert_eq!(u.bytes().len(), std::mem::size_of::<FrameUniforms>());
    }
}
