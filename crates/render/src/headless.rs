//! Offscreen rendering without a window: a renderer, its target and a readback ring,
//! for the command line and the tests.

use crate::corners::{CornerBuffer, DrawPath};
use crate::error::RenderError;
use crate::frame::Sphere;
use crate::motion_blur::SubFrameDraw;
use crate::readback::{Image, Pending, Readback};
use crate::renderer::{ChunkBinding, Drawn, Renderer, View};
use crate::target::{RenderTarget, supported_sample_count};

/// Renders frames of one size and reads them back, `slots` frames in flight at most.
#[derive(Debug)]
pub struct Offscreen {
    /// The renderer (pipelines and per-frame buffers).
    pub renderer: Renderer,
    /// The image drawn into.
    pub target: RenderTarget,
    /// What is drawn: camera, style, bounds.
    pub view: View,
    readback: Readback,
}

impl Offscreen {
    /// An offscreen renderer of `width × height` on `device`, with 4× MSAA when
    /// `adapter` supports it.
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        width: u32,
        height: u32,
        view: View,
        slots: usize,
    ) -> Result<Offscreen, RenderError> {
        Self::with_samples(
            device,
            supported_sample_count(adapter),
            width,
            height,
            view,
            slots,
        )
    }

    /// [`Offscreen::new`] with an explicit sample count (1 turns MSAA off).
    pub fn with_samples(
        device: &wgpu::Device,
        samples: u32,
        width: u32,
        height: u32,
        view: View,
        slots: usize,
    ) -> Result<Offscreen, RenderError> {
        let path = DrawPath::StorageBuffers;
        Self::with_path(device, samples, width, height, view, slots, path)
    }

    /// [`Offscreen::with_samples`] drawing fragments on `path`: on
    /// [`DrawPath::VertexBuffers`] with [`Offscreen::render_corners`].
    pub fn with_path(
        device: &wgpu::Device,
        samples: u32,
        width: u32,
        height: u32,
        view: View,
        slots: usize,
        path: DrawPath,
    ) -> Result<Offscreen, RenderError> {
        let renderer = Renderer::with_path(device, samples, path);
        let target = renderer.create_target(device, width, height)?;
        Ok(Offscreen {
            renderer,
            target,
            view,
            readback: Readback::new(device, width, height, slots),
        })
    }

    /// Whether a new frame can be submitted without first finishing an older one.
    pub fn can_submit(&self) -> bool {
        !self.readback.next_is_busy()
    }

    /// Renders the fragments of `chunks` and `spheres`, copies the image for readback
    /// and submits; the image comes from [`Offscreen::finish`].
    pub fn submit(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        chunks: &[ChunkBinding],
        spheres: &[Sphere],
    ) -> Result<Pending, RenderError> {
        let fragments = Drawn::Chunks(chunks);
        let pending = self.record(device, queue, fragments, spheres, |_| {}, true)?;
        pending.ok_or_else(|| RenderError::Readback("no readback was recorded".into()))
    }

    /// One sub-frame of a blurred frame: drawn exactly like [`Offscreen::submit`]'s frame,
    /// then added into the sum as `sub` says and submitted. The frame's last sub-frame
    /// also writes the sum into the target and copies it for readback: only it returns a
    /// ticket.
    pub fn submit_sub_frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        chunks: &[ChunkBinding],
        spheres: &[Sphere],
        sub: SubFrameDraw<'_>,
    ) -> Result<Option<Pending>, RenderError> {
        let add = |encoder: &mut wgpu::CommandEncoder| {
            sub.sum.accumulate(queue, encoder, sub.weight, sub.first);
            if sub.last {
                sub.sum.resolve(encoder);
            }
        };
        self.record(device, queue, Drawn::Chunks(chunks), spheres, add, sub.last)
    }

    /// Prepares and draws the frame, then `after` records more into the same encoder;
    /// with `read` the target is copied for readback. Submits.
    fn record(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        fragments: Drawn<'_>,
        spheres: &[Sphere],
        after: impl FnOnce(&mut wgpu::CommandEncoder),
        read: bool,
    ) -> Result<Option<Pending>, RenderError> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.renderer
            .prepare(device, queue, &self.view, spheres, self.target.aspect());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("exploder offscreen frame"),
        });
        match fragments {
            Drawn::Chunks(chunks) => self.renderer.encode(&mut encoder, &self.target, chunks),
            Drawn::Corners(corners) => {
                self.renderer
                    .encode_corners(&mut encoder, &self.target, corners)
            }
        }
        after(&mut encoder);
        let pending = if read {
            Some(self.readback.copy(&mut encoder, &self.target)?)
        } else {
            None
        };
        let index = queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        if let Some(p) = &pending {
            self.readback.submitted(p, index);
        }
        Ok(pending)
    }

    /// Waits for a submitted frame and returns its image.
    pub fn finish(
        &mut self,
        device: &wgpu::Device,
        pending: Pending,
    ) -> Result<Image, RenderError> {
        self.readback.finish(device, pending)
    }

    /// Renders one frame and waits for it.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        chunks: &[ChunkBinding],
        spheres: &[Sphere],
    ) -> Result<Image, RenderError> {
        let pending = self.submit(device, queue, chunks, spheres)?;
        self.finish(device, pending)
    }

    /// [`Offscreen::render`] on the vertex-buffer path: the fragments of `corners`.
    pub fn render_corners(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        corners: &CornerBuffer,
        spheres: &[Sphere],
    ) -> Result<Image, RenderError> {
        let pending = self.record(
            device,
            queue,
            Drawn::Corners(corners),
            spheres,
            |_| {},
            true,
        )?;
        let pending =
            pending.ok_or_else(|| RenderError::Readback("no readback was recorded".into()))?;
        self.finish(device, pending)
    }
}
