//! The draw list: what each pass of a frame draws, decided on the CPU before
//! anything is recorded. Culling (outside the pass's frustum), level of
//! detail (by size on screen) and batching (runs of instanceable draws that
//! share a pipeline, a cull mode and a mesh range become one instanced draw)
//! all happen here, on plain data, so they unit-test without a device; the
//! passes only record what the list says.

use glam::Vec3;

use super::cull::{Frustum, world_sphere};
use super::layout::{EXACT_INTS, Morphing, PUSH_CONSTANTS_SIZE, PushConstants};
use super::lod::LodView;
use super::ranges::{MeshLookup, MeshRange};
use crate::common::frame::{Draw, Mark};
use crate::common::material::{Alpha, Pass, Shader, Shape, ShapeRef};

/// One draw's push constants, as bytes.
pub type Push = [u8; PUSH_CONSTANTS_SIZE as usize];

/// Instances a frame's batched draws may hold; runs beyond it are drawn one
/// by one.
pub const MAX_INSTANCES: usize = 65_536;

/// Joint matrices a frame's skinned draws may read; a skinned draw past
/// them is not drawn.
pub const MAX_JOINTS: usize = 16_384;

/// Which pipeline draws an item: a material's (by its alpha, which is
/// opaque for every shader but pbr), or the shadow pass's (a masked
/// caster's with its holes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pipe {
    Material(Shader, Alpha),
    Shadow,
    ShadowMasked,
}

/// Which faces are culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Faces {
    /// Closed shapes: only the sides facing the eye are drawn.
    CullBack,
    /// A volume's box: its far side is drawn.
    CullFront,
    /// Planes, open meshes, and every shadow caster.
    Both,
}

/// What one recorded draw reads for its model matrix and parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// Its own push constants.
    Push(Push),
    /// `count` instances of the frame's instance buffer from `first`.
    Instances { first: u32, count: u32 },
}

/// One draw command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    pub pipe: Pipe,
    pub faces: Faces,
    pub range: MeshRange,
    pub source: Source,
}

/// What a pass drawn through one view may skip (outside `frustum`) or
/// coarsen (by its size in that view, `lod`, but never finer than in
/// `no_finer_than`'s view), and where it is seen from (blended draws go
/// back to front from `eye`).
#[derive(Clone, Copy, Debug)]
pub struct PassView {
    pub frustum: Option<Frustum>,
    pub lod: Option<LodView>,
    /// The shadow pass: a caster drawn finer than the camera draws it would
    /// stand outside its own surface and shadow it (acne), so it is at
    /// least as coarse as in the camera's view.
    pub no_finer_than: Option<LodView>,
    pub eye: Vec3,
}

impl PassView {
    /// Everything, at full detail, seen from the origin.
    pub const ALL: PassView = PassView {
        frustum: None,
        lod: None,
        no_finer_than: None,
        eye: Vec3::ZERO,
    };
}

/// The draws of one frame's passes, and the instances their batches read
/// (what the frame's instance buffer gets).
#[derive(Debug, Default)]
pub struct FrameDraws {
    pub shadow: Vec<Item>,
    pub scene: Vec<Item>,
    /// The scene's blended draws, farthest first: drawn over the rest.
    pub blend: Vec<Item>,
    pub volume: Vec<Item>,
    pub instances: Vec<Push>,
    /// Which of `instances` the shadow pass's batches read.
    pub shadow_instances: std::ops::Range<usize>,
    /// The order of the draws a pass takes (kept for its allocation).
    order: Vec<usize>,
}

/// Which draws a pass takes, and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassKind {
    /// Depth from the light: every scene-pass material but ghosts and
    /// blended ones (which cast no shadow).
    Shadow,
    /// The scene's opaque and masked draws.
    Scene,
    /// The scene's blended draws.
    Blend,
    Volume,
}

impl PassKind {
    fn takes(self, d: &Draw) -> bool {
        let pass = d.material.shader.pass();
        let blended = alpha_of(d) == Alpha::Blend;
        match self {
            PassKind::Shadow => pass == Pass::Scene && d.mark != Mark::Ghost && !blended,
            PassKind::Scene => pass == Pass::Scene && !blended,
            PassKind::Blend => pass == Pass::Scene && blended,
            PassKind::Volume => pass == Pass::Volume,
        }
    }
}

/// How a draw's alpha counts: its material's, where its shader has one.
fn alpha_of(d: &Draw) -> Alpha {
    if d.material.shader.has_alpha() {
        d.material.alpha
    } else {
        Alpha::Opaque
    }
}

