//! The pbr material on lavapipe: a grid of spheres against an independent
//! f64 evaluation of the glTF 2.0 Appendix B BRDF (written here from the
//! specification, not from the shader); the same spheres, white, in a
//! white furnace (the sky's image-based light); alpha MASK's holes (in the picture
//! and in the shadow map), BLEND's order, the two sides of a double-sided
//! plane, vertex colours, and emission above 1 feeding bloom. Every render
//! runs with the validation layer on.

mod support;

use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DVec3, Mat4, Vec2, Vec3};
use inbetween::common::geometry::{CustomMesh, Sampler, Texture};
use inbetween::common::material::{Alpha, Material, Shader, ShapeRef};
use inbetween::render::environment::LUT_SIZE;
use inbetween::render::headless::Headless;
use inbetween::render::{Draw, FrameParams, Settings, Shot, Sky};
use inbetween::view::pick::Ray;
use support::brdf::{d_ggx, split_sum, v_smith};
use support::{assert_clean, front_camera, gpu_with, linear, sphere, unit_square};

const W: u32 = 192;
const H: u32 = 144;

const BLACK_SKY: Sky = Sky {
    zenith: Vec3::ZERO,
    horizon: Vec3::ZERO,
    ground: Vec3::ZERO,
    floor: None,
};

/// The plain picture (one sample, straight into sRGB, no fog), at full
/// detail: each pixel is the shader's value at its centre.
fn plain() -> Settings {
    Settings {
        lod: false,
        ..Settings::PLAIN
    }
}

/// A frame through the front camera lit by `light` (position, colour).
fn shot(light: (Vec3, Vec3), sky: Sky) -> Shot {
    let cam = front_camera();
    Shot {
        view: cam.view(),
        proj: cam.proj(W as f32 / H as f32),
        eye: cam.eye,
        light: inbetween::render::Light {
            position: light.0,
            color: light.1,
        },
        sky,
        bounds: (Vec3::splat(-2.0), Vec3::splat(2.0)),
        clear: [0.0, 0.0, 0.0, 1.0],
    }
}

fn render(gpu: &mut Headless, draws: &[Draw], shot: Shot) -> Vec<u8> {
    gpu.still(&FrameParams {
        shot,
        time: 0.0,
        draws,
        joints: &[],
    })
    .expect("render")
}

fn pbr(color: [f32; 3], metallic: f32, roughness: f32) -> Material {
    let mut m = Material::new(Shader::Pbr);
    m.set("color", &color).unwrap();
    m.set("metallic", &[metallic]).unwrap();
    m.set("roughness", &[roughness]).unwrap();
    m
}

/// The glTF 2.0 specification's Appendix B BRDF, in f64: the sum of
/// (1 − F) c_diff / π and F D V, with D the Trowbridge-Reitz distribution,
/// V the height-correlated Smith joint term over 4 |n·l| |n·v|, F Schlick's
/// with F0 = 0.04 mixed to the base colour by metalness.
fn appendix_b(n: DVec3, v: DVec3, l: DVec3, base: DVec3, metallic: f64, roughness: f64) -> DVec3 {
    let alpha = (roughness * roughness).max(2e-3);
    let h = (l + v).normalize();
    let (nl, nv) = (n.dot(l).max(0.0), n.dot(v).abs().max(1e-4));
    let (nh, vh) = (n.dot(h).max(0.0), v.dot(h).max(0.0));
    let c_diff = base * (1.0 - metallic);
    let f0 = DVec3::splat(0.04) * (1.0 - metallic) + base * metallic;
    let f = f0 + (DVec3::ONE - f0) * (1.0 - vh).powi(5);
    (DVec3::ONE - f) * c_diff / PI + f * d_ggx(nh, alpha) * v_smith(nl, nv, alpha)
}

/// Where the ray through pixel (x, y) first meets the sphere at `c` of
/// radius `r`, if it does.
fn hit(x: u32, y: u32, c: DVec3, r: f64) -> Option<DVec3> {
    let ndc = Vec2::new(
        (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
        (y as f32 + 0.5) / H as f32 * 2.0 - 1.0,
    );
    let ray = Ray::through(&front_camera(), W as f32 / H as f32, ndc);
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3().normalize());
    let oc = o - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    (disc >= 0.0).then(|| o + d * (-b - disc.sqrt()))
}

