//! The compute pipelines and their bind group layouts, the layouts built from the
//! kernels' reflected binding tables ([`crate::bindings`]).

use std::sync::OnceLock;

use crate::bindings::Layout;
use crate::plan::UNROLLED_MAX;
use exploder_shaders::{Kernel, sim};

mod collider;
mod cull;
mod rigid;

pub use crate::variant::{KernelVariant, RK4Variant};
pub use collider::ColliderKernels;
pub use cull::CullKernels;
pub use rigid::{RigidKernels, RotatedContact};

/// A shader module of `kernel`'s linked WGSL, labelled with its artifact.
fn module(device: &wgpu::Device, kernel: &Kernel) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(kernel.artifact),
        source: wgpu::ShaderSource::Wgsl(kernel.wgsl.into()),
    })
}

/// `kernel`'s pipeline under `layout` (made for it, alone or with others).
fn pipeline(device: &wgpu::Device, layout: &Layout, kernel: Kernel) -> wgpu::ComputePipeline {
    pipeline_with(device, layout, &module(device, &kernel), &kernel, &[])
}

/// `kernel` alone: its own layout and pipeline.
pub(crate) fn alone(device: &wgpu::Device, kernel: Kernel) -> (Layout, wgpu::ComputePipeline) {
    let layout = Layout::new(device, kernel.artifact, &[kernel]);
    let p = pipeline(device, &layout, kernel);
    (layout, p)
}

/// `kernel`'s pipeline from `module` (its WGSL) with pipeline constants, labelled with
/// its artifact.
fn pipeline_with(
    device: &wgpu::Device,
    layout: &Layout,
    module: &wgpu::ShaderModule,
    kernel: &Kernel,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    debug_assert!(layout.serves(kernel), "{}", kernel.artifact);
    let label = Some(kernel.artifact);
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label,
        bind_group_layouts: &[Some(&layout.layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label,
        layout: Some(&pl),
        module,
        entry_point: Some(kernel.entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    })
}

/// A windowed kernel (`rk4_window`, `rigid_window`): its layout, and its pipelines, one
/// per unrolled bomb count (`BOMBS`) and one for any count (`DYNAMIC_COUNT`), each
/// compiled the first time it is asked for.
#[derive(Debug)]
pub struct WindowKernel {
    /// The bind group layout.
    pub layout: Layout,
    kernel: Kernel,
    module: wgpu::ShaderModule,
    /// Index `n ≤ UNROLLED_MAX` is specialised to `n` bombs, the last one reads the
    /// count from the plan.
    cache: [OnceLock<wgpu::ComputePipeline>; UNROLLED_MAX + 2],
}

impl WindowKernel {
    fn new(device: &wgpu::Device, kernel: Kernel) -> Self {
        WindowKernel {
            layout: Layout::new(device, kernel.entry, &[kernel]),
            module: module(device, &kernel),
            kernel,
            cache: Default::default(),
        }
    }

    /// The pipeline for a window of `unrolled` bombs (`None`: any count), compiled the
    /// first time it is asked for. Errors surface through the caller's error scope.
    pub fn pipeline(
        &self,
        device: &wgpu::Device,
        unrolled: Option<usize>,
    ) -> &wgpu::ComputePipeline {
        let slot = unrolled.map_or(UNROLLED_MAX + 1, |n| n.min(UNROLLED_MAX));
        self.cache[slot].get_or_init(|| {
            let (count, dynamic) = match unrolled {
                Some(n) => (n.min(UNROLLED_MAX) as f64, 0.0),
                None => (0.0, 1.0),
            };
            let constants = [("BOMBS", count), ("DYNAMIC_COUNT", dynamic)];
            pipeline_with(device, &self.layout, &self.module, &self.kernel, &constants)
        })
    }
}

/// All pipelines of the simulation.
#[derive(Debug)]
pub struct Kernels {
    /// The driver-specific variant these kernels were linked as.
    pub variant: KernelVariant,
    /// Layout of `rk4_step`'s bind group.
    pub rk4_layout: Layout,
    /// `rk4_step`.
    pub rk4: wgpu::ComputePipeline,
    /// `rk4_window` (several steps per dispatch over a window of bombs).
    pub window: WindowKernel,
    /// Layout of the contact kernels (both bind one group per chunk).
    pub contact_layout: Layout,
    /// `ball_contact_count`.
    pub count: wgpu::ComputePipeline,
    /// `ball_contact_scatter`.
    pub scatter: wgpu::ComputePipeline,
    /// Layout of `spawn_scan`.
    pub scan_layout: Layout,
    /// `spawn_scan`.
    pub scan: wgpu::ComputePipeline,
    /// Layout of `window_plan`.
    pub plan_layout: Layout,
    /// `window_plan`.
    pub window_plan: wgpu::ComputePipeline,
    /// The culled ball step (issue 12), compiled on first use.
    cull: OnceLock<CullKernels>,
    /// The rigid kernels (docs/model.md §5) without and with rotation, compiled on first use.
    rigid: [OnceLock<RigidKernels>; 2],
    /// The collider contact kernels without and with rotation, compiled on first use.
    collider: [OnceLock<ColliderKernels>; 2],
}

impl Kernels {
    /// Compiles every kernel, `rk4_window` as `variant`. Errors surface through the
    /// caller's error scope.
    pub fn new(device: &wgpu::Device, variant: KernelVariant) -> Self {
        let (rk4_layout, rk4) = alone(device, sim::RK4_STEP);
        let (plan_layout, window_plan) = alone(device, sim::WINDOW_PLAN);
        let (scan_layout, scan) = alone(device, sim::SPAWN_SCAN);
        let (count, scatter) = (sim::BALL_CONTACT_COUNT, sim::BALL_CONTACT_SCATTER);
        let contact_layout = Layout::new(device, "ball_contact", &[count, scatter]);
        Self {
            variant,
            rk4,
            window: WindowKernel::new(device, variant.rk4_window()),
            count: pipeline(device, &contact_layout, count),
            scatter: pipeline(device, &contact_layout, scatter),
            scan,
            window_plan,
            rigid: Default::default(),
            collider: Default::default(),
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

    /// The collider contact kernels with rotation on or off, compiled the first time
    /// they are asked for. Errors surface through the caller's error scope.
    pub fn collider(&self, device: &wgpu::Device, rotation: bool) -> &ColliderKernels {
        self.collider[usize::from(rotation)].get_or_init(|| ColliderKernels::new(device, rotation))
    }

    /// The reach grid's passes and `rk4_step_culled`, compiled the first time they are asked for.
    /// Errors surface through the caller's error scope.
    pub fn cull(&self, device: &wgpu::Device) -> &CullKernels {
        self.cull.get_or_init(|| CullKernels::new(device))
    }
}
