//! The Look section: how frames are drawn (`[render]`), never what is simulated, so an
//! edit shows at once without re-simulating. Shadows: on or off, the map's resolution and
//! the softness of their edge.

use egui::ComboBox;
use exploder_sim::scene::{MAX_SHADOW_SOFTNESS, RenderSpec, SHADOW_RESOLUTIONS};

use super::Param;

/// Shows the section for the scene's `render`; a `[render]` left at its defaults is
/// dropped again, so a scene without one saves without one.
pub fn ui(ui: &mut egui::Ui, render: &mut Option<RenderSpec>) {
    let mut spec = render.clone().unwrap_or_default();
    shadow_rows(ui, &mut spec);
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
