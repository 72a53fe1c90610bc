//! The frame loop's file rules: frames are `frame_00000.png`, … in one folder
//! ([`frame_file_name`]), every file is written under a temporary name and renamed
//! when complete ([`crate::output::write_atomically`]), and a run refuses to replace
//! any of its outputs that already exist unless told to, before anything renders.

use std::path::{Path, PathBuf};

use exploder_gpu::GpuError;

use crate::error::RenderError;
use crate::sink::existing_outputs;

pub use crate::sink::frame_file_name;

/// Why a frame loop stopped.
#[derive(Debug, thiserror::Error)]
pub enum FrameLoopError {
    /// Outputs of this run exist and overwriting was not allowed.
    #[error("{}: already exists{}", first.display(), more_text(*more))]
    Exists {
        /// The first existing output.
        first: PathBuf,
        /// How many more of this run's outputs exist.
        more: usize,
    },
    /// The output folder cannot be created.
    #[error("{}: cannot create the folder: {reason}", dir.display())]
    CreateDir {
        /// The folder.
        dir: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// Rendering, reading back or writing failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The simulation failed.
    #[error(transparent)]
    Engine(#[from] GpuError),
}

fn more_text(more: usize) -> String {
    match more {
        0 => String::new(),
        n => format!(" (and {n} more of this run's outputs)"),
    }
}

/// The overwrite rule: unless `overwrite`, an error naming the first of the `frames`
/// frames in `dir` (and the GIF) that already exists.
pub fn check_outputs(
    dir: &Path,
    frames: u64,
    gif: Option<&Path>,
    overwrite: bool,
) -> Result<(), FrameLoopError> {
    if overwrite {
        return Ok(());
    }
    let existing = existing_outputs(dir, frames, gif);
    match existing.first() {
        Some(first) => Err(FrameLoopError::Exists {
            first: first.clone(),
            more: existing.len() - 1,
        }),
        None => Ok(()),
    }
}

/// Creates `dir` (and its parents) if missing.
pub fn create_dir(dir: &Path) -> Result<(), FrameLoopError> {
    std::fs::create_dir_all(dir).map_err(|e| FrameLoopError::CreateDir {
        dir: dir.to_owned(),
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::output::{temp_path_for, write_png};
    use crate::readback::Image;

    fn tempdir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("exploder-frame-loop-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn frames_are_named_with_five_digits() {
        assert_eq!(frame_file_name(0), "frame_00000.png");
        assert_eq!(frame_file_name(7), "frame_00007.png");
        assert_eq!(frame_file_name(99_999), "frame_99999.png");
    }

    #[test]
    fn existing_frames_are_refused_unless_overwriting() {
        let dir = tempdir("overwrite");
        assert!(check_outputs(&dir, 3, None, false).is_ok(), "empty folder");
        std::fs::write(dir.join("frame_00002.png"), b"x").unwrap();
        std::fs::write(dir.join("frame_00001.png"), b"x").unwrap();
        std::fs::write(dir.join("frame_00009.png"), b"x").unwrap();
        std::fs::write(dir.join("notes.txt"), b"x").unwrap();
        let e = check_outputs(&dir, 3, None, false).unwrap_err();
        match &e {
            FrameLoopError::Exists { first, more } => {
                assert_eq!(first, &dir.join("frame_00001.png"));
                assert_eq!(*more, 1, "frame 9 is not part of a 3-frame run");
            }
            other => panic!("{other:?}"),
        }
        let text = e.to_string();
        assert!(
            text.contains("frame_00001.png: already exists (and 1 more"),
            "{text}"
        );
        assert!(check_outputs(&dir, 3, None, true).is_ok());
        assert!(check_outputs(&dir, 1, None, false).is_ok(), "only frame 0");
        let gif = dir.join("a.gif");
        std::fs::write(&gif, b"x").unwrap();
        let e = check_outputs(&dir, 1, Some(&gif), false).unwrap_err();
        assert!(e.to_string().starts_with(&gif.display().to_string()), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn frames_are_written_whole_or_not_at_all() {
        let dir = tempdir("atomic");
        let path = dir.join(frame_file_name(0));
        let image = Image {
            width: 2,
            height: 1,
            rgba: vec![255, 0, 0, 255, 0, 255, 0, 255],
        };
        write_png(&image, &path).unwrap();
        assert_eq!(crate::output::read_png(&path).unwrap(), image);
        assert!(!temp_path_for(&path).exists(), "the temporary name is gone");
        // A failed write (a pixel buffer too short for its size) leaves the old file.
        let broken = Image {
            width: 4,
            height: 4,
            rgba: vec![0; 4],
        };
        assert!(write_png(&broken, &path).is_err());
        assert_eq!(crate::output::read_png(&path).unwrap(), image);
        assert!(!temp_path_for(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
