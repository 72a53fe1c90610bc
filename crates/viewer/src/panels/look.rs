//! "Render": the look of exported frames that is not a cut, here motion blur
//! (`[render] motion_blur_samples`, `shutter`). The viewport shows the sharp frame; the
//! export uses these settings (docs/decisions.md, "Motion blur in the viewer").

use egui::DragValue;
use exploder_sim::scene::{MAX_MOTION_BLUR_SAMPLES, RenderSpec};

/// Shows the section; true when a setting changed. A `[render]` left at its defaults is
/// dropped again, so a scene without one saves without one.
pub fn ui(ui: &mut egui::Ui, render: &mut Option<RenderSpec>) -> bool {
    let mut spec = render.clone().unwrap_or_default();
    let mut changed = false;
    egui::Grid::new("render grid")
        .num_columns(2)
        .show(ui, |ui| {
            let l = ui.label("motion blur").on_hover_text(
                "Samples averaged over the shutter into each exported frame (0 or 1: off). \
             Each distinct one costs a frame's rendering; samples are rounded to the \
             simulation's steps, so more substeps give more distinct ones",
            );
            changed |= ui
                .add(
                    DragValue::new(&mut spec.motion_blur_samples)
                        .range(0..=MAX_MOTION_BLUR_SAMPLES),
                )
                .labelled_by(l.id)
                .changed();
            ui.end_row();
            let l = ui.label("shutter").on_hover_text(
            "How long the shutter is open, as a fraction of a frame, centred on the frame's time",
        );
            changed |= ui
                .add_enabled(
                    spec.motion_blur_samples > 1,
                    DragValue::new(&mut spec.shutter)
                        .range(0.01..=1.0)
                        .speed(0.01),
                )
                .labelled_by(l.id)
                .changed();
            ui.end_row();
        });
    if changed {
        *render = (spec != RenderSpec::default()).then_some(spec);
    }
    changed
}
