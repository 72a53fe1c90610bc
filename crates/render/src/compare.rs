//! Comparing images with a tolerance: rasterisers differ in a few edge pixels
//! (lavapipe vs llvmpipe, MSAA patterns), so tests bound the mean difference and the
//! share of clearly different pixels rather than asking for equality.

use crate::readback::Image;

/// How two images of the same size differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Mean absolute difference over all RGB channels, in 0–255.
    pub mean_abs: f64,
    /// Largest channel difference.
    pub max: u8,
    /// Fraction of pixels whose largest channel difference exceeds the threshold.
    pub over_fraction: f64,
    /// The threshold used for `over_fraction`.
    pub threshold: u8,
}

/// Limits an [`ImageDiff`] must stay within.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Largest allowed [`ImageDiff::mean_abs`].
    pub mean_abs: f64,
    /// Per-pixel threshold for counting a pixel as different.
    pub threshold: u8,
    /// Largest allowed fraction of different pixels.
    pub over_fraction: f64,
}

impl Tolerance {
    /// Whether `diff` is within these limits.
    pub fn accepts(&self, diff: &ImageDiff) -> bool {
        diff.mean_abs <= self.mean_abs && diff.over_fraction <= self.over_fraction
    }
}

/// Compares `a` and `b` (`None` when their sizes differ), counting pixels whose largest
/// channel difference exceeds `threshold`.
pub fn diff(a: &Image, b: &Image, threshold: u8) -> Option<ImageDiff> {
    if a.width != b.width || a.height != b.height || a.rgba.len() != b.rgba.len() {
        return None;
    }
    let mut sum = 0u64;
    let mut max = 0u8;
    let mut over = 0u64;
    for (p, q) in a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)) {
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        sum += (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>();
        max = max.max(d);
        over += u64::from(d > threshold);
    }
    let pixels = (a.width as u64 * a.height as u64).max(1);
    Some(ImageDiff {
        mean_abs: sum as f64 / (pixels * 3) as f64,
        max,
        over_fraction: over as f64 / pixels as f64,
        threshold,
    })
}

/// A picture of where `a` and `b` differ: `a` darkened, with differing pixels in
/// red (brighter for larger differences).
pub fn diff_image(a: &Image, b: &Image) -> Image {
    let rgba = a
        .rgba
        .chunks_exact(4)
        .zip(b.rgba.chunks_exact(4))
        .flat_map(|(p, q)| {
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            let grey = ((p[0] as u16 + p[1] as u16 + p[2] as u16) / 12) as u8;
            if d > 0 {
                [128u8.saturating_add(d / 2).max(160), grey, grey, 255]
            } else {
                [grey, grey, grey, 255]
            }
        })
        .collect();
    Image {
        width: a.width,
        height: a.height,
        rgba,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(px: &[[u8; 4]]) -> Image {
        Image {
            width: px.len() as u32,
            height: 1,
            rgba: px.concat(),
        }
    }

    #[test]
    fn identical_images_do_not_differ() {
        let a = img(&[[1, 2, 3, 255], [4, 5, 6, 255]]);
        let d = diff(&a, &a, 8).expect("same size");
        assert_eq!((d.mean_abs, d.max, d.over_fraction), (0.0, 0, 0.0));
    }

    #[test]
    fn differences_are_measured() {
        let a = img(&[[0, 0, 0, 255], [0, 0, 0, 255]]);
        let b = img(&[[30, 0, 0, 255], [0, 0, 3, 255]]);
        let d = diff(&a, &b, 8).expect("same size");
        assert_eq!(d.max, 30);
        assert!((d.mean_abs - 33.0 / 6.0).abs() < 1e-9);
        assert!((d.over_fraction - 0.5).abs() < 1e-9);
        assert!(diff(&a, &img(&[[0, 0, 0, 255]]), 8).is_none());
    }
}
