//! The compute pipelines and their bind group layouts.

use wgpu::{BindGroupLayoutEntry, BindingType, BufferBindingType, ShaderStages};

use crate::layout::StepParams;
use crate::plan::{PLAN_BYTES, UNROLLED_MAX};
use std::sync::OnceLock;

/// `shaders/step_params.wgsl`: `StepParams`, `Control`, `ChunkInfo`, prepended to every
/// simulation kernel.
pub const STEP_PARAMS_WGSL: &str = include_str!("../../../shaders/step_params.wgsl");
/// `shaders/bomb.wgsl`: `struct Bomb`, prepended to every kernel that reads bombs.
pub const BOMB_WGSL: &str = include_str!("../../../shaders/bomb.wgsl");
/// `shaders/accel.wgsl`: shared by the kernels that evaluate bombs.
pub const ACCEL_WGSL: &str = include_str!("../../../shaders/accel.wgsl");
/// `shaders/rk4_step.wgsl` (without the prepended files).
pub const RK4_STEP_WGSL: &str = include_str!("../../../shaders/rk4_step.wgsl");
/// `shaders/ball_contact.wgsl` (without the prepended files).
pub const BALL_CONTACT_WGSL: &str = include_str!("../../../shaders/ball_contact.wgsl");
/// `shaders/spawn_scan.wgsl` (without the prepended file).
pub const SPAWN_SCAN_WGSL: &str = include_str!("../../../shaders/spawn_scan.wgsl");
/// `shaders/plan.wgsl`: `struct StepPlan`, prepended to the kernels that use plans.
pub const PLAN_WGSL: &str = include_str!("../../../shaders/plan.wgsl");
/// `shaders/window_sum.wgsl`: a dynamic window's sums, appended to the RK4 module.
pub const WINDOW_SUM_WGSL: &str = include_str!("../../../shaders/window_sum.wgsl");
/// `shaders/window_sum_subgroup.wgsl`: the same sums with subgroup broadcasts, for
/// software adapters (see [`RK4Variant`]).
pub const WINDOW_SUM_SUBGROUP_WGSL: &str =
    include_str!("../../../shaders/window_sum_subgroup.wgsl");
/// `shaders/window_plan.wgsl` (without the prepended files).
pub const WINDOW_PLAN_WGSL: &str = include_str!("../../../shaders/window_plan.wgsl");

/// How the RK4 module sums a dynamic window (`rk4_steps` over a plan whose bomb count
/// is read at run time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RK4Variant {
    /// One uniform read per bomb field (window_sum.wgsl): one load for all lanes on a
    /// GPU.
    Plain,
    /// Each lane of 8 reads one bomb and the others take it by `subgroupBroadcast`
    /// (window_sum_subgroup.wgsl): lavapipe reads a uniform inside a loop lane by lane,
    /// so this cuts those reads 8-fold. Needs `Features::SUBGROUP` and subgroups of at
    /// least 8 lanes.
    Subgroup,
}

/// The full source of the RK4 kernel module (step_params.wgsl, bomb.wgsl, accel.wgsl
/// and plan.wgsl prepended, the window sums of `variant` appended).
pub fn rk4_source(variant: RK4Variant) -> String {
    // naga 30 takes subgroup builtins without `enable subgroups;` (it rejects the
    // directive) and checks the device feature instead.
    let sums = match variant {
        RK4Variant::Plain => WINDOW_SUM_WGSL,
        RK4Variant::Subgroup => WINDOW_SUM_SUBGROUP_WGSL,
    };
    format!("{STEP_PARAMS_WGSL}\n{BOMB_WGSL}\n{ACCEL_WGSL}\n{PLAN_WGSL}\n{RK4_STEP_WGSL}\n{sums}")
}

/// The full source of the GPU planner (step_params.wgsl, bomb.wgsl and plan.wgsl
/// prepended).
pub fn window_plan_source() -> String {
    format!("{STEP_PARAMS_WGSL}\n{BOMB_WGSL}\n{PLAN_WGSL}\n{WINDOW_PLAN_WGSL}")
}

/// The full source of the contact kernel module (step_params.wgsl and bomb.wgsl
/// prepended).
pub fn contact_source() -> String {
    format!("{STEP_PARAMS_WGSL}\n{BOMB_WGSL}\n{BALL_CONTACT_WGSL}")
}

