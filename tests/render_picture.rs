//! The picture (issue 9), on lavapipe with validation and synchronization
//! validation: anti-aliasing against a supersampled reference, tone mapping
//! that does not clip, shadows that darken, per-object noise seeds.

mod support;

use glam::{Mat4, Vec3};
use inbetween::anim::{Interpolation, Mesh, Scene, Timeline, Transform};
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::render::{Draw, Mark, Settings};
use inbetween::view::framer::Framer;
use inbetween::view::stage::Stage;
use support::*;

fn draw(shape: Shape, model: Mat4) -> Draw {
    Draw {
        model,
        mesh: shape.into(),
        material: Material::new(Shader::Lambert),
        mark: Mark::None,
        skin: None,
        morph: None,
    }
}

/// Lambert shapes with plenty of edges at every angle.
fn edges() -> Vec<Draw> {
    let r = |x: f32, y: f32, z: f32| Mat4::from_euler(glam::EulerRot::XYZ, x, y, z);
    vec![
        draw(
            Shape::Cube,
            Mat4::from_translation(Vec3::new(-0.9, 0.4, 0.0))
                * r(0.5, 0.7, 0.2)
                * Mat4::from_scale(Vec3::splat(0.5)),
        ),
        draw(
            Shape::Torus,
            Mat4::from_translation(Vec3::new(0.8, 0.5, 0.0))
                * r(1.2, 0.3, 0.0)
                * Mat4::from_scale(Vec3::splat(0.6)),
        ),
        draw(
            Shape::Cone,
            Mat4::from_translation(Vec3::new(-0.2, -0.7, 0.3))
                * r(0.2, 0.0, 0.9)
                * Mat4::from_scale(Vec3::splat(0.45)),
        ),
        draw(
            Shape::Sphere,
            Mat4::from_translation(Vec3::new(0.9, -0.7, -0.4)) * Mat4::from_scale(Vec3::splat(0.3)),
        ),
    ]
}

/// Linear-light RGB of an sRGB8 image.
fn linear_rgb(px: &[u8]) -> Vec<f32> {
    px.chunks(4)
        .flat_map(|p| [linear(p[0]), linear(p[1]), linear(p[2])])
        .collect()
}

