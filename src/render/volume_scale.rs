//! The volume pass's resolution. The volumetric flame is ray-marched per
//! pixel (its cost is the pixels its box covers times its steps), so with
//! HDR it is marched at a fraction of the scene's resolution, its divisor,
//! into its own image (`SceneTargets::volume`), and added onto the picture
//! by a joint bilateral upsample over the scene's depth
//! (glsl/volume_upsample.frag). This file holds the numbers the passes and
//! the uniforms agree on: the divisor a frame's fidelity gets, the image's
//! size, the rectangle of it that the rows a frame adds read, and, for a
//! picture drawn band by band, which rows each band adds: a band adds the
//! rows up to a little before its lower edge, so that every volume pixel a
//! row reads marched against depth that the bands so far have drawn (the
//! picture stays byte for byte the one drawn in one frame).

use ash::vk;
use glam::{Mat4, Vec2, Vec4};

use crate::common::frame::Fidelity;
use crate::render::output::Band;

/// The smallest divisor a volume is drawn at with HDR: the volume image is
/// this fraction of the targets' size.
pub const MIN_VOLUME_DIVISOR: u32 = 2;

/// The divisor of the volume pass: 1 (the scene's own pixels) without HDR,
/// where the volumes are added straight into the output; with HDR half the
/// scene's resolution for the full picture (what `render` draws), and a
/// quarter for a lowered frame whose scene is still at least half the
/// view's (Fast's, and Adaptive's upper range), whose pixels are bigger on
/// screen than the full picture's flame pixels only below that.
pub fn volume_divisor(fidelity: &Fidelity, hdr: bool) -> u32 {
    if !hdr {
        1
    } else if fidelity.scale >= 1.0 || fidelity.scale < 0.5 {
        MIN_VOLUME_DIVISOR
    } else {
        4
    }
}

/// The volume image's size for targets of `extent` at divisor `d`:
/// enough pixels to cover them.
pub fn volume_extent(extent: vk::Extent2D, d: u32) -> vk::Extent2D {
    vk::Extent2D {
        width: extent.width.div_ceil(d).max(1),
        height: extent.height.div_ceil(d).max(1),
    }
}

/// The rows `[from, to)` of targets `height` rows high whose volumes a
/// frame adds: all of them, or for a band, from where the band before it
/// stopped to `2 d` rows above its own lower edge (the last band: to the
/// bottom). At `d` = 1 the volumes are drawn per pixel, and a band adds
/// exactly its rows.
pub fn upsampled_rows(band: Option<Band>, height: u32, d: u32) -> (u32, u32) {
    let Some(band) = band else {
        return (0, height);
    };
    let margin = if d > 1 { 2 * d } else { 0 };
    let edge = |index: u32| {
        let b = Band { index, of: band.of };
        if b.last() {
            height
        } else {
            b.rows(height, false).1.saturating_sub(margin)
        }
    };
    let from = if band.index == 0 {
        0
    } else {
        edge(band.index - 1)
    };
    (from, edge(band.index).max(from))
}

/// The rectangle of the volume image (at divisor `d`, `size` pixels) whose
/// pixels the upsample of `rect` (target pixels) reads: the volume pixels
/// whose centres surround those pixels' centres, one more on every side.
pub fn volume_rect(rect: vk::Rect2D, d: u32, size: vk::Extent2D) -> vk::Rect2D {
    let span = |at: i32, len: u32, limit: u32| {
        let at = at.max(0) as u32;
        let from = (at / d).saturating_sub(1).min(limit);
        let to = ((at + len).div_ceil(d) + 1).min(limit);
        (from, to.max(from))
    };
    let (x0, x1) = span(rect.offset.x, rect.extent.width, size.width);
    let (y0, y1) = span(rect.offset.y, rect.extent.height, size.height);
    vk::Rect2D {
        offset: vk::Offset2D {
            x: x0 as i32,
            y: y0 as i32,
        },
        extent: vk::Extent2D {
            width: x1 - x0,
            height: y1 - y0,
        },
    }
}

