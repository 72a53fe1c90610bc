//! The compute pipelines and their bind group layouts.

use wgpu::{BindGroupLayoutEntry, BindingType, BufferBindingType, ShaderStages};

use crate::layout::StepParams;
use crate::plan::{PLAN_BYTES, UNROLLED_MAX};
use exploder_shaders::sim;
use std::sync::OnceLock;

mod cull;
mod rigid;

pub use crate::variant::{KernelVariant, RK4Variant};
pub use cull::CullKernels;
pub use rigid::{BODY_BINDING, PHYSICS_BINDING, RigidKernels, SPIN_BINDING};

/// A shader module of linked WGSL (`exploder_shaders`), labelled with its kernel.
fn module(device: &wgpu::Device, label: &str, source: &'static str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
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

/// A uniform binding; `slot` is the size of one slot of a buffer bound at a dynamic
/// offset (`None`: bound whole, no dynamic offset).
fn uniform(binding: u32, slot: Option<u64>) -> BindGroupLayoutEntry {
    BindGroupLayoutEntry {
        binding,
        visibility: ShaderStages::COMPUTE,
        ty: BindingType::Buffer {
            ty: BufferBindingType::Uniform,
            has_dynamic_offset: slot.is_some(),
            min_binding_size: slot.and_then(wgpu::BufferSize::new),
        },
        count: None,
    }
}

const STEP_SLOT: Option<u64> = Some(size_of::<StepParams>() as u64);

/// All pipelines of the simulation.
#[derive(Debug)]
pub struct Kernels {
    /// The driver-specific variant these kernels were linked as.
    pub variant: KernelVariant,
    /// Layout of `rk4_step`'s bind group: rest, state, bombs, control, step, chunk.
    pub rk4_layout: wgpu::BindGroupLayout,
    /// `rk4_step`.
    pub rk4: wgpu::ComputePipeline,
    /// Layout of `rk4_window`'s bind group: rest, state, chunk, plan.
    pub window_layout: wgpu::BindGroupLayout,
    /// `rk4_window` (several steps per dispatch over a window of bombs), compiled on
    /// first use: index `n ≤ UNROLLED_MAX` is specialised to `n` bombs, the last one
    /// reads the count from the plan.
    windows: [OnceLock<wgpu::ComputePipeline>; UNROLLED_MAX + 2],
    window_module: wgpu::ShaderModule,
    /// Layout of the contact kernels: rest, state, hit, bombs, masks, groups, step, chunk, ball, strength.
    pub contact_layout: wgpu::BindGroupLayout,
    /// `ball_contact_count`.
    pub count: wgpu::ComputePipeline,
    /// `ball_contact_scatter`.
    pub scatter: wgpu::ComputePipeline,
    /// Layout of `spawn_scan`: groups, control, chunk.
    pub scan_layout: wgpu::BindGroupLayout,
    /// `spawn_scan`.
    pub scan: wgpu::ComputePipeline,
    /// Layout of `window_plan`: bombs, control, step, plan, args, dims, cull params,
    /// cull lists.
    pub plan_layout: wgpu::BindGroupLayout,
    /// `window_plan`.
    pub window_plan: wgpu::ComputePipeline,
    /// The culled ball step (issue 12), compiled on first use.
    cull: OnceLock<CullKernels>,
    /// The rigid kernels (docs/model.md §5) without and with rotation, compiled on first use.
    rigid: [OnceLock<RigidKernels>; 2],
}

/// The bindings of the contact kernels: chunk, hit flags, bombs, masks, groups, step,
/// chunk info and ball (0–8), then `last`: the spawn strengths in paper mode, the spin
/// blocks with rotation.
fn contact_entries(last: BindGroupLayoutEntry) -> [BindGroupLayoutEntry; 10] {
    [
        storage(0, true),
        storage(1, false),
        storage(2, false),
        storage(3, false),
        storage(4, false),
        storage(5, false),
        uniform(6, STEP_SLOT),
        uniform(7, None),
        uniform(8, None),
        last,
    ]
}

/// One windowed kernel's pipelines, one per unrolled bomb count (`BOMBS`) and one for
/// any count (`DYNAMIC_COUNT`), each compiled the first time it is asked for.
struct WindowPipelines<'a> {
    cache: &'a [OnceLock<wgpu::ComputePipeline>; UNROLLED_MAX + 2],
    layout: &'a wgpu::BindGroupLayout,
    module: &'a wgpu::ShaderModule,
    entry: &'a str,
}

