//! The renderer on lavapipe with validation on: each shader does what the
//! spec asks, keyframed motion moves pixels, the noise volume is what §3.1
//! describes. Every test ends with zero validation messages and no leaks.

mod support;

use glam::{Mat4, Vec3};
use inbetween::anim::{Interpolation, Pose, Scene, Timeline, Transform};
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::render::noise::{self, NOISE_SIZE};
use inbetween::render::{Draw, Mark};
use inbetween::view::framer;
use support::*;

const SIZE: u32 = 128;

/// Rows of the sphere's silhouette from top to bottom, split into `bands`.
fn band_rows(mask: &[bool], width: u32, bands: usize) -> Vec<(u32, u32)> {
    let rows: Vec<u32> = (0..mask.len() as u32 / width)
        .filter(|y| (0..width).any(|x| mask[(y * width + x) as usize]))
        .collect();
    let (top, bottom) = (rows[0], *rows.last().unwrap());
    let h = (bottom - top + 1) as f32 / bands as f32;
    (0..bands)
        .map(|b| {
            (
                top + (b as f32 * h) as u32,
                top + ((b + 1) as f32 * h) as u32,
            )
        })
        .collect()
}

#[test]
fn fire_is_black_at_the_bottom_and_rises_toward_the_top() {
    let mut gpu = gpu(SIZE, SIZE);
    let light = Vec3::new(0.0, 0.0, 5.0);
    // The silhouette from a lit sphere; the fire measured inside it.
    let shape = mask(&still(&mut gpu, &[sphere(Shader::Lambert)], light, 0.0));
    // Average several times so one frame's flames do not decide.
    let bands = band_rows(&shape, SIZE, 6);
    let mut means = vec![0.0f32; bands.len()];
    for t in [0.0, 0.7, 1.9, 3.1] {
        let fire = still(&mut gpu, &[sphere(Shader::Fire)], light, t);
        for (b, &(lo, hi)) in bands.iter().enumerate() {
            means[b] += mean_luma(&fire, SIZE, &shape, |_, y| y >= lo && y < hi) / 4.0;
        }
    }
    // bands are top (model y = 1) to bottom (y = -1)
    let bottom = *means.last().unwrap();
    assert!(
        bottom < 0.02,
        "bottom band should be about black: {means:?}"
    );
    assert!(means[0] > 0.15, "top band should be bright: {means:?}");
    for w in means.windows(2) {
        assert!(
            w[0] > w[1],
            "luminance should fall from top to bottom: {means:?}"
        );
    }
    assert_clean(gpu);
}

#[test]
fn animated_shaders_change_over_time() {
    let mut gpu = gpu(SIZE, SIZE);
    let light = Vec3::new(3.0, 3.0, 5.0);
    for shader in [
        Shader::Fire,
        Shader::Clouds,
        Shader::Marble,
        Shader::Lava,
        Shader::Plasma,
    ] {
        let a = still(&mut gpu, &[sphere(shader)], light, 0.0);
        let b = still(&mut gpu, &[sphere(shader)], light, 1.5);
        let d = mean_abs_diff(&a, &b);
        assert!(
            d > 0.5,
            "{shader:?}: frames at t=0 and t=1.5 barely differ ({d})"
        );
    }
    // ...and the default shader does not animate
    let a = still(&mut gpu, &[sphere(Shader::Lambert)], light, 0.0);
    let b = still(&mut gpu, &[sphere(Shader::Lambert)], light, 1.5);
    assert_eq!(a, b);
    assert_clean(gpu);
}

#[test]
fn lit_side_is_brighter_for_clouds_and_the_default_shader() {
    let mut gpu = gpu(SIZE, SIZE);
    let light = Vec3::new(6.0, 0.0, 0.5); // to the right
    for shader in [Shader::Lambert, Shader::Clouds, Shader::Marble] {
        let img = still(&mut gpu, &[sphere(shader)], light, 0.4);
        let m = mask(&img);
        let right = mean_luma(&img, SIZE, &m, |x, _| x > SIZE / 2 + 8);
        let left = mean_luma(&img, SIZE, &m, |x, _| x < SIZE / 2 - 8);
        assert!(
            right > left * 2.0,
            "{shader:?}: lit {right} vs unlit {left}"
        );
    }
    assert_clean(gpu);
}