impl FrameDraws {
    pub fn clear(&mut self) {
        self.shadow.clear();
        self.scene.clear();
        self.blend.clear();
        self.volume.clear();
        self.instances.clear();
        self.shadow_instances = 0..0;
    }

    /// The list of one pass over `draws`, appended to the pass's list; its
    /// batches' instances appended to `self.instances`. `instancing` allows
    /// batches at all.
    pub fn add_pass(
        &mut self,
        kind: PassKind,
        draws: &[Draw],
        meshes: &dyn MeshLookup,
        view: &PassView,
        instancing: bool,
    ) {
        let mut list = std::mem::take(match kind {
            PassKind::Shadow => &mut self.shadow,
            PassKind::Scene => &mut self.scene,
            PassKind::Blend => &mut self.blend,
            PassKind::Volume => &mut self.volume,
        });
        let first_instance = self.instances.len();
        let mut batcher = Batcher {
            list: &mut list,
            instances: &mut self.instances,
            open: None,
            items: Vec::new(),
        };
        let mut order = std::mem::take(&mut self.order);
        pass_order(&mut order, kind, draws, view.eye);
        for draw in order.iter().map(|&i| &draws[i]) {
            let shader = draw.material.shader;
            let alpha = alpha_of(draw);
            let volume = shader.pass() == Pass::Volume;
            // A volume fills its node's box, whatever the node's shape.
            let mesh = if volume {
                ShapeRef::Builtin(Shape::Cube)
            } else {
                draw.mesh
            };
            let Some(full) = meshes.range_at(mesh, 0) else {
                continue; // a custom mesh not uploaded: nothing to draw
            };
            // A deformed draw's model matrix maps [-1, 1]^3 onto the box
            // that holds its vertices: the sphere must hold the box's corners.
            let radius = match draw.skin {
                Some(_) => full.radius.max(3f32.sqrt()),
                None => full.radius,
            };
            let (center, radius) = world_sphere(&draw.model, Vec3::ZERO, radius);
            if view.frustum.is_some_and(|f| !f.sees(center, radius)) {
                continue;
            }
            let range = match view.lod {
                Some(lod) if !volume => {
                    let err = shader.lod_error_px();
                    let level = lod.level(center, radius, err, mesh).max(
                        view.no_finer_than
                            .map_or(0, |v| v.level(center, radius, err, mesh)),
                    );
                    meshes.range_at(mesh, level).unwrap_or(full)
                }
                _ => full,
            };
            let shadow = kind == PassKind::Shadow;
            let faces = if volume {
                Faces::CullFront
            } else if range.two_sided || shadow {
                Faces::Both
            } else {
                Faces::CullBack
            };
            let pipe = match (shadow, alpha) {
                (true, Alpha::Mask) => Pipe::ShadowMasked,
                (true, _) => Pipe::Shadow,
                (false, _) => Pipe::Material(shader, alpha),
            };
            let deform = match (draw.skin, volume) {
                (Some(first), false) => match deforming(first, draw.morph, &full, &range) {
                    Some(d) => Some(d),
                    None => continue,
                },
                _ => None,
            };
            // Depth only reads the model matrix: every caster may batch. A
            // deformed mesh reads its own joints: it never does. Blended
            // draws keep their order.
            let batchable = instancing
                && deform.is_none()
                && kind != PassKind::Blend
                && (shadow || shader.instanced());
            let push = match deform {
                Some((first, skin, morph)) => {
                    PushConstants::deformed(first, skin, morph, &draw.material.params, draw.mark)
                }
                None => PushConstants::new(draw.model, &draw.material.params, draw.mark),
            }
            .bytes();
            batcher.push(
                Run {
                    pipe,
                    faces,
                    range,
                    batchable,
                },
                push,
            );
        }
        batcher.close();
        self.order = order;
        if kind == PassKind::Shadow {
            self.shadow_instances = first_instance..self.instances.len();
        }
        *match kind {
            PassKind::Shadow => &mut self.shadow,
            PassKind::Scene => &mut self.scene,
            PassKind::Blend => &mut self.blend,
            PassKind::Volume => &mut self.volume,
        } = list;
    }
}

