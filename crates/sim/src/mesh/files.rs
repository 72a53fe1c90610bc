//! Reading mesh files and the files they name, with the caps and the folder rule that
//! keep a downloaded model from reading anything else or hanging the program.
//!
//! A model's references (glTF buffers and images, OBJ `mtllib`) must stay inside the folder
//! of the file that names them: no absolute paths, no `..` that climbs out of it. They are
//! checked lexically first (the same code runs on in-memory files for fuzzing), then, for
//! files on disk, once more after following symbolic links.

use std::io::Read as _;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use super::memory::{MemoryFiles, not_found};
use crate::error::{Result, SimError};

/// The default of [`LoadOptions::max_file_bytes`]: 2 GiB.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 2 << 30;

/// How meshes are read: the folder rule and the caps checked before any work.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// Let a model name files outside its folder (absolute paths, escaping `..`).
    pub allow_outside_paths: bool,
    /// The largest mesh file (and external glTF buffer) read, in bytes.
    pub max_file_bytes: u64,
    /// The most triangles a mesh may hold before degenerate ones are dropped; a scene sets
    /// it from its memory limit so a huge mesh is refused before it is decoded.
    pub max_triangles: u64,
    /// Read the mesh and what it names from these files instead of the disk (paths are
    /// looked up by [`super::memory::key_of`]); the caps and the folder rule still apply.
    pub files: Option<Arc<MemoryFiles>>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            allow_outside_paths: false,
            max_file_bytes: DEFAULT_MAX_FILE_BYTES,
            max_triangles: u64::MAX,
            files: None,
        }
    }
}

/// A file that a model names, e.g. glTF buffer 0 with the URI `"data/mesh.bin"`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileRef {
    /// What names it, for messages: `buffer 0`, `image 2`, `line 3: mtllib`.
    pub what: String,
    /// The reference as the model writes it.
    pub uri: String,
    /// The decoded path: relative to the model's folder and without `.` or `..` when it
    /// stays inside; as written (absolute or climbing out) when outside paths are allowed.
    pub path: PathBuf,
    /// Whether `path` stays inside the model's folder.
    pub inside: bool,
}

impl FileRef {
    /// Resolves the decoded `path` that `what` names as `uri`; refuses a path outside the
    /// model's folder unless `options` allow it. `model` names the model in the error.
    pub fn resolve(
        model: &Path,
        what: String,
        uri: &str,
        path: &str,
        options: &LoadOptions,
    ) -> Result<FileRef> {
        let (path, inside) = match lexically_inside(Path::new(path)) {
            Some(p) => (p, true),
            None if options.allow_outside_paths => (PathBuf::from(path), false),
            None => return Err(outside(model, &what, uri)),
        };
        Ok(FileRef {
            what,
            uri: uri.to_owned(),
            path,
            inside,
        })
    }
}

/// The error for a reference that leaves the model's folder.
fn outside(model: &Path, what: &str, uri: &str) -> SimError {
    SimError::OutsideFolder {
        path: model.to_owned(),
        what: what.to_owned(),
        uri: uri.to_owned(),
    }
}

/// `path` without `.` and with each `..` applied, if it is relative and never climbs above
/// its starting folder (`a/../b` stays inside; `../b`, `a/../../b` and `/b` do not).
pub fn lexically_inside(path: &Path) -> Option<PathBuf> {
    let mut parts: Vec<&std::ffi::OsStr> = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(p) => parts.push(p),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(parts.iter().collect())
}

/// Reads a file named by the model at `model`, with the caps of [`read_capped`]; for a
/// reference inside the folder, also after following symbolic links.
pub fn read_ref(model: &Path, file: &FileRef, options: &LoadOptions) -> Result<Vec<u8>> {
    let folder = model.parent().unwrap_or_else(|| Path::new(""));
    let full = folder.join(&file.path);
    if options.files.is_some() {
        // In memory there are no links to follow: the lexical check was the whole rule.
        return read_model(&full, options);
    }
    if file.inside && !options.allow_outside_paths {
        let canonical = |path: &Path| {
            let path = if path.as_os_str().is_empty() {
                Path::new(".")
            } else {
                path
            };
            std::fs::canonicalize(path).map_err(|source| SimError::Io {
                path: path.to_owned(),
                source,
            })
        };
        let base = canonical(folder)?;
        let real = canonical(&full)?;
        if !real.starts_with(&base) {
            return Err(outside(model, &file.what, &file.uri));
        }
    }
    read_capped(&full, options.max_file_bytes)
}

/// Reads the mesh file (or a file it names) at `path`: from [`LoadOptions::files`] when
/// set, else from disk by [`read_capped`]; either way at most `max_file_bytes`.
pub fn read_model(path: &Path, options: &LoadOptions) -> Result<Vec<u8>> {
    let Some(files) = &options.files else {
        return read_capped(path, options.max_file_bytes);
    };
    let bytes = files.get(path).ok_or_else(|| SimError::Io {
        path: path.to_owned(),
        source: not_found(),
    })?;
    let max = options.max_file_bytes;
    if bytes.len() as u64 > max {
        return Err(SimError::mesh(
            path,
            format!(
                "the file has {} bytes, over the limit of {max} bytes for mesh files",
                bytes.len()
            ),
        ));
    }
    Ok(bytes.to_vec())
}

/// Reads a whole mesh file after checking, before opening it, that it is a regular file
/// (a FIFO or a device would block or never end) of at most `max_bytes` bytes.
pub fn read_capped(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    read_regular_file(path, max_bytes, "mesh").map_err(|e| match e {
        ReadError::Io(source) => SimError::Io {
            path: path.to_owned(),
            source,
        },
        ReadError::Refused(reason) => SimError::mesh(path, reason),
    })
}

/// Why [`read_regular_file`] gave up.
#[derive(Debug)]
pub(crate) enum ReadError {
    /// The operating system's error.
    Io(std::io::Error),
    /// Not a regular file, or too big: in words.
    Refused(String),
}

/// [`read_capped`] for any `kind` of file (the word used in the message).
pub(crate) fn read_regular_file(
    path: &Path,
    max_bytes: u64,
    kind: &str,
) -> std::result::Result<Vec<u8>, ReadError> {
    let io = ReadError::Io;
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::Refused(format!(
            "{}, not a regular file",
            file_kind(&meta.file_type())
        )));
    }
    let too_big = |len: u64| {
        ReadError::Refused(format!(
            "the file has {len} bytes, over the limit of {max_bytes} bytes for {kind} files"
        ))
    };
    if meta.len() > max_bytes {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    // The file may grow after the check: read one byte past the cap to notice.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// What a file that is not a regular file is, in words.
fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return "it is a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "it is a device";
        }
        if t.is_socket() {
            return "it is a socket";
        }
    }
    if t.is_dir() {
        "it is a folder"
    } else {
        "it is a special file"
    }
}
