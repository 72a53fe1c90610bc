//! Contact sheets: one frame of every variant in a grid, each tile its frame (shrunk
//! by a whole factor so the sheet's frames span at most [`MAX_FRAMES_WIDTH`] pixels)
//! over a band with its values (`bomb[0].c = 0.05`, a line per key). The layout is in
//! docs/decisions.md ("Wedges"); it depends only on the variants, not on the frames.

use exploder_render::Image;

use super::font;

/// The widest row of frames on a sheet (labels may widen a cell beyond its frame).
pub const MAX_FRAMES_WIDTH: u32 = 2048;
/// Pixels between cells and around the sheet.
pub const GAP: u32 = 2;
const BACKGROUND: [u8; 4] = [16, 16, 20, 255];
const BAND: [u8; 4] = [36, 36, 44, 255];
const INK: [u8; 4] = [236, 236, 236, 255];

/// Where everything goes on a sheet.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Columns of cells (in reading order: variant `i` at `i % cols, i / cols`).
    pub cols: u32,
    /// Rows of cells.
    pub rows: u32,
    /// Frames are shrunk by this whole factor (box filter).
    pub factor: u32,
    /// The frame box of a cell: the largest frame, shrunk.
    pub frame: (u32, u32),
    /// A cell: the frame box (centred in it) over the label band.
    pub cell: (u32, u32),
    /// Label text scale (font pixels per image pixel side).
    pub scale: u32,
}

impl Layout {
    /// The layout of `count` variants labelled `labels` (lines each) whose frames are at
    /// most `largest` pixels; `cols` columns.
    pub fn new(cols: u32, count: usize, largest: (u32, u32), labels: &[Vec<String>]) -> Layout {
        let cols = cols.clamp(1, count.max(1) as u32);
        let rows = (count as u32).div_ceil(cols).max(1);
        let factor = (cols * largest.0).div_ceil(MAX_FRAMES_WIDTH).max(1);
        let frame = ((largest.0 / factor).max(1), (largest.1 / factor).max(1));
        let scale = if frame.0 >= 400 { 2 } else { 1 };
        let lines = labels.iter().map(Vec::len).max().unwrap_or(0) as u32;
        let text = labels
            .iter()
            .flatten()
            .map(|l| font::text_width(l, scale))
            .max()
            .unwrap_or(0);
        let cell = (
            frame.0.max(text + 2 * pad(scale)),
            frame.1 + band_height(lines, scale),
        );
        Layout {
            cols,
            rows,
            factor,
            frame,
            cell,
            scale,
        }
    }

    /// The sheet's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (
            self.cols * self.cell.0 + (self.cols + 1) * GAP,
            self.rows * self.cell.1 + (self.rows + 1) * GAP,
        )
    }

    /// The top-left corner of cell `i`.
    pub fn cell_origin(&self, i: usize) -> (u32, u32) {
        let (c, r) = (i as u32 % self.cols, i as u32 / self.cols);
        (GAP + c * (self.cell.0 + GAP), GAP + r * (self.cell.1 + GAP))
    }
}

fn pad(scale: u32) -> u32 {
    2 * scale
}

/// A band of `lines` lines of text: padding, then one line every 9 font pixels.
fn band_height(lines: u32, scale: u32) -> u32 {
    2 * pad(scale) + lines * (font::GLYPH.1 + 2) * scale
}

/// The sheet of one frame: `frames[i]` (absent where variant `i` has no such frame)
/// labelled `labels[i]`.
pub fn compose(layout: &Layout, frames: &[Option<Image>], labels: &[Vec<String>]) -> Image {
    let (w, h) = layout.size();
    let mut sheet = Image {
        width: w,
        height: h,
        rgba: BACKGROUND.repeat((w * h) as usize),
    };
    for (i, label) in labels.iter().enumerate() {
        let (x, y) = layout.cell_origin(i);
        let band_y = y + layout.frame.1;
        fill(
            &mut sheet,
            (x, band_y),
            (layout.cell.0, layout.cell.1 - layout.frame.1),
            BAND,
        );
        let (p, s) = (pad(layout.scale), layout.scale);
        for (line, text) in label.iter().enumerate() {
            let ty = band_y + p + line as u32 * (font::GLYPH.1 + 2) * s + s;
            font::draw(&mut sheet, (x + p, ty), s, text, INK);
        }
        if let Some(Some(frame)) = frames.get(i) {
            let small = shrink(frame, layout.factor);
            let fx = x + (layout.cell.0 - small.width.min(layout.cell.0)) / 2;
            let fy = y + (layout.frame.1 - small.height.min(layout.frame.1)) / 2;
            blit(&mut sheet, &small, (fx, fy), layout.frame);
        }
    }
    sheet
}