/// Nine spheres (metalness 0, 0.5, 1 across; roughness 0.3, 0.6, 1 up), an
/// orange base colour, one white light, no sky (so no indirect light): every
/// pixel well inside a sphere within 0.02 + 6 % of the f64 BRDF times π
/// (the shader's unit of light), n·l and the light's colour. The tolerance
/// covers the 8-bit sRGB output and the tessellated sphere's normals.
#[test]
fn the_sphere_grid_matches_the_appendix_b_brdf_in_f64() {
    let base = [0.9f32, 0.5, 0.2];
    let light = (Vec3::new(1.5, 2.5, 4.0), Vec3::splat(0.7));
    let radius = 0.42;
    let mut draws = Vec::new();
    let mut spheres = Vec::new();
    for (j, roughness) in [0.3f32, 0.6, 1.0].into_iter().enumerate() {
        for (i, metallic) in [0.0f32, 0.5, 1.0].into_iter().enumerate() {
            let c = Vec3::new(i as f32 - 1.0, j as f32 - 1.0, 0.0);
            draws.push(Draw {
                model: Mat4::from_translation(c) * Mat4::from_scale(Vec3::splat(radius)),
                material: pbr(base, metallic, roughness),
                ..sphere(Shader::Pbr)
            });
            spheres.push((c.as_dvec3(), metallic as f64, roughness as f64));
        }
    }
    let mut gpu = gpu_with(W, H, plain());
    let px = render(&mut gpu, &draws, shot(light, BLACK_SKY));
    assert_clean(gpu);
    let eye = front_camera().eye.as_dvec3();
    let (lp, lc) = (light.0.as_dvec3(), light.1.as_dvec3());
    let (mut compared, mut worst) = (0, 0.0f64);
    for y in 0..H {
        for x in 0..W {
            for &(c, metallic, roughness) in &spheres {
                let Some(p) = hit(x, y, c, radius as f64) else {
                    continue;
                };
                let n = (p - c).normalize();
                let v = (eye - p).normalize();
                if n.dot(v) < 0.35 {
                    continue; // the silhouette: the mesh's outline is not the sphere's
                }
                let l = (lp - p).normalize();
                let base = DVec3::new(base[0] as f64, base[1] as f64, base[2] as f64);
                let want =
                    appendix_b(n, v, l, base, metallic, roughness) * PI * lc * n.dot(l).max(0.0);
                let at = ((y * W + x) * 4) as usize;
                let got = DVec3::new(
                    linear(px[at]) as f64,
                    linear(px[at + 1]) as f64,
                    linear(px[at + 2]) as f64,
                );
                if want.max_element() > 0.95 {
                    continue; // clipped by the 8-bit output
                }
                let err = (got - want).abs().max_element();
                assert!(
                    err <= 0.02 + 0.06 * want.max_element(),
                    "pixel ({x}, {y}) on the sphere of metalness {metallic}, roughness \
                     {roughness}: {got} against the BRDF's {want}"
                );
                worst = worst.max(err);
                compared += 1;
            }
        }
    }
    assert!(compared > 3000, "{compared} pixels compared");
    eprintln!("{compared} pixels, the largest difference {worst:.4}");
}

/// The pixels of white spheres drawn by `draws` (centre, radius, metalness,
/// roughness) whose normal faces the eye by at least 0.35: each with its
/// sphere's index, n.v and the linear colour drawn.
fn sphere_pixels(px: &[u8], spheres: &[(DVec3, f64, f64, f64)]) -> Vec<(usize, f64, DVec3)> {
    let eye = front_camera().eye.as_dvec3();
    let mut out = Vec::new();
    for y in 0..H {
        for x in 0..W {
            for (k, &(c, r, _, _)) in spheres.iter().enumerate() {
                let Some(p) = hit(x, y, c, r) else {
                    continue;
                };
                let n_dot_v = (p - c).normalize().dot((eye - p).normalize());
                if n_dot_v < 0.35 {
                    continue; // the silhouette: the mesh's outline is not the sphere's
                }
                let at = ((y * W + x) * 4) as usize;
                let got = DVec3::new(
                    linear(px[at]) as f64,
                    linear(px[at + 1]) as f64,
                    linear(px[at + 2]) as f64,
                );
                out.push((k, n_dot_v, got));
            }
        }
    }
    out
}

