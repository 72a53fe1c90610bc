//! The compute pipelines and their bind group layouts.

use wgpu::{BindGroupLayoutEntry, BindingType, BufferBindingType, ShaderStages};

use crate::layout::StepParams;

/// `shaders/bomb.wgsl`: `struct Bomb`, prepended to every kernel that reads bombs.
pub const BOMB_WGSL: &str = include_str!("../../../shaders/bomb.wgsl");
/// `shaders/accel.wgsl`: shared by the kernels that evaluate bombs.
pub const ACCEL_WGSL: &str = include_str!("../../../shaders/accel.wgsl");
/// `shaders/rk4_step.wgsl` (without the prepended files).
pub const RK4_STEP_WGSL: &str = include_str!("../../../shaders/rk4_step.wgsl");
/// `shaders/ball_contact.wgsl` (without the prepended files).
pub const BALL_CONTACT_WGSL: &str = include_str!("../../../shaders/ball_contact.wgsl");
/// `shaders/spawn_scan.wgsl`.
pub const SPAWN_SCAN_WGSL: &str = include_str!("../../../shaders/spawn_scan.wgsl");

/// The full source of the RK4 kernel module (bomb.wgsl and accel.wgsl prepended).
pub fn rk4_source() -> String {
    format!("{BOMB_WGSL}\n{ACCEL_WGSL}\n{RK4_STEP_WGSL}")
}

/// The full source of the contact kernel module (bomb.wgsl prepended).
pub fn contact_source() -> String {
    format!("{BOMB_WGSL}\n{BALL_CONTACT_WGSL}")
}

fn storage(binding: u32, read_only: bool) -> BindGroupLayoutEntry {
    BindGroupLayoutEntry {
        binding,
        visibility: ShaderStages::COMPUTE,
        ty: BindingType::Buffer {
            ty: BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform(binding: u32, dynamic: bool) -> BindGroupLayoutEntry {
    BindGroupLayoutEntry {
        binding,
        visibility: ShaderStages::COMPUTE,
        ty: BindingType::Buffer {
            ty: BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: dynamic
                .then(|| wgpu::BufferSize::new(size_of::<StepParams>() as u64))
                .flatten(),
        },
        count: None,
    }
}

/// All pipelines of the simulation.
#[derive(Debug)]
pub struct Kernels {
    /// Layout of `rk4_step`'s bind group: rest, state, bombs, control, step, chunk.
    pub rk4_layout: wgpu::BindGroupLayout,
    /// `rk4_step`.
    pub rk4: wgpu::ComputePipeline,
    /// Layout of the contact kernels: rest, state, hit, bombs, masks, groups, step, chunk, ball, strength.
    pub contact_layout: wgpu::BindGroupLayout,
    /// `count_contacts`.
    pub count: wgpu::ComputePipeline,
    /// `scatter_contacts`.
    pub scatter: wgpu::ComputePipeline,
    /// Layout of `scan_groups`: groups, control, chunk.
    pub scan_layout: wgpu::BindGroupLayout,
    /// `scan_groups`.
    pub scan: wgpu::ComputePipeline,
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> wgpu::ComputePipeline {
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(entry),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(&pl),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

impl Kernels {
    /// Compiles every kernel. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device) -> Self {
        let rk4_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rk4_step.wgsl"),
            source: wgpu::ShaderSource::Wgsl(rk4_source().into()),
        });
        let contact_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ball_contact.wgsl"),
            source: wgpu::ShaderSource::Wgsl(contact_source().into()),
        });
        let scan_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("spawn_scan.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SPAWN_SCAN_WGSL.into()),
        });
        let rk4_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_step"),
            entries: &[
                storage(0, true),
                storage(1, false),
                storage(2, true),
                storage(3, true),
                uniform(4, true),
                uniform(5, false),
            ],
        });
        let contact_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ball_contact"),
            entries: &[
                storage(0, true),
                storage(1, false),
                storage(2, false),
                storage(3, false),
                storage(4, false),
                storage(5, false),
                uniform(6, true),
                uniform(7, false),
                uniform(8, false),
                storage(9, true),
            ],
        });
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("spawn_scan"),
            entries: &[storage(0, false), storage(1, false), uniform(2, false)],
        });
        Self {
            rk4: pipeline(device, &rk4_layout, &rk4_module, "rk4_step"),
            count: pipeline(device, &contact_layout, &contact_module, "count_contacts"),
            scatter: pipeline(device, &contact_layout, &contact_module, "scatter_contacts"),
            scan: pipeline(device, &scan_layout, &scan_module, "scan_groups"),
            rk4_layout,
            contact_layout,
            scan_layout,
        }
    }
}