/// Into `order`, the indices of the draws `kind` takes, in the order it
/// draws them: as given, but the blended ones farthest from `eye` first
/// (each over what is behind it), by the distance of their mesh's centre;
/// ties keep their order.
fn pass_order(order: &mut Vec<usize>, kind: PassKind, draws: &[Draw], eye: Vec3) {
    order.clear();
    order.extend((0..draws.len()).filter(|&i| kind.takes(&draws[i])));
    if kind == PassKind::Blend {
        let far = |i: usize| {
            draws[i]
                .model
                .transform_point3(Vec3::ZERO)
                .distance_squared(eye)
        };
        order.sort_by(|&a, &b| far(b).total_cmp(&far(a)));
    }
}

const _: () = assert!((MAX_JOINTS as i64) < EXACT_INTS);

/// What a deformed draw pushes (see [`PushConstants::deformed`]): its first
/// joint matrix, its influence shift if skinned, its morph targets; None
/// when it cannot be drawn: its joints or weights past the frame's joint
/// buffer, a mesh neither skinned nor morphed, or an index past what a
/// float carries.
fn deforming(
    first: u32,
    weights: Option<u32>,
    full: &MeshRange,
    range: &MeshRange,
) -> Option<(u32, Option<i64>, Option<Morphing>)> {
    let matrices = match full.skin {
        Some(s) => s.joints as usize,
        None if full.morph.is_some() => 1,
        None => return None,
    };
    if first as usize + matrices > MAX_JOINTS {
        return None;
    }
    let skin = full
        .skin
        .map(|s| s.first as i64 - range.vertex_offset as i64);
    let morph = match (full.morph, weights) {
        (Some(m), Some(w)) => {
            if w as usize + (m.targets as usize).div_ceil(16) > MAX_JOINTS {
                return None;
            }
            Some(Morphing {
                targets: m.targets,
                first_weights: w,
                record_shift: m.first as i64 - range.vertex_offset as i64,
                stride: m.vertices,
            })
        }
        _ => None,
    };
    // The joint and weight slots are within MAX_JOINTS, far below.
    let exact = |v: i64| v.abs() < EXACT_INTS;
    let last_record = morph.map_or(0, |m| m.record_shift + m.stride as i64 * m.targets as i64);
    if !(skin.is_none_or(exact) && exact(last_record)) {
        return None;
    }
    Some((first, skin, morph))
}

/// Draws that may become one: a pipeline, cull mode and mesh range.
#[derive(Clone, Copy, Debug)]
struct Run {
    pipe: Pipe,
    faces: Faces,
    range: MeshRange,
    batchable: bool,
}

impl Run {
    fn joins(&self, next: &Run) -> bool {
        self.batchable
            && next.batchable
            && self.pipe == next.pipe
            && self.faces == next.faces
            && self.range.first_index == next.range.first_index
            && self.range.index_count == next.range.index_count
            && self.range.vertex_offset == next.range.vertex_offset
    }
}

/// Collects consecutive draws of one run, then writes them out as one
/// instanced item (when several, and they fit the instance buffer) or one
/// item each.
struct Batcher<'a> {
    list: &'a mut Vec<Item>,
    instances: &'a mut Vec<Push>,
    open: Option<Run>,
    items: Vec<Push>,
}

impl Batcher<'_> {
    fn push(&mut self, run: Run, push: Push) {
        if !self.open.is_some_and(|open| open.joins(&run)) {
            self.close();
            self.open = Some(run);
        }
        self.items.push(push);
    }

    fn close(&mut self) {
        let Some(run) = self.open.take() else {
            return;
        };
        let n = self.items.len();
        let item = |source| Item {
            pipe: run.pipe,
            faces: run.faces,
            range: run.range,
            source,
        };
        if n > 1 && self.instances.len() + n <= MAX_INSTANCES {
            let first = self.instances.len() as u32;
            self.instances.extend_from_slice(&self.items);
            self.list.push(item(Source::Instances {
                first,
                count: n as u32,
            }));
        } else {
            self.list
                .extend(self.items.iter().map(|&p| item(Source::Push(p))));
        }
        self.items.clear();
    }
}

/// What a batched draw pushes (see [`PushConstants::batched`]).
pub fn batched_push() -> Push {
    PushConstants::batched().bytes()
}

#[cfg(test)]
mod tests {
    use glam::{Mat4, Vec3};

    use super::*;
    use crate::common::material::{Material, Shader};
    use crate::render::ranges::{MorphRange, SkinRange};

    /// Each builtin shape at `levels` levels, 100 indices a level apart;
    /// custom mesh 0 exists, others do not.
    struct Table;