/// A white furnace, drawn: white spheres, dielectric (bottom row) and
/// metal (top), roughness 0 to 1 across, in an even sky of 0.5 and no
/// point light, so that all their light is the sky's image-based light.
/// A white dielectric returns the sky (the diffuse lobe gets what the
/// specular does not reflect); a white metal returns the sky times the
/// split sum's A + B at its n.v (tests/support/brdf.rs, in f64): what
/// single-scattering GGX keeps, all of it at roughness 0, and at
/// roughness 1 0.54 at n.v 0.35 down to 0.32 facing the eye (printed),
/// the rest the energy GGX without multiple scattering loses. Each pixel
/// within 3 % (measured: 0.6 % for the dielectrics, 1.0 to 1.4 % for the
/// metals, printed).
#[test]
fn white_spheres_in_a_white_furnace_return_the_sky_less_what_single_scattering_loses() {
    let sky = 0.5f32;
    let even = Sky {
        zenith: Vec3::splat(sky),
        horizon: Vec3::splat(sky),
        ground: Vec3::splat(sky),
        floor: None,
    };
    let roughnesses = [0.0, 0.25, 0.5, 0.75, 1.0];
    let radius = 0.3;
    let mut draws = Vec::new();
    let mut spheres = Vec::new();
    for (j, metallic) in [0.0f32, 1.0].into_iter().enumerate() {
        for (i, roughness) in roughnesses.into_iter().enumerate() {
            let c = Vec3::new(0.72 * (i as f32 - 2.0), 0.8 * (j as f32 - 0.5), 0.0);
            draws.push(Draw {
                model: Mat4::from_translation(c) * Mat4::from_scale(Vec3::splat(radius)),
                material: pbr([1.0; 3], metallic, roughness),
                ..sphere(Shader::Pbr)
            });
            spheres.push((
                c.as_dvec3(),
                radius as f64,
                metallic as f64,
                roughness as f64,
            ));
        }
    }
    let mut gpu = gpu_with(W, H, plain());
    let px = render(
        &mut gpu,
        &draws,
        shot((Vec3::new(0.0, 5.0, 5.0), Vec3::ZERO), even),
    );
    assert_clean(gpu);
    // The split sum's A + B by n.v, every 0.05 from 0.35, per roughness.
    let steps: Vec<f64> = (0..=13).map(|k| 0.35 + 0.05 * k as f64).collect();
    let kept: Vec<Vec<f64>> = roughnesses
        .iter()
        .map(|&r| {
            steps
                .iter()
                .map(|&nv| {
                    // Within the lookup table's texel centres, as it is sampled.
                    let edge = 0.5 / f64::from(LUT_SIZE);
                    let (a, b) = split_sum(nv.min(0.999), f64::from(r).clamp(edge, 1.0 - edge));
                    a + b
                })
                .collect()
        })
        .collect();
    let kept_at = |i: usize, nv: f64| {
        let t = ((nv - 0.35) / 0.05).clamp(0.0, 12.999);
        let k = t as usize;
        kept[i][k] + (kept[i][k + 1] - kept[i][k]) * (t - k as f64)
    };
    eprintln!(
        "single-scattering GGX keeps, roughness 1, n.v 0.35 .. 1: {:.3} .. {:.3}",
        kept[4][0], kept[4][13]
    );
    let pixels = sphere_pixels(&px, &spheres);
    let mut seen = [0usize; 10];
    let mut worst = [0.0f64; 10];
    for &(k, n_dot_v, got) in &pixels {
        let (_, _, metallic, _) = spheres[k];
        let i = k % roughnesses.len();
        let want = f64::from(sky)
            * if metallic > 0.5 {
                kept_at(i, n_dot_v)
            } else {
                1.0
            };
        worst[k] = worst[k].max((got - DVec3::splat(want)).abs().max_element() / want);
        seen[k] += 1;
    }
    eprintln!("largest relative difference per sphere (dielectrics, then metals): {worst:.4?}");
    assert!(
        worst.iter().all(|&w| w <= 0.03),
        "dielectrics, then metals, by roughness: {worst:.4?}"
    );
    assert!(seen.iter().all(|&n| n > 150), "pixels per sphere: {seen:?}");
}

