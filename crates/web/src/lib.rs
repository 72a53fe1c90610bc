//! Exploder in the browser: scenes handed in as text and in-memory files, simulated on the
//! engines of the native build (the GPU one on WebGPU, the CPU one in wasm), and the
//! `window.exploder` JavaScript API over them (docs/web.md).
//!
//! [`session`] is plain Rust and tested natively; [`js`] is the wasm-bindgen layer, the
//! crate's one target gate.

pub mod export;
pub mod session;

#[cfg(target_arch = "wasm32")]
mod js;
#[cfg(target_arch = "wasm32")]
mod viewer;

pub use export::{GltfFiles, GltfRequest, GltfRun};
pub use session::{Positions, WebError, WebScene};
