//! The texture egui shows the 3D view from. egui-wgpu samples a registered texture as
//! gamma-encoded `Rgba8Unorm`, but the render target is `Rgba8UnormSrgb`, whose sampled
//! (decoded, linear) values egui would show too dark. So each frame's bytes are copied
//! as they are into a texture of the plain format (the formats are copy-compatible), and
//! the viewer shows what `exploder render` writes. A copy rather than a reinterpreting
//! view because GL backends without texture views cannot make one; through a buffer
//! where the backend cannot copy between the two formats (WebGL2).

use exploder_render::{RenderTarget, TARGET_FORMAT};

/// A plain-`Rgba8Unorm` twin of a render target, for egui.
#[derive(Debug)]
pub struct Display {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// The bytes on their way (rows padded to wgpu's copy alignment), when the copy goes
    /// through a buffer.
    staging: Option<(wgpu::Buffer, u32)>,
}

impl Display {
    /// A texture the size of `target`; with `via_buffer` each copy goes through a
    /// buffer.
    pub fn new(device: &wgpu::Device, target: &RenderTarget, via_buffer: bool) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("exploder viewer display"),
            size: extent(target),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: TARGET_FORMAT.remove_srgb_suffix(),
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let staging = via_buffer.then(|| {
            let row = (target.width() * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("exploder viewer display copy"),
                size: u64::from(row) * u64::from(target.height()),
                usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            (buffer, row)
        });
        Self {
            texture,
            view,
            staging,
        }
    }

    /// The view to register with egui.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Copies the bytes of `target`'s resolved image (same size) into this texture.
    pub fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, target: &RenderTarget) {
        let Some((buffer, row)) = &self.staging else {
            encoder.copy_texture_to_texture(
                target.texture().as_image_copy(),
                self.texture.as_image_copy(),
                extent(target),
            );
            return;
        };
        let layout = wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(*row),
            rows_per_image: None,
        };
        encoder.copy_texture_to_buffer(
            target.texture().as_image_copy(),
            wgpu::TexelCopyBufferInfo { buffer, layout },
            extent(target),
        );
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo { buffer, layout },
            self.texture.as_image_copy(),
            extent(target),
        );
    }
}

fn extent(target: &RenderTarget) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width: target.width(),
        height: target.height(),
        depth_or_array_layers: 1,
    }
}
