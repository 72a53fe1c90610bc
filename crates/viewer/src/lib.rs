//! # exploder-viewer — the interactive viewer of Exploder
//!
//! An egui / eframe window that shows a scene drawn by `exploder-render` on the same
//! wgpu device that runs the simulation (CPU reference or `exploder-gpu`). Bombs are
//! placed by clicking the mesh, tuned in the side panel and dragged in the view; the
//! timeline plays, steps and scrubs, and every change re-simulates so the picture at
//! the current time always follows the current parameters (keyframes make this quick).
//! Scenes are opened by path or by dropping a file, saved as the TOML the command line
//! reads, and animations are exported as PNG frames in the background.
//!
//! Entry points: `run` opens the window, `web::start` (wasm32) draws into a page's
//! canvas; [`ExploderApp`] is the whole application
//! state with an [`ExploderApp::ui`] method, usable without a window (tests drive it
//! through `egui_kittest`).
//!
//! | module | what |
//! | --- | --- |
//! | [`app`] | [`ExploderApp`]: state, layout, keyboard shortcuts |
//! | [`document`] | the edited scene: open, save, relative mesh paths |
//! | [`keyframes`] | memory-bounded saved states, what an edit invalidates |
//! | [`timeline`] | the engine (CPU or GPU, `exploder-engine`) over the frames, with keyframes |
//! | [`camera`] | orbit camera and picking rays |
//! | [`pick`] | ray casts against fragments and markers |
//! | [`viewport`] | the 3D view: offscreen render shown as an egui texture, mouse |
//! | [`panels`] | side panel sections and the timeline bar |
//! | [`export`] | PNG frame export on a background thread (desktop only) |
//! | `platform` | what differs between the desktop and the browser build |
//! | `web` | the browser's entry point (wasm32) |

pub mod app;
pub mod camera;
mod display;
pub mod document;
pub mod error;
pub mod export;
pub mod keyframes;
pub mod panels;
mod pending;
pub mod pick;
mod platform;
pub mod timeline;
pub mod viewport;

pub use app::{AppConfig, ExploderApp};
pub use error::ViewerError;
pub use platform::GPU_ENGINE;

// The entry point: a window on the desktop, a canvas handed in by a page in a browser.
#[cfg(not(target_arch = "wasm32"))]
mod run;
#[cfg(not(target_arch = "wasm32"))]
pub use run::{ViewOptions, default_scene_path, run, run_with};
#[cfg(target_arch = "wasm32")]
pub mod web;

mod device;
pub use device::device_descriptor;
