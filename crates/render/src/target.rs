//! The offscreen render target: a multisampled colour and depth attachment resolved
//! into a single-sampled RGBA8 texture that can be read back or shown by the viewer.

use crate::error::RenderError;

/// Format of the resolved image: RGBA8 with sRGB encoding, so shaders write linear
/// colour and the bytes read back are ready to show (the viewer copies them as they are
/// into the plain-RGBA8 texture egui expects).
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Format of the depth attachment.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The preferred multisample count.
pub const PREFERRED_SAMPLES: u32 = 4;

/// The sample count to use on `adapter`: 4 when both attachment formats support it,
/// else 1.
pub fn supported_sample_count(adapter: &wgpu::Adapter) -> u32 {
    let ok = |f| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(PREFERRED_SAMPLES)
    };
    if ok(TARGET_FORMAT) && ok(DEPTH_FORMAT) {
        PREFERRED_SAMPLES
    } else {
        1
    }
}

/// An offscreen target of a fixed size; make a new one to resize.
#[derive(Debug)]
pub struct RenderTarget {
    width: u32,
    height: u32,
    samples: u32,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl RenderTarget {
    /// A target of `width × height` pixels with `samples` samples per pixel (use the
    /// renderer's [`crate::Renderer::samples`]).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        samples: u32,
    ) -> Result<RenderTarget, RenderError> {
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let resolved = texture(
            "exploder target",
            TARGET_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let resolved_view = resolved.create_view(&wgpu::TextureViewDescriptor::default());
        let msaa_view = (samples > 1).then(|| {
            texture(
                "exploder target msaa",
                TARGET_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth_view = texture(
            "exploder depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        Ok(RenderTarget {
            width,
            height,
            samples,
            resolved,
            resolved_view,
            msaa_view,
            depth_view,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Width / height.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// Samples per pixel of the attachments.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The resolved image ([`TARGET_FORMAT`]; usable as a texture binding and copy source).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.resolved
    }

    /// The colour attachment to draw into and where it resolves to.
    pub(crate) fn color_attachment(&self) -> (&wgpu::TextureView, Option<&wgpu::TextureView>) {
        match &self.msaa_view {
            Some(msaa) => (msaa, Some(&self.resolved_view)),
            None => (&self.resolved_view, None),
        }
    }

    /// The depth attachment.
    pub(crate) fn depth_view(&self) -> &wgpu::TextureView {
        &self.depth_view
    }
}
