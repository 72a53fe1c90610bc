//! The frame loop's file rules: frames are `frame_00000.png`, … in one folder
//! ([`frame_file_name`]), every file is written under a temporary name and renamed
//! when complete ([`crate::output::write_atomically`]), and a run refuses to replace
//! any of its outputs that already exist unless told to ([`Existing`]), and to start
//! more than [`DEFAULT_MAX_FRAMES`] frames unless allowed, before anything renders.

use std::ops::Range;
use std::path::{Path, PathBuf};

use exploder_gpu::GpuError;

use crate::error::RenderError;
use crate::output::read_png;
use crate::readback::Image;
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
    /// More frames were asked for than the run allows.
    #[error("{frames} frames requested, more than the limit of {max}")]
    TooManyFrames {
        /// Frames requested.
        frames: u64,
        /// The limit.
        max: u64,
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

/// The most frames a run starts unless told otherwise: a duration or rate typed wrong
/// should not start a job of days.
pub const DEFAULT_MAX_FRAMES: u64 = 100_000;

/// What a run does with outputs that already exist.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Existing {
    /// Refuse to start when any exists.
    #[default]
    Refuse,
    /// Replace them all.
    Replace,
    /// Keep every frame that decodes as a PNG of the run's size and render only the
    /// others (missing or broken ones are replaced); the GIF, made from all the frames,
    /// is replaced. Frames are deterministic, so the result is the uninterrupted run's.
    Resume,
}

/// The frame cap: an error when `frames` is above `max`.
pub fn check_frame_count(frames: u64, max: u64) -> Result<(), FrameLoopError> {
    if frames > max {
        return Err(FrameLoopError::TooManyFrames { frames, max });
    }
    Ok(())
}

/// The overwrite rule: with [`Existing::Refuse`], an error naming the first of the
/// frames numbered `frames` in `dir` (and the GIF) that already exists.
pub fn check_outputs(
    dir: &Path,
    frames: Range<u64>,
    gif: Option<&Path>,
    existing: Existing,
) -> Result<(), FrameLoopError> {
    if existing != Existing::Refuse {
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

/// A frame that a resumed run keeps: `path` decodes as a PNG of `size`. Anything else
/// (missing, truncated, another size, not a PNG) is rendered again.
pub fn kept_frame(path: &Path, size: (u32, u32)) -> Option<Image> {
    if !path.symlink_metadata().is_ok_and(|m| m.is_file()) {
        return None;
    }
    read_png(path)
        .ok()
        .filter(|image| (image.width, image.height) == size)
}

/// Removes the temporary files of frames that a killed run (SIGKILL, a power cut) left
/// in `dir`: `.frame_00000.png.tmp-<pid>`, … (see [`crate::output::temp_path_for`]).
/// Only a resumed run does this: it takes the folder over from the run before it.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(".frame_")
            && name.contains(".png.tmp-")
            && entry.file_type().is_ok_and(|t| t.is_file())
        {
            let _ = std::fs::remove_file(entry.path());
        }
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
        assert!(
            check_outputs(&dir, 0..3, None, Existing::Refuse).is_ok(),
            "empty folder"
        );
        std::fs::write(dir.join("frame_00002.png"), b"x").unwrap();
        std::fs::write(dir.join("frame_00001.png"), b"x").unwrap();
        std::fs::write(dir.join("frame_00009.png"), b"x").unwrap();
        std::fs::write(dir.join("notes.txt"), b"x").unwrap();
        let e = check_outputs(&dir, 0..3, None, Existing::Refuse).unwrap_err();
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
        assert!(
            check_outputs(&dir, 3..5, None, Existing::Refuse).is_ok(),
            "a chunk of frames 3 and 4"
        );
        match check_outputs(&dir, 2..3, None, Existing::Refuse).unwrap_err() {
            FrameLoopError::Exists { first, more } => {
                assert_eq!((first, more), (dir.join("frame_00002.png"), 0));
            }
            other => panic!("{other:?}"),
        }
        assert!(check_outputs(&dir, 0..3, None, Existing::Replace).is_ok());
        assert!(check_outputs(&dir, 0..3, None, Existing::Resume).is_ok());
        assert!(
            check_outputs(&dir, 0..1, None, Existing::Refuse).is_ok(),
            "only frame 0"
        );
        let gif = dir.join("a.gif");
        std::fs::write(&gif, b"x").unwrap();
        let e = check_outputs(&dir, 0..1, Some(&gif), Existing::Refuse).unwrap_err();
        assert!(e.to_string().starts_with(&gif.display().to_string()), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_frame_cap_names_the_request_and_the_limit() {
        assert!(check_frame_count(DEFAULT_MAX_FRAMES, DEFAULT_MAX_FRAMES).is_ok());
        let e = check_frame_count(DEFAULT_MAX_FRAMES + 1, DEFAULT_MAX_FRAMES).unwrap_err();
        assert_eq!(
            e.to_string(),
            "100001 frames requested, more than the limit of 100000"
        );
    }

    #[test]
    fn a_resumed_run_keeps_only_frames_that_decode_at_its_size() {
        let dir = tempdir("kept");
        let image = Image {
            width: 2,
            height: 1,
            rgba: vec![255, 0, 0, 255, 0, 255, 0, 255],
        };
        let good = dir.join(frame_file_name(0));
        write_png(&image, &good).unwrap();
        assert_eq!(kept_frame(&good, (2, 1)), Some(image));
        assert_eq!(kept_frame(&good, (1, 2)), None, "another size");
        let bytes = std::fs::read(&good).unwrap();
        let cut = dir.join(frame_file_name(1));
        std::fs::write(&cut, &bytes[..bytes.len() - 5]).unwrap(); // IEND cut
        assert_eq!(kept_frame(&cut, (2, 1)), None, "truncated");
        assert_eq!(kept_frame(&dir.join(frame_file_name(2)), (2, 1)), None);
        std::fs::create_dir(dir.join(frame_file_name(3))).unwrap();
        assert_eq!(kept_frame(&dir.join(frame_file_name(3)), (2, 1)), None);
        let stale = temp_path_for(&dir.join(frame_file_name(4)));
        std::fs::write(&stale, b"half a frame").unwrap();
        std::fs::write(dir.join(".notes.tmp-1"), b"not ours").unwrap();
        remove_stale_temporaries(&dir);
        assert!(!stale.exists());
        assert!(dir.join(".notes.tmp-1").exists());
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
