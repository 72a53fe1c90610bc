//! The texture egui shows the 3D view from. egui-wgpu samples a registered texture as
//! gamma-encoded `Rgba8Unorm`, but the render target is `Rgba8UnormSrgb`, whose sampled
//! (decoded, linear) values egui would show too dark. So each frame's bytes are copied
//! as they are into a texture of the plain format (the formats are copy-compatible), and
//! the viewer shows what `exploder render` writes. A copy rather than a reinterpreting
//! view because GL backends without texture views cannot make one.

use exploder_render::{RenderTarget, TARGET_FORMAT};

/// A plain-`Rgba8Unorm` twin of a render target, for egui.
#[derive(Debug)]
pub struct Display {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl Display {
    /// A texture the size of `target`.
    pub fn new(device: &wgpu::Device, target: &RenderTarget) -> Self {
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
        Self { texture, view }
    }

    /// The view to register with egui.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Copies the bytes of `target`'s resolved image (same size) into this texture.
    pub fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, target: &RenderTarget) {
        encoder.copy_texture_to_texture(
            target.texture().as_image_copy(),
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