/// A unit square in the xy-plane facing +z, as a custom mesh: texture
/// coordinates (0, 0) top left, and a colour per corner.
fn square(two_sided: bool, colors: Vec<[f32; 4]>, texture: Option<Texture>) -> CustomMesh {
    let (g, uvs) = unit_square();
    CustomMesh::normalized("square", g, two_sided)
        .textured(uvs, texture.map(Arc::new))
        .colored(colors)
}

fn at(px: &[u8], x: u32, y: u32) -> [u8; 3] {
    let i = ((y * W + x) * 4) as usize;
    [px[i], px[i + 1], px[i + 2]]
}

/// The pixel where world point `p` is seen.
fn pixel_of(p: Vec3) -> (u32, u32) {
    let cam = front_camera();
    let ndc = (cam.proj(W as f32 / H as f32) * cam.view()).project_point3(p);
    (
        ((ndc.x + 1.0) * 0.5 * W as f32) as u32,
        ((ndc.y + 1.0) * 0.5 * H as f32) as u32,
    )
}

/// An unlit pbr material of this colour and alpha.
fn flat(color: [f32; 3], alpha: f32, mode: Alpha) -> Material {
    let mut m = pbr(color, 0.0, 1.0);
    m.set("alpha", &[alpha]).unwrap();
    m.set("unlit", &[1.0]).unwrap();
    m.alpha = mode;
    m
}

/// A 4x4 checker of alpha 1 and alpha 0 (white), sampled nearest.
fn checker() -> Texture {
    let rgba: Vec<u8> = (0..16)
        .flat_map(|i| {
            let on = (i % 4 + i / 4) % 2 == 0;
            [255, 255, 255, if on { 255 } else { 0 }]
        })
        .collect();
    let nearest = Sampler {
        magnify: inbetween::common::geometry::Filter::Nearest,
        minify: inbetween::common::geometry::Filter::Nearest,
        mipmaps: false,
        ..Sampler::default()
    };
    Texture::new("checker", 4, 4, rgba, nearest).unwrap()
}