#[test]
fn every_shape_and_shader_draws_something() {
    let mut gpu = gpu(SIZE, SIZE);
    for shape in Shape::ALL {
        for shader in Shader::ALL {
            let model = if shape == Shape::Plane {
                // tilt the plane toward the camera
                Mat4::from_rotation_x(1.1)
            } else {
                Mat4::from_rotation_x(0.4)
            };
            let draw = Draw {
                model,
                mesh: shape.into(),
                material: Material::new(shader),
                mark: Mark::None,
                skin: None,
                morph: None,
            };
            let img = still(&mut gpu, &[draw], Vec3::new(2.0, 3.0, 5.0), 0.5);
            let covered = mask(&img).iter().filter(|m| **m).count();
            assert!(
                covered > 500,
                "{shape:?} with {shader:?} covers only {covered} pixels"
            );
        }
    }
    assert_clean(gpu);
}

#[test]
fn keyframed_motion_moves_the_pixels() {
    // A cube keyed at x = -1.5 (frame 0) and x = +1.5 (frame 20), and up by 1 at frame 30.
    let mut scene = Scene::new();
    let mesh = inbetween::anim::Mesh {
        shape: Shape::Cube.into(),
        material: Material::new(Shader::Lambert),
    };
    scene.add("box", None, Some(mesh)).unwrap();
    let at = |x: f32, y: f32| Transform {
        translation: Vec3::new(x, y, 0.0),
        scale: Vec3::splat(0.3),
        ..Transform::default()
    };
    let mut tl = Timeline::new(scene, vec![at(-1.5, 0.0)]).unwrap();
    tl.set_keyframe(20, vec![at(1.5, 0.0)]).unwrap();
    tl.set_keyframe(30, vec![at(1.5, 1.0)]).unwrap();
    let mut gpu = gpu(SIZE, SIZE);
    let mut pose = Pose::new(tl.scene());
    let mut draws = Vec::new();
    let mut centre = |frame: u32| {
        pose.update(&tl, frame, Interpolation::Linear);
        framer::draws(&pose, &mut draws, &mut Vec::new());
        centroid(
            SIZE,
            &mask(&still(&mut gpu, &draws, Vec3::new(1.0, 2.0, 5.0), 0.0)),
        )
    };
    let xs: Vec<(f32, f32)> = [0, 5, 10, 15, 20, 30]
        .into_iter()
        .map(&mut centre)
        .collect();
    for w in xs[..5].windows(2) {
        assert!(
            w[1].0 > w[0].0 + 3.0,
            "moves right between keyframes: {xs:?}"
        );
        assert!((w[1].1 - w[0].1).abs() < 1.0, "stays level: {xs:?}");
    }
    assert!(
        (xs[2].0 - SIZE as f32 / 2.0).abs() < 2.0,
        "halfway is the middle: {xs:?}"
    );
    assert!(
        xs[5].1 < xs[4].1 - 5.0,
        "moving up in y moves up on screen: {xs:?}"
    );
    assert_clean(gpu);
}

#[test]
fn the_noise_volume_tiles_and_halves_amplitude_per_channel() {
    let gpu = gpu(8, 8);
    let data = noise::read_back(&gpu.ctx, gpu.renderer().noise_image()).unwrap();
    let n = NOISE_SIZE as usize;
    let at =
        |x: usize, y: usize, z: usize, c: usize| data[((z * n + y) * n + x) * 4 + c] as f32 / 255.0;
    for c in 0..4 {
        // amplitude: spread around 0.5 halves from channel to channel
        let mut dev = 0.0f32;
        // frequency: sign changes of (v - 0.5) along x double from channel to channel
        let mut crossings = 0;
        // tiling: the step across the wrap is as small as steps inside
        let (mut wrap_step, mut inner_step) = (0.0f32, 0.0f32);
        // A stride of 7 keeps the sampled lines off the lattice planes.
        for z in (0..n).step_by(7) {
            for y in (0..n).step_by(7) {
                for x in 0..n {
                    let v = at(x, y, z, c);
                    dev += (v - 0.5).abs();
                    let next = at((x + 1) % n, y, z, c);
                    if (v - 0.5) * (next - 0.5) < 0.0 {
                        crossings += 1;
                    }
                    if x == n - 1 {
                        wrap_step += (next - v).abs();
                    } else {
                        inner_step += (next - v).abs();
                    }
                }
            }
        }
        let lines = n.div_ceil(7) * n.div_ceil(7);
        let dev = dev / (lines * n) as f32;
        let inner = inner_step / (lines * (n - 1)) as f32;
        let wrap = wrap_step / lines as f32;
        assert!(
            wrap < inner * 2.0 + 2.0 / 255.0,
            "channel {c} does not tile: {wrap} vs {inner}"
        );
        eprintln!(
            "channel {c}: mean |v - 0.5| {dev:.4}, crossings per line {:.2}",
            crossings as f32 / lines as f32
        );
        if c > 0 {
            let prev = DEVIATION.with(|d| d.get());
            let ratio = dev / prev;
            assert!(
                (0.4..0.6).contains(&ratio),
                "channel {c} amplitude ratio {ratio}"
            );
            let prev_x = CROSSINGS.with(|d| d.get());
            let fratio = crossings as f32 / prev_x as f32;
            assert!(
                (1.6..2.5).contains(&fratio),
                "channel {c} frequency ratio {fratio}"
            );
        }
        DEVIATION.with(|d| d.set(dev));
        CROSSINGS.with(|d| d.set(crossings));
    }
    assert_clean(gpu);
}

