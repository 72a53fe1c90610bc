//! The Look section: how frames are drawn (`[render]`), never what is simulated, so an
//! edit applies without re-simulating. Shadows (on or off, the map's resolution, the
//! softness of their edge) show at once; motion blur (`motion_blur_samples`, `shutter`)
//! applies to exported frames and to the paused view, while playback stays sharp
//! (docs/decisions.md, "Motion blur in the viewer").

use egui::{ComboBox, DragValue};
use exploder_sim::scene::{
    MAX_MOTION_BLUR_SAMPLES, MAX_SHADOW_SOFTNESS, RenderSpec, SHADOW_RESOLUTIONS,
};

use super::Param;

/// Shows the section for the scene's `render`; a `[render]` left at its defaults is
/// dropped again, so a scene without one saves without one.
pub fn ui(ui: &mut egui::Ui, render: &mut Option<RenderSpec>) {
    let mut spec = render.clone().unwrap_or_default();
    shadow_rows(ui, &mut spec);
    blur_rows(ui, &mut spec);
    if Some(&spec) != render.as_ref() {
        *render = (spec != RenderSpec::default()).then_some(spec);
    }
}

/// The shadow keys: a checkbox, then resolution and softness while shadows are on.
fn shadow_rows(ui: &mut egui::Ui, spec: &mut RenderSpec) {
    ui.checkbox(&mut spec.shadows, "shadows").on_hover_text(
        "The key light casts shadows from the fragments, the ball and colliders onto the \
         ground and each other ([render] shadows)",
    );
    ui.add_enabled_ui(spec.shadows, |ui| {
        ui.horizontal(|ui| {
            ComboBox::from_label("shadow map")
                .selected_text(format!("{0}×{0}", spec.shadow_resolution))
                .show_ui(ui, |ui| {
                    let (lo, hi) = (*SHADOW_RESOLUTIONS.start(), *SHADOW_RESOLUTIONS.end());
                    let sizes = (lo.ilog2()..=hi.ilog2()).map(|k| 1u32 << k);
                    for side in sizes {
                        ui.selectable_value(&mut spec.shadow_resolution, side, format!("{side}"));
                    }
                })
                .response
                .on_hover_text(
                    "Texels a side of the shadow map ([render] shadow_resolution): finer \
                     shows the shadows of smaller debris, at some cost per frame",
                );
        });
        Param::linear(
            "softness",
            "Radius of the shadow's soft edge in shadow-map texels, 0 for a hard edge \
             ([render] shadow_softness)",
            0.0..=MAX_SHADOW_SOFTNESS,
        )
        .limits(0.0, MAX_SHADOW_SOFTNESS)
        .suffix(" texels")
        .show(ui, &mut spec.shadow_softness);
    });
}

/// Motion blur: samples per frame (exported, and the paused view) and the shutter.
fn blur_rows(ui: &mut egui::Ui, spec: &mut RenderSpec) {
    egui::Grid::new("motion blur grid")
        .num_columns(2)
        .show(ui, |ui| {
            let l = ui.label("motion blur").on_hover_text(
                "Samples averaged over the shutter into each exported frame and the \
                 paused view (0 or 1: off; playback stays sharp). Each distinct one \
                 costs a frame's rendering; samples are rounded to the simulation's \
                 steps, so more substeps give more distinct ones",
            );
            ui.add(
                DragValue::new(&mut spec.motion_blur_samples).range(0..=MAX_MOTION_BLUR_SAMPLES),
            )
            .labelled_by(l.id);
            ui.end_row();
            let l = ui.label("shutter").on_hover_text(
                "How long the shutter is open, as a fraction of a frame, centred on the \
                 frame's time",
            );
            ui.add_enabled(
                spec.motion_blur_samples > 1,
                DragValue::new(&mut spec.shutter)
                    .range(0.01..=1.0)
                    .speed(0.01),
            )
            .labelled_by(l.id);
            ui.end_row();
        });
}
