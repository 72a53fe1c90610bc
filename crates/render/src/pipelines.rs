//! Shader module, bind group layouts and the render pipelines; the textured ones
//! ([`TexturedPipelines`]) are built on first use, for scenes with a look.

use crate::target::{DEPTH_FORMAT, TARGET_FORMAT};

use exploder_shaders::render;

/// Bytes per sphere instance: centre + radius, colour + alpha, params.
pub const SPHERE_INSTANCE_BYTES: u64 = 48;

/// Everything compiled once per device.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the frame uniforms.
    pub frame_layout: wgpu::BindGroupLayout,
    /// Group 1: rest and state storage buffers of one chunk.
    pub chunk_layout: wgpu::BindGroupLayout,
    /// Group 1 for rigid fragments: rest, state and spin storage buffers of one chunk.
    pub spin_chunk_layout: wgpu::BindGroupLayout,
    /// Fragments pulled from storage buffers.
    pub fragments: wgpu::RenderPipeline,
    /// Rigid fragments (SPEC §5.3), drawn rotated by their spin blocks.
    pub spin_fragments: wgpu::RenderPipeline,
    /// The ground plane (SPEC §5.5).
    pub ground: wgpu::RenderPipeline,
    /// Instanced spheres (markers, ball).
    pub spheres: wgpu::RenderPipeline,
    /// The parts of spheres hidden behind fragments, drawn faintly.
    pub hidden_spheres: wgpu::RenderPipeline,
    /// The ground grid.
    pub grid: wgpu::RenderPipeline,
}

/// The pipelines of fragments with the source's look (`render_textured`), paper and
/// rigid, and their extra bind group layouts.
#[derive(Debug)]
pub struct TexturedPipelines {
    /// Group 2: texture coordinates and normals of one chunk's corners.
    pub attributes_layout: wgpu::BindGroupLayout,
    /// Group 3: one material (uniform, base colour texture, sampler).
    pub material_layout: wgpu::BindGroupLayout,
    /// Fragments that only translate.
    pub fragments: wgpu::RenderPipeline,
    /// Rigid fragments, rotated by their spin blocks.
    pub spin_fragments: wgpu::RenderPipeline,
}

impl TexturedPipelines {
    /// Builds them for `samples` samples per pixel, sharing `base`'s layouts of groups 0
    /// and 1.
    pub fn new(device: &wgpu::Device, samples: u32, base: &Pipelines) -> TexturedPipelines {
        let attributes_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder corner attributes"),
            entries: &[storage_entry(0), storage_entry(1)],
        });
        let fragment_entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder material"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ..fragment_entry(
                        0,
                        wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                    )
                },
                fragment_entry(
                    1,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                fragment_entry(
                    2,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                ),
            ],
        });
        let make = |label, chunk: &wgpu::BindGroupLayout, source: &'static str| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[
                    Some(&base.frame_layout),
                    Some(chunk),
                    Some(&attributes_layout),
                    Some(&material_layout),
                ],
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_textured"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                // Two-sided, like the flat fragments.
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_state(true, wgpu::CompareFunction::LessEqual)),
                multisample: multisample(samples),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_textured"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: TARGET_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let fragments = make(
            "exploder textured fragments",
            &base.chunk_layout,
            render::TEXTURED,
        );
        let spin_fragments = make(
            "exploder textured rigid fragments",
            &base.spin_chunk_layout,
            render::TEXTURED_SPIN,
        );
        TexturedPipelines {
            attributes_layout,
            material_layout,
            fragments,
            spin_fragments,
        }
    }
}

