//! Image files: PNG frames (fast compression) and animated GIFs, each written to a
//! temporary name beside its final one and renamed when complete, so a failed or
//! interrupted run never leaves a partial file under a final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::RenderError;
use crate::readback::Image;

/// The temporary name `path` is written under: `.<name>.tmp-<pid>` in the same folder.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> RenderError {
    RenderError::Write {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// Writes `path` through `write` into its temporary name, then renames it into place
/// (replacing any existing file). On error the temporary file is removed.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
) -> Result<(), RenderError> {
    let tmp = temp_path_for(path);
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| e.to_string())?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.error().to_string())?;
        file.sync_data().ok();
        drop(file);
        std::fs::rename(&tmp, path).map_err(|e| e.to_string())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| write_error(path, e))
}

/// Encodes `image` as an 8-bit RGBA PNG marked sRGB, with the fastest compression
/// (about half the encoding time of `Compression::Fast` for 1.5× the size: encoding is
/// on the critical path of `exploder render` on small machines).
pub fn encode_png(image: &Image, out: impl Write) -> Result<(), String> {
    let mut enc = png::Encoder::new(out, image.width, image.height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fastest);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut w = enc.write_header().map_err(|e| e.to_string())?;
    w.write_image_data(&image.rgba).map_err(|e| e.to_string())?;
    w.finish().map_err(|e| e.to_string())
}

/// Writes `image` to `path` as PNG, atomically.
pub fn write_png(image: &Image, path: &Path) -> Result<(), RenderError> {
    write_atomically(path, |w| encode_png(image, w))
}

/// Reads an 8-bit RGBA or RGB PNG (the references of the golden tests, the frames a
/// resumed run keeps), through its end chunk: a file cut short is an error.
pub fn read_png(path: &Path) -> Result<Image, RenderError> {
    let file = File::open(path).map_err(|e| write_error(path, e))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().map_err(|e| write_error(path, e))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| write_error(path, "image too large"))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| write_error(path, e))?;
    buf.truncate(info.buffer_size());
    reader.finish().map_err(|e| write_error(path, e))?;
    let rgba = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgba, png::BitDepth::Eight) => buf,
        (png::ColorType::Rgb, png::BitDepth::Eight) => buf
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        (c, d) => {
            return Err(write_error(
                path,
                format!("unsupported PNG format {c:?} {d:?}"),
            ));
        }
    };
    Ok(Image {
        width: info.width,
        height: info.height,
        rgba,
    })
}

/// Shrinks `image` by an integer factor so its width is at most `max_width` (box
/// filter); returns RGB bytes and the new size.
pub fn downscale_rgb(image: &Image, max_width: u32) -> (u32, u32, Vec<u8>) {
    if image.width == 0 || image.height == 0 {
        return (0, 0, Vec::new());
    }
    let f = image.width.div_ceil(max_width.max(1)).max(1);
    let (w, h) = ((image.width / f).max(1), (image.height / f).max(1));
    let mut out = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 3];
            for dy in 0..f {
                for dx in 0..f {
                    let sx = (x * f + dx).min(image.width - 1);
                    let sy = (y * f + dy).min(image.height - 1);
                    let i = ((sy * image.width + sx) * 4) as usize;
                    for (a, v) in acc.iter_mut().zip(&image.rgba[i..i + 3]) {
                        *a += *v as u32;
                    }
                }
            }
            let n = f * f;
            out.extend(acc.map(|a| ((a + n / 2) / n) as u8));
        }
    }
    (w, h, out)
}

/// An animated GIF being written: frames are downscaled, quantised with NeuQuant (a
/// local palette each) and appended; [`GifWriter::finish`] renames it into place.
pub struct GifWriter {
    path: PathBuf,
    max_width: u32,
    delay_cs: u16,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
}

impl std::fmt::Debug for GifWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl GifWriter {
    /// Starts `path` (at its temporary name); frames are at most `max_width` pixels wide
    /// and shown for `delay_cs` hundredths of a second each. The encoder is created with
    /// the first frame, whose size every frame must have.
    pub fn new(path: &Path, max_width: u32, delay_cs: u16) -> GifWriter {
        GifWriter {
            path: path.to_owned(),
            max_width,
            delay_cs: delay_cs.max(2),
            encoder: None,
        }
    }

    /// Appends a frame.
    pub fn push(&mut self, image: &Image) -> Result<(), RenderError> {
        let (w, h, rgb) = downscale_rgb(image, self.max_width);
        let (w16, h16) = (
            u16::try_from(w).map_err(|e| write_error(&self.path, e))?,
            u16::try_from(h).map_err(|e| write_error(&self.path, e))?,
        );
        if self.encoder.is_none() {
            let file =
                File::create(temp_path_for(&self.path)).map_err(|e| write_error(&self.path, e))?;
            let mut enc = gif::Encoder::new(BufWriter::new(file), w16, h16, &[])
                .map_err(|e| write_error(&self.path, e))?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(|e| write_error(&self.path, e))?;
            self.encoder = Some(enc);
        }
        let mut frame = gif::Frame::from_rgb_speed(w16, h16, &rgb, 10);
        frame.delay = self.delay_cs;
        match &mut self.encoder {
            Some(enc) => enc
                .write_frame(&frame)
                .map_err(|e| write_error(&self.path, e)),
            None => Ok(()),
        }
    }

    /// Completes the file and renames it into place.
    pub fn finish(mut self) -> Result<(), RenderError> {
        let Some(enc) = self.encoder.take() else {
            return Err(write_error(&self.path, "no frames"));
        };
        let tmp = temp_path_for(&self.path);
        let done = enc
            .into_inner()
            .map_err(|e| e.to_string())
            .and_then(|w| w.into_inner().map_err(|e| e.error().to_string()))
            .and_then(|_| std::fs::rename(&tmp, &self.path).map_err(|e| e.to_string()));
        if done.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        done.map_err(|e| write_error(&self.path, e))
    }
}

impl Drop for GifWriter {
    /// An unfinished GIF (an error or an interrupted run) leaves no file behind.
    fn drop(&mut self) {
        if self.encoder.take().is_some() {
            let _ = std::fs::remove_file(temp_path_for(&self.path));
        }
    }
}
