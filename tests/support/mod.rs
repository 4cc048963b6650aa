//! Shared by the Vulkan tests: a validated lavapipe context that must exist,
//! scenes to draw, and image measurements.
#![allow(dead_code)]

pub mod brdf;

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use inbetween::common::geometry::Geometry;
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::render::headless::Headless;
use inbetween::render::{ContextOptions, Draw, FrameParams, Light, Reports, Settings, Shot, Sky};
use inbetween::view::stage::Camera;

pub const CLEAR: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// Runs the real binary with `args` and extra environment variables.
pub fn inbetween(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run inbetween")
}

/// Runs the real binary with `args`, which must succeed: its stdout (on
/// failure, the panic shows the args and stderr).
pub fn ok(args: &[&str]) -> String {
    let o = inbetween(args, &[]);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The path of a shipped example animation, as a string for the command line.
pub fn asset(name: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
        .display()
        .to_string()
}

/// A fresh, empty folder for one test, under the target directory.
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A validated headless renderer with every feature on but the sky and
/// bloom (so the background stays black for the masks). No Vulkan device
/// is a failure, not a skip.
pub fn gpu(width: u32, height: u32) -> Headless {
    gpu_with(
        width,
        height,
        Settings {
            sky: false,
            bloom: false,
            ..Settings::default()
        },
    )
}

/// A validated headless renderer with these settings.
pub fn gpu_with(width: u32, height: u32, settings: Settings) -> Headless {
    let options = ContextOptions {
        validate: true,
        device: None,
    };
    match Headless::with_settings(&options, width, height, 2, settings) {
        Ok(h) => h,
        Err(e) => panic!(
            "this test needs Vulkan with the validation layer (on Debian: libvulkan1 \
             mesa-vulkan-drivers vulkan-validationlayers): {e}"
        ),
    }
}

/// Drops the renderer and asserts that validation and the allocator reported nothing.
pub fn assert_clean(gpu: Headless) {
    let reports: Arc<Reports> = gpu.reports();
    drop(gpu);
    assert_eq!(reports.total(), 0, "{}", reports.summary());
}

/// A camera on +z looking at the origin.
pub fn front_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 4.0),
        target: Vec3::ZERO,
        fov_y_deg: 40.0,
    }
}

/// A dim, even ambient light: the sky and ground alike, dark grey.
pub const DIM: Sky = Sky {
    zenith: Vec3::splat(0.15),
    horizon: Vec3::splat(0.15),
    ground: Vec3::splat(0.15),
    floor: None,
};

/// A frame through the front camera, a white light at `light`, a dim even
/// ambient, bounds of the unit box.
pub fn frame<'a>(draws: &'a [Draw], light: Vec3, time: f32, aspect: f32) -> FrameParams<'a> {
    let cam = front_camera();
    FrameParams {
        shot: Shot {
            view: cam.view(),
            proj: cam.proj(aspect),
            eye: cam.eye,
            light: Light {
                position: light,
                color: Vec3::ONE,
            },
            sky: DIM,
            bounds: (Vec3::splat(-1.0), Vec3::ONE),
            clear: CLEAR,
        },
        time,
        draws,
        joints: &[],
    }
}

pub fn sphere(shader: Shader) -> Draw {
    Draw {
        model: Mat4::IDENTITY,
        mesh: Shape::Sphere.into(),
        material: Material::new(shader),
        mark: Default::default(),
        skin: None,
        morph: None,
    }
}

/// Renders one draw list at a shader time.
pub fn still(gpu: &mut Headless, draws: &[Draw], light: Vec3, time: f32) -> Vec<u8> {
    let e = gpu.extent();
    let aspect = e.width as f32 / e.height as f32;
    gpu.still(&frame(draws, light, time, aspect))
        .expect("render")
}

/// sRGB-encoded byte to linear light (IEC 61966-2-1).
pub fn linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Relative luminance (Rec. 709 weights, linear light) of an sRGB8 pixel, 0..1.
pub fn luma(px: &[u8]) -> f32 {
    0.2126 * linear(px[0]) + 0.7152 * linear(px[1]) + 0.0722 * linear(px[2])
}

/// Pixels that are not the (black) background.
pub fn mask(rgba: &[u8]) -> Vec<bool> {
    rgba.chunks(4)
        .map(|p| p[0] > 2 || p[1] > 2 || p[2] > 2)
        .collect()
}

/// Mean luminance over the pixels where `keep(x, y)` and `mask` hold.
pub fn mean_luma(rgba: &[u8], width: u32, mask: &[bool], keep: impl Fn(u32, u32) -> bool) -> f32 {
    let (mut sum, mut n) = (0.0, 0);
    for (i, px) in rgba.chunks(4).enumerate() {
        let (x, y) = (i as u32 % width, i as u32 / width);
        if mask[i] && keep(x, y) {
            sum += luma(px);
            n += 1;
        }
    }
    assert!(n > 0, "no pixels selected");
    sum / n as f32
}

