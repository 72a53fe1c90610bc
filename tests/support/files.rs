//! Looking at what a run left in a folder.

use std::path::Path;

/// The name of every entry of `dir`, sorted; panics when `dir` cannot be read.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("the folder can be read")
        .map(|e| {
            e.expect("a folder entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}
