//! Everything a [`super::GpuSimulation`] keeps on the device: the fragment chunks, the
//! buffers they share (bombs, their count, step parameters, plans, the ball) and the
//! GPU planner's bind group.

use wgpu::util::DeviceExt;

use exploder_sim::Simulation;

use super::cull::{CullBuffers, CullInputs, cull_params};
use super::limits::SimLimits;
use super::options::GpuOptions;
use super::window::WindowPlanner;
use crate::chunk::{FragmentChunk, RigidShared, Shared, upload_chunks};
use crate::collider::{ColliderShared, DeviceCollider};
use crate::kernels::Kernels;
use crate::layout::{
    BOMB_BYTES, BallParams, Control, CullParams, PhysicsParams, cull_margin, spawn_strengths,
};
use crate::plan::PLAN_BYTES;
use exploder_sim::fragments::BodyBlock;

/// `StepPlan` slots of the plan buffer: `rk4_window` dispatches per submission at most.
pub(super) const PLAN_SLOTS: usize = 8;

/// The simulation's device buffers and bind groups.
#[derive(Debug)]
pub(super) struct SimBuffers {
    /// The fragment chunks, in fragment order.
    pub chunks: Vec<FragmentChunk>,
    /// Given bombs, then spawned ones (`struct Bomb` of `shaders/shared/bomb.wesl`).
    pub bombs: wgpu::Buffer,
    /// The bomb count ([`Control`]), which the contact pass raises on the GPU.
    pub control: wgpu::Buffer,
    /// One [`crate::layout::StepParams`] slot per single step of a submission.
    pub params: wgpu::Buffer,
    /// [`PLAN_SLOTS`] host-made `StepPlan` slots of `rk4_window`.
    pub plans: wgpu::Buffer,
    /// `window_plan`'s bind group (its plan and indirect arguments), when
    /// [`SimLimits::gpu_plans`]: then the steps whose bombs only the GPU knows get a
    /// GPU-made plan too.
    pub window_bind: Option<wgpu::BindGroup>,
    /// Indirect arguments that `window_plan` writes: per chunk, `rk4_window`,
    /// `rk4_step`, then `rk4_step_culled` (or their rigid twins).
    pub window_args: wgpu::Buffer,
    /// The reach grid of culled ball steps (issue 12).
    pub cull: CullBuffers,
    /// The colliders (docs/model.md §8), in scene order.
    pub colliders: Vec<DeviceCollider>,
    /// One `ColliderParams` slot per single step of a submission and collider.
    pub collider_params: wgpu::Buffer,
}

/// The buffers every chunk binds, before the chunks exist.
struct Common {
    bombs: wgpu::Buffer,
    control: wgpu::Buffer,
    params: wgpu::Buffer,
    plans: wgpu::Buffer,
    /// The one `StepPlan` that `window_plan` writes (storage there, uniform in
    /// `rk4_window`).
    gpu_plan: wgpu::Buffer,
    /// The ball's parameters (zeros without a ball).
    ball: wgpu::Buffer,
}

impl SimBuffers {
    /// Creates every buffer at the sizes of `limits`, uploads `sim` and binds it to
    /// `kernels`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        kernels: &Kernels,
        limits: &SimLimits,
        sim: &Simulation,
        opts: &GpuOptions,
    ) -> SimBuffers {
        let common = Common::new(device, queue, limits, sim);
        let frags = &sim.fragments;
        // With rotation the contact kernels compute `l` from the turning normal.
        let strengths = match sim.ball() {
            Some(b) if !frags.rotates() => spawn_strengths(frags, b),
            _ => Vec::new(),
        };
        let rigid = RigidBuffers::new(device, sim);
        let rigid_shared = rigid.as_ref().map(|r| RigidShared {
            kernels: kernels.rigid(device, frags.rotates()),
            physics_window: &r.physics_window,
            physics_step: &r.physics_step,
            unit_body: &r.unit_body,
        });
        let shared = Shared {
            kernels,
            bombs: &common.bombs,
            control: &common.control,
            params: &common.params,
            plans: &common.plans,
            gpu_plan: &common.gpu_plan,
            fused: limits.max_fused_steps > 0,
            ball: &common.ball,
            strengths: &strengths,
            rigid: rigid_shared,
        };
        let chunks = upload_chunks(device, &shared, frags, &limits.chunks);
        let inputs = CullInputs {
            device,
            kernels,
            bombs: &common.bombs,
            params: &common.params,
            chunks: &chunks,
            rigid: shared.rigid.as_ref(),
        };
        let cull = CullBuffers::new(&inputs, grid_params(device, limits, sim, opts));
        let planner = WindowPlanner {
            device,
            kernels,
            bombs: &common.bombs,
            control: &common.control,
            params: &common.params,
            gpu_plan: &common.gpu_plan,
            cull: &cull,
        };
        // The rigid kernels take one fragment lane per thread.
        let four_lanes = kernels.variant.four_lanes && rigid.is_none();
        let (window_bind, window_args) =
            planner.build(&chunks, limits.max_dim, limits.gpu_plans, four_lanes);
        let (colliders, collider_params) =
            upload_colliders(device, kernels, limits, sim, &common, &chunks);
        // The bind groups keep the GPU plan and the ball alive.
        let Common {
            bombs,
            control,
            params,
            plans,
            ..
        } = common;
        SimBuffers {
            chunks,
            bombs,
            control,
            params,
            plans,
            window_bind,
            window_args,
            cull,
            colliders,
            collider_params,
        }
    }
}

