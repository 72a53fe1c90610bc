//! # exploder-gpu — Exploder's simulation as WGSL compute kernels
//!
//! The same model as `exploder-sim` (SPEC §2–4), run on any wgpu device: [`GpuContext`]
//! picks an adapter (real GPU first, then lavapipe / llvmpipe), and [`GpuSimulation`]
//! keeps fragments, bombs and the ball on the device, advancing a batch of steps in
//! one submission. Fragment buffers use the CPU's AoSoA block layout unchanged, so the
//! renderer can draw straight from [`FragmentChunk`]s.
//!
//! Kernels (in `shaders/`): `rk4_step.wgsl` (with `accel.wgsl` prepended) advances every
//! fragment, several steps per dispatch when the host knows every bomb ([`plan`]); `ball_contact.wgsl` + `spawn_scan.wgsl` test contacts, push fragments out
//! and append spawned bombs in fragment order. The bomb count lives on the GPU, so
//! steps follow each other without a CPU round trip.

pub mod bench;
pub mod chunk;
pub mod context;
pub mod error;
pub mod kernels;
pub mod layout;
pub mod plan;
pub mod probe;
pub mod readback;
pub mod simulation;

pub use bench::{BenchResult, bench_gpu, bench_gpu_with};
pub use chunk::FragmentChunk;
pub use context::{AdapterSummary, BackendChoice, GpuContext};
pub use error::GpuError;
pub use probe::probe_acceleration;
pub use simulation::{GpuOptions, GpuSimulation};
