//! "Stats": sizes and timings.

use std::time::Duration;

use super::mesh::group_digits;

/// The numbers shown.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Fragments simulated.
    pub fragments: usize,
    /// Bombs of the scene.
    pub given_bombs: usize,
    /// Bombs spawned by the ball so far.
    pub spawned_bombs: usize,
    /// Mean wall time of one RK4 step.
    pub step_time: Option<Duration>,
    /// Mean time between frames.
    pub frame_time: Option<Duration>,
    /// Mean time spent in the viewer's own frame code (simulation included).
    pub ui_time: Option<Duration>,
    /// Keyframes held, their memory in bytes (device memory with the GPU engine) and their
    /// spacing in frames.
    pub keyframes: Option<(usize, usize, u64)>,
    /// Frames still to simulate to reach the current time.
    pub pending_frames: u64,
    /// Adapter the window draws with.
    pub adapter: Option<String>,
}

fn ms(d: Option<Duration>) -> String {
    d.map_or("–".into(), |d| format!("{:.2} ms", d.as_secs_f64() * 1e3))
}

/// Shows the section.
pub fn ui(ui: &mut egui::Ui, s: &Stats) {
    egui::Grid::new("stats grid").num_columns(2).show(ui, |ui| {
        ui.label("fragments");
        ui.label(group_digits(s.fragments as u64));
        ui.end_row();
        ui.label("bombs")
            .on_hover_text("Given in the scene + spawned by the ball so far");
        ui.label(format!(
            "{} given, {} spawned",
            s.given_bombs, s.spawned_bombs
        ));
        ui.end_row();
        ui.label("step time")
            .on_hover_text("Wall time of one RK4 step of all fragments");
        ui.label(ms(s.step_time));
        ui.end_row();
        ui.label("frame time")
            .on_hover_text("Time between two frames of the window");
        let fps = s
            .frame_time
            .filter(|d| !d.is_zero())
            .map_or(String::new(), |d| {
                format!(" ({:.0} fps)", 1.0 / d.as_secs_f64())
            });
        ui.label(format!("{}{fps}", ms(s.frame_time)));
        ui.end_row();
        ui.label("viewer work").on_hover_text(
            "Time of the viewer's own work per frame (simulation, drawing commands)",
        );
        ui.label(ms(s.ui_time));
        ui.end_row();
        if let Some((n, bytes, every)) = s.keyframes {
            ui.label("keyframes").on_hover_text(
                "Saved states that make scrubbing and re-simulation quick \
                     (in GPU memory with the GPU engine)",
            );
            ui.label(format!(
                "{n} × every {every} frames, {:.1} MiB",
                bytes as f64 / (1024.0 * 1024.0)
            ));
            ui.end_row();
        }
        if s.pending_frames > 0 {
            ui.label("re-simulating");
            ui.label(format!("{} frames to go", s.pending_frames));
            ui.end_row();
        }
    });
    if let Some(a) = &s.adapter {
        ui.add(egui::Label::new(format!("adapter: {a}")).wrap());
    }
}
