//! Motion blur as shutter sampling: each output frame is the weighted mean of sub-frames
//! the simulation itself produced while the shutter was open ([`MotionBlur::sub_frames`]),
//! accumulated on the GPU in linear light ([`Accumulator`]).

mod accumulate;

pub use accumulate::Accumulator;

use exploder_sim::Scene;

/// `[render] motion_blur_samples` and `shutter`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionBlur {
    /// Sub-frames per frame; 0 and 1 mean off.
    pub samples: u32,
    /// Open time as a fraction of the output frame interval, centred on the frame's time.
    pub shutter: f32,
}

impl Default for MotionBlur {
    /// Off, with the scene format's default shutter.
    fn default() -> Self {
        let r = exploder_sim::scene::RenderSpec::default();
        MotionBlur {
            samples: r.motion_blur_samples,
            shutter: r.shutter,
        }
    }
}

/// One sub-frame of a blurred frame: a step the simulation reaches, and how many of the
/// frame's samples landed on it (its weight is `count / samples`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SubFrame {
    /// The simulation step drawn.
    pub step: u64,
    /// Samples that rounded to this step.
    pub count: u32,
}

/// How [`crate::Offscreen::submit_sub_frame`] adds one sub-frame into a frame's sum.
#[derive(Clone, Copy, Debug)]
pub struct SubFrameDraw<'a> {
    /// The frame's sum.
    pub sum: &'a Accumulator,
    /// The sub-frame's weight: its count over the frame's samples.
    pub weight: f32,
    /// The frame's first sub-frame: starts the sum.
    pub first: bool,
    /// The frame's last sub-frame: the sum is written into the target and read back.
    pub last: bool,
}

impl MotionBlur {
    /// The scene's settings (off without a `[render]` table).
    pub fn of_scene(scene: &Scene) -> MotionBlur {
        let r = scene.render.clone().unwrap_or_default();
        MotionBlur {
            samples: r.motion_blur_samples,
            shutter: r.shutter,
        }
    }

    /// Whether frames are blurred (more than one sample).
    pub fn is_on(&self) -> bool {
        self.samples > 1
    }

    /// The sub-frames of frame `k` of a run at `fps` output frames per second, in step
    /// order. Sample `i` of `N` is at `k/fps + (shutter/fps)·((i + 0.5)/N − 0.5)`, clamped
    /// at 0 and rounded to the simulation's step like a frame's time
    /// ([`Scene::steps_until`]); samples on the same step are one sub-frame. Off, the one
    /// sub-frame is the frame's own step.
    pub fn sub_frames(&self, scene: &Scene, fps: f32, k: u64) -> Vec<SubFrame> {
        if !self.is_on() {
            return vec![SubFrame {
                step: scene.steps_until(k as f32 / fps),
                count: 1,
            }];
        }
        let n = self.samples;
        let (fps, shutter) = (fps as f64, self.shutter as f64);
        let mut out: Vec<SubFrame> = Vec::new();
        for i in 0..n {
            let offset = shutter / fps * ((i as f64 + 0.5) / n as f64 - 0.5);
            let t = (k as f64 / fps + offset).max(0.0);
            let step = scene.steps_until(t as f32);
            match out.last_mut() {
                Some(last) if last.step == step => last.count += 1,
                _ => out.push(SubFrame { step, count: 1 }),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(fps: f32, substeps: u32) -> Scene {
        let mut s = Scene::from_toml_str(
            "[mesh]\npath = \"m.obj\"\n",
            std::path::Path::new("blur.toml"),
        )
        .expect("a minimal scene parses");
        s.simulation.fps = fps;
        s.simulation.substeps = substeps;
        s
    }

    #[test]
    fn samples_spread_over_a_centred_shutter_and_round_to_steps() {
        // 24 frames/s, 10 substeps: h = 1/240 s; half a frame is 5 steps.
        let s = scene(24.0, 10);
        let blur = MotionBlur {
            samples: 4,
            shutter: 0.5,
        };
        // Frame 10 is step 100; samples at 100 + 5·(-0.375, -0.125, 0.125, 0.375).
        let steps: Vec<_> = blur
            .sub_frames(&s, 24.0, 10)
            .iter()
            .map(|f| f.step)
            .collect();
        assert_eq!(steps, [98, 99, 101, 102]);
        // Rounded to the nearest step: 98.125 → 98, 99.375 → 99, 100.625 → 101, 101.875 → 102.
        let total: u32 = blur.sub_frames(&s, 24.0, 10).iter().map(|f| f.count).sum();
        assert_eq!(total, 4);
    }

    #[test]
    fn samples_on_one_step_are_one_sub_frame_and_time_is_clamped_at_zero() {
        // 1 substep at 24 frames/s: a half-frame shutter spans half a step.
        let s = scene(24.0, 1);
        let blur = MotionBlur {
            samples: 8,
            shutter: 0.5,
        };
        assert_eq!(
            blur.sub_frames(&s, 24.0, 3),
            [SubFrame { step: 3, count: 8 }]
        );
        // Frame 0: the four samples before time 0 are clamped to step 0.
        let s = scene(24.0, 100);
        let f0 = blur.sub_frames(&s, 24.0, 0);
        assert_eq!(f0[0], SubFrame { step: 0, count: 4 });
        assert_eq!(f0.iter().map(|f| f.count).sum::<u32>(), 8);
        assert!(f0.windows(2).all(|w| w[0].step < w[1].step), "{f0:?}");
    }

    #[test]
    fn frames_only_move_forward_with_a_whole_frame_shutter() {
        let s = scene(30.0, 7);
        let blur = MotionBlur {
            samples: 16,
            shutter: 1.0,
        };
        let mut last = 0;
        for k in 0..40 {
            for f in blur.sub_frames(&s, 30.0, k) {
                assert!(f.step >= last, "frame {k}: step {} after {last}", f.step);
                last = f.step;
            }
        }
    }

    #[test]
    fn off_is_the_frame_step() {
        let s = scene(24.0, 10);
        for samples in [0, 1] {
            let blur = MotionBlur {
                samples,
                shutter: 0.5,
            };
            assert!(!blur.is_on());
            assert_eq!(
                blur.sub_frames(&s, 12.0, 5),
                [SubFrame {
                    step: s.steps_until(5.0 / 12.0),
                    count: 1
                }]
            );
        }
    }
}
