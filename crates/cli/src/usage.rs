//! Mistakes in the command-line arguments and the argument parsers shared by the
//! subcommands.

use exploder_gpu::BackendChoice;

/// A mistake in the command-line arguments (exit code 2, like bad input files).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Parses `--backend`; `None` means "automatic" (`WGPU_BACKEND`, then the best).
pub fn backend_choice(backend: Option<&str>) -> Result<BackendChoice, UsageError> {
    match backend {
        None => Ok(BackendChoice::Auto),
        Some(s) => s.parse().map_err(|_| {
            UsageError(format!(
                "--backend: expected auto, vulkan, gl, metal or dx12, got {s:?}"
            ))
        }),
    }
}
