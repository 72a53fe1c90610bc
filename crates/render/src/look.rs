//! The source's look on the GPU: each chunk's slices of the host [`Look`] (texture
//! coordinates and normals per fragment corner, in storage buffers that exist only for the
//! attributes the source has) and one bind group per material (factor, texture, sampler).
//! Chunks with a look are drawn by the `render_textured` pipelines, one draw per run of
//! fragments with one material; chunks without keep the flat-shaded pipelines as they were.
//!
//! Every material of a mesh is kept (one per glTF primitive or OBJ `usemtl`); the cost is
//! one draw per run of consecutive fragments sharing a material.

use std::ops::Range;
use std::sync::Arc;

use exploder_sim::mesh::{Material, Texture};
use exploder_sim::subdivide::Look;
use wgpu::util::DeviceExt;

use crate::pipelines::TexturedPipelines;
use crate::renderer::{ChunkBinding, Renderer};

/// A scene's look as a [`crate::View`] carries it: shared, and equal only to itself (a
/// view is compared every frame; the look's data never is).
#[derive(Clone, Debug)]
pub struct LookRef(pub Arc<Look>);

impl PartialEq for LookRef {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Keep in sync with `Material` in shaders/render/textured.wesl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniform {
    /// Linear RGBA base colour factor.
    pub factor: [f32; 4],
    /// x: 1 with texture coordinates; y: 1 with normals; z: 1 for the scene's colour.
    pub flags: [f32; 4],
}

/// A chunk's look: its attribute slices and its runs of one material, in local fragments.
#[derive(Debug)]
pub(crate) struct ChunkLook {
    pub(crate) attributes: wgpu::BindGroup,
    pub(crate) runs: Vec<(Range<u32>, wgpu::BindGroup)>,
}

impl Renderer {
    /// Gives `chunks` (in order, covering the look's fragments from the first) the look
    /// of their fragments: uploads their attribute slices and the materials' textures.
    /// Drawn with [`Renderer::encode`] as usual.
    pub fn attach_look(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        chunks: &mut [ChunkBinding],
        look: &Look,
    ) {
        // The vertex-buffer path draws no textures: the chunks stay flat.
        let Some(pipelines) = self.textured_pipelines(device) else {
            return;
        };
        let flags = [
            f32::from(u8::from(look.uv.is_some())),
            f32::from(u8::from(look.normal.is_some())),
        ];
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("exploder base colour"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let white = upload_texture(device, queue, 1, 1, &[255; 4]);
        let material = |m: Option<&Material>| {
            let (factor, scene) = m.map_or(([1.0; 4], 1.0), |m| (m.base_color_factor, 0.0));
            let u = MaterialUniform {
                factor,
                flags: [flags[0], flags[1], scene, 0.0],
            };
            let texture = m.and_then(|m| m.base_color_texture.as_deref());
            let view = match texture {
                Some(t) => texture_view(device, queue, t),
                None => white.clone(),
            };
            material_bind_group(device, pipelines, &u, &view, &sampler)
        };
        let none = material(None);
        let materials: Vec<wgpu::BindGroup> =
            look.materials.iter().map(|m| material(Some(m))).collect();
        let mut first = 0usize;
        for chunk in chunks.iter_mut() {
            let count = chunk.fragments() as usize;
            let range = first..first + count;
            let attributes = attribute_bind_group(device, pipelines, look, range.clone());
            let mut runs = Vec::new();
            for run in &look.runs {
                let (s, e) = (
                    run.fragments.start.max(first),
                    run.fragments.end.min(range.end),
                );
                if s < e {
                    let bind = run.material.and_then(|m| materials.get(m)).unwrap_or(&none);
                    runs.push(((s - first) as u32..(e - first) as u32, bind.clone()));
                }
            }
            if look.runs.is_empty() {
                runs.push((0..count as u32, none.clone()));
            }
            chunk.set_look(ChunkLook { attributes, runs });
            first = range.end;
        }
    }
}

/// The chunk's slices of the look's attributes (a 16-byte stand-in for one it lacks).
fn attribute_bind_group(
    device: &wgpu::Device,
    pipelines: &TexturedPipelines,
    look: &Look,
    fragments: Range<usize>,
) -> wgpu::BindGroup {
    let corners = fragments.start * 3..fragments.end * 3;
    let buffer = |label, bytes: Option<&[u8]>| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes.filter(|b| !b.is_empty()).unwrap_or(&[0; 16]),
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let uv = look.uv.as_ref().and_then(|v| v.get(corners.clone()));
    let uv = buffer("exploder corner uv", uv.map(bytemuck::cast_slice));
    let normal = look.normal.as_ref().and_then(|v| v.get(corners));
    let normal = buffer("exploder corner normals", normal.map(bytemuck::cast_slice));
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("exploder corner attributes"),
        layout: &pipelines.attributes_layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uv.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: normal.as_entire_binding(),
            },
        ],
    })
}

