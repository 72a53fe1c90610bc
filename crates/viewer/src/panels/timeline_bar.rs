//! The timeline bar: play / pause, step, reset and a scrub slider.

use egui::Slider;

/// What the bar asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TimelineInput {
    /// Toggle play / pause.
    pub toggle_play: bool,
    /// Step by this many frames.
    pub step: i64,
    /// Back to time 0.
    pub reset: bool,
    /// Jump to this frame.
    pub scrub: Option<u64>,
}

/// Shows the bar. `frame` is the frame shown (or being computed), `frames` the count,
/// `fps` the frame rate, `pending` the frames still to simulate; `looping` is the
/// "loop" toggle.
pub fn ui(
    ui: &mut egui::Ui,
    playing: bool,
    looping: &mut bool,
    frame: u64,
    frames: u64,
    fps: f32,
    pending: u64,
) -> TimelineInput {
    let mut out = TimelineInput::default();
    ui.horizontal(|ui| {
        let play = if playing { "⏸ Pause" } else { "▶ Play" };
        out.toggle_play = ui
            .button(play)
            .on_hover_text("Play or pause the animation (Space)")
            .clicked();
        if ui
            .button("⏮")
            .on_hover_text("Reset to time 0 (R)")
            .clicked()
        {
            out.reset = true;
        }
        if ui
            .button("◀")
            .on_hover_text("One frame back (Left arrow)")
            .clicked()
        {
            out.step = -1;
        }
        if ui
            .button("▶|")
            .on_hover_text("One frame forward (Right arrow)")
            .clicked()
        {
            out.step = 1;
        }
        ui.checkbox(looping, "loop")
            .on_hover_text("Start over at the end");
        let mut f = frame;
        let last = frames.saturating_sub(1);
        let width = (ui.available_width() - 190.0).max(80.0);
        ui.spacing_mut().slider_width = width;
        let r = ui
            .add(Slider::new(&mut f, 0..=last).text("frame").show_value(true))
            .on_hover_text("Drag to scrub through the animation");
        if r.changed() {
            out.scrub = Some(f);
        }
        let t = frame as f32 / fps.max(1e-6);
        ui.label(format!("t = {t:.3} s"));
        if pending > 0 {
            ui.spinner()
                .on_hover_text(format!("re-simulating: {pending} frames to go"));
        }
    });
    out
}
