//! Offscreen rendering without a window: a renderer, its target and a readback ring,
//! for the command line and the tests.

use crate::error::RenderError;
use crate::frame::Sphere;
use crate::readback::{Image, Pending, Readback};
use crate::renderer::{ChunkBinding, Renderer, View};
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
        let renderer = Renderer::new(device, samples);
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
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.renderer
            .prepare(device, queue, &self.view, spheres, self.target.aspect());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("exploder offscreen frame"),
        });
        self.renderer.encode(&mut encoder, &self.target, chunks);
        let pending = self.readback.copy(&mut encoder, &self.target)?;
        let index = queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        self.readback.submitted(&pending, index);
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
}
