//! Culling and level of detail on lavapipe, validated: culling changes
//! nothing in the picture, byte for byte, in the camera's view and in the
//! light's (shadows cast from outside the view still land in it); level of
//! detail only ever coarsens what is small on screen; instanced draws of
//! runs of lambert nodes and shadow casters change nothing either.

mod support;

use glam::Vec3;
use inbetween::anim::Interpolation;
use inbetween::common::geometry;
use inbetween::common::material::{Shader, ShapeRef};
use inbetween::generate::{Spec, grid};
use inbetween::render::cull::{Frustum, world_sphere};
use inbetween::render::{Draw, FrameParams, Settings};
use inbetween::view::framer::Framer;
use inbetween::view::stage::{Camera, Stage};
use support::{assert_clean, gpu_with};

const W: u32 = 320;
const H: u32 = 180;

fn radius(d: &Draw) -> f32 {
    let shape = if d.material.shader == Shader::Flame {
        inbetween::common::material::Shape::Cube
    } else {
        match d.mesh {
            ShapeRef::Builtin(s) => s,
            ShapeRef::Custom(_) => unreachable!("generated scenes use the shapes"),
        }
    };
    geometry::shape(shape)
        .vertices
        .iter()
        .map(|v| Vec3::from(v.position).length())
        .fold(0.0, f32::max)
}

/// How many of `draws` lie wholly outside `view_proj`'s frustum.
fn outside(draws: &[Draw], view_proj: glam::Mat4) -> usize {
    let f = Frustum::new(view_proj);
    draws
        .iter()
        .filter(|d| {
            let (c, r) = world_sphere(&d.model, Vec3::ZERO, radius(d));
            !f.sees(c, r)
        })
        .count()
}

fn render(settings: Settings, frame: &FrameParams) -> Vec<u8> {
    let mut gpu = gpu_with(W, H, settings);
    let px = gpu.still(frame).expect("render");
    assert_clean(gpu);
    px
}

/// A 400-node grid of every shape and shader, seen close up from one
/// corner, so most of it is outside the view; the light's box only the
/// near part of the grid, so the shadow pass culls too.
fn scene(framer: &mut Framer) -> FrameParams<'_> {
    let doc = grid(&Spec {
        nodes: 400,
        ..Spec::default()
    });
    let stage = Stage::for_document(&doc);
    let aspect = W as f32 / H as f32;
    let camera = Camera {
        eye: Vec3::new(-20.0, 6.0, -20.0),
        target: Vec3::new(-9.0, 1.0, -9.0),
        fov_y_deg: 15.0,
    };
    framer.pose(
        &doc.timeline,
        20,
        Interpolation::Cubic,
        &inbetween::anim::Overrides::NONE,
    );
    let mut p = framer.params(&camera, aspect, &stage, 20.0 / 30.0, false);
    p.shot.bounds = (Vec3::new(-14.0, -1.0, -14.0), Vec3::new(-4.0, 6.0, -4.0));
    p
}

#[test]
fn culling_changes_no_pixel() {
    let mut framer = Framer::new();
    let frame = scene(&mut framer);
    let n = frame.draws.len();
    let out = outside(frame.draws, frame.shot.proj * frame.shot.view);
    assert!(out > n / 2 && out < n, "{out} of {n} outside the view");
    let light =
        inbetween::render::renderer::shadow_matrix(frame.shot.light.position, frame.shot.bounds)
            .expect("the light is outside the bounds");
    let dark = outside(frame.draws, light);
    assert!(
        dark > 0 && dark < n,
        "{dark} of {n} outside the light's view"
    );
    eprintln!("{out} of {n} draws outside the view, {dark} outside the light's");

    let on = Settings {
        sky: false,
        bloom: false,
        lod: false,
        ..Settings::default()
    };
    let off = Settings { cull: false, ..on };
    let culled = render(on, &frame);
    assert!(
        culled.chunks(4).any(|p| p[..3] != [0, 0, 0]),
        "something is drawn"
    );
    assert!(culled == render(off, &frame), "culling changed the picture");

    // Without shadows, the same as the scene without the nodes outside.
    let (on, off) = (
        Settings {
            shadows: false,
            ..on
        },
        Settings {
            shadows: false,
            ..off
        },
    );
    let f = Frustum::new(frame.shot.proj * frame.shot.view);
    let inside: Vec<Draw> = frame
        .draws
        .iter()
        .filter(|d| {
            let (c, r) = world_sphere(&d.model, Vec3::ZERO, radius(d));
            f.sees(c, r)
        })
        .copied()
        .collect();
    let fewer = FrameParams {
        draws: &inside,
        ..frame
    };
    assert!(render(on, &frame) == render(off, &fewer));
}