    impl MeshLookup for Table {
        fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange> {
            let (base, two_sided) = match shape {
                ShapeRef::Builtin(s) => (s as u32 * 1000, s == Shape::Plane),
                ShapeRef::Custom(0) => (50_000, true),
                ShapeRef::Custom(_) => return None,
            };
            let level = level.min(3) as u32;
            Some(MeshRange {
                first_index: base + level * 100,
                index_count: 96 >> level,
                vertex_offset: 0,
                two_sided,
                radius: 1.0,
                skin: None,
                morph: None,
                texture: None,
            })
        }
    }

    fn draw(shape: Shape, shader: Shader, at: Vec3) -> Draw {
        Draw {
            model: Mat4::from_translation(at),
            mesh: shape.into(),
            material: Material::new(shader),
            mark: Mark::None,
            skin: None,
            morph: None,
        }
    }

    fn build(kind: PassKind, draws: &[Draw], view: &PassView, instancing: bool) -> FrameDraws {
        let mut f = FrameDraws::default();
        f.add_pass(kind, draws, &Table, view, instancing);
        f
    }

    fn list(f: &FrameDraws, kind: PassKind) -> &[Item] {
        match kind {
            PassKind::Shadow => &f.shadow,
            PassKind::Scene => &f.scene,
            PassKind::Blend => &f.blend,
            PassKind::Volume => &f.volume,
        }
    }

    #[test]
    fn lambert_runs_of_one_mesh_batch_and_others_do_not() {
        let draws = [
            draw(Shape::Sphere, Shader::Lambert, Vec3::X),
            draw(Shape::Sphere, Shader::Lambert, Vec3::Y),
            draw(Shape::Sphere, Shader::Lambert, Vec3::Z),
            draw(Shape::Sphere, Shader::Fire, Vec3::X),
            draw(Shape::Sphere, Shader::Fire, Vec3::Y),
            draw(Shape::Cube, Shader::Lambert, Vec3::X),
        ];
        let f = build(PassKind::Scene, &draws, &PassView::ALL, true);
        assert_eq!(f.scene.len(), 4, "{:?}", f.scene);
        assert_eq!(f.scene[0].source, Source::Instances { first: 0, count: 3 });
        assert_eq!(f.instances.len(), 3);
        // The instances are the draws' push constants, in order.
        for (i, d) in draws[..3].iter().enumerate() {
            let want = PushConstants::new(d.model, &d.material.params, d.mark).bytes();
            assert_eq!(f.instances[i], want);
        }
        // Fire reads its push constants: one draw each.
        assert!(matches!(f.scene[1].source, Source::Push(_)));
        assert!(matches!(f.scene[2].source, Source::Push(_)));
        assert_eq!(f.scene[1].pipe, Pipe::Material(Shader::Fire, Alpha::Opaque));
        // A run of one is a single draw.
        assert!(matches!(f.scene[3].source, Source::Push(_)));
        assert_eq!(f.scene[3].range.first_index, Shape::Cube as u32 * 1000);
    }

    #[test]
    fn without_instancing_every_draw_is_its_own() {
        let draws = [
            draw(Shape::Sphere, Shader::Lambert, Vec3::X),
            draw(Shape::Sphere, Shader::Lambert, Vec3::Y),
        ];
        for kind in [PassKind::Scene, PassKind::Shadow] {
            let f = build(kind, &draws, &PassView::ALL, false);
            let l = list(&f, kind);
            assert_eq!(l.len(), 2);
            assert!(l.iter().all(|i| matches!(i.source, Source::Push(_))));
            assert!(f.instances.is_empty());
        }
    }

    #[test]
    fn shadows_take_every_scene_material_as_depth_but_ghosts_and_volumes() {
        let mut ghost = draw(Shape::Sphere, Shader::Lambert, Vec3::X);
        ghost.mark = Mark::Ghost;
        let draws = [
            draw(Shape::Sphere, Shader::Fire, Vec3::X),
            draw(Shape::Sphere, Shader::Clouds, Vec3::Y),
            ghost,
            draw(Shape::Sphere, Shader::Flame, Vec3::Z),
            draw(Shape::Plane, Shader::Lambert, Vec3::Z),
        ];
        let f = build(PassKind::Shadow, &draws, &PassView::ALL, true);
        // Fire and clouds share the shadow pipeline and mesh: one batch.
        assert_eq!(f.shadow.len(), 2, "{:?}", f.shadow);
        assert_eq!(f.shadow[0].source, Source::Instances { first: 0, count: 2 });
        assert!(f.shadow.iter().all(|i| i.pipe == Pipe::Shadow));
        assert_eq!(f.shadow_instances, 0..2);
        let mut g = FrameDraws::default();
        g.add_pass(PassKind::Scene, &draws, &Table, &PassView::ALL, true);
        g.add_pass(PassKind::Shadow, &draws, &Table, &PassView::ALL, true);
        assert_eq!(
            g.shadow_instances,
            0..2,
            "fire and clouds do not batch in the scene"
        );
        g.add_pass(PassKind::Scene, &draws[..2], &Table, &PassView::ALL, true);
        assert_eq!(g.shadow_instances, 0..2, "only the shadow pass sets it");
        assert!(f.shadow.iter().all(|i| i.faces == Faces::Both));
    }