/// Centroid (x, y) of the masked pixels.
pub fn centroid(width: u32, mask: &[bool]) -> (f32, f32) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (i, &m) in mask.iter().enumerate() {
        if m {
            sx += (i as u32 % width) as f32;
            sy += (i as u32 / width) as f32;
            n += 1.0;
        }
    }
    assert!(n > 0.0, "nothing drawn");
    (sx / n, sy / n)
}

pub fn mean_abs_diff(a: &[u8], b: &[u8]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x as f32 - *y as f32).abs())
        .sum::<f32>()
        / a.len() as f32
}

/// Runs xdotool with these arguments; it must be installed (CI installs it).
pub fn xdotool(args: &[&str]) -> String {
    let o = std::process::Command::new("xdotool")
        .args(args)
        .output()
        .expect("xdotool (Debian: apt-get install xdotool) drives the window test");
    assert!(
        o.status.success(),
        "xdotool {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The mean FLIP error (NVIDIA's perceptual difference, 0 = the same)
/// between two RGBA8 pictures of `width` x `height`.
pub fn mean_flip(a: &[u8], b: &[u8], width: u32, height: u32) -> f32 {
    let rgb =
        |p: &[u8]| -> Vec<u8> { p.chunks_exact(4).flat_map(|q| [q[0], q[1], q[2]]).collect() };
    let err = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(width, height, &rgb(a)),
        nv_flip::FlipImageRgb8::with_data(width, height, &rgb(b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&err).mean()
}

/// Blender's rig (tests/blender/rig.glb) with a morph target on its tube
/// that swells it along its normals, keyed from 0 at frame 0 to 1 at
/// frame 40: a skinned mesh (whose node has a parent) with animated
/// weights.
pub fn swelling_rig() -> inbetween::anim::Timeline {
    swelling_rig_of(1)
}

/// [`swelling_rig`] with `targets` shape keys on the tube, each swelling
/// it by a share of 0.15 along the normals (the last by all of it),
/// keyed at frame 40 to weights falling from 1 (`[1.0]` for one).
pub fn swelling_rig_of(targets: usize) -> inbetween::anim::Timeline {
    use inbetween::anim::{Interpolation, scene::Transform};
    use inbetween::common::geometry::{Morph, MorphTarget};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/rig.glb");
    let doc = inbetween::formats::open::open(&path).unwrap().document;
    let old = &doc.timeline;
    let tube = old.scene().index_of("tube").unwrap();
    let mut scene = old.scene().clone();
    let mesh = scene.nodes()[tube].mesh.unwrap();
    let inbetween::common::material::ShapeRef::Custom(c) = mesh.shape else {
        panic!("a custom mesh")
    };
    let base = (*scene.meshes()[c as usize]).clone();
    // Offsets in the file's units (`morphed` scales them in).
    let unit = base.placement.x_axis.x;
    let swell = |k: usize| MorphTarget {
        name: if targets == 1 {
            "swell".into()
        } else {
            format!("swell{k}")
        },
        positions: base
            .geometry
            .vertices
            .iter()
            .map(|v| {
                (Vec3::from(v.normal) * 0.15 * unit * (k + 1) as f32 / targets as f32).to_array()
            })
            .collect(),
        normals: Vec::new(),
    };
    let shapes = (0..targets).map(swell).collect();
    let morphed = base.morphed(Morph {
        targets: shapes,
        weights: vec![0.0; targets],
    });
    let index = scene.add_mesh(morphed);
    let mut tl = inbetween::anim::Timeline::new(scene, old.rest().to_vec()).unwrap();
    tl.set_mesh(
        tube,
        Some(inbetween::anim::Mesh {
            shape: inbetween::common::material::ShapeRef::Custom(index),
            ..mesh
        }),
    );
    for &f in &old.frames()[1..] {
        let key = old.keyframe(f).unwrap();
        let held: Vec<_> = (0..old.scene().len())
            .filter_map(|n| key.transform(n).map(|t| (n, *t)))
            .collect();
        tl.key_nodes(f, &held).unwrap();
    }
    tl.set_length(old.length());
    let at_40 = old.sample_node(tube, 40, Interpolation::Linear);
    let t = Transform {
        translation: at_40.translation,
        rotation_deg: at_40.rotation_deg,
        scale: at_40.scale,
    };
    tl.key_nodes(40, &[(tube, t)]).unwrap();
    let falling: Vec<f32> = (0..targets)
        .map(|k| 1.0 - k as f32 / targets as f32)
        .collect();
    tl.key_weights(40, tube, &falling).unwrap();
    tl
}

/// The square in the xy plane, facing +z, u along +x and v down (−y), as
/// glTF lays out an image on it.
pub fn unit_square() -> (Geometry, Vec<[f32; 2]>) {
    let mut g = Geometry::default();
    for p in [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        g.vertex(Vec3::from(p), Vec3::Z);
    }
    g.indices = vec![0, 1, 2, 0, 2, 3];
    (g, vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
}

/// xorshift64*: a fixed sequence, so a failure of a fuzz test can be run
/// again.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}