/// A masked square: each checker cell's centre shows the square where the
/// alpha is 1 and what is behind where it is 0, with one sample (cut) and
/// with 4 (by coverage); and the square's shadow on a floor behind it has
/// the same holes.
#[test]
fn a_masked_square_cuts_its_holes_in_the_picture_and_in_its_shadow() {
    for samples in [1, 4] {
        let mut gpu = gpu_with(W, H, Settings { samples, ..plain() });
        gpu.set_custom_meshes(&[Arc::new(square(false, Vec::new(), Some(checker())))])
            .unwrap();
        let draw = Draw {
            mesh: ShapeRef::Custom(0),
            material: flat([0.0, 1.0, 0.0], 1.0, Alpha::Mask),
            ..sphere(Shader::Pbr)
        };
        let px = render(
            &mut gpu,
            &[draw],
            shot((Vec3::Z * 5.0, Vec3::ONE), BLACK_SKY),
        );
        assert_clean(gpu);
        for cy in 0..4 {
            for cx in 0..4 {
                let centre = Vec3::new(-0.75 + 0.5 * cx as f32, 0.75 - 0.5 * cy as f32, 0.0);
                let (x, y) = pixel_of(centre);
                let solid = (cx + cy) % 2 == 0;
                let want = if solid { [0, 255, 0] } else { [0, 0, 0] };
                assert_eq!(at(&px, x, y), want, "{samples} samples, cell ({cx}, {cy})");
            }
        }
    }
    // The shadow: the square between the light and a lit floor square.
    let mut gpu = gpu_with(
        W,
        H,
        Settings {
            shadows: true,
            ..plain()
        },
    );
    gpu.set_custom_meshes(&[Arc::new(square(false, Vec::new(), Some(checker())))])
        .unwrap();
    let mut cutout = Draw {
        mesh: ShapeRef::Custom(0),
        material: pbr([0.0, 1.0, 0.0], 0.0, 1.0),
        ..sphere(Shader::Pbr)
    };
    cutout.material.alpha = Alpha::Mask;
    cutout.model =
        Mat4::from_translation(Vec3::new(1.2, 0.0, 1.0)) * Mat4::from_scale(Vec3::splat(0.25));
    let wall = Draw {
        mesh: ShapeRef::Custom(0),
        model: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0))
            * Mat4::from_scale(Vec3::splat(1.5)),
        material: pbr([1.0, 1.0, 1.0], 0.0, 1.0),
        ..sphere(Shader::Pbr)
    };
    // The light at (3, 0, 3), the cutout at z = 1, the wall at z = -1: a
    // point m of the cutout's square casts its shadow at 2 (1.2 + m / 4) - 3
    // on the wall, left of the cutout as the camera sees it, twice its size.
    let light = (Vec3::new(3.0, 0.0, 3.0), Vec3::ONE);
    let px = render(&mut gpu, &[cutout, wall], shot(light, BLACK_SKY));
    assert_clean(gpu);
    let on_wall = |m: Vec2| Vec3::new(-0.6 + 0.5 * m.x, 0.5 * m.y, -1.0);
    let bright = |p: Vec3| {
        let (x, y) = pixel_of(p);
        at(&px, x, y).iter().map(|&c| c as u32).sum::<u32>()
    };
    // Beside the shadow, about as far from the light as the cells.
    let lit = bright(Vec3::new(-0.6, 0.85, -1.0));
    assert!(lit > 150, "the wall is lit: {lit}");
    let solid = bright(on_wall(Vec2::new(-0.75, 0.75))); // cell (0, 0)
    assert!(
        solid * 4 < lit,
        "a solid cell casts its shadow: {solid} of {lit}"
    );
    let hole = bright(on_wall(Vec2::new(-0.25, 0.75))); // cell (1, 0)
    assert!(
        hole * 4 > lit * 3,
        "a hole lets the light through: {hole} of {lit}"
    );
}

/// Two half-transparent squares, red in front of blue, over a white one:
/// whatever order the draws come in, the far one is laid first and the
/// near one over it (glTF's BLEND: c·a + d·(1 − a)), and both show the
/// opaque one behind.
#[test]
fn blended_squares_are_laid_farthest_first_in_either_order() {
    let mut gpu = gpu_with(W, H, plain());
    gpu.set_custom_meshes(&[Arc::new(square(false, Vec::new(), None))])
        .unwrap();
    let at_z = |z: f32, m: Material| Draw {
        mesh: ShapeRef::Custom(0),
        model: Mat4::from_translation(Vec3::new(0.0, 0.0, z)) * Mat4::from_scale(Vec3::splat(0.6)),
        material: m,
        ..sphere(Shader::Pbr)
    };
    let red = at_z(0.5, flat([1.0, 0.0, 0.0], 0.5, Alpha::Blend));
    let blue = at_z(0.0, flat([0.0, 0.0, 1.0], 0.5, Alpha::Blend));
    let white = at_z(-0.5, flat([1.0, 1.0, 1.0], 1.0, Alpha::Opaque));
    let shot = shot((Vec3::Z * 5.0, Vec3::ONE), BLACK_SKY);
    let one = render(&mut gpu, &[red, blue, white], shot);
    let other = render(&mut gpu, &[white, blue, red], shot);
    assert_clean(gpu);
    assert_eq!(one, other, "the order of the draws does not matter");
    // Linear light: white, then blue over it, then red over that.
    let under = [1.0f32, 1.0, 1.0];
    let with_blue = [0.5 * under[0], 0.5 * under[1], 0.5 + 0.5 * under[2]];
    let with_red = [
        0.5 + 0.5 * with_blue[0],
        0.5 * with_blue[1],
        0.5 * with_blue[2],
    ];
    let (x, y) = pixel_of(Vec3::new(0.0, 0.0, 0.5));
    let got = at(&one, x, y).map(linear);
    for k in 0..3 {
        assert!(
            (got[k] - with_red[k]).abs() < 0.01,
            "channel {k}: {got:?}, want {with_red:?}"
        );
    }
}

