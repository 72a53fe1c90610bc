//! Shader module, bind group layouts and the render pipelines; the textured ones
//! ([`TexturedPipelines`]) are built on first use, for scenes with a look.

use crate::corners::{DrawPath, corners_pipeline};
use crate::target::{DEPTH_FORMAT, TARGET_FORMAT};

use exploder_shaders::render;

/// Bytes per sphere instance: centre + radius, colour + alpha, params.
pub const SPHERE_INSTANCE_BYTES: u64 = 48;

/// A unit-sphere vertex per vertex; centre and radius, colour, params per instance.
pub(crate) const SPHERE_BUFFERS: [wgpu::VertexBufferLayout<'static>; 2] = [
    wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &SPHERE_VERTEX,
    },
    wgpu::VertexBufferLayout {
        array_stride: SPHERE_INSTANCE_BYTES,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &SPHERE_INSTANCE,
    },
];
const SPHERE_VERTEX: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
const SPHERE_INSTANCE: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![1 => Float32x4, 2 => Float32x4, 3 => Float32x4];

/// Everything compiled once per device.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the frame uniforms.
    pub frame_layout: wgpu::BindGroupLayout,
    /// The fragments' pipelines of the storage-buffer path; `None` on the vertex-buffer
    /// path, whose device cannot create them.
    pub storage: Option<StoragePipelines>,
    /// The fragments' pipeline of the vertex-buffer path (crate::corners).
    pub corners: Option<wgpu::RenderPipeline>,
    /// The ground plane (docs/model.md §5.5).
    pub ground: wgpu::RenderPipeline,
    /// Instanced spheres (markers, ball).
    pub spheres: wgpu::RenderPipeline,
    /// The parts of spheres hidden behind fragments, drawn faintly.
    pub hidden_spheres: wgpu::RenderPipeline,
    /// The ground grid.
    pub grid: wgpu::RenderPipeline,
    /// The layout of the pipelines that bind only the frame uniforms.
    pub frame_only: wgpu::PipelineLayout,
}

/// The fragments' pipelines of the storage-buffer path and their chunk layouts.
#[derive(Debug)]
pub struct StoragePipelines {
    /// Group 1: rest and state storage buffers of one chunk.
    pub chunk_layout: wgpu::BindGroupLayout,
    /// Group 1 for rigid fragments: rest, state and spin storage buffers of one chunk.
    pub spin_chunk_layout: wgpu::BindGroupLayout,
    /// Fragments pulled from storage buffers.
    pub fragments: wgpu::RenderPipeline,
    /// Rigid fragments (docs/model.md §5.3), drawn rotated by their spin blocks.
    pub spin_fragments: wgpu::RenderPipeline,
}

/// Group 1 of the storage-buffer path: a chunk's rest and state buffers, and with `spin`
/// its spin buffer.
pub(crate) fn chunk_layout(device: &wgpu::Device, spin: bool) -> wgpu::BindGroupLayout {
    if spin {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder rigid fragment chunk"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        })
    } else {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder fragment chunk"),
            entries: &[storage_entry(0), storage_entry(1)],
        })
    }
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
    /// Builds them for `samples` samples per pixel, sharing the layouts of group 0
    /// (`frame_layout`) and group 1 (`base`'s).
    pub fn new(
        device: &wgpu::Device,
        samples: u32,
        frame_layout: &wgpu::BindGroupLayout,
        base: &StoragePipelines,
    ) -> TexturedPipelines {
        let attributes_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("exploder corner attributes"),
            entries: &[storage_entry(0), storage_entry(1)],
        });
        let material_layout = material_layout(device);
        let make = |label, chunk: &wgpu::BindGroupLayout, source: &'static str| {
            let groups = [frame_layout, chunk, &attributes_layout, &material_layout];
            let layout = pipeline_layout(device, label, &groups);
            let module = module(device, label, source);
            // Two-sided, like the flat fragments.
            let desc = PipelineDesc {
                label,
                layout: &layout,
                module: &module,
                vs: "vs_textured",
                fs: "fs_textured",
                buffers: &[],
                blend: None,
                raster: Raster::OPAQUE,
            };
            render_pipeline(device, samples, &desc)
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

/// Group 3 of the textured pipelines: the material's uniform, base colour texture and
/// sampler.
fn material_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding, visibility, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    };
    let uniform = wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    let texture = wgpu::BindingType::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: true },
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    };
    let sampler = wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering);
    let fragment = wgpu::ShaderStages::FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("exploder material"),
        entries: &[
            entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT, uniform),
            entry(1, fragment, texture),
            entry(2, fragment, sampler),
        ],
    })
}

/// A shader module of linked WGSL.
pub(crate) fn module(
    device: &wgpu::Device,
    label: &str,
    source: &'static str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

pub(crate) fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    groups: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().copied().map(Some).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// What differs between the render pipelines.
pub(crate) struct PipelineDesc<'a> {
    pub label: &'static str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    pub vs: &'static str,
    pub fs: &'static str,
    pub buffers: &'a [wgpu::VertexBufferLayout<'a>],
    pub blend: Option<wgpu::BlendState>,
    pub raster: Raster,
}

