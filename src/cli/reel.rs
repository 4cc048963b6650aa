//! `inbetween reel DIR`: every picture of the README's gallery, made from
//! the current code: a contact sheet of each example (eight frames over its
//! loop), the demo as a small GIF, and a before/after pair for each feature
//! of the picture.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::Args;
use image::{RgbaImage, imageops};

use super::render::GpuArgs;
use crate::anim::{Document, Interpolation, Mesh};
use crate::common::material::{Material, Shader, Shape};
use crate::formats::keyframe;
use crate::render::headless::Headless;
use crate::render::{Reports, Settings};
use crate::sink::{Spec, Target};
use crate::view::framer::Framer;
use crate::view::stage::Stage;

#[derive(Args, Debug)]
pub struct ReelArgs {
    /// Folder for the pictures (created if missing; files of the same names
    /// are replaced).
    pub out: PathBuf,
    /// The example animations (every .json in it).
    #[arg(long, value_name = "DIR", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/assets"))]
    pub assets: PathBuf,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// One frame of a contact sheet.
const CELL: (u32, u32) = (320, 180);
/// Frames across and down a contact sheet.
const SHEET: (u32, u32) = (4, 2);
/// The demo GIF: its size and every how many frames.
const GIF: (u32, u32, u32) = (320, 180, 3);
/// Each half of a before/after pair.
const PAIR: (u32, u32) = (400, 225);

pub fn run(args: ReelArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut examples: Vec<PathBuf> = std::fs::read_dir(&args.assets)
        .with_context(|| format!("cannot read {}", args.assets.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    examples.sort();
    if examples.is_empty() {
        bail!(
            "{}: no example animations (.json) in it",
            args.assets.display()
        );
    }
    let mut reel = Reel {
        gpu: &args.gpu,
        reports: Vec::new(),
    };
    for path in &examples {
        let doc = keyframe::load(path)?;
        let name = path.file_stem().unwrap_or_default().to_string_lossy();
        let out = args.out.join(format!("{name}.png"));
        reel.sheet(&doc, &out)?;
        eprintln!("wrote {}", out.display());
    }
    let demo = crate::anim::Document::demo();
    let gif = args.out.join("demo.gif");
    reel.gif(&demo, &gif)?;
    eprintln!("wrote {}", gif.display());
    for (name, what) in reel.features(&demo, &args.out)? {
        eprintln!("wrote {} ({what})", args.out.join(name).display());
    }
    if args.gpu.validate {
        let total: u32 = reel.reports.iter().map(|r| r.total()).sum();
        if total > 0 {
            let summaries: Vec<String> = reel.reports.iter().map(|r| r.summary()).collect();
            bail!("validation: {}", summaries.join("; "));
        }
    }
    Ok(())
}

struct Reel<'a> {
    gpu: &'a GpuArgs,
    reports: Vec<Arc<Reports>>,
}

impl Reel<'_> {
    fn headless(
        &mut self,
        doc: &Document,
        (w, h): (u32, u32),
        settings: Settings,
    ) -> Result<Headless> {
        let mut gpu = Headless::with_settings(&self.gpu.options(), w, h, 1, settings)?;
        self.reports.push(gpu.reports());
        gpu.set_custom_meshes(doc.timeline.scene().meshes())?;
        Ok(gpu)
    }

    /// Frame `frame` of `doc` (cubic, as the examples are meant to be seen).
    fn still(
        &mut self,
        doc: &Document,
        frame: u32,
        size: (u32, u32),
        settings: Settings,
    ) -> Result<RgbaImage> {
        let mut gpu = self.headless(doc, size, settings)?;
        let px = picture(&mut gpu, doc, frame, size)?;
        Ok(px)
    }

    /// Eight frames spread over the loop, in one picture.
    fn sheet(&mut self, doc: &Document, out: &Path) -> Result<()> {
        let (cols, rows) = SHEET;
        let mut gpu = self.headless(doc, CELL, Settings::default())?;
        let mut sheet = RgbaImage::new(CELL.0 * cols, CELL.1 * rows);
        let n = cols * rows;
        let length = doc.timeline.length();
        for i in 0..n {
            let frame = (i * length) / n;
            let cell = picture(&mut gpu, doc, frame, CELL)?;
            imageops::replace(
                &mut sheet,
                &cell,
                ((i % cols) * CELL.0) as i64,
                ((i / cols) * CELL.1) as i64,
            );
        }
        save(out, &sheet)
    }

    /// The demo's loop, every other frame, small.
    fn gif(&mut self, doc: &Document, out: &Path) -> Result<()> {
        let (w, h, every) = GIF;
        let mut gpu = self.headless(doc, (w, h), Settings::default())?;
        let spec = Spec {
            width: w,
            height: h,
            fps: doc.timeline.fps() / every as f32,
        };
        let mut sink = Target::video(out)?.open(spec)?;
        for (i, frame) in (0..doc.timeline.length())
            .step_by(every as usize)
            .enumerate()
        {
            let px = picture(&mut gpu, doc, frame, (w, h))?;
            sink.write(i as u32, w, h, px.as_raw())?;
        }
        sink.finish()?;
        Ok(())
    }

    /// Before/after pairs of each feature of the picture on the demo.
    fn features(&mut self, demo: &Document, dir: &Path) -> Result<Vec<(String, &'static str)>> {
        let frame = 0;
        let on = Settings::default();
        let pairs: [(&str, &str, Settings); 5] = [
            (
                "msaa",
                "1 sample and 4 (a corner, 2x)",
                Settings { samples: 1, ..on },
            ),
            (
                "tonemap",
                "8-bit straight and HDR with PBR Neutral",
                Settings {
                    hdr: false,
                    bloom: false,
                    ..on
                },
            ),
            (
                "shadows",
                "without and with shadows",
                Settings {
                    shadows: false,
                    ..on
                },
            ),
            (
                "sky",
                "flat background and the sky with its floor",
                Settings { sky: false, ..on },
            ),
            (
                "bloom",
                "without and with bloom",
                Settings { bloom: false, ..on },
            ),
        ];
        let mut written = Vec::new();
        for (name, what, off) in pairs {
            let (mut a, mut b) = if name == "msaa" {
                // Aliasing shows at the pixel: round the elbow, doubled.
                let size = (PAIR.0 * 2, PAIR.1 * 2);
                let (cx, cy) = where_is(demo, "elbow", frame, size)?;
                let (w, h) = (PAIR.0 / 2, PAIR.1 / 2);
                let x = cx.saturating_sub(w / 2).min(size.0 - w);
                let y = cy.saturating_sub(h / 2).min(size.1 - h);
                let crop = |img: RgbaImage| {
                    let part = imageops::crop_imm(&img, x, y, w, h).to_image();
                    imageops::resize(&part, PAIR.0, PAIR.1, imageops::FilterType::Nearest)
                };
                (
                    crop(self.still(demo, frame, size, off)?),
                    crop(self.still(demo, frame, size, on)?),
                )
            } else {
                (
                    self.still(demo, frame, PAIR, off)?,
                    self.still(demo, frame, PAIR, on)?,
                )
            };
            let file = format!("feature-{name}.png");
            save(&dir.join(&file), &side_by_side(&mut a, &mut b))?;
            written.push((file, what));
        }
        // The torch: the spec's fire on a solid cone, and the volumetric flame.
        let mut solid = demo.clone();
        let tl = &mut solid.timeline;
        let torch = tl
            .scene()
            .index_of("torch")
            .context("the demo has a torch")?;
        for f in tl.node_frames(torch).to_vec() {
            let mut key = *tl
                .keyframe(f)
                .and_then(|k| k.transform(torch))
                .expect("its key");
            key.translation.y -= 0.05;
            key.scale = glam::Vec3::new(0.2, 0.36, 0.2);
            tl.key_nodes(f, &[(torch, key)])?;
        }
        tl.set_mesh(
            torch,
            Some(Mesh {
                shape: Shape::Cone.into(),
                material: {
                    let mut m = Material::new(Shader::Fire);
                    m.set("world_up", &[1.0]).map_err(anyhow::Error::msg)?;
                    m
                },
            }),
        );
        let mut a = self.still(&solid, frame, PAIR, on)?;
        let mut b = self.still(demo, frame, PAIR, on)?;
        save(
            &dir.join("feature-flame.png"),
            &side_by_side(&mut a, &mut b),
        )?;
        written.push((
            "feature-flame.png".into(),
            "fire on a cone and the volumetric flame",
        ));
        Ok(written)
    }
}

/// Frame `frame` of `doc` at `size`, through its own camera.
fn picture(
    gpu: &mut Headless,
    doc: &Document,
    frame: u32,
    (w, h): (u32, u32),
) -> Result<RgbaImage> {
    let stage = Stage::for_document(doc);
    let mut framer = Framer::new();
    let params = framer.at(
        &doc.timeline,
        &stage,
        frame,
        Interpolation::Cubic,
        w as f32 / h as f32,
    );
    let px = gpu.still(&params)?;
    RgbaImage::from_raw(w, h, px).context("the renderer returned a picture of the wrong size")
}

/// Where node `name`'s origin shows in a picture of `size`, in pixels.
fn where_is(doc: &Document, name: &str, frame: u32, (w, h): (u32, u32)) -> Result<(u32, u32)> {
    let tl = &doc.timeline;
    let node = tl
        .scene()
        .index_of(name)
        .with_context(|| format!("no node {name}"))?;
    let mut pose = crate::anim::Pose::new(tl.scene());
    pose.update(tl, frame, Interpolation::Cubic);
    let aspect = w as f32 / h as f32;
    let camera = Stage::for_document(doc).camera(tl, frame, Interpolation::Cubic, aspect);
    let clip = camera.proj(aspect) * camera.view();
    let p = clip.project_point3(pose.world(node).w_axis.truncate());
    let px = ((p.x * 0.5 + 0.5) * w as f32).clamp(0.0, w as f32) as u32;
    let py = ((p.y * 0.5 + 0.5) * h as f32).clamp(0.0, h as f32) as u32;
    Ok((px, py))
}

/// `a` on the left, `b` on the right, a thin dark line between.
fn side_by_side(a: &mut RgbaImage, b: &mut RgbaImage) -> RgbaImage {
    let (w, h) = a.dimensions();
    let mut out = RgbaImage::from_pixel(w * 2 + 4, h, image::Rgba([20, 20, 20, 255]));
    imageops::replace(&mut out, a, 0, 0);
    imageops::replace(&mut out, b, (w + 4) as i64, 0);
    out
}

/// A PNG compressed hard (these go into the repository), without its alpha,
/// written atomically.
fn save(path: &Path, img: &RgbaImage) -> Result<()> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
    crate::common::atomic_file::write_atomically(path, |file| {
        let mut out = std::io::BufWriter::new(file);
        PngEncoder::new_with_quality(&mut out, CompressionType::Best, FilterType::Adaptive)
            .write_image(
                rgb.as_raw(),
                rgb.width(),
                rgb.height(),
                image::ExtendedColorType::Rgb8,
            )
            .map_err(std::io::Error::other)?;
        std::io::Write::flush(&mut out)
    })
    .with_context(|| format!("cannot write {}", path.display()))
}
