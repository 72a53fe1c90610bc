//! The simulation on the GPU: fragments, bombs and the ball stay on the device; a
//! batch of steps is recorded in one submission and nothing is read back unless asked.

use std::sync::Arc;

use wgpu::util::DeviceExt;

use exploder_sim::fragments::Fragments;
use exploder_sim::{Ball, Bomb, Simulation};

use crate::chunk::{FragmentChunk, Shared, max_blocks_per_chunk, plan_chunks};
use crate::context::{ErrorSink, GpuContext, scoped};
use crate::error::GpuError;
use crate::kernels::Kernels;
use crate::layout::{BOMB_BYTES, BallParams, Control, LANES, StepParams, spawn_strengths};
use crate::plan::{PLAN_BYTES, PLAN_MAX_STEPS};
use crate::variant::{KernelVariant, RK4Variant};

mod download;
mod submit;
mod window;

use submit::{Dispatch, PLAN_SLOTS};
use window::WindowPlanner;

/// Knobs of [`GpuSimulation::with_options`]; the defaults suit every scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuOptions {
    /// Caps the bytes of one fragment binding below the device's limit, to force
    /// chunking (tests). `None`: the device's `max_storage_buffer_binding_size`.
    pub max_binding_bytes: Option<u64>,
    /// Caps how many spawned bombs the bomb buffer holds (tests of
    /// [`GpuError::SpawnCapacity`]). `None`: one per fragment that can still be hit,
    /// which can never overflow, as long as it fits one binding.
    pub max_spawned_bombs: Option<u64>,
    /// Caps workgroups per dispatch dimension below the device's
    /// `max_compute_workgroups_per_dimension`, to force 2D dispatches (tests).
    pub max_workgroups_per_dimension: Option<u32>,
    /// Steps recorded per submission at most (each needs one 256-byte uniform slot).
    pub steps_per_submit: u32,
    /// Fragment-steps per submission at most, so one submission stays short (well under
    /// a second on software drivers): large scenes get fewer steps per submission.
    /// Steps of `rk4_window` count [`FUSED_STEP_COST`] each.
    pub fragment_steps_per_submit: u64,
    /// Steps one `rk4_window` dispatch may take while the host knows every bomb (at most
    /// [`PLAN_MAX_STEPS`]); 0 runs every step with the one-step kernel `rk4_step`.
    pub max_fused_steps: u32,
    /// Sums dynamic windows with subgroup broadcasts where
    /// [`GpuContext::subgroup_window`] says so ([`RK4Variant::Subgroup`]); `false`
    /// always uses [`RK4Variant::Plain`] (tests compare the two).
    pub subgroup_window: bool,
    /// Whether `rk4_window` takes four fragment lanes per thread (one vec4 load per
    /// block row for four fragments) or one. `None`: four on software adapters, where
    /// every load is a loop over the SIMD lanes, one on GPUs, where it keeps fewer
    /// registers live.
    pub four_lanes: Option<bool>,
}

impl Default for GpuOptions {
    fn default() -> Self {
        Self {
            max_binding_bytes: None,
            max_spawned_bombs: None,
            max_workgroups_per_dimension: None,
            steps_per_submit: 256,
            fragment_steps_per_submit: 1 << 25,
            max_fused_steps: PLAN_MAX_STEPS,
            subgroup_window: true,
            four_lanes: None,
        }
    }
}

