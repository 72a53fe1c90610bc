//! The simulation on the GPU: fragments, bombs and the ball stay on the device; a
//! batch of steps is recorded in one submission and nothing is read back unless asked.
//!
//! Creation is three parts: [`SimLimits::new`] turns the device's limits, the
//! [`GpuOptions`] and the scene's size into every size and switch (a pure function);
//! `buffers` makes the device buffers and bind groups at those sizes; the simulation
//! keeps both. `submit` records steps, `download` reads results back.

use std::sync::Arc;

use exploder_sim::{Ball, Bomb, Physics, Simulation};

use crate::chunk::FragmentChunk;
use crate::context::{ErrorSink, GpuContext, scoped};
use crate::error::GpuError;
use crate::kernels::Kernels;
use crate::layout::{Control, LANES};
use crate::variant::{KernelVariant, RK4Variant};

mod buffers;
mod cull;
mod download;
mod limits;
mod options;
mod snapshot;
mod submit;
mod window;

pub use cull::GRID_BYTES_PER_SLOT;
pub use limits::{STORAGE_BUFFERS_NEEDED, SceneSize, SimLimits, device_bytes_per_fragment};
pub use options::{CULL_ENTRIES_PER_BOMB, CULL_MIN_BOMBS, CULL_WIDE, FUSED_STEP_COST, GpuOptions};
pub use snapshot::GpuSnapshot;

use buffers::SimBuffers;
use submit::Dispatch;

/// A [`Simulation`] living on a wgpu device. Computes the same steps as the CPU
/// (docs/model.md §2–4) with the same operations in the same order; results agree to float
/// rounding (GPU `sqrt`, `/` and `pow` are not correctly rounded).
#[derive(Debug)]
pub struct GpuSimulation {
    device: wgpu::Device,
    queue: wgpu::Queue,
    errors: Arc<ErrorSink>,
    kernels: Arc<Kernels>,
    /// Sizes and switches, fixed at creation ([`SimLimits::new`]).
    limits: SimLimits,
    buffers: SimBuffers,
    /// Every bomb on the device, while the host knows them: from the upload until the
    /// first contact pass (which may spawn bombs on the GPU). Enables `rk4_window`.
    host_bombs: Option<Vec<Bomb>>,
    ball: Option<Ball>,
    /// The §5 extensions: paper mode runs the paper's kernels, anything else the rigid
    /// ones (`kernels.rigid`).
    physics: Physics,
    step_size: f32,
    steps: u64,
    fragments: usize,
    given_bombs: usize,
    /// wgpu's GL backend holds its context lock while it waits for the GPU and panics
    /// any other thread kept waiting over 6 s: there, each batch is waited for alone.
    wait_each_batch: bool,
}

/// The RK4 kernels that `opts` asks for on `ctx`'s device: how dynamic windows are
/// summed, and how many fragment lanes one `rk4_window` thread takes.
fn kernels_for(ctx: &GpuContext, opts: &GpuOptions) -> Result<Arc<Kernels>, GpuError> {
    let variant = KernelVariant::choose(
        ctx.summary.is_software(),
        ctx.subgroup_window(),
        opts.subgroup_window,
        opts.four_lanes,
    )
    .with_unrolled_windows(crate::variant::unrolled_windows_fit(
        &ctx.adapter.get_info(),
    ));
    ctx.kernels(variant)
}

impl GpuSimulation {
    /// Uploads `sim` (at whatever time it is) to the device of `ctx`.
    pub fn new(ctx: &GpuContext, sim: &Simulation) -> Result<Self, GpuError> {
        Self::with_options(ctx, sim, GpuOptions::default())
    }

    /// [`GpuSimulation::new`] with explicit [`GpuOptions`]. Every size and switch comes
    /// from [`SimLimits::new`]; the buffers are then made at those sizes.
    pub fn with_options(
        ctx: &GpuContext,
        sim: &Simulation,
        opts: GpuOptions,
    ) -> Result<Self, GpuError> {
        let device = ctx.device.clone();
        let flags = ctx.adapter.get_downlevel_capabilities().flags;
        let limits = SimLimits::new(&device.limits(), flags, &opts, SceneSize::of(sim))?;
        let kernels = kernels_for(ctx, &opts)?;
        let buffers = scoped(&device, &ctx.errors, || {
            SimBuffers::new(&device, &ctx.queue, &kernels, &limits, sim, &opts)
        })?;
        Ok(Self {
            device,
            queue: ctx.queue.clone(),
            errors: ctx.errors.clone(),
            kernels,
            limits,
            buffers,
            host_bombs: Some(sim.bombs().to_vec()),
            ball: sim.ball().copied(),
            physics: *sim.physics(),
            step_size: sim.step_size(),
            steps: sim.steps(),
            fragments: sim.fragments.len(),
            given_bombs: sim.given_bombs().len(),
            wait_each_batch: ctx.adapter.get_info().backend == wgpu::Backend::Gl,
        })
    }

    /// The §5 extensions this simulation runs with (paper mode by default).
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The sizes and switches this simulation was built with.
    pub fn limits(&self) -> &SimLimits {
        &self.limits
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
        &self.buffers.chunks
    }

    /// The bomb buffer: given bombs, then spawned ones (`struct Bomb` of shaders/shared/bomb.wesl).
    pub fn bomb_buffer(&self) -> &wgpu::Buffer {
        &self.buffers.bombs
    }