thread_local! {
    static DEVIATION: std::cell::Cell<f32> = const { std::cell::Cell::new(0.0) };
    static CROSSINGS: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

fn full(mask: &[bool]) -> f32 {
    mask.iter().filter(|m| **m).count() as f32
}

#[test]
fn editor_marks_tint_the_marked_draw_and_ghosts_show_the_scene_through() {
    let mut gpu = gpu(SIZE, SIZE);
    let light = Vec3::new(3.0, 3.0, 5.0);
    let plain = sphere(Shader::Lambert);
    let base = still(&mut gpu, &[plain], light, 0.0);
    let shape = mask(&base);
    let mut change = Vec::new();
    for mark in [Mark::Hover, Mark::Selected] {
        let img = still(&mut gpu, &[Draw { mark, ..plain }], light, 0.0);
        // The same silhouette (but for anti-aliased edge pixels).
        let differ = mask(&img)
            .iter()
            .zip(&shape)
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            (differ as f32) < full(&shape) * 0.02,
            "{mark:?}: {differ} pixels differ"
        );
        // warmer: red up against blue
        let warm = |img: &[u8]| {
            img.chunks(4)
                .map(|p| p[0] as f32 - p[2] as f32)
                .sum::<f32>()
        };
        change.push((warm(&img) - warm(&base)) / full(&shape));
        if std::env::var_os("INBETWEEN_KEEP").is_some() {
            let out = format!("{}/mark-{mark:?}.png", env!("CARGO_TARGET_TMPDIR"));
            image::save_buffer(&out, &img, SIZE, SIZE, image::ColorType::Rgba8).unwrap();
        }
    }
    assert!(change[0] > 3.0, "hover tints: {change:?}");
    assert!(
        change[1] > 2.0 * change[0],
        "selection tints more: {change:?}"
    );
    // A ghost: every other pixel of the sphere is the background.
    let img = still(
        &mut gpu,
        &[Draw {
            mark: Mark::Ghost,
            ..plain
        }],
        light,
        0.0,
    );
    let share = full(&mask(&img)) / full(&shape);
    assert!((0.4..0.6).contains(&share), "{share}");
    assert_clean(gpu);
}

#[test]
fn a_custom_mesh_draws_where_its_own_coordinates_put_it() {
    use inbetween::anim::Mesh;
    use inbetween::common::geometry::{self, CustomMesh, Geometry};
    // A cube 1.2 units across, centred at (0.5, 0.2, 0), in its own units:
    // normalised into [-1, 1]^3 with the placement that undoes it.
    let mut g: Geometry = geometry::shape(Shape::Cube).clone();
    for v in &mut g.vertices {
        v.position = (Vec3::from(v.position) * 0.6 + Vec3::new(0.5, 0.2, 0.0)).into();
    }
    let custom = CustomMesh::normalized("box", g, false);
    let mut scene = Scene::new();
    let m = scene.add_mesh(custom);
    scene
        .add(
            "box",
            None,
            Some(Mesh {
                shape: inbetween::common::material::ShapeRef::Custom(m),
                material: Material::new(Shader::Lambert),
            }),
        )
        .unwrap();
    let tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Interpolation::Linear);
    let mut draws = Vec::new();
    framer::draws(&pose, &mut draws, &mut Vec::new());
    assert_eq!(draws.len(), 1);
    let mut gpu = gpu(SIZE, SIZE);
    gpu.set_custom_meshes(tl.scene().meshes()).unwrap();
    let light = Vec3::new(2.0, 3.0, 5.0);
    let custom_px = still(&mut gpu, &draws, light, 0.0);
    // The same box as the built-in cube, moved and scaled there.
    let builtin = Draw {
        model: Mat4::from_translation(Vec3::new(0.5, 0.2, 0.0))
            * Mat4::from_scale(Vec3::splat(0.6)),
        ..sphere(Shader::Lambert)
    };
    let builtin = Draw {
        mesh: Shape::Cube.into(),
        ..builtin
    };
    let builtin_px = still(&mut gpu, &[builtin], light, 0.0);
    let differ = mean_abs_diff(&custom_px, &builtin_px);
    assert!(differ < 0.05, "{differ}");
    assert!(mask(&custom_px).iter().filter(|m| **m).count() > 500);
    assert_clean(gpu);
}