/// A square seen from behind, lit from behind: double-sided, it is drawn
/// and lit as its back faces the light (its normal turned over);
/// one-sided, it is not drawn.
#[test]
fn a_double_sided_square_is_lit_from_behind_and_a_one_sided_one_is_not_drawn() {
    let turned = Mat4::from_rotation_y(std::f32::consts::PI) * Mat4::from_scale(Vec3::splat(0.8));
    let mut seen = Vec::new();
    for two_sided in [true, false] {
        let mut gpu = gpu_with(W, H, plain());
        gpu.set_custom_meshes(&[Arc::new(square(two_sided, Vec::new(), None))])
            .unwrap();
        let draw = Draw {
            mesh: ShapeRef::Custom(0),
            model: turned,
            material: pbr([1.0, 1.0, 1.0], 0.0, 1.0),
            ..sphere(Shader::Pbr)
        };
        // The light on the camera's side: the side the camera sees.
        let px = render(
            &mut gpu,
            &[draw],
            shot((Vec3::new(0.0, 0.5, 5.0), Vec3::ONE), BLACK_SKY),
        );
        assert_clean(gpu);
        let (x, y) = pixel_of(Vec3::ZERO);
        seen.push(at(&px, x, y));
    }
    assert!(
        seen[0].iter().all(|&c| c > 150),
        "lit from behind: {:?}",
        seen[0]
    );
    assert_eq!(seen[1], [0, 0, 0], "one-sided, its back is not drawn");
}

