//! Where a frame goes and which part of it a frame draws: the caller's
//! [`Output`] (its view, the viewport the scene is shown in, the fidelity),
//! the [`Band`] of a picture drawn band by band, and [`rows_of`], which clips
//! a rectangle to a band's rows. Plain data the renderer decides with and
//! the passes record with.

use ash::vk;

use crate::common::frame::Fidelity;

/// Where a frame ends up: a colour view the caller put into
/// COLOR_ATTACHMENT_OPTIMAL; the renderer leaves it there, written.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    pub view: vk::ImageView,
    /// The whole image, all of which is cleared.
    pub extent: vk::Extent2D,
    /// Where the scene is shown (the window leaves room for its panels).
    pub viewport: vk::Rect2D,
    /// How much of the full picture to draw ([`Fidelity::FULL`] for
    /// everything `render` draws).
    pub fidelity: Fidelity,
}

impl Output {
    /// Drawing into all of the image, the full picture.
    pub fn full(view: vk::ImageView, extent: vk::Extent2D) -> Self {
        Output {
            view,
            extent,
            viewport: vk::Rect2D::default().extent(extent),
            fidelity: Fidelity::FULL,
        }
    }

    /// Where in the targets the scene is drawn: the viewport itself at full
    /// scale; else a smaller rectangle at the targets' origin, which the
    /// tone map scales up into the viewport.
    pub fn scene_rect(&self) -> vk::Rect2D {
        if self.fidelity.scale >= 1.0 {
            return self.viewport;
        }
        let v = self.viewport.extent;
        let (width, height) = self.fidelity.scene_size(v.width, v.height);
        vk::Rect2D::default().extent(vk::Extent2D { width, height })
    }
}

/// Which band of a banded picture a frame draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub index: u32,
    pub of: u32,
}

impl Band {
    /// The picture's last band (the one that draws bloom).
    pub fn last(self) -> bool {
        self.index + 1 == self.of
    }

    /// Rows `[from, to)` of a picture `height` rows high: band `index` of
    /// `of` (the first from the top), or every band up to and including it.
    pub fn rows(self, height: u32, up_to: bool) -> (u32, u32) {
        let at = |k: u32| (u64::from(height) * u64::from(k) / u64::from(self.of)) as u32;
        let from = if up_to { 0 } else { at(self.index) };
        (from, at(self.index + 1))
    }
}

/// The rows `[from, to)` of `r`, clipped to it (empty when they miss it).
pub fn rows_of(r: vk::Rect2D, (from, to): (u32, u32)) -> vk::Rect2D {
    let top = (r.offset.y.max(0) as u32).max(from);
    let bottom = (r.offset.y.max(0) as u32 + r.extent.height).min(to);
    vk::Rect2D {
        offset: vk::Offset2D {
            x: r.offset.x,
            y: top as i32,
        },
        extent: vk::Extent2D {
            width: r.extent.width,
            height: bottom.saturating_sub(top),
        },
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
    fn bands_cover_the_picture_top_to_bottom_without_gaps() {
        for (height, of) in [(96, 4), (97, 3), (5, 8), (1, 1), (720, 6)] {
            let mut next = 0;
            for index in 0..of {
                let band = Band { index, of };
                let (from, to) = band.rows(height, false);
                assert_eq!(from, next, "{height} rows, band {index} of {of}");
                assert!(to >= from);
                assert_eq!(band.rows(height, true), (0, to));
                assert_eq!(band.last(), index + 1 == of);
                next = to;
            }
            assert_eq!(next, height, "{height} rows in {of} bands");
        }
    }

    #[test]
    fn rows_of_clips_a_rectangle_to_the_rows() {
        let r = rect(10, 20, 100, 50);
        assert_eq!(rows_of(r, (0, 1000)), r);
        assert_eq!(rows_of(r, (30, 40)), rect(10, 30, 100, 10));
        assert_eq!(rows_of(r, (0, 25)), rect(10, 20, 100, 5));
        assert_eq!(rows_of(r, (65, 90)), rect(10, 65, 100, 5));
        // Rows that miss it: empty.
        assert_eq!(rows_of(r, (0, 10)).extent.height, 0);
        assert_eq!(rows_of(r, (80, 90)).extent.height, 0);
    }

    #[test]
    fn a_lowered_scene_is_drawn_at_the_targets_origin() {
        let view = vk::ImageView::null();
        let extent = vk::Extent2D {
            width: 200,
            height: 100,
        };
        let full = Output {
            viewport: rect(40, 10, 160, 90),
            ..Output::full(view, extent)
        };
        assert_eq!(full.scene_rect(), full.viewport);
        assert_eq!(
            Output::full(view, extent).scene_rect(),
            rect(0, 0, 200, 100)
        );
        let lowered = Output {
            fidelity: Fidelity {
                scale: 0.5,
                ..Fidelity::FULL
            },
            ..full
        };
        let (width, height) = lowered.fidelity.scene_size(160, 90);
        assert_eq!(lowered.scene_rect(), rect(0, 0, width, height));
        assert!(width < 160 && height < 90);
    }
}
