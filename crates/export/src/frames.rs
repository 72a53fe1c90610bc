//! Which frames a run covers, shared by `render`, `export` and the web build's
//! `exportGltf`: the whole run's frame count (`frames` or `duration` at `fps`) and the
//! frames of it one call produces (`start_frame ..= end_frame`). The messages name the
//! command line's flags, which the page's options mirror.

use std::ops::Range;

use exploder_sim::Scene;

/// The most frames a run starts unless told otherwise (`--max-frames`): a duration or
/// rate typed wrong should not start a job of days. `exploder_render::frame_loop` (not
/// built for wasm) has the same limit; the command line's tests hold the two equal.
pub const DEFAULT_MAX_FRAMES: u64 = 100_000;

/// A mistake in the timing or the frame range (a usage error: exit code 2).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct FramesError(pub String);

/// `--frames`, `--duration` and `--fps`, each `None` for the scene's own.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timing {
    /// Frames of the whole run (frame k at time k / fps).
    pub frames: Option<u64>,
    /// Seconds of the run: frames 0 ..= duration · fps.
    pub duration: Option<f32>,
    /// Frames per second of the output.
    pub fps: Option<f32>,
}

/// `--start-frame` and `--end-frame` (inclusive), `None` for the run's first and last.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame to produce.
    pub start_frame: Option<u64>,
    /// Last frame to produce, inclusive.
    pub end_frame: Option<u64>,
}

impl Timing {
    /// The output's frame rate and the frames of the run this call produces (`range`
    /// of the whole run); a run of more than `max_frames` frames is refused, with a
    /// hint that ends "to `verb` them".
    pub fn resolve(
        &self,
        scene: &Scene,
        range: &FrameRange,
        max_frames: u64,
        verb: &str,
    ) -> Result<(f32, Range<u64>), FramesError> {
        let fps = self.fps(scene)?;
        let total = self.frame_count(fps, scene)?;
        // The words of `exploder_render::frame_loop::check_frame_count`.
        if total > max_frames {
            return Err(FramesError(format!(
                "{total} frames requested, more than the limit of {max_frames}; \
                 pass --max-frames {total} (or more) to {verb} them"
            )));
        }
        Ok((fps, range.resolve(total)?))
    }

    /// The frame rate of the output: `fps`, else the scene's.
    fn fps(&self, scene: &Scene) -> Result<f32, FramesError> {
        let fps = self.fps.unwrap_or(scene.simulation.fps);
        if !fps.is_finite() || fps <= 0.0 {
            return Err(FramesError(format!(
                "--fps: must be a positive number, got {fps}"
            )));
        }
        Ok(fps)
    }

    /// Frames of the whole run: `frames`, else `duration · fps + 1` (frame 0 at t = 0
    /// and the last at `duration`), the duration being `duration` or the scene's.
    fn frame_count(&self, fps: f32, scene: &Scene) -> Result<u64, FramesError> {
        match (self.frames, self.duration) {
            (Some(0), _) => Err(FramesError("--frames: must be at least 1".into())),
            (Some(n), _) => Ok(n),
            (None, Some(d)) if !d.is_finite() || d < 0.0 => Err(FramesError(format!(
                "--duration: must be a time ≥ 0 in seconds, got {d}"
            ))),
            (None, d) => {
                Ok((d.unwrap_or(scene.simulation.duration) as f64 * fps as f64).round() as u64 + 1)
            }
        }
    }
}

impl FrameRange {
    /// The frames to produce out of a run of `total` frames (`0..total` by default).
    pub fn resolve(&self, total: u64) -> Result<Range<u64>, FramesError> {
        let last = total.saturating_sub(1);
        let start = self.start_frame.unwrap_or(0);
        let end = self.end_frame.unwrap_or(last);
        if end > last {
            return Err(FramesError(format!(
                "--end-frame: the run has frames 0 to {last} (--frames, --duration, --fps), got {end}"
            )));
        }
        if start > end {
            return Err(FramesError(format!(
                "--start-frame: must be at most the end frame {end}, got {start}"
            )));
        }
        Ok(start..end + 1)
    }
}