fn depth_state(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

fn multisample(samples: u32) -> wgpu::MultisampleState {
    wgpu::MultisampleState {
        count: samples,
        ..Default::default()
    }
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Topology, depth test, depth write and culling of a pipeline.
#[derive(Clone, Copy)]
struct Raster {
    topology: wgpu::PrimitiveTopology,
    write: bool,
    compare: wgpu::CompareFunction,
    cull: Option<wgpu::Face>,
}

impl Raster {
    /// Triangles, nearest wins, depth written, nothing culled.
    const OPAQUE: Raster = Raster {
        topology: wgpu::PrimitiveTopology::TriangleList,
        write: true,
        compare: wgpu::CompareFunction::LessEqual,
        cull: None,
    };
}

/// Premultiplied-alpha "over".
const PREMULTIPLIED: wgpu::BlendState = wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING;

impl Pipelines {
    /// Compiles the shaders and builds the pipelines for `samples` samples per pixel.
    pub fn new(device: &wgpu::Device, samples: u32) -> Pipelines {
        let module = |label, source: &'static str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let fragment_module = module("render_fragments", render::FRAGMENTS);
        let spin_module = module("render_fragments_spin", render::FRAGMENTS_SPIN);
        let ground_module = module("render_ground", render::GROUND);
        let sphere_module = module("render_spheres", render::SPHERES);
        let grid_module = module("render_grid", render::GRID);
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder frame uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let chunk_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder fragment chunk"),
            entries: &[storage_entry(0), storage_entry(1)],
        });
        let spin_chunk_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder rigid fragment chunk"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        });
        let frame_only = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("exploder frame-only layout"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });
        let with_chunk = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("exploder fragments layout"),
            bind_group_layouts: &[Some(&frame_layout), Some(&chunk_layout)],
            immediate_size: 0,
        });
        let with_spin_chunk = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("exploder rigid fragments layout"),
            bind_group_layouts: &[Some(&frame_layout), Some(&spin_chunk_layout)],
            immediate_size: 0,
        });
        let sphere_buffers = [
            wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            },
            wgpu::VertexBufferLayout {
                array_stride: SPHERE_INSTANCE_BYTES,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![1 => Float32x4, 2 => Float32x4, 3 => Float32x4],
            },
        ];
        let make = |label,
                    layout,
                    module: &wgpu::ShaderModule,
                    vs,
                    fs,
                    buffers: &[wgpu::VertexBufferLayout<'_>],
                    blend,
                    depth: Raster| {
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
                primitive: wgpu::PrimitiveState {
                    topology: depth.topology,
                    cull_mode: depth.cull,
                    ..Default::default()
                },
                depth_stencil: Some(depth_state(depth.write, depth.compare)),
                multisample: multisample(samples),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: TARGET_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // Fragments are two-sided: no culling.
        let fragments = make(
            "exploder fragments",
            &with_chunk,
            &fragment_module,
            "vs_fragments",
            "fs_fragments",
            &[],
            None,
            Raster::OPAQUE,
        );
        let spin_fragments = make(
            "exploder rigid fragments",
            &with_spin_chunk,
            &spin_module,
            "vs_fragments",
            "fs_fragments",
            &[],
            None,
            Raster::OPAQUE,
        );
        // Drawn after the fragments, faded at its edge: blended, no depth write.
        let ground = make(
            "exploder ground",
            &frame_only,
            &ground_module,
            "vs_ground",
            "fs_ground",
            &[],
            Some(PREMULTIPLIED),
            Raster {
                write: false,
                ..Raster::OPAQUE
            },
        );
        let spheres = make(
            "exploder spheres",
            &frame_only,
            &sphere_module,
            "vs_spheres",
            "fs_spheres",
            &sphere_buffers,
            Some(PREMULTIPLIED),
            Raster {
                cull: Some(wgpu::Face::Back),
                ..Raster::OPAQUE
            },
        );
        let hidden_spheres = make(
            "exploder hidden spheres",
            &frame_only,
            &sphere_module,
            "vs_spheres",
            "fs_spheres_hidden",
            &sphere_buffers,
            Some(PREMULTIPLIED),
            Raster {
                write: false,
                compare: wgpu::CompareFunction::Greater,
                cull: Some(wgpu::Face::Back),
                ..Raster::OPAQUE
            },
        );
        let grid_buffers = [wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        }];
        let grid = make(
            "exploder grid",
            &frame_only,
            &grid_module,
            "vs_grid",
            "fs_grid",
            &grid_buffers,
            Some(PREMULTIPLIED),
            Raster {
                topology: wgpu::PrimitiveTopology::LineList,
                write: false,
                ..Raster::OPAQUE
            },
        );
        Pipelines {
            frame_layout,
            chunk_layout,
            spin_chunk_layout,
            fragments,
            spin_fragments,
            ground,
            spheres,
            hidden_spheres,
            grid,
        }
    }
}
