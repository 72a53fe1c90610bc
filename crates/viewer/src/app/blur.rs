//! The viewport's motion blur: paused on a frame, the view shows it as `exploder render`
//! draws it, the mean of the sub-frames the simulation reaches while the shutter is open
//! (`MotionBlur::sub_frames`). Playing or catching up, it draws the sharp frame: a
//! blurred one costs the steps from the keyframe before the shutter opens and one draw
//! per sub-frame.

use std::hash::{Hash, Hasher};

use exploder_render::MotionBlur;
use exploder_render::motion_blur::SubFrame;

use super::ExploderApp;
use crate::timeline::Timeline;
use crate::viewport::{DrawSource, SubFrames};

/// Marks the versions of sub-frame sources: the viewer's own state versions count up
/// from 0 and never reach it.
const SUB_FRAME_BIT: u64 = 1 << 62;

/// The sub-frames of the timeline's current frame.
pub(super) struct TimelineSubFrames<'a> {
    timeline: &'a mut Timeline,
    sub_frames: Vec<SubFrame>,
    samples: u32,
    /// The fragment set and the drawn state's version (the frame's identity).
    scene_key: u64,
    version: u64,
    blur: MotionBlur,
    /// Counts every sub-frame drawn, so that each one's state is uploaded.
    drawn: &'a mut u64,
}

impl ExploderApp {
    /// The blur to draw the view with now: on in the scene, paused, at the target.
    pub(super) fn view_blur(&self) -> Option<MotionBlur> {
        let blur = MotionBlur::of_scene(&self.doc.scene);
        let settled = !self.playing && self.engine.frame() == self.target;
        (blur.is_on() && settled).then_some(blur)
    }
}

impl<'a> TimelineSubFrames<'a> {
    /// The sub-frames of `timeline`'s frame under `blur` at the scene's frame rate.
    pub(super) fn new(
        app_scene: &exploder_sim::Scene,
        timeline: &'a mut Timeline,
        blur: MotionBlur,
        (scene_key, version): (u64, u64),
        drawn: &'a mut u64,
    ) -> TimelineSubFrames<'a> {
        let fps = app_scene.simulation.fps;
        let sub_frames = blur.sub_frames(app_scene, fps, timeline.frame());
        TimelineSubFrames {
            timeline,
            sub_frames,
            samples: blur.samples,
            scene_key,
            version,
            blur,
            drawn,
        }
    }
}

impl SubFrames for TimelineSubFrames<'_> {
    fn version(&self) -> u64 {
        let mut h = std::hash::DefaultHasher::new();
        (self.scene_key, self.version, self.blur.samples).hash(&mut h);
        self.blur.shutter.to_bits().hash(&mut h);
        h.finish()
    }

    fn count(&self) -> usize {
        self.sub_frames.len()
    }

    fn each(
        &mut self,
        draw: &mut dyn FnMut(DrawSource<'_>, f32) -> Result<(), String>,
    ) -> Result<(), String> {
        let steps: Vec<u64> = self.sub_frames.iter().map(|f| f.step).collect();
        let (subs, samples, key) = (&self.sub_frames, self.samples, self.scene_key);
        let drawn = &mut *self.drawn;
        self.timeline.visit_steps(&steps, |engine, i| {
            *drawn += 1;
            let version = SUB_FRAME_BIT | *drawn;
            let source = match engine.gpu() {
                None => DrawSource::Cpu {
                    fragments: &engine.cpu().fragments,
                    key,
                    version,
                },
                Some((_, g)) => DrawSource::Gpu {
                    sim: g,
                    generation: (key << 20) ^ engine.generation(),
                    version,
                },
            };
            draw(source, subs[i].count as f32 / samples as f32)
        })
    }
}
