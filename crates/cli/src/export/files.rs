//! Where an export goes: the output paths (`.glb`, or `.gltf` plus `.bin`), the
//! overwrite rule of `render` ([`Existing`]) and files written under a temporary
//! name, opened before the simulation (an unwritable output fails at once) and
//! renamed into place only when complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use exploder_render::frame_loop::{Existing, FrameLoopError};
use exploder_render::output::temp_path_for;

use super::ExportError;
use crate::usage::UsageError;

/// The files of one export.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// The `.glb`, or the `.gltf` JSON.
    pub main: PathBuf,
    /// The `.bin` beside the `.gltf` (same stem), with `--gltf`.
    pub bin: Option<PathBuf>,
}

impl Outputs {
    /// The outputs for `-o` (default `out/<scene stem>.glb` or `.gltf`); the extension
    /// must match the format.
    pub fn new(out: Option<&Path>, scene: &Path, gltf: bool) -> Result<Outputs, UsageError> {
        let ext = if gltf { "gltf" } else { "glb" };
        let main = match out {
            Some(p) => p.to_owned(),
            None => {
                let stem = scene
                    .file_stem()
                    .map_or("scene".into(), |s| s.to_string_lossy());
                PathBuf::from("out").join(format!("{stem}.{ext}"))
            }
        };
        let got = main.extension().map(|e| e.to_string_lossy().to_lowercase());
        if got.as_deref() != Some(ext) {
            let hint = match gltf {
                true => "--gltf writes FILE.gltf and FILE.bin",
                false => "pass --gltf for JSON plus .bin",
            };
            return Err(UsageError(format!(
                "-o {}: the file name must end in .{ext} ({hint})",
                main.display()
            )));
        }
        let bin = gltf.then(|| main.with_extension("bin"));
        Ok(Outputs { main, bin })
    }

    /// Every file, the main one first.
    pub fn all(&self) -> impl Iterator<Item = &Path> {
        std::iter::once(self.main.as_path()).chain(self.bin.as_deref())
    }

    /// The `.bin`'s URI as the `.gltf` names it: its file name, percent-encoded.
    pub fn bin_uri(&self) -> Option<String> {
        let name = self
            .bin
            .as_ref()?
            .file_name()?
            .to_string_lossy()
            .into_owned();
        Some(exploder_export::bin_uri(&name))
    }

    /// The overwrite rule: with [`Existing::Refuse`], an error naming the first output
    /// that exists.
    pub fn check(&self, existing: Existing) -> Result<(), FrameLoopError> {
        refuse_existing(self.all(), existing)
    }
}

/// The overwrite rule for any set of outputs: with [`Existing::Refuse`], an error naming
/// the first of `paths` that exists (a dangling link counts: it would be replaced).
pub fn refuse_existing<'a>(
    paths: impl Iterator<Item = &'a Path>,
    existing: Existing,
) -> Result<(), FrameLoopError> {
    if existing != Existing::Refuse {
        return Ok(());
    }
    let found: Vec<&Path> = paths.filter(|p| p.symlink_metadata().is_ok()).collect();
    match found.first() {
        Some(first) => Err(FrameLoopError::Exists {
            first: first.to_path_buf(),
            more: found.len() - 1,
        }),
        None => Ok(()),
    }
}

/// A file being written under its temporary name; removed unless committed.
pub struct Pending {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl Pending {
    /// Creates `path`'s folder and its temporary file.
    pub fn create(path: &Path) -> Result<Pending, ExportError> {
        let err = |e: std::io::Error| ExportError::Write {
            path: path.to_owned(),
            reason: e.to_string(),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(err)?;
        }
        let tmp = temp_path_for(path);
        let file = File::create(&tmp).map_err(err)?;
        Ok(Pending {
            path: path.to_owned(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// Writes the whole content through `write`, then renames the file into place.
    pub fn commit(
        mut self,
        write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
    ) -> Result<(), ExportError> {
        self.append(write)?;
        self.finish()
    }

    /// Writes more of the content through `write` (a streamed file: the rest follows);
    /// still under the temporary name.
    pub fn append<T, E: ToString>(
        &mut self,
        write: impl FnOnce(&mut BufWriter<File>) -> Result<T, E>,
    ) -> Result<T, ExportError> {
        let path = &self.path;
        let err = |reason: String| ExportError::Write {
            path: path.clone(),
            reason,
        };
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| err("written after it was finished".into()))?;
        write(w).map_err(|e| err(e.to_string()))
    }

    /// Flushes the content written so far to the temporary file (a full disk fails
    /// here, so a set of files can all be flushed before any is renamed).
    pub fn flush(&mut self) -> Result<(), ExportError> {
        self.append(|w| w.flush())
    }

    /// Appends the content of `other` (a side file never renamed into place, removed
    /// when dropped), read back from its temporary file.
    pub fn append_from(&mut self, mut other: Pending) -> Result<(), ExportError> {
        other.flush()?;
        let read = File::open(&other.tmp);
        self.append(|w| read.and_then(|mut r| std::io::copy(&mut r, w).map(drop)))
    }

    /// Flushes the content written so far and renames the file into place.
    pub fn finish(mut self) -> Result<(), ExportError> {
        self.flush()?;
        let err = |reason: String| ExportError::Write {
            path: self.path.clone(),
            reason,
        };
        let w = self
            .writer
            .take()
            .ok_or_else(|| err("finished twice".into()))?;
        let file = w.into_inner().map_err(|e| err(e.error().to_string()))?;
        file.sync_data().ok();
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| err(e.to_string()))?;
        self.tmp = PathBuf::new();
        Ok(())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn outputs_follow_the_format_and_name_the_bin_beside_the_json() {
        let scene = Path::new("assets/scenes/two_bombs.toml");
        let o = Outputs::new(None, scene, false).unwrap();
        assert_eq!(o.main, Path::new("out/two_bombs.glb"));
        assert_eq!(o.bin, None);
        let o = Outputs::new(Some(Path::new("a b/x y.gltf")), scene, true).unwrap();
        assert_eq!(o.bin.as_deref(), Some(Path::new("a b/x y.bin")));
        assert_eq!(o.bin_uri().as_deref(), Some("x%20y.bin"));
        let e = Outputs::new(Some(Path::new("x.gltf")), scene, false).unwrap_err();
        assert!(e.to_string().contains("pass --gltf"), "{e}");
        let e = Outputs::new(Some(Path::new("x.glb")), scene, true).unwrap_err();
        assert!(e.to_string().contains("must end in .gltf"), "{e}");
    }
}
