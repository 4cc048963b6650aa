//! The shadow map: its size and image, the spot projection that aims it at
//! the scene's bounds (pure maths, also for the light's level of detail and
//! the tests), and what it holds, so that a frame whose casters and light
//! are the ones already drawn into it does not draw it again.

use ash::vk;
use glam::{Mat4, Vec3};

use super::Renderer;
use crate::render::context::Context;
use crate::render::drawlist::{FrameDraws, Item, Push};
use crate::render::error::Result;
use crate::render::memory::{self, Image, ImageDesc};
use crate::render::passes;
use crate::render::targets::DEPTH_FORMAT;

/// Shadow map size (square).
pub const SHADOW_SIZE: u32 = 2048;

/// The spot shadow map's projection: from the light, aimed at the bounding
/// sphere of `bounds`. None when the light is inside it (a spot cannot
/// cover all around; the scene is drawn without shadows then).
pub fn shadow_matrix(light: Vec3, bounds: (Vec3, Vec3)) -> Option<Mat4> {
    shadow_view(light, bounds).map(|(view, proj)| proj * view)
}

/// [`shadow_matrix`]'s view and projection, apart (for the light's level
/// of detail).
pub fn shadow_view(light: Vec3, bounds: (Vec3, Vec3)) -> Option<(Mat4, Mat4)> {
    let (lo, hi) = bounds;
    let center = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let to_center = center - light;
    let dist = to_center.length();
    if dist <= radius * 1.05 {
        return None;
    }
    let fov = 2.0 * (radius / dist).asin() * 1.04;
    let up = if to_center.normalize().y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let view = glam::camera::rh::view::look_at_mat4(light, center, up);
    let near = (dist - radius).max(dist * 0.01);
    let far = dist + radius;
    let proj = glam::camera::rh::proj::vulkan::perspective(fov, 1.0, near, far);
    Some((view, proj))
}

/// The shadow map's image: [`SHADOW_SIZE`] square, or 1x1 without shadows
/// (set 0 names it either way).
pub fn shadow_map(ctx: &Context, shadows: bool) -> Result<Image> {
    Image::new(
        ctx,
        &ImageDesc::d2(
            "shadow map",
            DEPTH_FORMAT,
            vk::Extent2D {
                width: if shadows { SHADOW_SIZE } else { 1 },
                height: if shadows { SHADOW_SIZE } else { 1 },
            },
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST,
            vk::ImageAspectFlags::DEPTH,
        ),
    )
}

/// The shadow map's contents: the light's projection and the casters drawn.
#[derive(Debug, Default)]
pub struct ShadowHolds {
    matrix: Mat4,
    /// The skinned casters' joints.
    joints: Vec<Mat4>,
    items: Vec<Item>,
    instances: Vec<Push>,
}

impl ShadowHolds {
    /// Whether the shadow map must be drawn anew: it does not hold these
    /// casters (`draws.shadow`, their instances and `joints`) seen through
    /// `matrix`. When it must, `holds` remembers them.
    pub fn redraw(
        holds: &mut Option<ShadowHolds>,
        matrix: Mat4,
        joints: &[Mat4],
        draws: &FrameDraws,
    ) -> bool {
        let instances = &draws.instances[draws.shadow_instances.clone()];
        let same = holds.as_ref().is_some_and(|k| {
            k.matrix == matrix
                && k.joints == joints
                && k.items == draws.shadow
                && k.instances == instances
        });
        if !same {
            let held = holds.get_or_insert_with(ShadowHolds::default);
            held.matrix = matrix;
            held.joints.clear();
            held.joints.extend_from_slice(joints);
            held.items.clone_from(&draws.shadow);
            held.instances.clear();
            held.instances.extend_from_slice(instances);
        }
        !same
    }
}

impl Renderer {
    /// Clears the shadow map and leaves it ready to be sampled: it is
    /// sampled before its first pass.
    pub(super) fn clear_shadow_map(&self, ctx: &Context) -> Result<()> {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as P};
        let map = &self.shadow_map;
        ctx.submit_once("clearing the shadow map", |cmd| {
            map.transition(
                ctx,
                cmd,
                (P::CLEAR, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
            );
            let range = [memory::subresource(map.aspect)];
            // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL.
            unsafe {
                ctx.device.cmd_clear_depth_stencil_image(
                    cmd,
                    map.raw,
                    L::TRANSFER_DST_OPTIMAL,
                    &vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                    &range,
                )
            };
            map.transition(ctx, cmd, passes::shadow::SAMPLED);
        })
    }
}
