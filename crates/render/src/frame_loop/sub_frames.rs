//! The frame loop's motion blur: a frame drawn as its sub-frames
//! ([`MotionBlur::sub_frames`](crate::motion_blur::MotionBlur::sub_frames)), each a step
//! the engine reaches on its way forward, summed on the GPU and read back once.

use exploder_engine::Engine;

use super::{FrameLoopError, Frames, InFlight, Source};
use crate::Offscreen;
use crate::motion_blur::{SubFrame, SubFrameDraw};
use crate::readback::Pending;
use crate::sink::FrameSink;

impl Frames<'_> {
    /// Frame `k`'s sub-frames (one, at its own step, without motion blur).
    pub(super) fn sub_frames_of(&self, k: u64) -> Vec<SubFrame> {
        self.job
            .motion_blur
            .sub_frames(&self.job.scene, self.job.fps, k)
    }

    /// The step of frame `k`'s first sub-frame.
    pub(super) fn first_sub_frame_step(&self, k: u64) -> u64 {
        self.sub_frames_of(k)
            .first()
            .map_or_else(|| self.step_of(k), |f| f.step)
    }

    /// Steps `engine` through frame `k`'s sub-frames without drawing them (a frame
    /// before a chunk, or kept by a resumed run), stopping where a drawing run stops so
    /// the later frames are the same bytes.
    pub(super) fn pass_sub_frames(
        &mut self,
        engine: &mut Engine,
        k: u64,
    ) -> Result<(), FrameLoopError> {
        if self.blur.is_none() {
            return Ok(());
        }
        for f in self.sub_frames_of(k) {
            self.simulate_to(engine, f.step)?;
        }
        Ok(())
    }

    /// Draws frame `k` (the engine is at its first sub-frame's step) and returns its
    /// readback ticket.
    pub(super) fn submit_frame(
        &mut self,
        engine: &mut Engine,
        off: &mut Offscreen,
        source: &Source,
        sink: &mut FrameSink,
        in_flight: &mut InFlight,
        k: u64,
    ) -> Result<Pending, FrameLoopError> {
        let pending = match self.blur {
            Some(_) => Some(self.submit_blurred(engine, off, source, sink, in_flight, k)?),
            None => self.submit(engine, off, source, sink, in_flight, None)?,
        };
        pending.ok_or_else(|| no_readback(k))
    }

    /// Draws frame `k` as its sub-frames, each weighted by its share of the samples,
    /// stepping the engine forward to each; the last one's readback ticket is the
    /// frame's.
    pub(super) fn submit_blurred(
        &mut self,
        engine: &mut Engine,
        off: &mut Offscreen,
        source: &Source,
        sink: &mut FrameSink,
        in_flight: &mut InFlight,
        k: u64,
    ) -> Result<Pending, FrameLoopError> {
        let subs = self.sub_frames_of(k);
        let samples = self.job.motion_blur.samples as f32;
        let mut pending = None;
        for (i, f) in subs.iter().enumerate() {
            self.simulate_to(engine, f.step)?;
            // Taken out for the draw, which borrows the loop's state mutably.
            let Some(sum) = self.blur.take() else {
                break;
            };
            let sub = SubFrameDraw {
                sum: &sum,
                weight: f.count as f32 / samples,
                first: i == 0,
                last: i + 1 == subs.len(),
            };
            let drawn = self.submit(engine, off, source, sink, in_flight, Some(sub));
            self.blur = Some(sum);
            pending = drawn?;
        }
        pending.ok_or_else(|| no_readback(k))
    }
}

fn no_readback(k: u64) -> FrameLoopError {
    FrameLoopError::Render(crate::RenderError::Readback(format!(
        "frame {k} was drawn without a readback"
    )))
}
