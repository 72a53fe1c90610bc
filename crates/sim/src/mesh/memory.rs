//! Files held in memory instead of on disk: a page that is handed a scene and its mesh
//! (the browser build), or a test. The loaders read them through the same caps and folder
//! rule as files on disk, so a model behaves, and fails, alike from either.

use std::collections::BTreeMap;
use std::path::{Component, Path};

/// Files keyed by their path relative to the scene's folder, `/`-separated, with `.` and
/// inner `..` applied (`a/./b/../c.obj` is `a/c.obj`; a leading `../x.obj` stays).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MemoryFiles {
    files: BTreeMap<String, Vec<u8>>,
}

impl MemoryFiles {
    /// No files.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the file at `key` (normalised by [`key_of`]).
    pub fn insert(&mut self, key: &str, bytes: Vec<u8>) {
        self.files.insert(key_of(Path::new(key)), bytes);
    }

    /// The file at `path`, if held.
    pub fn get(&self, path: &Path) -> Option<&[u8]> {
        self.files.get(&key_of(path)).map(Vec::as_slice)
    }

    /// The keys held, sorted.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.files.keys().map(String::as_str)
    }

    /// How many files are held.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether no file is held.
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }
}

impl FromIterator<(String, Vec<u8>)> for MemoryFiles {
    fn from_iter<I: IntoIterator<Item = (String, Vec<u8>)>>(iter: I) -> Self {
        let mut files = MemoryFiles::new();
        for (k, v) in iter {
            files.insert(&k, v);
        }
        files
    }
}

/// The key of `path`: its parts joined with `/`, without `.`, each `..` applied to the
/// part before it and kept where there is none (a root or prefix is kept as a leading
/// `/`, so an absolute path never matches a relative key).
pub fn key_of(path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut absolute = false;
    for c in path.components() {
        match c {
            Component::Normal(p) => parts.push(p.to_string_lossy().into_owned()),
            Component::CurDir => {}
            Component::ParentDir => match parts.last().map(String::as_str) {
                Some("..") | None => parts.push("..".to_owned()),
                Some(_) => {
                    parts.pop();
                }
            },
            Component::RootDir | Component::Prefix(_) => absolute = true,
        }
    }
    let joined = parts.join("/");
    if absolute {
        format!("/{joined}")
    } else {
        joined
    }
}

/// The error a missing file gives, worded as the operating system words it on Linux so
/// that a page reports what the command line would.
pub(crate) fn not_found() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::NotFound,
        "No such file or directory (os error 2)",
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn keys_are_normalised_lexically() {
        assert_eq!(key_of(Path::new("a/./b/../c.obj")), "a/c.obj");
        assert_eq!(key_of(Path::new("./x.obj")), "x.obj");
        assert_eq!(
            key_of(Path::new("../meshes/bunny.obj")),
            "../meshes/bunny.obj"
        );
        assert_eq!(key_of(Path::new("../../a/../b")), "../../b");
        assert_eq!(key_of(Path::new("/etc/passwd")), "/etc/passwd");
        let mut files = MemoryFiles::new();
        files.insert("./m/a.obj", b"v".to_vec());
        assert_eq!(files.get(Path::new("m/x/../a.obj")), Some(&b"v"[..]));
        assert_eq!(files.get(Path::new("a.obj")), None);
        assert_eq!(files.keys().collect::<Vec<_>>(), ["m/a.obj"]);
    }
}