fn fill(image: &mut Image, (x, y): (u32, u32), (w, h): (u32, u32), rgba: [u8; 4]) {
    for yy in y..(y + h).min(image.height) {
        for xx in x..(x + w).min(image.width) {
            let i = ((yy * image.width + xx) * 4) as usize;
            image.rgba[i..i + 4].copy_from_slice(&rgba);
        }
    }
}

/// Copies `src` (at most `max` of it) to `(x, y)`, opaque.
fn blit(dst: &mut Image, src: &Image, (x, y): (u32, u32), max: (u32, u32)) {
    let w = src.width.min(max.0).min(dst.width.saturating_sub(x));
    let h = src.height.min(max.1).min(dst.height.saturating_sub(y));
    for row in 0..h {
        let s = (row * src.width * 4) as usize;
        let d = (((y + row) * dst.width + x) * 4) as usize;
        let n = (w * 4) as usize;
        dst.rgba[d..d + n].copy_from_slice(&src.rgba[s..s + n]);
        for a in dst.rgba[d..d + n].iter_mut().skip(3).step_by(4) {
            *a = 255;
        }
    }
}

/// `image` shrunk by `factor` with a box filter (rounded means); `factor` 1 is a copy.
fn shrink(image: &Image, factor: u32) -> Image {
    if factor <= 1 {
        return image.clone();
    }
    let (w, h) = (
        (image.width / factor).max(1),
        (image.height / factor).max(1),
    );
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    let n = factor * factor;
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 4];
            for dy in 0..factor {
                for dx in 0..factor {
                    let sx = (x * factor + dx).min(image.width - 1);
                    let sy = (y * factor + dy).min(image.height - 1);
                    let i = ((sy * image.width + sx) * 4) as usize;
                    for (a, v) in acc.iter_mut().zip(&image.rgba[i..i + 4]) {
                        *a += *v as u32;
                    }
                }
            }
            rgba.extend(acc.map(|a| ((a + n / 2) / n) as u8));
        }
    }
    Image {
        width: w,
        height: h,
        rgba,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, v: u8) -> Image {
        Image {
            width: w,
            height: h,
            rgba: [v, v, v, 255].repeat((w * h) as usize),
        }
    }

    #[test]
    fn sheets_fit_the_frames_into_2048_pixels_by_a_whole_factor() {
        let labels = vec![vec!["a.b = 1".to_string()]; 3];
        let l = Layout::new(3, 3, (1280, 720), &labels);
        assert_eq!((l.cols, l.rows, l.factor, l.frame), (3, 1, 2, (640, 360)));
        assert_eq!(l.scale, 2);
        // Band: 2·4 padding + one line of 9 font pixels at scale 2.
        assert_eq!(l.cell, (640, 360 + 8 + 18));
        assert_eq!(l.size(), (3 * 640 + 4 * GAP, 386 + 2 * GAP));
        // A label wider than the frame widens the cell.
        let l = Layout::new(2, 3, (20, 10), &labels);
        assert_eq!((l.cols, l.rows, l.factor, l.scale), (2, 2, 1, 1));
        assert_eq!(l.cell, (font::text_width("a.b = 1", 1) + 4, 10 + 4 + 9));
    }

    #[test]
    fn each_frame_lands_in_its_cell_shrunk() {
        let labels = vec![vec!["x".to_string()], vec!["y".to_string()]];
        let l = Layout::new(2, 2, (4, 2), &labels);
        let frames = [Some(solid(4, 2, 200)), None];
        let sheet = compose(&l, &frames, &labels);
        assert_eq!((sheet.width, sheet.height), l.size());
        let px = |x: u32, y: u32| sheet.rgba[((y * sheet.width + x) * 4) as usize];
        let (x0, y0) = l.cell_origin(0);
        let dx = (l.cell.0 - 4) / 2;
        assert_eq!(px(x0 + dx, y0), 200);
        assert_eq!(px(x0 + dx + 3, y0 + 1), 200);
        let (x1, y1) = l.cell_origin(1);
        assert_eq!(px(x1 + dx, y1), BACKGROUND[0], "no frame, no tile");
        let s = shrink(&solid(5, 4, 10), 2);
        assert_eq!((s.width, s.height, s.rgba[0]), (2, 2, 10));
    }
}