fn material_bind_group(
    device: &wgpu::Device,
    pipelines: &TexturedPipelines,
    u: &MaterialUniform,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("exploder material"),
        contents: bytemuck::bytes_of(u),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("exploder material"),
        layout: &pipelines.material_layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}

/// `t` as an sRGB texture with mipmaps, halved first while a side exceeds the device's
/// limit.
fn texture_view(device: &wgpu::Device, queue: &wgpu::Queue, t: &Texture) -> wgpu::TextureView {
    let max = device.limits().max_texture_dimension_2d.max(1);
    let mut level = (t.width, t.height, t.rgba.clone());
    while level.0 > max || level.1 > max {
        level = halve(&level);
    }
    upload_texture(device, queue, level.0, level.1, &level.2)
}

/// Uploads RGBA8 sRGB pixels with their mip chain (box filtered in linear light).
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> wgpu::TextureView {
    let mut data = rgba.to_vec();
    let mut level = (width, height, rgba.to_vec());
    let mut levels = 1;
    while level.0 > 1 || level.1 > 1 {
        level = halve(&level);
        data.extend_from_slice(&level.2);
        levels += 1;
    }
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("exploder base colour"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    );
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

/// The next mip level: each side halved (at least 1), 2×2 boxes averaged in linear light.
fn halve((w, h, px): &(u32, u32, Vec<u8>)) -> (u32, u32, Vec<u8>) {
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let to_linear = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let to_srgb = |l: f32| {
        let c = if l <= 0.003_130_8 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        };
        (c * 255.0).round().clamp(0.0, 255.0) as u8
    };
    let mut out = Vec::with_capacity((nw * nh * 4) as usize);
    for y in 0..nh {
        for x in 0..nw {
            for c in 0..4 {
                let mut sum = 0.0;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let sx = (2 * x + dx).min(w - 1);
                    let sy = (2 * y + dy).min(h - 1);
                    let v = px[((sy * w + sx) * 4 + c) as usize];
                    sum += if c == 3 {
                        f32::from(v) / 255.0
                    } else {
                        to_linear(v)
                    };
                }
                let avg = sum / 4.0;
                out.push(if c == 3 {
                    (avg * 255.0).round() as u8
                } else {
                    to_srgb(avg)
                });
            }
        }
    }
    (nw, nh, out)
}

#[cfg(test)]
mod tests {
    use super::MaterialUniform;

    /// `MaterialUniform` has the size of the shader's `Material` (naga's layout).
    #[test]
    fn material_uniform_matches_the_shader() {
        for source in [
            exploder_shaders::render::TEXTURED,
            exploder_shaders::render::TEXTURED_SPIN,
        ] {
            let module = naga::front::wgsl::parse_str(source).expect("textured shader parses");
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).expect("layout");
            let (handle, _) = module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some("Material"))
                .expect("struct Material");
            assert_eq!(
                layouter[handle].size as usize,
                std::mem::size_of::<MaterialUniform>()
            );
        }
    }
}
