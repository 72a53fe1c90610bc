//! Which frames a run covers, shared by `render` and `export`: the whole run's frame
//! count (`--frames N | --duration S` at `--fps`) and the frames of it this call
//! produces (`--start-frame A --end-frame B`, inclusive, numbered as in the file names).

use std::ops::Range;

use exploder_export::{FrameRange, Timing};
use exploder_sim::Scene;
use indicatif::{ProgressBar, ProgressStyle};

use crate::usage::UsageError;

/// `--frames`, `--duration` and `--fps` (flattened into `render` and `export`; the
/// wording is `render`'s, `export` says it with `mut_arg`).
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct TimingArgs {
    /// Number of frames to render (frame k at time k / fps).
    #[arg(long, value_name = "N", conflicts_with = "duration")]
    pub frames: Option<u64>,
    /// Seconds to render: frames 0 ..= duration · fps (default: the scene's duration).
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f32>,
    /// Frames per second of the output (default: the scene's fps; the simulation keeps
    /// the scene's step).
    #[arg(long, value_name = "F")]
    pub fps: Option<f32>,
}

impl TimingArgs {
    /// The output's frame rate and the frames of the run this call produces (`range`
    /// of the whole run); a run of more than `max_frames` frames is refused, with a
    /// hint that ends "to `verb` them" ([`exploder_export::Timing::resolve`]).
    pub fn resolve(
        &self,
        scene: &Scene,
        range: &FrameRangeArgs,
        max_frames: u64,
        verb: &str,
    ) -> Result<(f32, Range<u64>), UsageError> {
        let timing = Timing {
            frames: self.frames,
            duration: self.duration,
            fps: self.fps,
        };
        timing
            .resolve(scene, &range.frames(), max_frames, verb)
            .map_err(|e| UsageError(e.0))
    }
}

/// The progress bar of a run of `frames` frames, each counted as `what` ("frames").
pub fn progress_bar(frames: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(frames);
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{bar:40.cyan/blue}} {{pos}}/{{len}} {what}  {{per_sec}}  ETA {{eta}}  {{elapsed_precise}}"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// `--start-frame` and `--end-frame` (flattened into `render` and `export`).
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct FrameRangeArgs {
    /// First frame to produce (default 0). The frames before it are simulated, not
    /// drawn, so a chunk is byte for byte those frames of one whole run.
    #[arg(long, value_name = "A")]
    pub start_frame: Option<u64>,
    /// Last frame to produce, inclusive (default: the run's last frame).
    #[arg(long, value_name = "B")]
    pub end_frame: Option<u64>,
}

impl FrameRangeArgs {
    /// True when either flag was given.
    pub fn is_set(&self) -> bool {
        self.start_frame.is_some() || self.end_frame.is_some()
    }

    /// The frames to produce out of a run of `total` frames (`0..total` by default).
    pub fn resolve(&self, total: u64) -> Result<Range<u64>, UsageError> {
        self.frames().resolve(total).map_err(|e| UsageError(e.0))
    }

    fn frames(&self) -> FrameRange {
        FrameRange {
            start_frame: self.start_frame,
            end_frame: self.end_frame,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn range(a: Option<u64>, b: Option<u64>) -> FrameRangeArgs {
        FrameRangeArgs {
            start_frame: a,
            end_frame: b,
        }
    }

    #[test]
    fn the_frame_cap_is_the_frame_loops() {
        use exploder_render::frame_loop::{DEFAULT_MAX_FRAMES, check_frame_count};
        assert_eq!(exploder_export::DEFAULT_MAX_FRAMES, DEFAULT_MAX_FRAMES);
        let scene: Scene = toml::from_str("[mesh]\npath = \"m.obj\"\n").unwrap();
        let timing = TimingArgs {
            frames: Some(11),
            ..Default::default()
        };
        let e = timing.resolve(&scene, &range(None, None), 10, "render");
        let words = check_frame_count(11, 10).unwrap_err().to_string();
        assert_eq!(
            e.unwrap_err().to_string(),
            format!("{words}; pass --max-frames 11 (or more) to render them")
        );
    }

    #[test]
    fn ranges_are_inclusive_and_checked_against_the_run() {
        assert_eq!(range(None, None).resolve(20).unwrap(), 0..20);
        assert_eq!(range(Some(10), None).resolve(20).unwrap(), 10..20);
        assert_eq!(range(None, Some(9)).resolve(20).unwrap(), 0..10);
        assert_eq!(range(Some(19), Some(19)).resolve(20).unwrap(), 19..20);
        let e = range(None, Some(20)).resolve(20).unwrap_err().to_string();
        assert!(e.contains("frames 0 to 19") && e.contains("got 20"), "{e}");
        let e = range(Some(5), Some(4)).resolve(20).unwrap_err().to_string();
        assert!(
            e.starts_with("--start-frame") && e.contains("end frame 4"),
            "{e}"
        );
        let e = range(Some(20), None).resolve(20).unwrap_err().to_string();
        assert!(e.starts_with("--start-frame"), "{e}");
    }
}