/// A pipeline drawing into the render target (`TARGET_FORMAT`, depth, `samples`).
pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    samples: u32,
    p: &PipelineDesc<'_>,
) -> wgpu::RenderPipeline {
    let buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> =
        p.buffers.iter().cloned().map(Some).collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(p.label),
        layout: Some(p.layout),
        vertex: wgpu::VertexState {
            module: p.module,
            entry_point: Some(p.vs),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: p.raster.topology,
            cull_mode: p.raster.cull,
            ..Default::default()
        },
        depth_stencil: Some(depth_state(p.raster.write, p.raster.compare)),
        multisample: multisample(samples),
        fragment: Some(wgpu::FragmentState {
            module: p.module,
            entry_point: Some(p.fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: TARGET_FORMAT,
                blend: p.blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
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

/// Group 0 of the frame's pass: the uniforms, the shadow map and its comparison sampler.
fn frame_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let fragment = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty,
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("exploder frame uniforms"),
        entries: &[
            uniform_entry(0),
            fragment(
                1,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
            ),
            fragment(
                2,
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
            ),
        ],
    })
}

/// The frame uniforms, seen by vertex and fragment shaders.
pub(crate) fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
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
pub(crate) struct Raster {
    pub topology: wgpu::PrimitiveTopology,
    pub write: bool,
    pub compare: wgpu::CompareFunction,
    pub cull: Option<wgpu::Face>,
}

impl Raster {
    /// Triangles, nearest wins, depth written, nothing culled.
    pub const OPAQUE: Raster = Raster {
        topology: wgpu::PrimitiveTopology::TriangleList,
        write: true,
        compare: wgpu::CompareFunction::LessEqual,
        cull: None,
    };
}

/// Premultiplied-alpha "over".
const PREMULTIPLIED: wgpu::BlendState = wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING;

impl Pipelines {
    /// Compiles the shaders and builds the pipelines of `path` for `samples` samples per
    /// pixel.
    pub fn new(device: &wgpu::Device, samples: u32, path: DrawPath) -> Pipelines {
        let frame_layout = frame_layout(device);
        let frame_only = pipeline_layout(device, "exploder frame-only layout", &[&frame_layout]);
        let (storage, corners) = match path {
            DrawPath::StorageBuffers => (
                Some(StoragePipelines::new(device, samples, &frame_layout)),
                None,
            ),
            DrawPath::VertexBuffers => (None, Some(corners_pipeline(device, samples, &frame_only))),
        };
        let overlays = Overlays::new(device, samples, &frame_only);
        Pipelines {
            frame_layout,
            storage,
            corners,
            ground: overlays.ground,
            spheres: overlays.spheres,
            hidden_spheres: overlays.hidden_spheres,
            grid: overlays.grid,
            frame_only,
        }
    }
}

impl StoragePipelines {
    fn new(
        device: &wgpu::Device,
        samples: u32,
        frame_layout: &wgpu::BindGroupLayout,
    ) -> StoragePipelines {
        let (chunk_layout, spin_chunk_layout) = (
            self::chunk_layout(device, false),
            self::chunk_layout(device, true),
        );
        // Fragments are two-sided: no culling.
        let fragments_on = |label, chunk: &wgpu::BindGroupLayout, name, source| {
            let layout = pipeline_layout(device, label, &[frame_layout, chunk]);
            let module = module(device, name, source);
            let desc = PipelineDesc {
                label,
                layout: &layout,
                module: &module,
                vs: "vs_fragments",
                fs: "fs_fragments",
                buffers: &[],
                blend: None,
                raster: Raster::OPAQUE,
            };
            render_pipeline(device, samples, &desc)
        };
        let fragments = fragments_on(
            "exploder fragments",
            &chunk_layout,
            "render_fragments",
            render::FRAGMENTS,
        );
        let spin_fragments = fragments_on(
            "exploder rigid fragments",
            &spin_chunk_layout,
            "render_fragments_spin",
            render::FRAGMENTS_SPIN,
        );
        StoragePipelines {
            chunk_layout,
            spin_chunk_layout,
            fragments,
            spin_fragments,
        }
    }
}

/// The pipelines drawn over the fragments, which bind only the frame uniforms.
struct Overlays {
    ground: wgpu::RenderPipeline,
    spheres: wgpu::RenderPipeline,
    hidden_spheres: wgpu::RenderPipeline,
    grid: wgpu::RenderPipeline,
}

impl Overlays {
    fn new(device: &wgpu::Device, samples: u32, layout: &wgpu::PipelineLayout) -> Overlays {
        let ground_module = module(device, "render_ground", render::GROUND);
        let sphere_module = module(device, "render_spheres", render::SPHERES);
        let grid_module = module(device, "render_grid", render::GRID);
        let grid_buffers = [wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        }];
        // All blended over what is drawn.
        let make = |label, module, vs, fs, buffers, raster| {
            let desc = PipelineDesc {
                label,
                layout,
                module,
                vs,
                fs,
                buffers,
                blend: Some(PREMULTIPLIED),
                raster,
            };
            render_pipeline(device, samples, &desc)
        };
        let front = Raster {
            cull: Some(wgpu::Face::Back),
            ..Raster::OPAQUE
        };
        Overlays {
            // Drawn after the fragments, faded at its edge: no depth write.
            ground: make(
                "exploder ground",
                &ground_module,
                "vs_ground",
                "fs_ground",
                &[],
                Raster {
                    write: false,
                    ..Raster::OPAQUE
                },
            ),
            spheres: make(
                "exploder spheres",
                &sphere_module,
                "vs_spheres",
                "fs_spheres",
                &SPHERE_BUFFERS,
                front,
            ),
            hidden_spheres: make(
                "exploder hidden spheres",
                &sphere_module,
                "vs_spheres",
                "fs_spheres_hidden",
                &SPHERE_BUFFERS,
                Raster {
                    write: false,
                    compare: wgpu::CompareFunction::Greater,
                    ..front
                },
            ),
            grid: make(
                "exploder grid",
                &grid_module,
                "vs_grid",
                "fs_grid",
                &grid_buffers,
                Raster {
                    topology: wgpu::PrimitiveTopology::LineList,
                    write: false,
                    ..Raster::OPAQUE
                },
            ),
        }
    }
}
