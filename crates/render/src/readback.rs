//! Reading rendered images back: a ring of mappable buffers so frame `k + 1` can be
//! rendered while frame `k` is still being copied out. Rows are padded to
//! [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`] (256 bytes) on the GPU and unpadded here.

use std::sync::mpsc;

use crate::error::RenderError;
use crate::target::RenderTarget;

/// An RGBA8 image (sRGB-encoded), rows top to bottom, no padding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 4` bytes.
    pub rgba: Vec<u8>,
}

/// Bytes per row of a `width`-pixel RGBA8 image padded for texture-to-buffer copies.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

#[derive(Debug)]
struct Slot {
    buffer: wgpu::Buffer,
    /// Receives the map result once the copy submitted into this slot has run.
    mapped: Option<(
        mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
        wgpu::SubmissionIndex,
    )>,
}

/// A ticket for an image copied into a readback slot, redeemed by [`Readback::finish`].
#[derive(Debug, PartialEq, Eq)]
pub struct Pending(usize);

/// A ring of readback buffers for one image size.
#[derive(Debug)]
pub struct Readback {
    width: u32,
    height: u32,
    padded_row: u32,
    slots: Vec<Slot>,
    next: usize,
}

impl Readback {
    /// `slots` buffers (at least 1) for images of `width × height`.
    pub fn new(device: &wgpu::Device, width: u32, height: u32, slots: usize) -> Readback {
        let padded_row = padded_bytes_per_row(width);
        let slots = (0..slots.max(1))
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("exploder readback"),
                    size: padded_row as u64 * height as u64,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
                mapped: None,
            })
            .collect();
        Readback {
            width,
            height,
            padded_row,
            slots,
            next: 0,
        }
    }

    /// Whether the next slot is still waiting to be finished (call [`Readback::finish`]
    /// on its ticket before copying again).
    pub fn next_is_busy(&self) -> bool {
        self.slots[self.next].mapped.is_some()
    }

    /// Records a copy of `target`'s image into the next slot. Submit `encoder`, then
    /// pass the submission index to [`Readback::submitted`].
    pub fn copy(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget,
    ) -> Result<Pending, RenderError> {
        if target.width() != self.width || target.height() != self.height {
            return Err(RenderError::Readback(format!(
                "target is {}×{}, readback buffers are {}×{}",
                target.width(),
                target.height(),
                self.width,
                self.height
            )));
        }
        let i = self.next;
        if self.slots[i].mapped.is_some() {
            return Err(RenderError::Readback("readback slot still in use".into()));
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: target.texture(),
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.slots[i].buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        self.next = (i + 1) % self.slots.len();
        Ok(Pending(i))
    }

    /// Starts mapping the slot of `pending` after the copy was submitted as `index`.
    pub fn submitted(&mut self, pending: &Pending, index: wgpu::SubmissionIndex) {
        let slot = &mut self.slots[pending.0];
        let (tx, rx) = mpsc::channel();
        slot.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            // The receiver only goes away when the readback is dropped.
            let _ = tx.send(r);
        });
        slot.mapped = Some((rx, index));
    }

    /// Waits for the copy of `pending` and returns the image, unpadded.
    pub fn finish(
        &mut self,
        device: &wgpu::Device,
        pending: Pending,
    ) -> Result<Image, RenderError> {
        let slot = &mut self.slots[pending.0];
        let Some((rx, index)) = slot.mapped.take() else {
            return Err(RenderError::Readback(
                "finish called before submitted".into(),
            ));
        };
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mapped = match rx.try_recv() {
            Ok(r) => r,
            // Mapping callbacks run inside poll; wait once more for everything if the
            // callback of this buffer has not run yet.
            Err(_) => {
                device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .map_err(|e| RenderError::Readback(e.to_string()))?;
                rx.recv()
                    .map_err(|e| RenderError::Readback(e.to_string()))?
            }
        };
        mapped.map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = self.width as usize * 4;
        let mut rgba = Vec::with_capacity(row * self.height as usize);
        {
            let view = slot
                .buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for chunk in view
                .chunks(self.padded_row as usize)
                .take(self.height as usize)
            {
                rgba.extend_from_slice(&chunk[..row]);
            }
        }
        slot.buffer.unmap();
        Ok(Image {
            width: self.width,
            height: self.height,
            rgba,
        })
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(super::padded_bytes_per_row(1), 256);
        assert_eq!(super::padded_bytes_per_row(64), 256);
        assert_eq!(super::padded_bytes_per_row(65), 512);
        assert_eq!(super::padded_bytes_per_row(1280), 5120);
        assert_eq!(super::padded_bytes_per_row(160), 768);
    }
}
