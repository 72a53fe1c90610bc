//! The sizes a [`super::GpuSimulation`] is built with, from the device's limits, the
//! options and the scene's size alone: one pure function, tested without a GPU.

use exploder_sim::{Physics, Simulation};

use super::options::{FUSED_STEP_COST, GpuOptions};
use crate::chunk::{max_blocks_per_chunk, plan_chunks};
use crate::collider::ColliderParams;
use crate::error::GpuError;
use crate::layout::{
    BODY_BLOCK_BYTES, BOMB_BYTES, LANES, REST_BLOCK_BYTES, SPIN_BLOCK_BYTES, STATE_BLOCK_BYTES,
    StepParams,
};
use crate::plan::{PLAN_BYTES, PLAN_MAX_STEPS};

/// Storage buffers one kernel binds at most, from the reflected tables
/// (`rigid_step_culled` with rotation: rest, state, bombs, the reach grid's lists,
/// starts and entries, spin, body).
pub const STORAGE_BUFFERS_NEEDED: u32 = exploder_shaders::MOST_STORAGE_BUFFERS as u32;

/// What of a scene decides the limits: how much there is to hold, not what it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneSize {
    /// Fragment blocks ([`LANES`] fragments each, padding included).
    pub blocks: u64,
    /// Bombs at upload (given and already spawned).
    pub bombs: u64,
    /// Fragments the ball can still hit, plus those each collider can still hit (each
    /// hit may spawn one bomb); 0 without contacts.
    pub hittable: u64,
}

impl SceneSize {
    /// The size of `sim` as it is now.
    pub fn of(sim: &Simulation) -> SceneSize {
        let frags = &sim.fragments;
        SceneSize {
            blocks: frags.rest.len() as u64,
            bombs: sim.bombs().len() as u64,
            hittable: if sim.ball().is_some() {
                hittable(&frags.hit)
            } else {
                0
            } + sim
                .colliders()
                .iter()
                .map(|c| hittable(&c.hit))
                .sum::<u64>(),
        }
    }
}

/// Fragments not hit yet by hit flags `hit` (padding lanes count as hit).
fn hittable(hit: &[u8]) -> u64 {
    hit.iter().map(|h| u64::from(h.count_zeros())).sum()
}

/// Device memory per fragment, in bytes (docs/model.md §6's limit is about the CPU's
/// [`exploder_sim::fragments::bytes_per_fragment`]; this is what the GPU holds): rest
/// blocks 36, state 24, the hit flags and contact masks (one u32 per block each) 1;
/// with a ball, one spawned-bomb slot per fragment (36) and, without rotation, the
/// host's spawn strength (4); with rotation or mass ∝ area the body blocks (28), with
/// rotation the spin blocks (28).
pub fn device_bytes_per_fragment(physics: &Physics, ball: bool) -> f64 {
    let lane = |block: u64| block as f64 / f64::from(LANES);
    let mut b = lane(REST_BLOCK_BYTES) + lane(STATE_BLOCK_BYTES) + 2.0 * lane(4);
    if ball {
        b += BOMB_BYTES as f64;
        if !physics.rotation {
            b += 4.0;
        }
    }
    if physics.needs_body() {
        b += lane(BODY_BLOCK_BYTES);
    }
    if physics.rotation {
        b += lane(SPIN_BLOCK_BYTES);
    }
    b
}

