//! A motion-blurred view: the sub-frames of the current frame drawn one by one and
//! averaged in linear light on the GPU, as `exploder render` does
//! (`exploder_render::motion_blur`), into the view's own target.

use exploder_render::motion_blur::Accumulator;
use exploder_render::{DrawPath, View};

use super::{DrawSource, Gpu, Overlays, drawn_chunks};

/// What the view draws: one state, or the sub-frames of a blurred frame.
pub enum Frame<'a> {
    /// One state (or nothing).
    Sharp(Option<DrawSource<'a>>),
    /// The sub-frames of a blurred frame.
    Blurred(&'a mut dyn SubFrames),
}

/// The sub-frames of a blurred frame, stepped by the caller: the engine moves between
/// them, so their states cannot be borrowed at once.
pub trait SubFrames {
    /// Changes whenever the blurred frame would look different (its frame, its state,
    /// the blur settings); a frame of an equal version is not drawn again.
    fn version(&self) -> u64;

    /// How many sub-frames [`SubFrames::each`] visits.
    fn count(&self) -> usize;

    /// Calls `draw` with each sub-frame's state and weight (its share of the samples),
    /// in order. Each sub-frame's source needs a version of its own, so that its
    /// state is uploaded.
    fn each(
        &mut self,
        draw: &mut dyn FnMut(DrawSource<'_>, f32) -> Result<(), String>,
    ) -> Result<(), String>;
}

impl Gpu {
    /// Draws the sub-frames of `frames` into the view's sum, then their mean into the
    /// target and its display copy. One submission per sub-frame: the uniforms,
    /// instances and state are queue writes that apply to the next submission.
    pub(super) fn draw_blurred(
        &mut self,
        view: &View,
        scene: Overlays<'_>,
        frames: &mut dyn SubFrames,
    ) -> Result<(), String> {
        if self.renderer.path() == DrawPath::VertexBuffers {
            return self.draw_middle(view, scene, frames);
        }
        let device = self.state.device.clone();
        let queue = self.state.queue.clone();
        if self.sum.is_none()
            && let Some((target, _)) = &self.target
        {
            self.sum = Some(Accumulator::new(&device, target).map_err(|e| e.to_string())?);
        }
        let count = frames.count();
        let mut drawn = 0usize;
        frames.each(&mut |source, weight| {
            let version = self.sync_source(&device, &queue, Some(source), view.look.as_ref());
            let (Some((target, display)), Some(sum)) = (&self.target, &self.sum) else {
                return Ok(());
            };
            self.renderer
                .set_colliders(&device, &queue, scene.colliders);
            self.renderer
                .prepare(&device, &queue, view, scene.spheres, target.aspect());
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("exploder viewer sub-frame"),
            });
            let chunks = drawn_chunks(&self.cpu, &self.gpu, version);
            self.renderer.encode(&mut encoder, target, chunks);
            sum.accumulate(&queue, &mut encoder, weight, drawn == 0);
            drawn += 1;
            if drawn == count {
                sum.resolve(&mut encoder);
                display.copy_from(&mut encoder, target);
            }
            queue.submit([encoder.finish()]);
            Ok(())
        })
    }

    /// The vertex-buffer path has no motion blur (its sum is a compute pass): the middle
    /// sub-frame is drawn sharp.
    fn draw_middle(
        &mut self,
        view: &View,
        scene: Overlays<'_>,
        frames: &mut dyn SubFrames,
    ) -> Result<(), String> {
        let device = self.state.device.clone();
        let queue = self.state.queue.clone();
        let middle = frames.count() / 2;
        let mut i = 0;
        frames.each(&mut |source, _| {
            if i == middle {
                let version = self.sync_source(&device, &queue, Some(source), view.look.as_ref());
                self.draw_sharp(view, scene, version);
            }
            i += 1;
            Ok(())
        })
    }
}
