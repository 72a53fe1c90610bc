//! Errors of the viewer: only what can stop it from starting; everything that goes
//! wrong while it runs is shown in the window instead.

use std::path::PathBuf;

/// Why [`crate::run`] could not show the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// The scene given on the command line could not be loaded or built.
    #[error("{0}")]
    Scene(#[from] exploder_sim::SimError),
    /// The default scene was asked for but is not where it should be.
    #[error("default scene {} not found (run from the project folder or pass a scene file)", .0.display())]
    DefaultSceneMissing(PathBuf),
    /// `--backend` named no known graphics API.
    #[error("{0}")]
    Backend(#[from] exploder_gpu::GpuError),
    /// The window or its graphics context could not be created (no display, no GPU
    /// adapter, …).
    #[error("could not open the viewer window: {0}")]
    Window(String),
}