/// Each collider's BVH, hit flags and bind groups over `chunks`, and the buffer of
/// their per-step parameter slots.
fn upload_colliders(
    device: &wgpu::Device,
    kernels: &Kernels,
    limits: &SimLimits,
    sim: &Simulation,
    common: &Common,
    chunks: &[FragmentChunk],
) -> (Vec<DeviceCollider>, wgpu::Buffer) {
    let states = sim.colliders();
    let slots = u64::from(limits.steps_per_submit) * states.len().max(1) as u64;
    let params = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("collider params"),
        size: limits.collider_stride * slots,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    if states.is_empty() {
        return (Vec::new(), params);
    }
    let shared = ColliderShared {
        kernels: kernels.collider(device, sim.fragments.rotates()),
        scan_layout: &kernels.scan_layout,
        bombs: &common.bombs,
        control: &common.control,
        params: &params,
    };
    let colliders = states
        .iter()
        .map(|s| DeviceCollider::new(device, &shared, &sim.fragments, chunks, s))
        .collect();
    (colliders, params)
}

/// The reach grid's sizes and choices for `sim` (culling needs the GPU's plans).
fn grid_params(
    device: &wgpu::Device,
    limits: &SimLimits,
    sim: &Simulation,
    opts: &GpuOptions,
) -> CullParams {
    let cull_on = opts.cull && sim.cull() && limits.gpu_plans;
    let min_bombs = if cull_on {
        opts.cull_min_bombs.max(1)
    } else {
        u32::MAX
    };
    let margin = opts
        .cull_margin
        .unwrap_or_else(|| cull_margin(&sim.fragments));
    cull_params(
        limits.bomb_capacity,
        device.limits().max_storage_buffer_binding_size,
        margin,
        min_bombs,
        opts.cull_wide as f32,
        opts.cull_entries_per_bomb.into(),
    )
}

impl Common {
    fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        limits: &SimLimits,
        sim: &Simulation,
    ) -> Common {
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let bombs_now = sim.bombs();
        let bombs = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("bombs"),
            size: limits.bomb_capacity * BOMB_BYTES,
            usage: storage,
            mapped_at_creation: false,
        });
        queue.write_buffer(&bombs, 0, bytemuck::cast_slice(bombs_now));
        let control = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("control"),
            contents: bytemuck::bytes_of(&Control {
                bomb_count: bombs_now.len() as u32,
                pad: [0; 3],
            }),
            usage: storage,
        });
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("step params"),
            size: limits.param_stride * u64::from(limits.steps_per_submit),
            usage: uniform,
            mapped_at_creation: false,
        });
        let plans = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("step plans"),
            size: limits.plan_stride * PLAN_SLOTS as u64,
            usage: uniform,
            mapped_at_creation: false,
        });
        let gpu_plan = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gpu step plan"),
            size: PLAN_BYTES,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::UNIFORM,
            mapped_at_creation: false,
        });
        let ball_params = sim.ball().map(BallParams::of).unwrap_or_default();
        let ball = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("ball"),
            contents: bytemuck::bytes_of(&ball_params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        Common {
            bombs,
            control,
            params,
            plans,
            gpu_plan,
            ball,
        }
    }
}

/// The uniforms and the unit body block of the rigid kernels (any §5 extension on).
struct RigidBuffers {
    /// `PhysicsParams` for `rigid_window` over host plans (ground contact in it).
    physics_window: wgpu::Buffer,
    /// `PhysicsParams` for every other rigid kernel.
    physics_step: wgpu::Buffer,
    /// One `BodyBlock` of `s = 1`, for scenes that store no body blocks.
    unit_body: wgpu::Buffer,
}

impl RigidBuffers {
    /// `None` in paper mode, which takes the paper's kernels.
    fn new(device: &wgpu::Device, sim: &Simulation) -> Option<RigidBuffers> {
        let physics = sim.physics();
        if physics.is_paper() {
            return None;
        }
        let params = |label, window_ground| {
            let p = PhysicsParams::of(physics, sim.step_size(), window_ground);
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::bytes_of(&p),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        };
        let unit = BodyBlock {
            s: [1.0; 8],
            ..BodyBlock::default()
        };
        Some(RigidBuffers {
            physics_window: params("physics (fused)", true),
            physics_step: params("physics", false),
            unit_body: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("unit body"),
                contents: bytemuck::bytes_of(&unit),
                usage: wgpu::BufferUsages::STORAGE,
            }),
        })
    }
}
