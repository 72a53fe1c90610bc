//! # exploder-engine — which engine runs a simulation
//!
//! [`Engine`] is the CPU reference (`exploder-sim`) or the GPU kernels
//! (`exploder-gpu`) behind one interface; [`EngineKind`] is what the user asks for
//! (`auto`, `cpu`, `gpu`) and [`decide`] is the one rule that turns `auto` into an
//! engine. `exploder simulate`, `render`, `bench` and the viewer all choose through
//! here; adapters are ranked by [`exploder_gpu::context::rank`].
//!
//! | module | what |
//! | --- | --- |
//! | [`kind`] | [`EngineKind`], the auto rule [`decide`] and its notice |
//! | [`engine`] | [`Engine`]: open, step, read back, restore |
//!
//! Every read back is an `async fn` (`…_async`, what the web awaits); the method of
//! the same name without the suffix waits for it on native targets
//! ([`exploder_gpu::platform::wait`]).

pub mod engine;
pub mod kind;

pub use engine::{Engine, corners, open_context, open_context_async, select_context};
pub use kind::{Decision, EngineKind, decide};
