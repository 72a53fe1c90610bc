//! # exploder-render — Exploder's renderer
//!
//! Draws an exploding mesh with wgpu into an offscreen RGBA8 target: fragments pulled
//! straight from storage buffers in the simulation's AoSoA layout (the GPU
//! simulation's own buffers, or uploads of the CPU state), flat shaded with each
//! fragment's normal and lit from both sides, depth tested, 4× MSAA; bomb markers and
//! the ball as spheres; colliders' triangles in their colours; an optional ground grid.
//! Shared by `exploder render` (headless, to PNG / GIF) and the viewer (which shows
//! [`RenderTarget::view`]).
//!
//! Per frame: [`Renderer::prepare`] (uniforms and spheres), then [`Renderer::encode`]
//! into a command encoder with the [`ChunkBinding`]s to draw. [`Offscreen`] adds
//! readback for headless use.
//!
//! | module | what |
//! | --- | --- |
//! | [`camera`] | scene camera or automatic framing |
//! | [`style`] | colours, lights, marker sizes |
//! | [`frame`] | markers and ball as spheres at a time |
//! | [`colliders`] | colliders' triangles at a time, each shape uploaded once |
//! | [`grid`] | the ground grid's lines |
//! | [`source`] | fragment buffers: GPU chunks or CPU uploads |
//! | [`look`] | the source's look: corner attributes and materials on the GPU |
//! | [`view`] | camera, style, bounds and look of an animation |
//! | [`renderer`] | pipelines' per-frame use, the render pass |
//! | [`corners`] | the vertex-buffer draw path (WebGL2): fragments' corners from the CPU |
//! | [`target`] | the offscreen target |
//! | [`readback`] | padded texture readback, pipelined |
//! | `output` | PNG / GIF files written atomically (not on the web) |
//! | `sink` | PNG encoder threads and the GIF thread for headless runs (not on the web) |
//! | [`motion_blur`] | sub-frames over the shutter, summed in linear light |
//! | `frame_loop` | the frame loop of `exploder render` and the viewer's export: engine → frames → files (not on the web) |
//! | [`compare`] | image differences with a tolerance |
//!
//! Shaders: `shaders/render/*.wesl`, linked by `exploder-shaders`.

pub mod camera;
mod chunk;
pub mod colliders;
pub mod compare;
pub mod corners;
pub mod error;
pub mod frame;
pub mod grid;
pub mod headless;
pub mod look;
pub mod motion_blur;
mod pipelines;
pub mod readback;
pub mod renderer;
pub mod shadow;
pub mod source;
mod sphere_mesh;
pub mod style;
pub mod target;
pub mod uniforms;
pub mod view;

// Threads, signals and files: native only, so the browser build (wasm32) leaves out the
// frame loop of `exploder render` and the viewer's export with what only it uses.
#[cfg(not(target_arch = "wasm32"))]
pub mod frame_loop;
#[cfg(not(target_arch = "wasm32"))]
pub mod output;
#[cfg(not(target_arch = "wasm32"))]
pub mod sink;
#[cfg(not(target_arch = "wasm32"))]
pub use frame_loop::{FrameJob, FrameLoopError, FrameProgress, Rendered, render_frames};

pub use camera::Camera;
pub use colliders::{ColliderDraw, frame_colliders};
pub use corners::{CornerBuffer, DrawPath};
pub use error::RenderError;
pub use frame::{Sphere, frame_spheres};
pub use headless::Offscreen;
pub use motion_blur::MotionBlur;
pub use readback::{Image, Readback};
pub use renderer::{ChunkBinding, Renderer, View, unsupported};
pub use source::{CpuFragments, gpu_bindings};
pub use style::Style;
pub use target::{RenderTarget, TARGET_FORMAT, supported_sample_count};

/// The linked WGSL of the render pipelines, one module each (for shader validation
/// tests): fragments, spheres, grid, colliders, motion blur's accumulation.
pub fn shader_sources() -> [&'static str; 5] {
    use exploder_shaders::render;
    [
        render::FRAGMENTS,
        render::SPHERES,
        render::GRID,
        render::COLLIDERS,
        render::ACCUMULATE,
    ]
}