/// The part of `rect` (the scene's pixels, drawn through `view_proj`)
/// that volumes drawn at `models` can add light to: the pixels their
/// boxes (model space [-1, 1]^3, which every mesh lies in) cover, grown by
/// `margin` pixels on every side (the upsample reads the volume pixels
/// around a pixel: `2 d` covers them); all of `rect` where a box reaches
/// the eye's plane or behind it; None where none is in the picture. The
/// volume pass marches and upsamples only there: the flame covers a
/// fraction of the picture, and an upsample of nothing adds nothing.
pub fn volumes_cover(
    models: impl IntoIterator<Item = Mat4>,
    view_proj: Mat4,
    rect: vk::Rect2D,
    margin: u32,
) -> Option<vk::Rect2D> {
    let (mut lo, mut hi) = (Vec2::INFINITY, Vec2::NEG_INFINITY);
    for model in models {
        let to_clip = view_proj * model;
        for k in 0..8 {
            let corner = |bit: u32| if k & bit == 0 { -1.0 } else { 1.0 };
            let p = to_clip * Vec4::new(corner(1), corner(2), corner(4), 1.0);
            if p.w <= 1e-6 {
                return Some(rect);
            }
            let ndc = Vec2::new(p.x, p.y) / p.w;
            (lo, hi) = (lo.min(ndc), hi.max(ndc));
        }
    }
    let origin = Vec2::new(rect.offset.x as f32, rect.offset.y as f32);
    let size = Vec2::new(rect.extent.width as f32, rect.extent.height as f32);
    let pixel = |ndc: Vec2| origin + (ndc + 1.0) * 0.5 * size;
    let from = (pixel(lo) - margin as f32).floor().max(origin);
    let to = (pixel(hi) + margin as f32).ceil().min(origin + size);
    // Also false for no models at all (lo and hi still infinite).
    if !(from.x < to.x && from.y < to.y) {
        return None;
    }
    Some(vk::Rect2D {
        offset: vk::Offset2D {
            x: from.x as i32,
            y: from.y as i32,
        },
        extent: vk::Extent2D {
            width: (to.x - from.x) as u32,
            height: (to.y - from.y) as u32,
        },
    })
}

/// Where `a` and `b` overlap, or None.
pub fn overlap(a: vk::Rect2D, b: vk::Rect2D) -> Option<vk::Rect2D> {
    let x0 = a.offset.x.max(b.offset.x);
    let y0 = a.offset.y.max(b.offset.y);
    let x1 = (a.offset.x + a.extent.width as i32).min(b.offset.x + b.extent.width as i32);
    let y1 = (a.offset.y + a.extent.height as i32).min(b.offset.y + b.extent.height as i32);
    (x0 < x1 && y0 < y1).then(|| vk::Rect2D {
        offset: vk::Offset2D { x: x0, y: y0 },
        extent: vk::Extent2D {
            width: (x1 - x0) as u32,
            height: (y1 - y0) as u32,
        },
    })
}

