//! Errors of the renderer.

/// Everything that can go wrong while rendering or writing images; never a panic.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image size is zero or beyond the device's texture limit.
    #[error("image size {width}×{height} is not supported (each side must be 1 to {max} pixels)")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest texture side.
        max: u32,
    },
    /// wgpu reported a validation or out-of-memory error.
    #[error("GPU error while rendering: {0}")]
    Gpu(String),
    /// The device does not support something the renderer needs.
    #[error("the GPU adapter cannot render fragments: {0}")]
    Unsupported(String),
    /// Mapping the readback buffer failed.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    /// A helper thread could not be started or stopped unexpectedly.
    #[error("{0}")]
    Thread(String),
    /// Encoding or writing an image file failed.
    #[error("{}: {reason}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        reason: String,
    },
}