/// The full source of the spawn scan (step_params.wgsl prepended).
pub fn spawn_scan_source() -> String {
    format!("{STEP_PARAMS_WGSL}\n{SPAWN_SCAN_WGSL}")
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
    /// How the RK4 module sums dynamic windows.
    pub variant: RK4Variant,
    /// Whether `rk4_steps` takes four fragment lanes per thread (WGSL `FOUR_LANES`; see
    /// `FragmentChunk::steps_groups`) rather than one.
    pub four_lanes: bool,
    /// Layout of `rk4_step`'s bind group: rest, state, bombs, control, step, chunk.
    pub rk4_layout: wgpu::BindGroupLayout,
    /// `rk4_step`.
    pub rk4: wgpu::ComputePipeline,
    /// Layout of `rk4_steps`'s bind group: rest, state, chunk, plan.
    pub steps_layout: wgpu::BindGroupLayout,
    /// `rk4_steps` (several steps per dispatch over a window of bombs), compiled on
    /// first use: index `n ≤ UNROLLED_MAX` is specialised to `n` bombs, the last one
    /// reads the count from the plan.
    steps: [OnceLock<wgpu::ComputePipeline>; UNROLLED_MAX + 2],
    rk4_module: wgpu::ShaderModule,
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
    /// Layout of `plan_window`: bombs, control, step, plan, args, dims.
    pub window_layout: wgpu::BindGroupLayout,
    /// `plan_window`.
    pub window: wgpu::ComputePipeline,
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
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    })
}

impl Kernels {
    /// Compiles every kernel, the RK4 module as `variant`, `rk4_steps` with four lanes
    /// per thread or one. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device, variant: RK4Variant, four_lanes: bool) -> Self {
        let rk4_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rk4_step.wgsl"),
            source: wgpu::ShaderSource::Wgsl(rk4_source(variant).into()),
        });
        let contact_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ball_contact.wgsl"),
            source: wgpu::ShaderSource::Wgsl(contact_source().into()),
        });
        let scan_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("spawn_scan.wgsl"),
            source: wgpu::ShaderSource::Wgsl(spawn_scan_source().into()),
        });
        let window_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("window_plan.wgsl"),
            source: wgpu::ShaderSource::Wgsl(window_plan_source().into()),
        });
        let window_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("window_plan"),
            entries: &[
                storage(0, true),
                storage(1, true),
                uniform(2, STEP_SLOT),
                storage(3, false),
                storage(4, false),
                storage(5, true),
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
        let steps_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_steps"),
            entries: &[
                storage(0, true),
                storage(1, false),
                uniform(5, None),
                uniform(6, Some(PLAN_BYTES)),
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
                uniform(6, STEP_SLOT),
                uniform(7, None),
                uniform(8, None),
                storage(9, true),
            ],
        });
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("spawn_scan"),
            entries: &[storage(0, false), storage(1, false), uniform(2, None)],
        });
        Self {
            variant,
            four_lanes,
            rk4: pipeline(device, &rk4_layout, &rk4_module, "rk4_step"),
            steps: Default::default(),
            steps_layout,
            count: pipeline(device, &contact_layout, &contact_module, "count_contacts"),
            scatter: pipeline(device, &contact_layout, &contact_module, "scatter_contacts"),
            scan: pipeline(device, &scan_layout, &scan_module, "scan_groups"),
            window: pipeline(device, &window_layout, &window_module, "plan_window"),
            window_layout,
            rk4_module,
            rk4_layout,
            contact_layout,
            scan_layout,
        }
    }

    /// The `rk4_steps` pipeline for a window of `unrolled` bombs (`None`: any count),
    /// compiled the first time it is asked for. Errors surface through the caller's
    /// error scope.
    pub fn steps(&self, device: &wgpu::Device, unrolled: Option<usize>) -> &wgpu::ComputePipeline {
        let slot = unrolled.map_or(UNROLLED_MAX + 1, |n| n.min(UNROLLED_MAX));
        self.steps[slot].get_or_init(|| {
            let (count, dynamic) = match unrolled {
                Some(n) => (n.min(UNROLLED_MAX) as f64, 0.0),
                None => (0.0, 1.0),
            };
            pipeline_with(
                device,
                &self.steps_layout,
                &self.rk4_module,
                "rk4_steps",
                &[
                    ("BOMBS", count),
                    ("DYNAMIC_COUNT", dynamic),
                    ("FOUR_LANES", f64::from(u8::from(self.four_lanes))),
                ],
            )
        })
    }
}
