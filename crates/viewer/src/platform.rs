//! What differs between the desktop build and the browser build (wasm32), in one place:
//! the rest of the crate calls what this module exports and holds no `#[cfg]` of its own
//! (`lib.rs` only picks the window's entry point, `run`, or the page's, `web`).
//!
//! | | desktop | browser |
//! | --- | --- | --- |
//! | engine | `auto`: GPU on a hardware adapter, else CPU | the same on WebGPU ([`GPU_ENGINE`]); CPU on WebGL 2 |
//! | frame export | background thread, SIGINT / SIGTERM stop it | refused |
//! | saving the scene | TOML file written atomically | refused: the page downloads [`crate::ExploderApp::scene_toml`] |
//! | wgpu error scopes | waited for | read when already known, else left to the console |
//! | the view's display copy on GL | texture to texture | through a buffer ([`GL_COPY_VIA_BUFFER`]) |
//!
//! Clocks everywhere are `web_time`'s: `std::time::Instant` itself on the desktop, the
//! page's `performance.now()` in a browser (where `std`'s panics).

pub use web_time::Instant;

#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(not(target_arch = "wasm32"))]
pub use native::*;

#[cfg(target_arch = "wasm32")]
mod web;
#[cfg(target_arch = "wasm32")]
pub use web::*;