    /// How many bombs the bomb buffer holds at most.
    pub fn bomb_capacity(&self) -> u64 {
        self.limits.bomb_capacity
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

    /// Simulated time `s·h` (a product, docs/model.md §3).
    pub fn time(&self) -> f32 {
        self.steps as f32 * self.step_size
    }

    /// Advances `n` steps: every step is RK4 for all chunks, then (when the ball exists
    /// at `t + h`) the contact pass chunk by chunk, then each collider's that sweeps
    /// (docs/model.md §8). While the host knows every bomb and no contact pass runs,
    /// runs of up to 64 steps take one `rk4_window` dispatch per chunk
    /// ([`crate::plan`]). Steps are batched into submissions ([`GpuOptions`]); nothing
    /// is read back unless the spawn capacity is bounded.
    /// Returns once the work is submitted, except on GL, where it waits batch by batch.
    /// With a bounded spawn buffer it then reads the bomb count back (native targets;
    /// on the web the next download reports an overflow).
    pub fn run_steps(&mut self, n: u64) -> Result<(), GpuError> {
        self.errors.check()?;
        let mut done = 0;
        while done < n {
            let cap = if self.host_bombs.is_some() {
                self.limits.fused_steps_per_submit
            } else {
                self.limits.steps_per_submit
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
        if self.checks_capacity_after_steps() && n > 0 {
            self.check_capacity()?;
        }
        Ok(())
    }

    /// Whether anything can spawn bombs on the GPU (a ball or a collider).
    pub fn has_contacts(&self) -> bool {
        self.ball.is_some() || !self.buffers.colliders.is_empty()
    }

    /// Blocks until the submitted steps are done (native; a no-op wait on the web);
    /// reports device errors.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
        self.errors.check()
    }

    /// Puts `sim`'s collider hit flags and BVH node count on the device (the count
    /// whole in the first record).
    fn upload_colliders(&self, sim: &Simulation) {
        let lanes = LANES as usize;
        let nodes = sim.collider_counts().nodes;
        for (k, (d, s)) in self
            .buffers
            .colliders
            .iter()
            .zip(sim.colliders())
            .enumerate()
        {
            for (i, (cc, c)) in d.chunks.iter().zip(&self.buffers.chunks).enumerate() {
                let first = c.first_fragment as usize / lanes;
                let range = first..first + c.blocks as usize;
                let hit: Vec<u32> = s.hit[range].iter().map(|&h| u32::from(h)).collect();
                self.queue
                    .write_buffer(&cc.hit, 0, bytemuck::cast_slice(&hit));
                let count = if k == 0 && i == 0 { nodes } else { 0 };
                let words = [count as u32, (count >> 32) as u32];
                self.queue
                    .write_buffer(&cc.contacts, 0, bytemuck::cast_slice(&words));
            }
        }
    }

    /// Puts `sim`'s state (with its rotational state), hit flags (the ball's and the
    /// colliders'), bombs and step count back on the device (to restart a run without
    /// re-creating buffers). `sim` must have the same fragments, colliders and physics.
    pub fn upload(&mut self, sim: &Simulation) -> Result<(), GpuError> {
        let frags = &sim.fragments;
        if frags.len() != self.fragments {
            return Err(GpuError::Limits(format!(
                "upload of {} fragments into a simulation of {}",
                frags.len(),
                self.fragments
            )));
        }
        if *sim.physics() != self.physics {
            return Err(GpuError::Limits(
                "upload of a simulation with other physics (make a new GpuSimulation)".into(),
            ));
        }
        if sim.colliders().len() != self.buffers.colliders.len() {
            return Err(GpuError::Limits(
                "upload of a simulation with other colliders (make a new GpuSimulation)".into(),
            ));
        }
        let bombs = sim.bombs();
        if bombs.len() as u64 > self.limits.bomb_capacity {
            return Err(GpuError::SpawnCapacity {
                needed: bombs.len() as u64,
                max: self.limits.bomb_capacity,
            });
        }
        scoped(&self.device, &self.errors, || {
            let lanes = LANES as usize;
            for c in &self.buffers.chunks {
                let first = c.first_fragment as usize / lanes;
                let range = first..first + c.blocks as usize;
                self.queue.write_buffer(
                    &c.state,
                    0,
                    bytemuck::cast_slice(&frags.state[range.clone()]),
                );
                if let (Some(buf), Some(spin)) = (&c.spin, frags.spin.get(range.clone())) {
                    self.queue.write_buffer(buf, 0, bytemuck::cast_slice(spin));
                }
                let hit: Vec<u32> = frags.hit[range].iter().map(|&h| u32::from(h)).collect();
                self.queue
                    .write_buffer(&c.hit, 0, bytemuck::cast_slice(&hit));
            }
            self.upload_colliders(sim);
            self.queue
                .write_buffer(&self.buffers.bombs, 0, bytemuck::cast_slice(bombs));
            let control = Control {
                bomb_count: bombs.len() as u32,
                pad: [0; 3],
            };
            self.queue
                .write_buffer(&self.buffers.control, 0, bytemuck::bytes_of(&control));
            self.queue.submit(std::iter::empty());
        })?;
        self.steps = sim.steps();
        self.given_bombs = sim.given_bombs().len();
        self.host_bombs = Some(bombs.to_vec());
        Ok(())
    }
}