/// A square with a colour per corner (red, green, blue, white) in unlit
/// pbr and in lambert: its corners show their colours, the centre their
/// mean; lambert's white light times the corner's colour.
#[test]
fn vertex_colours_multiply_the_base_colour_in_pbr_and_lambert() {
    let corners = vec![
        [1.0, 0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
    ];
    let mut gpu = gpu_with(W, H, plain());
    gpu.set_custom_meshes(&[Arc::new(square(false, corners, None))])
        .unwrap();
    let draw = |material| Draw {
        mesh: ShapeRef::Custom(0),
        material,
        ..sphere(Shader::Pbr)
    };
    let shot = shot((Vec3::new(0.0, 0.0, 5.0), Vec3::ONE), BLACK_SKY);
    let unlit = render(
        &mut gpu,
        &[draw(flat([1.0, 1.0, 1.0], 1.0, Alpha::Opaque))],
        shot,
    );
    let mut lambert = Material::new(Shader::Lambert);
    lambert.set("color", &[1.0, 1.0, 1.0]).unwrap();
    lambert.set("specular", &[0.0]).unwrap();
    let lit = render(&mut gpu, &[draw(lambert)], shot);
    assert_clean(gpu);
    let (x, y) = pixel_of(Vec3::new(-0.9, -0.9, 0.0)); // the red corner
    let p = at(&unlit, x, y).map(linear);
    assert!(
        p[0] > 0.85 && p[1] < 0.15 && p[2] < 0.15,
        "red corner: {p:?}"
    );
    let (x, y) = pixel_of(Vec3::new(0.9, 0.9, 0.0)); // the blue corner
    let p = at(&unlit, x, y).map(linear);
    assert!(
        p[2] > 0.85 && p[0] < 0.15 && p[1] < 0.15,
        "blue corner: {p:?}"
    );
    // The centre lies on the diagonal between red and blue: their mean.
    let (x, y) = pixel_of(Vec3::ZERO);
    let p = at(&unlit, x, y).map(linear);
    assert!(
        (p[0] - 0.5).abs() < 0.03 && p[1] < 0.03 && (p[2] - 0.5).abs() < 0.03,
        "centre: {p:?}"
    );
    // Lambert, lit head on: the same colours, darker by nothing but n·l.
    let (x, y) = pixel_of(Vec3::new(-0.9, -0.9, 0.0));
    let q = at(&lit, x, y).map(linear);
    assert!(
        q[0] > 0.8 && q[1] < 0.15 && q[2] < 0.15,
        "lambert's red corner: {q:?}"
    );
}

/// A blended square between the light and a wall casts no shadow (blended
/// surfaces are left out of the shadow map); an opaque one in its place does.
#[test]
fn a_blended_square_casts_no_shadow() {
    let mut seen = Vec::new();
    for alpha in [Alpha::Blend, Alpha::Opaque] {
        let mut gpu = gpu_with(
            W,
            H,
            Settings {
                shadows: true,
                ..plain()
            },
        );
        gpu.set_custom_meshes(&[Arc::new(square(false, Vec::new(), None))])
            .unwrap();
        let mut pane = Draw {
            mesh: ShapeRef::Custom(0),
            model: Mat4::from_translation(Vec3::new(1.2, 0.0, 1.0))
                * Mat4::from_scale(Vec3::splat(0.25)),
            material: pbr([1.0, 1.0, 1.0], 0.0, 1.0),
            ..sphere(Shader::Pbr)
        };
        pane.material.set("alpha", &[0.3]).unwrap();
        pane.material.alpha = alpha;
        let wall = Draw {
            mesh: ShapeRef::Custom(0),
            model: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0))
                * Mat4::from_scale(Vec3::splat(1.5)),
            material: pbr([1.0, 1.0, 1.0], 0.0, 1.0),
            ..sphere(Shader::Pbr)
        };
        let px = render(
            &mut gpu,
            &[pane, wall],
            shot((Vec3::new(3.0, 0.0, 3.0), Vec3::ONE), BLACK_SKY),
        );
        assert_clean(gpu);
        // Where the pane's centre throws its shadow (as in the mask test).
        let (x, y) = pixel_of(Vec3::new(-0.6, 0.0, -1.0));
        seen.push(at(&px, x, y).iter().map(|&c| c as u32).sum::<u32>());
    }
    assert!(seen[0] > 400, "no shadow behind the blended pane: {seen:?}");
    assert!(seen[1] * 4 < seen[0], "the opaque one's shadow: {seen:?}");
}

/// An emissive sphere at strength 4 in the full picture (HDR, tone map,
/// bloom): brighter than at strength 1, whose green is 1.0 (so the HDR
/// picture holds it above 1), and glowing past its outline, where the same
/// sphere without emission leaves the background as it is.
#[test]
fn emission_above_one_stays_above_one_and_blooms_past_the_outline() {
    let (mut halo, mut centre) = (Vec::new(), Vec::new());
    for strength in [4.0f32, 1.0, 0.0] {
        let mut gpu = gpu_with(
            W,
            H,
            Settings {
                sky: false,
                shadows: false,
                ..Settings::default()
            },
        );
        let mut m = pbr([0.0, 0.0, 0.0], 0.0, 0.5);
        m.set("emissive", &[0.1, 1.0, 0.2]).unwrap();
        m.set("emissive_strength", &[strength]).unwrap();
        let draw = Draw {
            model: Mat4::from_scale(Vec3::splat(0.5)),
            material: m,
            ..sphere(Shader::Pbr)
        };
        let px = render(
            &mut gpu,
            &[draw],
            shot((Vec3::new(0.0, 3.0, 3.0), Vec3::ONE), BLACK_SKY),
        );
        assert_clean(gpu);
        // A little outside the sphere's outline, to its right.
        let (x, y) = pixel_of(Vec3::new(0.75, 0.0, 0.0));
        halo.push(at(&px, x, y)[1]);
        let (x, y) = pixel_of(Vec3::ZERO);
        centre.push(at(&px, x, y)[1]);
    }
    assert!(
        centre[0] > centre[1] + 10,
        "4 shows brighter than 1: {centre:?}"
    );
    assert!(
        halo[0] > halo[2] + 20,
        "the emissive sphere's bloom reaches past it: {halo:?}"
    );
}