/// Every size and switch of one simulation on one device ([`SimLimits::new`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimLimits {
    /// Fragment chunks as `(first_block, blocks)`, in order; each fits one storage
    /// binding. Empty for a scene without fragments.
    pub chunks: Vec<(u64, u64)>,
    /// Bombs the bomb buffer holds (at least 1, so the buffer exists).
    pub bomb_capacity: u64,
    /// True when the capacity is below "one bomb per hittable fragment": then spawning
    /// may overflow, and every batch ends with a readback of the count.
    pub bounded: bool,
    /// Steps one `rk4_window` dispatch takes at most; 0 when the device's uniform
    /// bindings cannot hold a plan (every step then runs on `rk4_step`).
    pub max_fused_steps: u32,
    /// Steps per submission while steps run one by one (one parameter slot each).
    pub steps_per_submit: u32,
    /// Steps per submission while `rk4_window` can run (cheaper per step).
    pub fused_steps_per_submit: u32,
    /// Workgroups per dispatch dimension at most; larger dispatches go 2D.
    pub max_dim: u32,
    /// Bytes between step parameter slots (the uniform offset alignment).
    pub param_stride: u64,
    /// Bytes between plan slots.
    pub plan_stride: u64,
    /// Bytes between collider parameter slots.
    pub collider_stride: u64,
    /// Whether the GPU plans the steps whose bombs only it knows (`window_plan`, then
    /// indirect dispatches): needs indirect execution and fused steps.
    pub gpu_plans: bool,
}

