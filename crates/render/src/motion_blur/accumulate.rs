//! The GPU side of motion blur (`shaders/render/accumulate.wesl`): a per-pixel
//! `vec4<f32>` sum in linear light of the sub-frames' resolved images, then written
//! into the target's resolved texture, which the existing readback copies.
//!
//! Each sub-frame is drawn exactly as an unblurred frame (same MSAA target, resolved to
//! the `Rgba8UnormSrgb` texture) and loaded back decoded to linear by that format. The
//! weights of a frame add up to 1 and the first sub-frame writes instead of adding, so a
//! frame whose sub-frames are one state (a static frame) sums to the decoded centre of
//! its own 8-bit codes and encodes back to the same bytes.

use crate::error::RenderError;
use crate::pipelines::{module, pipeline_layout};
use crate::target::{RenderTarget, TARGET_FORMAT};

use exploder_shaders::render;

/// Bytes of one pixel's sum (`vec4<f32>`).
const SUM_BYTES_PER_PIXEL: u64 = 16;

/// Workgroup side of `cs_accumulate`.
const WORKGROUP: u32 = 8;

/// The uniform of `accumulate.wesl` (keep in sync with `Accumulate` there).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    weight: f32,
    first: u32,
    width: u32,
    height: u32,
}

/// The sum buffer and pipelines for one target.
#[derive(Debug)]
pub struct Accumulator {
    width: u32,
    height: u32,
    params: wgpu::Buffer,
    accumulate: wgpu::ComputePipeline,
    accumulate_bind: wgpu::BindGroup,
    resolve: wgpu::RenderPipeline,
    resolve_bind: wgpu::BindGroup,
    /// The resolved texture of the target, drawn into by the resolve pass.
    resolved: wgpu::TextureView,
}

impl Accumulator {
    /// A sum of `target`'s size, reading and writing its resolved texture. Refuses a
    /// target whose sum exceeds the device's storage buffer limits.
    pub fn new(device: &wgpu::Device, target: &RenderTarget) -> Result<Accumulator, RenderError> {
        let (width, height) = (target.width(), target.height());
        let bytes = width as u64 * height as u64 * SUM_BYTES_PER_PIXEL;
        let limits = device.limits();
        let max = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if bytes > max {
            return Err(RenderError::Unsupported(format!(
                "motion blur at {width}×{height} needs a {} MiB sum buffer, more than the \
                 device's limit of {} MiB",
                bytes >> 20,
                max >> 20
            )));
        }
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exploder motion blur params"),
            size: std::mem::size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sum = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exploder motion blur sum"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let resolved = target
            .texture()
            .create_view(&wgpu::TextureViewDescriptor::default());
        let module = module(device, "render_accumulate", render::ACCUMULATE);
        let (accumulate, accumulate_layout) = accumulate_pipeline(device, &module);
        let (resolve, resolve_layout) = resolve_pipeline(device, &module);
        let accumulate_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("exploder motion blur accumulate"),
            layout: &accumulate_layout,
            entries: &[
                entry(0, params.as_entire_binding()),
                entry(1, wgpu::BindingResource::TextureView(&resolved)),
                entry(2, sum.as_entire_binding()),
            ],
        });
        let resolve_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("exploder motion blur resolve"),
            layout: &resolve_layout,
            entries: &[
                entry(0, params.as_entire_binding()),
                entry(3, sum.as_entire_binding()),
            ],
        });
        Ok(Accumulator {
            width,
            height,
            params,
            accumulate,
            accumulate_bind,
            resolve,
            resolve_bind,
            resolved,
        })
    }

    /// Records the addition of the target's resolved image (just drawn into `encoder`)
    /// with `weight`; `first` starts a new sum. The weight is a queue write, so each
    /// sub-frame needs its own submission.
    pub fn accumulate(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        weight: f32,
        first: bool,
    ) {
        let p = Params {
            weight,
            first: first.into(),
            width: self.width,
            height: self.height,
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("exploder motion blur accumulate"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.accumulate);
        pass.set_bind_group(0, &self.accumulate_bind, &[]);
        pass.dispatch_workgroups(
            self.width.div_ceil(WORKGROUP),
            self.height.div_ceil(WORKGROUP),
            1,
        );
    }

    /// Records the write of the sum into the target's resolved texture (the hardware
    /// encodes sRGB), after the frame's last [`Accumulator::accumulate`].
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("exploder motion blur resolve"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.resolved,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        pass.set_pipeline(&self.resolve);
        pass.set_bind_group(0, &self.resolve_bind, &[]);
        pass.draw(0..3, 0..1);
    }
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

fn layout_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    }
}

const UNIFORM: wgpu::BindingType = wgpu::BindingType::Buffer {
    ty: wgpu::BufferBindingType::Uniform,
    has_dynamic_offset: false,
    min_binding_size: None,
};

fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn accumulate_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let compute = wgpu::ShaderStages::COMPUTE;
    let texture = wgpu::BindingType::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: true },
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("exploder motion blur accumulate"),
        entries: &[
            layout_entry(0, compute, UNIFORM),
            layout_entry(1, compute, texture),
            layout_entry(2, compute, storage(false)),
        ],
    });
    let pipeline_layout = pipeline_layout(device, "exploder motion blur accumulate", &[&layout]);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("exploder motion blur accumulate"),
        layout: Some(&pipeline_layout),
        module,
        entry_point: Some("cs_accumulate"),
        compilation_options: Default::default(),
        cache: None,
    });
    (pipeline, layout)
}

fn resolve_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let fragment = wgpu::ShaderStages::FRAGMENT;
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("exploder motion blur resolve"),
        entries: &[
            layout_entry(0, fragment, UNIFORM),
            layout_entry(3, fragment, storage(true)),
        ],
    });
    let pipeline_layout = pipeline_layout(device, "exploder motion blur resolve", &[&layout]);
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("exploder motion blur resolve"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_resolve"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_resolve"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: TARGET_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout)
}
