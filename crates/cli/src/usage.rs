//! Mistakes in the command-line arguments.

/// A mistake in the command-line arguments (exit code 2, like bad input files).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);