/// A [`Simulation`] living on a wgpu device. Computes the same steps as the CPU
/// (SPEC §2–4) with the same operations in the same order; results agree to float
/// rounding (GPU `sqrt`, `/` and `pow` are not correctly rounded).
#[derive(Debug)]
pub struct GpuSimulation {
    device: wgpu::Device,
    queue: wgpu::Queue,
    errors: Arc<ErrorSink>,
    kernels: Arc<Kernels>,
    chunks: Vec<FragmentChunk>,
    bombs: wgpu::Buffer,
    control: wgpu::Buffer,
    params: wgpu::Buffer,
    param_stride: u64,
    plans: wgpu::Buffer,
    plan_stride: u64,
    /// `window_plan`'s bind group (its plan and indirect arguments), when the device
    /// can dispatch indirectly: then the steps whose bombs only the GPU knows get a
    /// GPU-made plan too.
    window_bind: Option<wgpu::BindGroup>,
    /// Indirect arguments that `window_plan` writes: per chunk, `rk4_window` then `rk4_step`.
    window_args: wgpu::Buffer,
    max_fused_steps: u32,
    /// Every bomb on the device, while the host knows them: from the upload until the
    /// first contact pass (which may spawn bombs on the GPU). Enables `rk4_window`.
    host_bombs: Option<Vec<Bomb>>,
    steps_per_submit: u32,
    /// Steps per submission while `rk4_window` can run (it is cheaper per step).
    fused_steps_per_submit: u32,
    max_dim: u32,
    ball: Option<Ball>,
    step_size: f32,
    steps: u64,
    fragments: usize,
    given_bombs: usize,
    bomb_capacity: u64,
    /// True when the capacity is below "one bomb per hittable fragment": then every
    /// batch ends with a 16-byte readback of the count to catch an overflow.
    bounded: bool,
    /// wgpu's GL backend holds its context lock while it waits for the GPU and panics
    /// any other thread kept waiting over 6 s: there, each batch is waited for alone.
    wait_each_batch: bool,
}

/// What one step of `rk4_window` costs against one of `rk4_step`, as a fraction
/// (numerator, denominator): about a tenth on lavapipe, where state traffic dominates
/// the one-step kernel, so a submission may hold 8 times as many fused steps.
pub const FUSED_STEP_COST: (u64, u64) = (1, 8);

/// Fragments that the ball can still hit (padding lanes count as hit).
fn hittable(frags: &Fragments) -> u64 {
    frags.hit.iter().map(|h| u64::from(h.count_zeros())).sum()
}

impl GpuSimulation {
    /// Uploads `sim` (at whatever time it is) to the device of `ctx`.
    pub fn new(ctx: &GpuContext, sim: &Simulation) -> Result<Self, GpuError> {
        Self::with_options(ctx, sim, GpuOptions::default())
    }