    #[test]
    fn volumes_draw_their_box_far_side_at_full_detail() {
        let draws = [
            draw(Shape::Sphere, Shader::Flame, Vec3::new(0.0, 0.0, -400.0)),
            draw(Shape::Sphere, Shader::Lambert, Vec3::new(0.0, 0.0, -400.0)),
        ];
        let (view, proj) = camera();
        let lod = PassView {
            frustum: None,
            lod: Some(LodView::new(view, proj, 64.0, 64.0)),
            no_finer_than: None,
            eye: Vec3::ZERO,
        };
        let f = build(PassKind::Volume, &draws, &lod, true);
        assert_eq!(f.volume.len(), 1);
        let v = f.volume[0];
        assert_eq!(v.faces, Faces::CullFront);
        assert_eq!(v.pipe, Pipe::Material(Shader::Flame, Alpha::Opaque));
        assert_eq!(v.range.first_index, Shape::Cube as u32 * 1000);
        // The scene's far sphere is coarsened; the volume was not.
        let s = build(PassKind::Scene, &draws, &lod, true);
        assert_eq!(s.scene.len(), 1);
        assert!(s.scene[0].range.first_index > Shape::Sphere as u32 * 1000);
        assert_eq!(s.scene[0].faces, Faces::CullBack);
    }

