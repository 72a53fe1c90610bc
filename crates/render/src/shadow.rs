//! The key light's shadows: a depth map rendered from the light (orthographic, over a
//! square around the mesh) before the frame's pass, which every lit surface samples with
//! a 3×3 percentage-closer filter (`key_visibility` in `shaders/render/common.wesl`).
//! Fragments, colliders and the ball cast; bomb markers neither cast nor receive.

use glam::{Mat4, Vec3};

use crate::camera::bounds_radius;
use crate::pipelines::{module, pipeline_layout, uniform_entry};

use exploder_shaders::render;

/// Format of the shadow map.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Half the side of the square the shadow map covers, in mesh bounding radii: where
/// debris lands in the shipped scenes. Beyond it nothing is shadowed.
pub const SHADOW_REACH: f32 = 4.0;

/// How far toward the light the map's depth range starts, in mesh bounding radii: debris
/// high above the mesh still casts.
const LIGHT_HEIGHT: f32 = 30.0;

/// How far a receiver is pushed toward the light before the lookup, in shadow-map
/// texels: enough that a surface tilted up to the map's texel slope does not shadow
/// itself (acne), small enough that contact shadows stay attached.
const NORMAL_OFFSET_TEXELS: f32 = 1.5;

/// World to the light's clip space for a key light toward `key` (unit, from the scene
/// toward the light) over the mesh `bounds`: an orthographic box looking along `-key`,
/// [`SHADOW_REACH`] radii wide either side of the mesh's centre, depth 0 at
/// [`LIGHT_HEIGHT`] radii toward the light and 1 as far beyond the centre.
pub fn light_view_projection(key: Vec3, bounds: (Vec3, Vec3)) -> Mat4 {
    let radius = bounds_radius(bounds).max(1e-6);
    let centre = (bounds.0 + bounds.1) * 0.5;
    let key = key.try_normalize().unwrap_or(Vec3::Y);
    // Any up that is not along the light.
    let up = if key.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let height = LIGHT_HEIGHT * radius;
    let view = glam::camera::rh::view::look_at_mat4(centre + key * height, centre, up);
    let half = SHADOW_REACH * radius;
    glam::camera::rh::proj::directx::orthographic(-half, half, -half, half, 0.0, 2.0 * height)
        * view
}

/// The shadow parameters of the frame uniforms: on, filter radius (texels), 1 / side,
/// normal offset (world units) for a map of `side` texels over `bounds`.
pub fn shadow_params(on: bool, softness: f32, side: u32, bounds: (Vec3, Vec3)) -> [f32; 4] {
    let texel = 2.0 * SHADOW_REACH * bounds_radius(bounds) / side.max(1) as f32;
    [
        f32::from(u8::from(on)),
        softness,
        1.0 / side.max(1) as f32,
        NORMAL_OFFSET_TEXELS * texel,
    ]
}

/// The depth-only pipelines of the shadow pass; group 0 binds only the frame uniforms.
#[derive(Debug)]
pub(crate) struct ShadowPipelines {
    /// Group 0 of the shadow pass: the frame uniforms alone.
    pub light_layout: wgpu::BindGroupLayout,
    pub fragments: wgpu::RenderPipeline,
    pub spin_fragments: wgpu::RenderPipeline,
    pub colliders: wgpu::RenderPipeline,
    pub spheres: wgpu::RenderPipeline,
}

impl ShadowPipelines {
    /// Builds them; `chunk` and `spin_chunk` are the fragment chunks' group 1 layouts.
    pub fn new(
        device: &wgpu::Device,
        chunk: &wgpu::BindGroupLayout,
        spin_chunk: &wgpu::BindGroupLayout,
        collider_buffers: &[wgpu::VertexBufferLayout<'_>],
        sphere_buffers: &[wgpu::VertexBufferLayout<'_>],
    ) -> ShadowPipelines {
        let light_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder shadow pass uniforms"),
            entries: &[uniform_entry(0)],
        });
        let only = pipeline_layout(device, "exploder shadow layout", &[&light_layout]);
        let make = |label, layout: &wgpu::PipelineLayout, source, vs, buffers| {
            depth_pipeline(
                device,
                label,
                layout,
                &module(device, label, source),
                vs,
                buffers,
            )
        };
        let frag = pipeline_layout(device, "exploder shadow fragments", &[&light_layout, chunk]);
        let spin = pipeline_layout(
            device,
            "exploder shadow rigid",
            &[&light_layout, spin_chunk],
        );
        ShadowPipelines {
            fragments: make(
                "exploder shadow fragments",
                &frag,
                render::FRAGMENTS,
                "vs_fragments_depth",
                &[],
            ),
            spin_fragments: make(
                "exploder shadow rigid fragments",
                &spin,
                render::FRAGMENTS_SPIN,
                "vs_fragments_depth",
                &[],
            ),
            colliders: make(
                "exploder shadow colliders",
                &only,
                render::COLLIDERS,
                "vs_colliders_depth",
                collider_buffers,
            ),
            spheres: make(
                "exploder shadow spheres",
                &only,
                render::SPHERES,
                "vs_spheres_depth",
                sphere_buffers,
            ),
            light_layout,
        }
    }
}

/// A depth-only pipeline into the shadow map: two-sided (fragments are), with a
/// slope-scaled bias so a lit surface's own depth does not shadow it.
fn depth_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    vs: &str,
    buffers: &[wgpu::VertexBufferLayout<'_>],
) -> wgpu::RenderPipeline {
    let buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> =
        buffers.iter().cloned().map(Some).collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: SHADOW_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: wgpu::DepthBiasState {
                constant: 2,
                slope_scale: 2.0,
                clamp: 0.0,
            },
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    })
}

/// The shadow map texture and the comparison sampler that reads it.
#[derive(Debug)]
pub(crate) struct ShadowMap {
    /// Side in texels (1 while shadows are off: something must be bound).
    pub side: u32,
    pub view: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
}

impl ShadowMap {
    /// A map of `side × side` texels.
    pub fn new(device: &wgpu::Device, side: u32) -> ShadowMap {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("exploder shadow map"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        // Bilinear comparison: each of the filter's taps is already a 2×2 blend.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("exploder shadow sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        ShadowMap {
            side,
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            sampler,
        }
    }

    /// The side a style asks for on `device` (its largest texture at most), 1 when off.
    pub fn side_for(device: &wgpu::Device, on: bool, resolution: u32) -> u32 {
        if on {
            resolution.clamp(1, device.limits().max_texture_dimension_2d)
        } else {
            1
        }
    }

    /// Begins the shadow pass: depth cleared to the far plane.
    pub fn begin<'e>(&self, encoder: &'e mut wgpu::CommandEncoder) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("exploder shadow pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        })
    }
}