#[test]
fn msaa_halves_the_aliasing_error_against_a_supersampled_reference() {
    const N: u32 = 96;
    let light = Vec3::new(2.0, 3.0, 5.0);
    // Mid-grey materials on a grey background keep every value where the
    // tone mapping is affine, so that resolving before tone mapping (as the
    // renderer does) and averaging after it (as the reference does) agree,
    // and what differs is the edges.
    let mut scene = edges();
    for d in &mut scene {
        d.material.set("color", &[0.45, 0.45, 0.45]).unwrap();
        d.material.set("specular", &[0.0]).unwrap();
    }
    let plain = |samples| Settings {
        samples,
        // (dithering is noise by design, not aliasing)
        dither: false,
        sky: false,
        bloom: false,
        shadows: false,
        // The same geometry at every size: levels of detail would draw the
        // 4x reference finer, and measure outlines, not anti-aliasing.
        lod: false,
        ..Settings::default()
    };
    // The reference: 4x4 times the pixels, one sample each, box-filtered in linear light.
    let mut big = gpu_with(N * 4, N * 4, plain(1));
    let grey = |gpu: &mut inbetween::render::headless::Headless| {
        let e = gpu.extent();
        let mut f = support::frame(&scene, light, 0.0, e.width as f32 / e.height as f32);
        f.shot.clear = [0.3, 0.3, 0.3, 1.0];
        linear_rgb(&gpu.still(&f).expect("render"))
    };
    let hi = grey(&mut big);
    assert_clean(big);
    let mut reference = vec![0.0f32; (N * N * 3) as usize];
    for y in 0..N * 4 {
        for x in 0..N * 4 {
            for c in 0..3 {
                let i = ((y / 4 * N + x / 4) * 3 + c) as usize;
                reference[i] += hi[((y * N * 4 + x) * 3 + c) as usize] / 16.0;
            }
        }
    }
    // An 8-bit image like the renders, so that rounding is not counted as aliasing.
    for v in &mut reference {
        let srgb = if *v <= 0.0031308 {
            *v * 12.92
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        *v = linear((srgb * 255.0).round().clamp(0.0, 255.0) as u8);
    }
    // Root-mean-square error (what PSNR is made of): jaggies are large
    // errors on few pixels, which a mean of absolute errors underweighs.
    let error = |img: &[f32]| -> f32 {
        (img.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f32>()
            / img.len() as f32)
            .sqrt()
    };
    let mut one = gpu_with(N, N, plain(1));
    let single = error(&grey(&mut one));
    assert_clean(one);
    let mut four = gpu_with(N, N, plain(4));
    let msaa = error(&grey(&mut four));
    assert_clean(four);
    eprintln!("RMS error against 4x4 supersampling: 1 sample {single:.5}, 4x MSAA {msaa:.5}");
    assert!(msaa <= single * 0.5, "1 sample {single}, MSAA {msaa}");
}

#[test]
fn tone_mapping_keeps_emissive_shaders_from_clipping() {
    const N: u32 = 128;
    let mut gpu = gpu(N, N);
    let light = Vec3::new(3.0, 3.0, 5.0);
    let shape = mask(&still(&mut gpu, &[sphere(Shader::Lambert)], light, 0.0));
    let inside = shape.iter().filter(|m| **m).count() as f32;
    for shader in [Shader::Fire, Shader::Lava, Shader::Plasma] {
        let mut worst = 0.0f32;
        for t in [0.0, 1.3, 2.9] {
            let img = still(&mut gpu, &[sphere(shader)], light, t);
            let clipped = img
                .chunks(4)
                .zip(&shape)
                .filter(|(p, m)| **m && p[..3].contains(&255))
                .count() as f32;
            worst = worst.max(clipped / inside);
        }
        eprintln!(
            "{shader:?}: at worst {:.1}% of the pixels clip a channel",
            worst * 100.0
        );
        assert!(worst < 0.10, "{shader:?}: {:.1}% clip", worst * 100.0);
    }
    assert_clean(gpu);
}

#[test]
fn the_floor_under_an_object_in_the_light_is_in_shadow() {
    const N: u32 = 160;
    let floor = Draw {
        model: Mat4::from_scale(Vec3::new(4.0, 1.0, 4.0)),
        ..draw(Shape::Plane, Mat4::IDENTITY)
    };
    let block = draw(
        Shape::Cube,
        Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0)) * Mat4::from_scale(Vec3::splat(0.5)),
    );
    let mut gpu = gpu(N, N);
    let camera = inbetween::view::stage::Camera {
        eye: Vec3::new(0.0, 5.0, 5.0),
        target: Vec3::ZERO,
        fov_y_deg: 50.0,
    };
    let mut frame = |draws: &[Draw]| -> Vec<u8> {
        let mut f = support::frame(draws, Vec3::new(0.0, 14.0, 0.5), 0.0, 1.0);
        f.shot.view = camera.view();
        f.shot.proj = camera.proj(1.0);
        f.shot.eye = camera.eye;
        f.shot.bounds = (Vec3::new(-4.0, 0.0, -4.0), Vec3::new(4.0, 3.0, 4.0));
        gpu.still(&f).expect("render")
    };
    let lit = frame(&[floor]);
    let shaded = frame(&[floor, block]);
    // The floor straight below the block, where it shows on screen.
    let clip = camera.proj(1.0) * camera.view();
    let p = clip.project_point3(Vec3::ZERO);
    let (cx, cy) = (
        ((p.x * 0.5 + 0.5) * N as f32) as i32,
        ((p.y * 0.5 + 0.5) * N as f32) as i32,
    );
    let patch = |img: &[u8]| -> f32 {
        let mut sum = 0.0;
        for y in cy - 3..=cy + 3 {
            for x in cx - 3..=cx + 3 {
                let i = ((y * N as i32 + x) * 4) as usize;
                sum += luma(&img[i..i + 4]);
            }
        }
        sum / 49.0
    };
    let ratio = patch(&shaded) / patch(&lit);
    eprintln!("floor under the block: {ratio:.2} of its light without the block");
    assert!(ratio <= 0.7, "{ratio}");
    // Without shadows the block changes nothing there.
    assert_clean(gpu);
    let mut flat = gpu_with(
        N,
        N,
        Settings {
            shadows: false,
            sky: false,
            bloom: false,
            ..Settings::default()
        },
    );
    let both = [floor, block];
    let mut f = support::frame(&both, Vec3::new(0.0, 14.0, 0.5), 0.0, 1.0);
    f.shot.view = camera.view();
    f.shot.proj = camera.proj(1.0);
    f.shot.eye = camera.eye;
    let unshadowed = flat.still(&f).unwrap();
    let alone = [floor];
    let mut f = support::frame(&alone, Vec3::new(0.0, 14.0, 0.5), 0.0, 1.0);
    f.shot.view = camera.view();
    f.shot.proj = camera.proj(1.0);
    f.shot.eye = camera.eye;
    let bare = flat.still(&f).unwrap();
    assert!((patch(&unshadowed) / patch(&bare) - 1.0).abs() < 0.02);
    assert_clean(flat);
}

/// A fire sphere named `name` in front of the camera.
fn named_fire(name: &str) -> (Timeline, Stage) {
    let mut scene = Scene::new();
    scene
        .add(
            name,
            None,
            Some(Mesh {
                shape: Shape::Sphere.into(),
                material: Material::new(Shader::Fire),
            }),
        )
        .unwrap();
    let tl = Timeline::new(scene, vec![Transform::default()]).unwrap();
    let doc = inbetween::anim::Document {
        timeline: tl.clone(),
        camera: Some(inbetween::anim::CameraSpec {
            eye: [0.0, 0.0, 4.0],
            target: [0.0, 0.0, 0.0],
            fov_deg: 40.0,
        }),
        light: None,
        sky: None,
        clips: Default::default(),
        strips: Vec::new(),
    };
    let stage = Stage::for_document(&doc);
    (tl, stage)
}

#[test]
fn objects_with_the_same_parameters_differ_by_their_seeds() {
    const N: u32 = 128;
    let render = |name: &str| -> Vec<u8> {
        let (tl, stage) = named_fire(name);
        let mut gpu = gpu(N, N);
        let mut framer = Framer::new();
        let px = gpu
            .still(&framer.at(&tl, &stage, 0, Interpolation::Linear, 1.0))
            .unwrap();
        assert_clean(gpu);
        px
    };
    // The same sphere, the same place, the same parameters: only the name differs.
    let torch = render("torch");
    let other = render("brazier");
    let d = mean_abs_diff(&torch, &other);
    eprintln!("one fire sphere named torch or brazier: mean difference {d:.2}");
    assert!(d > 3.0, "{d}");
    // The same name renders the same, in another run.
    assert_eq!(render("torch"), torch);
}