impl SimLimits {
    /// The limits of a scene of `scene` size on a device with `limits` and downlevel
    /// `flags`, under `opts`. Errors: too few storage buffers per stage, a binding too
    /// small for one fragment block ([`GpuError::Limits`]), more bombs than one binding
    /// or the spawn cap holds ([`GpuError::SpawnCapacity`]).
    pub fn new(
        limits: &wgpu::Limits,
        flags: wgpu::DownlevelFlags,
        opts: &GpuOptions,
        scene: SceneSize,
    ) -> Result<SimLimits, GpuError> {
        if limits.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS_NEEDED {
            return Err(GpuError::Limits(format!(
                "the kernels bind {STORAGE_BUFFERS_NEEDED} storage buffers, the device allows {}",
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
        if max_blocks == 0 && scene.blocks > 0 {
            return Err(GpuError::Limits(format!(
                "a storage binding of {binding} bytes holds no fragment block"
            )));
        }
        let (bomb_capacity, bounded) = bomb_capacity(device_binding, opts, scene)?;
        // wgpu's defaults allow 64 KiB uniform bindings, some GLES devices only 16 KiB.
        let max_fused_steps = if limits.max_uniform_buffer_binding_size >= PLAN_BYTES {
            opts.max_fused_steps.min(PLAN_MAX_STEPS)
        } else {
            0
        };
        let (steps_per_submit, fused_steps_per_submit) = steps_per_submit(opts, scene.blocks);
        let align = u64::from(limits.min_uniform_buffer_offset_alignment);
        let device_dim = limits.max_compute_workgroups_per_dimension;
        Ok(SimLimits {
            chunks: plan_chunks(scene.blocks, max_blocks),
            bomb_capacity,
            bounded,
            max_fused_steps,
            steps_per_submit,
            fused_steps_per_submit,
            max_dim: opts
                .max_workgroups_per_dimension
                .map_or(device_dim, |m| m.min(device_dim)),
            param_stride: (size_of::<StepParams>() as u64).next_multiple_of(align),
            plan_stride: PLAN_BYTES.next_multiple_of(align),
            collider_stride: (size_of::<ColliderParams>() as u64).next_multiple_of(align),
            gpu_plans: flags.contains(wgpu::DownlevelFlags::INDIRECT_EXECUTION)
                && max_fused_steps > 0,
        })
    }
}

/// The bomb buffer's capacity and whether it is below what spawning may need: one bomb
/// per hittable fragment, capped by one binding and by `opts.max_spawned_bombs`.
fn bomb_capacity(
    device_binding: u64,
    opts: &GpuOptions,
    scene: SceneSize,
) -> Result<(u64, bool), GpuError> {
    let needed = scene.bombs + scene.hittable;
    let spawn_cap = opts
        .max_spawned_bombs
        .map_or(u64::MAX, |m| scene.bombs.saturating_add(m));
    let capacity = needed
        .min(device_binding / BOMB_BYTES)
        .min(spawn_cap)
        .max(1);
    if scene.bombs > capacity {
        return Err(GpuError::SpawnCapacity {
            needed: scene.bombs,
            max: capacity,
        });
    }
    Ok((capacity, capacity < needed))
}

/// Steps per submission, one by one and fused: at most `opts.steps_per_submit`, and
/// at most `opts.fragment_steps_per_submit` fragment-steps (fused steps count
/// [`FUSED_STEP_COST`]); at least 1.
fn steps_per_submit(opts: &GpuOptions, blocks: u64) -> (u32, u32) {
    let by_work = opts.fragment_steps_per_submit / (blocks * u64::from(LANES)).max(1);
    let cap = u64::from(opts.steps_per_submit);
    let single = (by_work.min(cap) as u32).max(1);
    let fused = ((by_work * FUSED_STEP_COST.1 / FUSED_STEP_COST.0).min(cap) as u32).max(1);
    (single, fused)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn each_collider_counts_its_hittable_fragments_for_the_spawn_capacity() {
        use exploder_sim::collider::shapes::icosphere;
        use exploder_sim::collider::{Collider, ColliderShape};
        use exploder_sim::{Fragments, Simulation};
        let tri = [glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y];
        let frags = Fragments::from_triangles(&[tri; 10]);
        let shape = ColliderShape::from_triangles(icosphere(1, 0.5)).expect("builds");
        let collider = Collider {
            shape: std::sync::Arc::new(shape),
            position: glam::Vec3::ZERO,
            velocity: glam::Vec3::X,
            start: 0.0,
            k: 1.0,
            duration: 0.1,
            abc: [1.0, 0.0, 0.1],
            expansion: 1.0,
        };
        let sim = Simulation::new(frags, Vec::new(), None, 0.01)
            .with_colliders(vec![collider.clone(), collider]);
        let size = SceneSize::of(&sim);
        assert_eq!((size.blocks, size.hittable), (2, 20));
        let mut sim = sim;
        let mut hit = sim.colliders()[1].hit.clone();
        hit[0] = 0xff;
        sim.overwrite_collider_hits(1, &hit);
        assert_eq!(SceneSize::of(&sim).hittable, 12);
    }

    fn scene(fragments: u64, bombs: u64, hittable: u64) -> SceneSize {
        SceneSize {
            blocks: fragments.div_ceil(u64::from(LANES)),
            bombs,
            hittable,
        }
    }

    /// wgpu's default limits, every downlevel capability, `opts`.
    fn with_opts(opts: GpuOptions, scene: SceneSize) -> Result<SimLimits, GpuError> {
        SimLimits::new(
            &wgpu::Limits::default(),
            wgpu::DownlevelFlags::all(),
            &opts,
            scene,
        )
    }

    fn typical(scene: SceneSize) -> Result<SimLimits, GpuError> {
        with_opts(GpuOptions::default(), scene)
    }

    #[test]
    fn typical_device_one_chunk_fused_steps_and_gpu_plans() {
        let l = typical(scene(1_000_000, 2, 0)).unwrap();
        assert_eq!(l.chunks, vec![(0, 125_000)]);
        assert_eq!((l.bomb_capacity, l.bounded), (2, false));
        assert_eq!(l.max_fused_steps, PLAN_MAX_STEPS);
        // 2^25 fragment-steps / 10^6 fragments = 33 steps; fused ones cost an eighth,
        // capped at 256 steps.
        assert_eq!((l.steps_per_submit, l.fused_steps_per_submit), (33, 256));
        assert_eq!(l.max_dim, 65535);
        assert_eq!(l.param_stride, 256);
        assert_eq!(l.plan_stride, PLAN_BYTES.next_multiple_of(256));
        assert!(l.plan_stride >= PLAN_BYTES && l.plan_stride < PLAN_BYTES + 256);
        assert!(l.gpu_plans);
    }

    #[test]
    fn small_scene_takes_the_step_caps() {
        let l = typical(scene(100, 8, 0)).unwrap();
        assert_eq!(l.chunks, vec![(0, 13)]);
        assert_eq!((l.steps_per_submit, l.fused_steps_per_submit), (256, 256));
    }

    #[test]
    fn device_memory_per_fragment_by_mode() {
        let paper = Physics::default();
        assert_eq!(device_bytes_per_fragment(&paper, false), 61.0);
        assert_eq!(device_bytes_per_fragment(&paper, true), 101.0);
        let rigid = Physics {
            rotation: true,
            mass: exploder_sim::Mass::Area,
            ..Physics::default()
        };
        assert_eq!(device_bytes_per_fragment(&rigid, false), 121.0);
        assert_eq!(device_bytes_per_fragment(&rigid, true), 157.0);
        let area = Physics {
            mass: exploder_sim::Mass::Area,
            ..Physics::default()
        };
        assert_eq!(device_bytes_per_fragment(&area, false), 89.0);
    }

    #[test]
    fn huge_scene_still_submits_one_step() {
        let l = typical(scene(1 << 30, 2, 0)).unwrap();
        assert_eq!((l.steps_per_submit, l.fused_steps_per_submit), (1, 1));
        // 2^27 blocks of 288 bytes against 128 MiB bindings: 466 033 blocks per chunk.
        let per_chunk = (128u64 << 20) / REST_BLOCK_BYTES;
        assert_eq!(per_chunk, 466_033);
        assert_eq!(l.chunks.len() as u64, (1u64 << 27).div_ceil(per_chunk));
        assert!(l.chunks.iter().all(|&(_, b)| b <= per_chunk));
    }

    #[test]
    fn tiny_limits_force_chunks_and_2d_dispatches() {
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: 3 * REST_BLOCK_BYTES + 10,
            max_compute_workgroups_per_dimension: 4,
            ..wgpu::Limits::default()
        };
        let l = SimLimits::new(
            &limits,
            wgpu::DownlevelFlags::all(),
            &GpuOptions::default(),
            scene(80, 2, 0),
        )
        .unwrap();
        assert_eq!(l.chunks, vec![(0, 3), (3, 3), (6, 3), (9, 1)]);
        assert_eq!(l.max_dim, 4);
        // The options only ever lower the device's limits.
        let opts = GpuOptions {
            max_binding_bytes: Some(2 * REST_BLOCK_BYTES),
            max_workgroups_per_dimension: Some(1000),
            ..GpuOptions::default()
        };
        let l =
            SimLimits::new(&limits, wgpu::DownlevelFlags::all(), &opts, scene(80, 2, 0)).unwrap();
        assert_eq!(l.chunks, vec![(0, 2), (2, 2), (4, 2), (6, 2), (8, 2)]);
        assert_eq!(l.max_dim, 4);
    }

    #[test]
    fn binding_without_room_for_a_block_is_a_limits_error() {
        let opts = GpuOptions {
            max_binding_bytes: Some(REST_BLOCK_BYTES - 1),
            ..GpuOptions::default()
        };
        let err = with_opts(opts, scene(8, 1, 0)).unwrap_err();
        assert!(matches!(err, GpuError::Limits(m) if m.contains("holds no fragment block")));
    }

    #[test]
    fn small_uniform_binding_runs_every_step_on_rk4_step() {
        // wgpu's downlevel defaults: 16 KiB uniform bindings, below one plan.
        let limits = wgpu::Limits {
            max_uniform_buffer_binding_size: wgpu::Limits::downlevel_defaults()
                .max_uniform_buffer_binding_size,
            ..wgpu::Limits::default()
        };
        assert!(limits.max_uniform_buffer_binding_size < PLAN_BYTES);
        let l = SimLimits::new(
            &limits,
            wgpu::DownlevelFlags::all(),
            &GpuOptions::default(),
            scene(1000, 2, 0),
        )
        .unwrap();
        assert_eq!(l.max_fused_steps, 0);
        assert!(!l.gpu_plans, "no plan binding, no GPU plans");
        assert_eq!(l.chunks, vec![(0, 125)]);
    }

    #[test]
    fn without_indirect_execution_the_gpu_plans_nothing() {
        let l = SimLimits::new(
            &wgpu::Limits::default(),
            wgpu::DownlevelFlags::all() - wgpu::DownlevelFlags::INDIRECT_EXECUTION,
            &GpuOptions::default(),
            scene(1000, 2, 0),
        )
        .unwrap();
        assert_eq!(l.max_fused_steps, PLAN_MAX_STEPS);
        assert!(!l.gpu_plans);
        let one_step = GpuOptions {
            max_fused_steps: 0,
            ..GpuOptions::default()
        };
        let l = with_opts(one_step, scene(1000, 2, 0)).unwrap();
        assert_eq!(l.max_fused_steps, 0);
        assert!(!l.gpu_plans);
    }

    #[test]
    fn too_few_storage_buffers_is_a_limits_error() {
        let err = SimLimits::new(
            &wgpu::Limits::downlevel_defaults(),
            wgpu::DownlevelFlags::all(),
            &GpuOptions::default(),
            scene(1000, 2, 0),
        )
        .unwrap_err();
        assert_eq!(
            err,
            GpuError::Limits("the kernels bind 8 storage buffers, the device allows 4".into())
        );
    }

    #[test]
    fn zero_fragments_make_no_chunks() {
        let l = typical(SceneSize::default()).unwrap();
        assert!(l.chunks.is_empty());
        assert_eq!((l.bomb_capacity, l.bounded), (1, false));
        assert_eq!((l.steps_per_submit, l.fused_steps_per_submit), (256, 256));
        // Even where a binding holds no block: there is nothing to hold.
        let opts = GpuOptions {
            max_binding_bytes: Some(0),
            ..GpuOptions::default()
        };
        let l = with_opts(opts, scene(0, 3, 0)).unwrap();
        assert!(l.chunks.is_empty());
        assert_eq!(l.bomb_capacity, 3);
    }

    #[test]
    fn bomb_capacity_holds_one_bomb_per_hittable_fragment() {
        let l = typical(scene(1000, 2, 1000)).unwrap();
        assert_eq!((l.bomb_capacity, l.bounded), (1002, false));
        let capped = GpuOptions {
            max_spawned_bombs: Some(10),
            ..GpuOptions::default()
        };
        let l = with_opts(capped, scene(1000, 2, 1000)).unwrap();
        assert_eq!((l.bomb_capacity, l.bounded), (12, true));
    }

    #[test]
    fn bomb_capacity_is_capped_by_one_binding() {
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: 100 * BOMB_BYTES,
            ..wgpu::Limits::default()
        };
        let flags = wgpu::DownlevelFlags::all();
        let opts = GpuOptions::default();
        let l = SimLimits::new(&limits, flags, &opts, scene(8, 2, 1000)).unwrap();
        assert_eq!((l.bomb_capacity, l.bounded), (100, true));
        let err = SimLimits::new(&limits, flags, &opts, scene(8, 101, 0)).unwrap_err();
        assert_eq!(
            err,
            GpuError::SpawnCapacity {
                needed: 101,
                max: 100
            }
        );
    }

    #[test]
    fn scene_size_counts_hittable_fragments_only_with_a_ball() {
        let sim = exploder_sim::synthetic::bench_simulation(20, 3);
        let size = SceneSize::of(&sim);
        assert_eq!(size, scene(20, 3, 0));
        let ball = exploder_sim::Ball {
            position: glam::Vec3::ZERO,
            velocity: glam::Vec3::X,
            radius: 0.1,
            start: 0.0,
            k: 1.0,
            duration: 1.0,
            abc: [1.0, 0.0, 0.0],
            expansion: f32::INFINITY,
        };
        let with_ball = Simulation::new(
            sim.fragments.clone(),
            sim.bombs().to_vec(),
            Some(ball),
            0.01,
        );
        // 20 fragments in 3 blocks: the 4 padding lanes count as hit.
        assert_eq!(SceneSize::of(&with_ball), scene(20, 3, 20));
    }
}
