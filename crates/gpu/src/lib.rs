//! # exploder-gpu — Exploder's simulation as WGSL compute kernels
//!
//! The same model as `exploder-sim` (docs/model.md §2–4), run on any wgpu device: [`GpuContext`]
//! picks an adapter (real GPU first, then lavapipe / llvmpipe), and [`GpuSimulation`]
//! keeps fragments, bombs and the ball on the device, advancing a batch of steps in
//! one submission. Fragment buffers use the CPU's AoSoA block layout unchanged, so the
//! renderer can draw straight from [`FragmentChunk`]s.
//!
//! Kernels (WESL modules in `shaders/`, linked by `exploder-shaders`): `rk4_step`
//! advances every fragment one step, `rk4_window` several steps per dispatch when the
//! host knows every bomb ([`plan`]); `ball_contact_count`, `spawn_scan` and
//! `ball_contact_scatter` test contacts, push fragments out and append spawned bombs in
//! fragment order; each collider of any shape (docs/model.md §8, [`collider`]) then walks
//! its BVH in `collider_contact_count`, and `collider_contact_scatter` moves its hits
//! and appends their bombs the same way. The driver-specific kernel variant is chosen in [`variant`]. The bomb count lives on the GPU, so
//! steps follow each other without a CPU round trip.
//!
//! Everything that waits for the device (context creation, readbacks) is one `async fn`
//! (`…_async`) for every target; the blocking forms wait for it on native targets.
//! What differs on the web (wasm32, WebGPU) is confined to [`platform`].

pub mod bench;
pub mod bindings;
pub mod chunk;
pub mod collider;
pub mod context;
pub mod error;
pub mod kernels;
pub mod layout;
pub mod plan;
pub mod platform;
pub mod probe;
pub mod readback;
pub mod simulation;
pub mod variant;

pub use bench::{BenchResult, bench_gpu, bench_gpu_with};
pub use chunk::FragmentChunk;
pub use context::{AdapterSummary, BackendChoice, GpuContext};
pub use error::GpuError;
pub use probe::probe_acceleration;
pub use simulation::{GpuOptions, GpuSimulation, GpuSnapshot};
