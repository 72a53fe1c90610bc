//! Frame timing: smoothed for the Stats section, every interval kept for the summary
//! printed at exit.

use std::time::Duration;

use crate::platform::Instant;

/// Frame timing, smoothed for the stats panel and summed for a final report.
#[derive(Clone, Debug, Default)]
pub struct Timing {
    last: Option<Instant>,
    /// Mean time between frames (exponential average).
    pub frame: Option<Duration>,
    /// Mean time of the viewer's work per frame.
    pub work: Option<Duration>,
    /// Every frame interval measured, in seconds.
    pub intervals: Vec<f32>,
}

fn ema(prev: Option<Duration>, x: Duration) -> Duration {
    prev.map_or(x, |p| (p * 15 + x) / 16)
}

impl Timing {
    pub(super) fn begin(&mut self, now: Instant) {
        if let Some(last) = self.last {
            let dt = now - last;
            self.frame = Some(ema(self.frame, dt));
            if self.intervals.len() < 1_000_000 {
                self.intervals.push(dt.as_secs_f32());
            }
        }
        self.last = Some(now);
    }

    pub(super) fn end(&mut self, work: Duration) {
        self.work = Some(ema(self.work, work));
    }

    /// "N frames, mean … ms (… fps), median, 95th percentile" over the intervals
    /// after the first `skip`.
    pub fn summary(&self, skip: usize) -> String {
        let mut v: Vec<f32> = self.intervals.iter().skip(skip).copied().collect();
        if v.is_empty() {
            return "no frames measured".into();
        }
        v.sort_by(f32::total_cmp);
        let mean = v.iter().sum::<f32>() / v.len() as f32;
        let pct = |p: f32| v[((v.len() - 1) as f32 * p) as usize] * 1e3;
        format!(
            "{} frames: mean {:.1} ms ({:.1} fps), median {:.1} ms, 95th percentile {:.1} ms",
            v.len(),
            mean * 1e3,
            1.0 / mean,
            pct(0.5),
            pct(0.95)
        )
    }
}

impl super::ExploderApp {
    /// Prints the frame-time summary (when configured) — called when the window closes.
    pub fn report(&self) {
        if self.config.print_stats {
            eprintln!(
                "exploder view: {} fragments, {} 3D renders; {}",
                self.engine.fragment_count(),
                self.viewport.renders(),
                self.timing.summary(30)
            );
            if let Some(w) = self.timing.work {
                eprintln!(
                    "exploder view: viewer work per frame {:.1} ms",
                    w.as_secs_f64() * 1e3
                );
            }
            if let Some(st) = self.engine.step_time() {
                eprintln!("exploder view: RK4 step {:.2} ms", st.as_secs_f64() * 1e3);
            }
        }
    }
}