impl<'a> WindowPipelines<'a> {
    fn get(&self, device: &wgpu::Device, unrolled: Option<usize>) -> &'a wgpu::ComputePipeline {
        let slot = unrolled.map_or(UNROLLED_MAX + 1, |n| n.min(UNROLLED_MAX));
        self.cache[slot].get_or_init(|| {
            let (count, dynamic) = match unrolled {
                Some(n) => (n.min(UNROLLED_MAX) as f64, 0.0),
                None => (0.0, 1.0),
            };
            pipeline_with(
                device,
                self.layout,
                self.module,
                self.entry,
                &[("BOMBS", count), ("DYNAMIC_COUNT", dynamic)],
            )
        })
    }
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> wgpu::ComputePipeline {
    pipeline_with(device, layout, module, entry, &[])
}

fn pipeline_with(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    labelled_pipeline(device, layout, module, entry, entry, constants)
}

/// A pipeline labelled `label` (for a variant whose entry point shares its name).
fn labelled_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    label: &str,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pl),
        module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    })
}

impl Kernels {
    /// Compiles every kernel, `rk4_window` as `variant`. Errors surface through the
    /// caller's error scope.
    pub fn new(device: &wgpu::Device, variant: KernelVariant) -> Self {
        let plan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("window_plan"),
            entries: &[
                storage(0, true),
                storage(1, true),
                uniform(2, STEP_SLOT),
                storage(3, false),
                storage(4, false),
                storage(5, true),
                uniform(6, None),
                storage(7, false),
            ],
        });
        let rk4_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_step"),
            entries: &[
                storage(0, true),
                storage(1, false),
                storage(2, true),
                storage(3, true),
                uniform(4, STEP_SLOT),
                uniform(5, None),
            ],
        });
        let window_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_window"),
            entries: &[
                storage(0, true),
                storage(1, false),
                uniform(5, None),
                uniform(6, Some(PLAN_BYTES)),
            ],
        });
        let contact_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ball_contact"),
            entries: &contact_entries(storage(9, true)),
        });
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("spawn_scan"),
            entries: &[storage(0, false), storage(1, false), uniform(2, None)],
        });
        let kernel =
            |layout, entry, source| pipeline(device, layout, &module(device, entry, source), entry);
        Self {
            variant,
            rk4: kernel(&rk4_layout, "rk4_step", sim::RK4_STEP),
            windows: Default::default(),
            window_layout,
            window_module: module(device, "rk4_window", variant.rk4_window_source()),
            count: kernel(
                &contact_layout,
                "ball_contact_count",
                sim::BALL_CONTACT_COUNT,
            ),
            scatter: kernel(
                &contact_layout,
                "ball_contact_scatter",
                sim::BALL_CONTACT_SCATTER,
            ),
            scan: kernel(&scan_layout, "spawn_scan", sim::SPAWN_SCAN),
            window_plan: kernel(&plan_layout, "window_plan", sim::WINDOW_PLAN),
            rigid: Default::default(),
            cull: OnceLock::new(),
            plan_layout,
            rk4_layout,
            contact_layout,
            scan_layout,
        }
    }

    /// The rigid kernels with rotation on or off, compiled the first time they are
    /// asked for. Errors surface through the caller's error scope.
    pub fn rigid(&self, device: &wgpu::Device, rotation: bool) -> &RigidKernels {
        self.rigid[usize::from(rotation)]
            .get_or_init(|| RigidKernels::new(device, rotation, self.variant))
    }

    /// The reach grid's passes and `rk4_step_culled`, compiled the first time they are asked for.
    /// Errors surface through the caller's error scope.
    pub fn cull(&self, device: &wgpu::Device) -> &CullKernels {
        self.cull.get_or_init(|| CullKernels::new(device))
    }

    /// The `rk4_window` pipeline for a window of `unrolled` bombs (`None`: any count),
    /// compiled the first time it is asked for. Errors surface through the caller's
    /// error scope.
    pub fn rk4_window(
        &self,
        device: &wgpu::Device,
        unrolled: Option<usize>,
    ) -> &wgpu::ComputePipeline {
        let w = WindowPipelines {
            cache: &self.windows,
            layout: &self.window_layout,
            module: &self.window_module,
            entry: "rk4_window",
        };
        w.get(device, unrolled)
    }
}