/// The viewport the volumes are drawn with into their image: the scene's
/// rectangle `rect` divided by `d` (in fractions of a pixel, so that a
/// volume pixel's centre times `d` is the scene's coordinate).
pub fn volume_viewport(rect: vk::Rect2D, d: u32) -> vk::Viewport {
    let d = d as f32;
    vk::Viewport {
        x: rect.offset.x as f32 / d,
        y: rect.offset.y as f32 / d,
        width: rect.extent.width as f32 / d,
        height: rect.extent.height as f32 / d,
        min_depth: 0.0,
        max_depth: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: i32, y: i32, width: u32, height: u32) -> vk::Rect2D {
        vk::Rect2D {
            offset: vk::Offset2D { x, y },
            extent: vk::Extent2D { width, height },
        }
    }

    #[test]
    fn the_divisor_follows_the_fidelity() {
        let at = |scale| Fidelity {
            scale,
            ..Fidelity::FULL
        };
        assert_eq!(volume_divisor(&Fidelity::FULL, false), 1);
        assert_eq!(volume_divisor(&at(0.5), false), 1);
        assert_eq!(volume_divisor(&Fidelity::FULL, true), 2);
        assert_eq!(volume_divisor(&Fidelity::in_bands(8), true), 2);
        assert_eq!(volume_divisor(&at(0.5), true), 4);
        assert_eq!(volume_divisor(&at(0.99), true), 4);
        assert_eq!(volume_divisor(&at(0.49), true), 2);
        assert_eq!(volume_divisor(&at(0.25), true), 2);
        // Never finer than the image made for the smallest divisor.
        for s in [0.25, 0.4, 0.5, 0.7, 1.0] {
            assert!(volume_divisor(&at(s), true) >= MIN_VOLUME_DIVISOR);
        }
    }

    #[test]
    fn the_image_covers_the_targets() {
        let e = |width, height| vk::Extent2D { width, height };
        assert_eq!(volume_extent(e(1280, 720), 2), e(640, 360));
        assert_eq!(volume_extent(e(1281, 721), 2), e(641, 361));
        assert_eq!(volume_extent(e(1, 1), 4), e(1, 1));
        assert_eq!(volume_extent(e(10, 9), 4), e(3, 3));
    }

    /// The rows the bands add cover the picture once, in order, and none
    /// reads a volume pixel that marched against a row not drawn yet: the
    /// lowest volume row read for the rows added, times `d`, plus the
    /// texel within its block (`d / 2`), lies above the band's lower edge.
    #[test]
    fn bands_add_every_row_once_and_read_only_drawn_depth() {
        for (height, of, d) in [
            (720, 16, 2),
            (720, 16, 4),
            (97, 3, 2),
            (20, 8, 4),
            (5, 1, 2),
        ] {
            let size = volume_extent(vk::Extent2D { width: 8, height }, d);
            let mut next = 0;
            for index in 0..of {
                let band = Band { index, of };
                let (from, to) = upsampled_rows(Some(band), height, d);
                assert_eq!(from, next, "{height} rows, {of} bands, d {d}: band {index}");
                next = to;
                let drawn = band.rows(height, false).1;
                if to > from && !band.last() {
                    let r = volume_rect(rect(0, from as i32, 8, to - from), d, size);
                    let lowest = r.offset.y as u32 + r.extent.height - 1;
                    assert!(
                        lowest * d + d / 2 < drawn,
                        "band {index}: reads row {lowest}"
                    );
                }
            }
            assert_eq!(next, height);
        }
        // Unbanded: everything; per pixel: the band's own rows.
        assert_eq!(upsampled_rows(None, 720, 2), (0, 720));
        let band = Band { index: 2, of: 4 };
        assert_eq!(upsampled_rows(Some(band), 400, 1), band.rows(400, false));
        assert_eq!(upsampled_rows(Some(band), 400, 2), (196, 296));
        // The margin is 2 d rows: 8 at d = 4.
        assert_eq!(upsampled_rows(Some(band), 400, 4), (192, 292));
    }

    #[test]
    fn the_volume_rectangle_surrounds_the_pixels_read() {
        let size = vk::Extent2D {
            width: 640,
            height: 360,
        };
        assert_eq!(
            volume_rect(rect(0, 0, 1280, 720), 2, size),
            rect(0, 0, 640, 360)
        );
        assert_eq!(
            volume_rect(rect(101, 50, 200, 100), 2, size),
            rect(49, 24, 103, 52)
        );
        // The taps of every pixel of the rectangle lie inside it (floor of
        // the pixel's centre in volume pixels, and the one after).
        let r = rect(101, 50, 200, 100);
        let v = volume_rect(r, 4, size);
        for x in [101.0f32, 300.0] {
            let base = ((x + 0.5) / 4.0 - 0.5).floor() as i32;
            assert!(base >= v.offset.x && base + 1 < v.offset.x + v.extent.width as i32);
        }
        // Clipped to the image.
        assert_eq!(
            volume_rect(rect(1200, 700, 80, 20), 2, size),
            rect(599, 349, 41, 11)
        );
    }

    #[test]
    fn the_viewport_divides_the_scene_rectangle() {
        let v = volume_viewport(rect(40, 10, 161, 90), 2);
        assert_eq!((v.x, v.y, v.width, v.height), (20.0, 5.0, 80.5, 45.0));
        assert_eq!((v.min_depth, v.max_depth), (0.0, 1.0));
    }

    #[test]
    fn the_cover_is_the_boxes_on_screen_grown_by_the_margin() {
        let whole = rect(10, 20, 200, 100);
        // Model space straight to NDC: a box half the picture wide.
        let half = Mat4::from_scale(glam::Vec3::new(0.5, 0.5, 0.5));
        let at = |x: f32, y: f32| Mat4::from_translation(glam::Vec3::new(x, y, 0.5)) * half;
        // x from -0.5 to 0.5 of 200 px: 60..160 (offset 10), grown by 3.
        let r = volumes_cover([half], Mat4::IDENTITY, whole, 3).unwrap();
        assert_eq!(r, rect(10 + 50 - 3, 20 + 25 - 3, 100 + 6, 50 + 6));
        // Two boxes: one rectangle round both, clipped to the picture.
        let r = volumes_cover([at(-0.8, 0.0), at(0.8, 0.6)], Mat4::IDENTITY, whole, 0).unwrap();
        assert_eq!(r, rect(10, 20 + 25, 200, 75));
        // A box turned 45 degrees about the view axis: its corners, not its
        // faces' centres, set the cover (x and y to 0.5 times the square
        // root of 2 from the middle: 100 +- 70.7 and 50 +- 35.4 pixels).
        let turned = Mat4::from_rotation_z(std::f32::consts::FRAC_PI_4) * half;
        let r = volumes_cover([turned], Mat4::IDENTITY, whole, 0).unwrap();
        assert_eq!(r, rect(10 + 29, 20 + 14, 142, 72));
        // Through a projection with w = 2: the box at half the size.
        let far = Mat4::from_diagonal(glam::Vec4::new(1.0, 1.0, 1.0, 2.0));
        let r = volumes_cover([half], far, whole, 0).unwrap();
        assert_eq!(r, rect(10 + 75, 20 + 37, 50, 26));
        // A box whose left edge is the picture's right edge, or whose top
        // is its bottom, adds nothing.
        for past in [
            glam::Vec3::new(2.0, 0.0, 0.5),
            glam::Vec3::new(0.0, 2.0, 0.5),
        ] {
            let past = Mat4::from_translation(past);
            assert_eq!(volumes_cover([past], Mat4::IDENTITY, whole, 0), None);
        }
        // Off the picture, or none: nothing to draw.
        assert_eq!(
            volumes_cover([at(3.0, 0.0)], Mat4::IDENTITY, whole, 2),
            None
        );
        assert_eq!(volumes_cover([], Mat4::IDENTITY, whole, 2), None);
        // A box reaching behind the eye: all of it.
        let behind = Mat4::from_cols_array_2d(&[
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 1.0],
            [0.0, 0.0, 0.0, 0.5],
        ]);
        assert_eq!(volumes_cover([half], behind, whole, 0), Some(whole));
    }

    #[test]
    fn rectangles_overlap_where_both_are() {
        let a = rect(0, 0, 100, 50);
        assert_eq!(
            overlap(a, rect(40, 10, 100, 100)),
            Some(rect(40, 10, 60, 40))
        );
        assert_eq!(overlap(a, a), Some(a));
        assert_eq!(overlap(a, rect(100, 0, 10, 10)), None);
        assert_eq!(overlap(a, rect(0, 50, 10, 10)), None);
        assert_eq!(overlap(rect(-5, -5, 10, 10), a), Some(rect(0, 0, 5, 5)));
    }
}