    /// [`GpuSimulation::new`] with explicit [`GpuOptions`].
    pub fn with_options(
        ctx: &GpuContext,
        sim: &Simulation,
        opts: GpuOptions,
    ) -> Result<Self, GpuError> {
        let device = ctx.device.clone();
        let limits = device.limits();
        if limits.max_storage_buffers_per_shader_stage < 7 {
            return Err(GpuError::Limits(format!(
                "the kernels bind 7 storage buffers, the device allows {}",
                limits.max_storage_buffers_per_shader_stage
            )));
        }
        let device_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let binding = opts
            .max_binding_bytes
            .map_or(device_binding, |m| m.min(device_binding));
        let max_blocks = max_blocks_per_chunk(binding);
        let frags = &sim.fragments;
        if max_blocks == 0 && !frags.rest.is_empty() {
            return Err(GpuError::Limits(format!(
                "a storage binding of {binding} bytes holds no fragment block"
            )));
        }

        let bombs_now = sim.bombs();
        let needed = bombs_now.len() as u64
            + if sim.ball().is_some() {
                hittable(frags)
            } else {
                0
            };
        let spawn_cap = opts
            .max_spawned_bombs
            .map_or(u64::MAX, |m| bombs_now.len() as u64 + m);
        let bomb_capacity = needed
            .min(device_binding / BOMB_BYTES)
            .min(spawn_cap)
            .max(1);
        if (bombs_now.len() as u64) > bomb_capacity {
            return Err(GpuError::SpawnCapacity {
                needed: bombs_now.len() as u64,
                max: bomb_capacity,
            });
        }
        // A device whose uniform bindings cannot hold a plan runs every step on
        // `rk4_step` (wgpu's defaults allow 64 KiB; some GLES devices only 16 KiB).
        let max_fused_steps = if limits.max_uniform_buffer_binding_size >= PLAN_BYTES {
            opts.max_fused_steps.min(PLAN_MAX_STEPS)
        } else {
            0
        };
        let variant = KernelVariant::choose(
            ctx.summary.is_software(),
            ctx.subgroup_window(),
            opts.subgroup_window,
            opts.four_lanes,
        );
        let kernels = ctx.kernels(variant)?;
        let align = u64::from(limits.min_uniform_buffer_offset_alignment);
        let param_stride = (size_of::<StepParams>() as u64).next_multiple_of(align);
        let plan_stride = PLAN_BYTES.next_multiple_of(align);
        let by_work =
            opts.fragment_steps_per_submit / (frags.rest.len() as u64 * u64::from(LANES)).max(1);
        let steps_per_submit = (by_work.min(u64::from(opts.steps_per_submit)) as u32).max(1);
        let fused_steps_per_submit = ((by_work * FUSED_STEP_COST.1 / FUSED_STEP_COST.0)
            .min(u64::from(opts.steps_per_submit)) as u32)
            .max(1);

        let max_dim = opts
            .max_workgroups_per_dimension
            .map_or(limits.max_compute_workgroups_per_dimension, |m| {
                m.min(limits.max_compute_workgroups_per_dimension)
            });
        let built = scoped(&device, &ctx.errors, || {
            let storage = wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST;
            let bombs = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("bombs"),
                size: bomb_capacity * BOMB_BYTES,
                usage: storage,
                mapped_at_creation: false,
            });
            ctx.queue
                .write_buffer(&bombs, 0, bytemuck::cast_slice(bombs_now));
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
                size: param_stride * u64::from(steps_per_submit),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let plans = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("step plans"),
                size: plan_stride * PLAN_SLOTS as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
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
            let strengths = sim
                .ball()
                .map(|b| spawn_strengths(frags, b))
                .unwrap_or_default();
            let shared = Shared {
                kernels: &kernels,
                bombs: &bombs,
                control: &control,
                params: &params,
                plans: &plans,
                gpu_plan: &gpu_plan,
                fused: max_fused_steps > 0,
                ball: &ball,
                strengths: &strengths,
            };
            let lanes = LANES as usize;
            let chunks: Vec<FragmentChunk> = plan_chunks(frags.rest.len() as u64, max_blocks)
                .into_iter()
                .map(|(first, blocks)| {
                    let (first, blocks) = (first as usize, blocks as usize);
                    let range = first..first + blocks;
                    let first_fragment = first * lanes;
                    let real = frags
                        .len()
                        .saturating_sub(first_fragment)
                        .min(blocks * lanes);
                    FragmentChunk::new(
                        &device,
                        &shared,
                        &frags.rest[range.clone()],
                        &frags.state[range.clone()],
                        &frags.hit[range],
                        first_fragment as u32,
                        real as u32,
                    )
                })
                .collect();
            let indirect = ctx
                .adapter
                .get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::INDIRECT_EXECUTION);
            let planner = WindowPlanner {
                device: &device,
                kernels: &kernels,
                bombs: &bombs,
                control: &control,
                params: &params,
                gpu_plan: &gpu_plan,
            };
            let (window_bind, window_args) =
                planner.build(&chunks, max_dim, indirect && max_fused_steps > 0);
            (
                kernels,
                chunks,
                bombs,
                control,
                params,
                plans,
                window_bind,
                window_args,
            )
        })?;
        let (kernels, chunks, bombs, control, params, plans, window_bind, window_args) = built;
        Ok(Self {
            device,
            queue: ctx.queue.clone(),
            errors: ctx.errors.clone(),
            kernels,
            chunks,
            bombs,
            control,
            params,
            param_stride,
            plans,
            plan_stride,
            window_bind,
            window_args,
            max_fused_steps,
            host_bombs: Some(bombs_now.to_vec()),
            steps_per_submit,
            fused_steps_per_submit,
            max_dim,
            ball: sim.ball().copied(),
            step_size: sim.step_size(),
            steps: sim.steps(),
            fragments: frags.len(),
            given_bombs: sim.given_bombs().len(),
            bomb_capacity,
            bounded: bomb_capacity < needed,
            wait_each_batch: ctx.adapter.get_info().backend == wgpu::Backend::Gl,
        })
    }

    /// How the RK4 module sums dynamic windows on this device.
    pub fn rk4_variant(&self) -> RK4Variant {
        self.kernels.variant.sums
    }

    /// Whether `rk4_window` takes four fragment lanes per thread.
    pub fn four_lanes(&self) -> bool {
        self.kernels.variant.four_lanes
    }

    /// The fragment chunks, in fragment order (one unless the scene exceeds a binding).
    pub fn chunks(&self) -> &[FragmentChunk] {
        &self.chunks
    }

    /// The bomb buffer: given bombs, then spawned ones (`struct Bomb` of shaders/shared/bomb.wesl).
    pub fn bomb_buffer(&self) -> &wgpu::Buffer {
        &self.bombs
    }

    /// How many bombs the bomb buffer holds at most.
    pub fn bomb_capacity(&self) -> u64 {
        self.bomb_capacity
    }

    /// Number of fragments (without padding).
    pub fn fragment_count(&self) -> usize {
        self.fragments
    }

    /// The step `h`.
    pub fn step_size(&self) -> f32 {
        self.step_size
    }

    /// Steps taken (including those the uploaded simulation had taken).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time `s·h` (a product, SPEC §3).
    pub fn time(&self) -> f32 {
        self.steps as f32 * self.step_size
    }

    /// Advances `n` steps: every step is RK4 for all chunks, then (when the ball exists
    /// at `t + h`) the contact pass chunk by chunk. While the host knows every bomb and
    /// the ball is off, runs of up to 64 steps take one `rk4_window` dispatch per chunk
    /// ([`crate::plan`]). Steps are batched into submissions ([`GpuOptions`]); nothing
    /// is read back unless the spawn capacity is bounded.
    /// Returns once the work is submitted, except on GL, where it waits batch by batch.
    pub fn run_steps(&mut self, n: u64) -> Result<(), GpuError> {
        self.errors.check()?;
        let mut done = 0;
        while done < n {
            let cap = if self.host_bombs.is_some() {
                self.fused_steps_per_submit
            } else {
                self.steps_per_submit
            };
            let batch = (n - done).min(u64::from(cap));
            let first = self.steps + done;
            let work = self.plan_batch(first, batch);
            let index = scoped(&self.device, &self.errors, || self.submit_batch(&work))?;
            let batch = work.iter().map(Dispatch::steps).sum::<u64>();
            if self.wait_each_batch {
                self.device
                    .poll(wgpu::PollType::Wait {
                        submission_index: Some(index),
                        timeout: None,
                    })
                    .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
            }
            done += batch;
        }
        self.steps += n;
        if self.bounded && self.ball.is_some() && n > 0 {
            self.check_capacity()?;
        }
        Ok(())
    }

    /// Blocks until the submitted steps are done; reports device errors.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
        self.errors.check()
    }

    /// Puts `sim`'s state, hit flags, bombs and step count back on the device (to
    /// restart a run without re-creating buffers). `sim` must have the same fragments.
    pub fn upload(&mut self, sim: &Simulation) -> Result<(), GpuError> {
        let frags = &sim.fragments;
        if frags.len() != self.fragments {
            return Err(GpuError::Limits(format!(
                "upload of {} fragments into a simulation of {}",
                frags.len(),
                self.fragments
            )));
        }
        let bombs = sim.bombs();
        if bombs.len() as u64 > self.bomb_capacity {
            return Err(GpuError::SpawnCapacity {
                needed: bombs.len() as u64,
                max: self.bomb_capacity,
            });
        }
        scoped(&self.device, &self.errors, || {
            let lanes = LANES as usize;
            for c in &self.chunks {
                let first = c.first_fragment as usize / lanes;
                let range = first..first + c.blocks as usize;
                self.queue.write_buffer(
                    &c.state,
                    0,
                    bytemuck::cast_slice(&frags.state[range.clone()]),
                );
                let hit: Vec<u32> = frags.hit[range].iter().map(|&h| u32::from(h)).collect();
                self.queue
                    .write_buffer(&c.hit, 0, bytemuck::cast_slice(&hit));
            }
            self.queue
                .write_buffer(&self.bombs, 0, bytemuck::cast_slice(bombs));
            let control = Control {
                bomb_count: bombs.len() as u32,
                pad: [0; 3],
            };
            self.queue
                .write_buffer(&self.control, 0, bytemuck::bytes_of(&control));
            self.queue.submit(std::iter::empty());
        })?;
        self.steps = sim.steps();
        self.given_bombs = sim.given_bombs().len();
        self.host_bombs = Some(bombs.to_vec());
        Ok(())
    }
}
