//! Typed errors of the simulation crate.
//!
//! Every error that comes from user input names the file it came from, so the
//! command line can print `error: <file>: <what is wrong>`.

use std::path::PathBuf;

/// Everything that can go wrong while loading meshes and scenes or building a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The mesh file could not be parsed or holds invalid data.
    #[error("{}: {reason}", path.display())]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
    },
    /// The scene file is not valid TOML or does not have the expected layout.
    #[error("{}: {reason}", path.display())]
    SceneParse {
        /// The scene file.
        path: PathBuf,
        /// What the parser said, with line and column.
        reason: String,
    },
    /// A scene value is out of range (docs/model.md §6).
    #[error("{}: {key}: {reason}", path.display())]
    SceneValue {
        /// The scene file (or `<scene>` for scenes built in memory).
        path: PathBuf,
        /// The offending key, e.g. `bomb[1].duration`.
        key: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A model names a file outside its own folder (see `mesh::LoadOptions`).
    #[error("{}: {what} refers to {uri:?} outside the model's folder", path.display())]
    OutsideFolder {
        /// The model file.
        path: PathBuf,
        /// What names the file: `buffer 0`, `image 1`, `line 2: mtllib`.
        what: String,
        /// The reference as the model writes it.
        uri: String,
    },
    /// The mesh holds more triangles than [`crate::mesh::LoadOptions::max_triangles`];
    /// found before decoding them.
    #[error("{}: the mesh has at least {at_least} triangles, over the limit of {limit}", path.display())]
    TriangleLimit {
        /// The mesh file.
        path: PathBuf,
        /// How many triangles were counted when the limit was passed.
        at_least: u64,
        /// The limit.
        limit: u64,
    },
    /// The fragments would need more memory than the configured limit.
    #[error(
        "{}: {fragments} fragments would need {needed_mib:.1} MiB, over the limit of {limit_mib} MiB (raise simulation.memory_limit_mib or lower {lower})",
        path.display()
    )]
    MemoryLimit {
        /// The scene or mesh file.
        path: PathBuf,
        /// How many fragments subdivision would make.
        fragments: u64,
        /// The memory they would need.
        needed_mib: f64,
        /// The configured limit.
        limit_mib: u64,
        /// The key that sets the fragment count: `mesh.subdivision` or
        /// `mesh.max_fragments`.
        lower: &'static str,
    },
}

impl SimError {
    /// Shorthand for a [`SimError::Mesh`].
    pub fn mesh(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::Mesh {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for a [`SimError::SceneValue`].
    pub fn value(
        path: impl Into<PathBuf>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self::SceneValue {
            path: path.into(),
            key: key.into(),
            reason: reason.into(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T, E = SimError> = std::result::Result<T, E>;