    fn camera() -> (Mat4, Mat4) {
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y);
        let proj = glam::camera::rh::proj::vulkan::perspective(1.0, 1.0, 0.1, 1000.0);
        (view, proj)
    }

    #[test]
    fn culled_draws_and_missing_meshes_are_left_out() {
        let (view, proj) = camera();
        let pass = PassView {
            frustum: Some(Frustum::new(proj * view)),
            lod: None,
            no_finer_than: None,
            eye: Vec3::ZERO,
        };
        let mut missing = draw(Shape::Sphere, Shader::Lambert, Vec3::ZERO);
        missing.mesh = ShapeRef::Custom(7);
        let mut custom = missing;
        custom.mesh = ShapeRef::Custom(0);
        let draws = [
            draw(Shape::Sphere, Shader::Lambert, Vec3::ZERO),
            draw(Shape::Sphere, Shader::Lambert, Vec3::new(0.0, 0.0, 50.0)), // behind the eye
            missing,
            custom,
        ];
        let f = build(PassKind::Scene, &draws, &pass, true);
        assert_eq!(f.scene.len(), 2, "{:?}", f.scene);
        assert_eq!(f.scene[1].range.first_index, 50_000);
        // Two-sided meshes are drawn from both sides.
        assert_eq!(f.scene[1].faces, Faces::Both);
        // Without culling the one behind is kept.
        let all = build(PassKind::Scene, &draws, &PassView::ALL, true);
        assert_eq!(all.scene.len(), 2);
        assert_eq!(all.instances.len(), 2);
    }

    #[test]
    fn shadows_are_never_finer_than_the_camera_draws_and_noise_keeps_detail() {
        let (view, proj) = camera();
        let far = |shader| draw(Shape::Sphere, shader, Vec3::new(0.0, 0.0, -60.0));
        let level = |d: Draw, pass: &PassView| {
            let f = build(PassKind::Shadow, &[d], pass, true);
            (f.shadow[0].range.first_index - Shape::Sphere as u32 * 1000) / 100
        };
        let sharp = Some(LodView::new(view, proj, 4096.0, 4096.0));
        let blunt = Some(LodView::new(view, proj, 64.0, 64.0));
        let only = |lod| PassView {
            frustum: None,
            lod,
            no_finer_than: None,
            eye: Vec3::ZERO,
        };
        let (fine, coarse) = (
            level(far(Shader::Lambert), &only(sharp)),
            level(far(Shader::Lambert), &only(blunt)),
        );
        assert!(fine < coarse, "{fine} {coarse}");
        let both = PassView {
            frustum: None,
            lod: sharp,
            no_finer_than: blunt,
            eye: Vec3::ZERO,
        };
        assert_eq!(level(far(Shader::Lambert), &both), coarse);
        let reversed = PassView {
            frustum: None,
            lod: blunt,
            no_finer_than: sharp,
            eye: Vec3::ZERO,
        };
        assert_eq!(level(far(Shader::Lambert), &reversed), coarse);
        // A noise shader at the same size keeps more of its detail.
        assert!(level(far(Shader::Clouds), &only(blunt)) < coarse);
    }

    #[test]
    fn batches_that_would_overflow_the_instance_buffer_draw_one_by_one() {
        let draws = [
            draw(Shape::Sphere, Shader::Lambert, Vec3::X),
            draw(Shape::Sphere, Shader::Lambert, Vec3::Y),
        ];
        let mut f = FrameDraws {
            instances: vec![[0; PUSH_CONSTANTS_SIZE as usize]; MAX_INSTANCES - 1],
            ..FrameDraws::default()
        };
        f.add_pass(PassKind::Scene, &draws, &Table, &PassView::ALL, true);
        assert_eq!(f.scene.len(), 2);
        assert_eq!(f.instances.len(), MAX_INSTANCES - 1);
        // Exactly filling it is allowed.
        let mut g = FrameDraws {
            instances: vec![[0; PUSH_CONSTANTS_SIZE as usize]; MAX_INSTANCES - 2],
            ..FrameDraws::default()
        };
        g.add_pass(PassKind::Scene, &draws, &Table, &PassView::ALL, true);
        assert_eq!(g.scene.len(), 1);
        assert_eq!(g.instances.len(), MAX_INSTANCES);
        g.clear();
        assert!(g.scene.is_empty() && g.instances.is_empty());
    }

    fn custom(skin: Option<SkinRange>, morph: Option<MorphRange>) -> MeshRange {
        MeshRange {
            first_index: 0,
            index_count: 3,
            vertex_offset: 40,
            two_sided: false,
            radius: 1.0,
            skin,
            morph,
            texture: None,
        }
    }

    #[test]
    fn a_deformed_draw_says_where_its_joints_weights_and_offsets_are() {
        let skin = Some(SkinRange {
            first: 100,
            joints: 3,
        });
        let morph = Some(MorphRange {
            first: 500,
            targets: 17,
            vertices: 3,
        });
        let targets = Morphing {
            targets: 17,
            first_weights: 7,
            record_shift: 460,
            stride: 3,
        };
        let (s, mo) = (custom(skin, None), custom(None, morph));
        assert_eq!(deforming(5, None, &s, &s), Some((5, Some(60), None)));
        assert_eq!(
            deforming(5, Some(7), &mo, &mo),
            Some((5, None, Some(targets)))
        );
        let both = custom(skin, morph);
        assert_eq!(
            deforming(5, Some(7), &both, &both),
            Some((5, Some(60), Some(targets)))
        );
        // Weights not given: drawn by its matrix alone.
        assert_eq!(deforming(5, None, &mo, &mo), Some((5, None, None)));
        // Neither skinned nor morphed: nothing to deform with.
        assert_eq!(
            deforming(5, Some(7), &custom(None, None), &custom(None, None)),
            None
        );
        // Its joints within the frame's buffer, to the last slot.
        let last = (MAX_JOINTS - 3) as u32;
        assert!(deforming(last, None, &s, &s).is_some());
        assert_eq!(deforming(last + 1, None, &s, &s), None);
        assert!(deforming(MAX_JOINTS as u32 - 1, None, &mo, &mo).is_some());
        assert_eq!(deforming(MAX_JOINTS as u32, None, &mo, &mo), None);
        // 17 weights take two slots.
        let w = (MAX_JOINTS - 2) as u32;
        assert!(deforming(0, Some(w), &mo, &mo).is_some());
        assert_eq!(deforming(0, Some(w + 1), &mo, &mo), None);
        // Offsets past what a float carries exactly.
        let far = custom(
            None,
            Some(MorphRange {
                first: (1 << 24) + 40 - 3,
                targets: 1,
                vertices: 3,
            }),
        );
        assert_eq!(deforming(0, Some(0), &far, &far), None);
        let near = custom(
            None,
            Some(MorphRange {
                first: (1 << 24) + 40 - 4,
                targets: 1,
                vertices: 3,
            }),
        );
        assert!(deforming(0, Some(0), &near, &near).is_some());
        let far_skin = custom(
            Some(SkinRange {
                first: (1 << 24) + 40,
                joints: 1,
            }),
            None,
        );
        assert_eq!(deforming(0, None, &far_skin, &far_skin), None);
    }

    #[test]
    fn a_deformed_draw_pushes_its_indices_where_the_shader_reads_them() {
        let targets = Morphing {
            targets: 17,
            first_weights: 7,
            record_shift: -460,
            stride: 3,
        };
        let params = [0.5; crate::common::material::PARAM_SLOTS];
        let p = PushConstants::deformed(5, Some(60), Some(targets), &params, Mark::Selected);
        assert_eq!(&p.model[..7], &[5.0, 60.0, 1.0, 17.0, 7.0, -460.0, 3.0]);
        assert_eq!(&p.model[7..15], &[0.0; 8]);
        assert_eq!(p.model[15], crate::render::layout::DEFORMED);
        assert_eq!(
            p.params[crate::render::layout::MARK_SLOT],
            Mark::Selected as u8 as f32
        );
        let rigid = PushConstants::deformed(9, None, None, &params, Mark::None);
        assert_eq!(&rigid.model[..4], &[9.0, 0.0, 0.0, 0.0]);
        assert_eq!(rigid.model[15], 2.0);
    }

    /// Custom mesh 0 skinned, custom mesh 1 morphed; the shapes as `Table`.
    struct Deforming;

    impl MeshLookup for Deforming {
        fn range_at(&self, shape: ShapeRef, level: usize) -> Option<MeshRange> {
            match shape {
                ShapeRef::Custom(0) => Some(custom(
                    Some(SkinRange {
                        first: 100,
                        joints: 3,
                    }),
                    None,
                )),
                ShapeRef::Custom(1) => Some(custom(
                    None,
                    Some(MorphRange {
                        first: 500,
                        targets: 2,
                        vertices: 3,
                    }),
                )),
                s => Table.range_at(s, level),
            }
        }
    }

    #[test]
    fn deformed_draws_push_their_indices_and_are_never_batched() {
        let draw = |mesh: u32, skin, morph| Draw {
            mesh: ShapeRef::Custom(mesh),
            skin,
            morph,
            ..draw(Shape::Cube, Shader::Lambert, Vec3::ZERO)
        };
        let draws = [
            draw(0, Some(4), None),
            draw(0, Some(4), None),
            draw(1, Some(9), Some(11)),
            // A skinned mesh whose draw says nothing of its joints: rigid.
            draw(0, None, None),
            // Joints past the frame's buffer: not drawn.
            draw(0, Some(MAX_JOINTS as u32), None),
        ];
        let mut f = FrameDraws::default();
        f.add_pass(PassKind::Scene, &draws, &Deforming, &PassView::ALL, true);
        assert_eq!(f.scene.len(), 4, "{:?}", f.scene);
        let model = |i: usize| match f.scene[i].source {
            Source::Push(p) => {
                let floats: Vec<f32> = p
                    .chunks(4)
                    .take(16)
                    .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                    .collect();
                floats
            }
            Source::Instances { .. } => panic!("batched: {:?}", f.scene[i]),
        };
        assert_eq!(&model(0)[..3], &[4.0, 60.0, 1.0]);
        assert_eq!(model(0)[15], 2.0);
        assert_eq!(model(1), model(0), "two of the same skin, each its own");
        assert_eq!(&model(2)[..7], &[9.0, 0.0, 0.0, 2.0, 11.0, 460.0, 3.0]);
        assert_eq!(model(3)[15], 1.0, "an ordinary model matrix");
    }

    #[test]
    fn offsets_are_bounded_by_the_last_targets_record() {
        let many = custom(
            None,
            Some(MorphRange {
                first: 40,
                targets: 20,
                vertices: 1 << 20,
            }),
        );
        assert_eq!(deforming(0, Some(0), &many, &many), None);
        let fewer = custom(
            None,
            Some(MorphRange {
                first: 40,
                targets: 15,
                vertices: 1 << 20,
            }),
        );
        assert!(deforming(0, Some(0), &fewer, &fewer).is_some());
    }

    #[test]
    fn a_deformed_draws_box_is_culled_by_its_corners_not_its_meshs_radius() {
        // A box turned 45 degrees with a corner reaching into the top of
        // the view, its centre a sphere of the mesh's radius (1) outside.
        let (view, proj) = camera();
        let pass = PassView {
            frustum: Some(Frustum::new(proj * view)),
            lod: None,
            no_finer_than: None,
            eye: Vec3::ZERO,
        };
        let model = Mat4::from_translation(Vec3::new(0.0, 3.93, 0.0))
            * Mat4::from_rotation_z(std::f32::consts::FRAC_PI_4);
        let at = |skin| Draw {
            model,
            mesh: ShapeRef::Custom(1),
            skin,
            morph: None,
            ..draw(Shape::Cube, Shader::Lambert, Vec3::ZERO)
        };
        let mut f = FrameDraws::default();
        f.add_pass(PassKind::Scene, &[at(Some(4))], &Deforming, &pass, true);
        assert_eq!(f.scene.len(), 1, "the deformed box's corner is seen");
        let mut f = FrameDraws::default();
        f.add_pass(PassKind::Scene, &[at(None)], &Deforming, &pass, true);
        assert_eq!(f.scene.len(), 0, "a rigid mesh of radius 1 there is not");
    }

    fn with_alpha(shader: Shader, alpha: Alpha, at: Vec3) -> Draw {
        let mut d = draw(Shape::Sphere, shader, at);
        d.material.alpha = alpha;
        d
    }

    #[test]
    fn blended_draws_go_to_their_own_list_farthest_first_and_cast_no_shadow() {
        let view = PassView {
            eye: Vec3::new(0.0, 0.0, 10.0),
            ..PassView::ALL
        };
        let draws = [
            with_alpha(Shader::Pbr, Alpha::Blend, Vec3::new(0.0, 0.0, 2.0)),
            with_alpha(Shader::Pbr, Alpha::Opaque, Vec3::ZERO),
            with_alpha(Shader::Pbr, Alpha::Blend, Vec3::new(0.0, 0.0, -3.0)),
            with_alpha(Shader::Pbr, Alpha::Blend, Vec3::new(1.0, 0.0, 0.0)),
        ];
        let mut f = FrameDraws::default();
        for kind in [PassKind::Shadow, PassKind::Scene, PassKind::Blend] {
            f.add_pass(kind, &draws, &Table, &view, true);
        }
        assert_eq!(f.scene.len(), 1, "the opaque one alone");
        assert_eq!(f.shadow.len(), 1, "blended draws cast no shadow");
        assert!(
            f.blend
                .iter()
                .all(|i| i.pipe == Pipe::Material(Shader::Pbr, Alpha::Blend))
        );
        // Farthest from the eye first: z = -3 (13 away), x = 1 (about 10.05), z = 2 (8).
        let order: Vec<Vec3> = f
            .blend
            .iter()
            .map(|i| match i.source {
                Source::Push(p) => {
                    let floats: Vec<f32> = p
                        .chunks_exact(4)
                        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                        .collect();
                    Vec3::new(floats[12], floats[13], floats[14])
                }
                Source::Instances { .. } => panic!("blended draws are never batched"),
            })
            .collect();
        assert_eq!(
            order,
            [Vec3::new(0.0, 0.0, -3.0), Vec3::X, Vec3::new(0.0, 0.0, 2.0)]
        );
    }

    #[test]
    fn a_masked_draw_cuts_its_holes_in_both_passes_and_alpha_means_nothing_to_other_shaders() {
        let draws = [
            with_alpha(Shader::Pbr, Alpha::Mask, Vec3::ZERO),
            with_alpha(Shader::Lambert, Alpha::Blend, Vec3::X),
            with_alpha(Shader::Fire, Alpha::Mask, Vec3::Y),
        ];
        let mut f = FrameDraws::default();
        for kind in [PassKind::Shadow, PassKind::Scene, PassKind::Blend] {
            f.add_pass(kind, &draws, &Table, &PassView::ALL, false);
        }
        assert!(f.blend.is_empty(), "only pbr blends");
        let pipes: Vec<Pipe> = f.scene.iter().map(|i| i.pipe).collect();
        assert_eq!(
            pipes,
            [
                Pipe::Material(Shader::Pbr, Alpha::Mask),
                Pipe::Material(Shader::Lambert, Alpha::Opaque),
                Pipe::Material(Shader::Fire, Alpha::Opaque),
            ]
        );
        let casters: Vec<Pipe> = f.shadow.iter().map(|i| i.pipe).collect();
        assert_eq!(casters, [Pipe::ShadowMasked, Pipe::Shadow, Pipe::Shadow]);
    }
}
