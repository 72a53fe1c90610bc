//! Errors of the GPU path.

/// Everything that can go wrong on the GPU path; never a panic.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched the requested backends.
    #[error("no GPU adapter found for backends {backends}: {hint}")]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
        /// What to install or change.
        hint: String,
    },
    /// A backend name that is not one of auto, vulkan, gl, metal, dx12.
    #[error("unknown GPU backend {0:?} (expected auto, vulkan, gl, metal or dx12)")]
    UnknownBackend(String),
    /// The adapter refused the device request.
    #[error("requesting the GPU device failed: {0}")]
    RequestDevice(String),
    /// wgpu reported a validation (or internal) error: a bug on our side.
    #[error("GPU validation error: {0}")]
    Validation(String),
    /// The device ran out of memory.
    #[error("GPU out of memory: {0}")]
    OutOfMemory(String),
    /// The device was lost (driver reset, timeout, …).
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    /// The scene does not fit the device's limits.
    #[error("scene exceeds GPU limits: {0}")]
    Limits(String),
    /// More bombs were spawned than the spawn buffer may ever grow to.
    #[error(
        "spawned-bomb capacity exceeded: {needed} bombs needed, at most {max} fit in one GPU binding"
    )]
    SpawnCapacity {
        /// Bombs that would be needed.
        needed: u64,
        /// The most that fit.
        max: u64,
    },
    /// A blocking call on the web, where the device's answer comes only after the
    /// browser's event loop has run: the `async` form of the call must be used.
    #[error("{0} would block the browser's event loop: use its async form")]
    WouldBlock(String),
    /// Mapping a buffer for readback failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
}