#[test]
fn level_of_detail_touches_only_what_is_small_on_screen() {
    let on = Settings {
        sky: false,
        bloom: false,
        ..Settings::default()
    };
    let off = Settings { lod: false, ..on };
    // A sphere filling the view (100 px in radius): full detail either way.
    let mut big = [support::sphere(Shader::Lambert)];
    big[0].model = glam::Mat4::from_scale(Vec3::splat(1.6));
    let aspect = W as f32 / H as f32;
    let near = support::frame(&big, Vec3::new(2.0, 3.0, 4.0), 0.0, aspect);
    assert!(render(on, &near) == render(off, &near));
    // 2,000 spheres far off, a few pixels each: coarser, nearly the same.
    let doc = grid(&Spec {
        nodes: 2000,
        shape: Some(inbetween::common::material::Shape::Sphere),
        ..Spec::default()
    });
    let stage = Stage::for_document(&doc);
    let mut framer = Framer::new();
    let far = framer.at(&doc.timeline, &stage, 10, Interpolation::Cubic, aspect);
    let (a, b) = (render(on, &far), render(off, &far));
    let diff = support::mean_abs_diff(&a, &b);
    let flip = support::mean_flip(&a, &b, W, H);
    eprintln!("2,000 far spheres: mean |difference| {diff:.4} of 255, mean FLIP {flip:.4}");
    assert!(a != b, "the far spheres were coarsened");
    // Half a pixel of outline on specks a few pixels across: the same
    // picture to the eye, and on the whole darker by less than a level of
    // 255 (coarser spheres keep their equator's area, 0.76 here; seen from
    // above the coarsest, with one ring of latitude, still lose some).
    assert!(flip < 0.05, "{flip}");
    let mean = |p: &[u8]| p.iter().map(|&v| f64::from(v)).sum::<f64>() / p.len() as f64;
    assert!(
        (mean(&a) - mean(&b)).abs() < 1.0,
        "{} vs {}",
        mean(&a),
        mean(&b)
    );
}

/// Runs of lambert cubes drawn as instanced draws (scene and shadow pass),
/// the selected node's mark among them: the same bytes as a draw each.
#[test]
fn instanced_draws_change_no_pixel() {
    let doc = grid(&Spec {
        nodes: 300,
        shape: Some(inbetween::common::material::Shape::Cube),
        ..Spec::default()
    });
    let stage = Stage::for_document(&doc);
    let aspect = W as f32 / H as f32;
    let mut framer = Framer::new();
    framer.pose(
        &doc.timeline,
        12,
        Interpolation::Cubic,
        &inbetween::anim::Overrides::NONE,
    );
    let camera = stage.camera(&doc.timeline, 12, Interpolation::Cubic, aspect);
    let mut frame = framer.params(&camera, aspect, &stage, 12.0 / 30.0, false);
    let mut draws = frame.draws.to_vec();
    draws[150].mark = inbetween::render::Mark::Selected;
    frame.draws = &draws;
    let on = Settings {
        bloom: false,
        ..Settings::default()
    };
    let render = |settings: Settings| {
        let mut gpu = gpu_with(W, H, settings);
        let px = gpu.still(&frame).expect("render");
        let batched = gpu.renderer().batched_instances();
        assert_clean(gpu);
        (px, batched)
    };
    let (batched, instances) = render(on);
    let (single, none) = render(Settings {
        instancing: false,
        ..on
    });
    assert!(instances > 250, "{instances} instances drawn in batches");
    assert_eq!(none, 0);
    assert!(
        batched.chunks(4).any(|p| p[..3] != [0, 0, 0]),
        "something is drawn"
    );
    assert!(batched == single, "instancing changed the picture");
}
