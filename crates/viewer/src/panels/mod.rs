//! The side panel's sections and the timeline bar. Each section edits its part of the
//! [`exploder_sim::Scene`] in place; the app notices what changed and re-simulates.
//!
//! Numbers are edited with sliders (logarithmic where values span decades) whose value
//! box is a `DragValue`: drag it, or click it and type an exact number. Typed values
//! may leave the slider's range but never the range the model allows.

pub mod ball;
pub mod bombs;
pub mod colliders;
pub mod files;
pub mod look;
pub mod mesh;
pub mod physics;
pub mod simulation;
pub mod stats;
pub mod timeline_bar;

use std::ops::RangeInclusive;

use egui::{DragValue, Slider, SliderClamping};

/// How a number may be edited.
#[derive(Clone, Debug)]
pub struct Param {
    /// Label shown beside the slider (also its accessible name).
    pub label: &'static str,
    /// Tooltip.
    pub tip: &'static str,
    /// The slider's range.
    pub range: RangeInclusive<f32>,
    /// Logarithmic slider.
    pub log: bool,
    /// The smallest value the model accepts.
    pub min: f32,
    /// The largest value the model accepts.
    pub max: f32,
    /// Unit suffix.
    pub suffix: &'static str,
}

impl Param {
    /// A linear parameter over `range`, accepting any finite value in `min..=max`.
    pub fn linear(label: &'static str, tip: &'static str, range: RangeInclusive<f32>) -> Param {
        Param {
            label,
            tip,
            min: f32::MIN,
            max: f32::MAX,
            range,
            log: false,
            suffix: "",
        }
    }

    /// A logarithmic parameter over `range`.
    pub fn log(label: &'static str, tip: &'static str, range: RangeInclusive<f32>) -> Param {
        Param {
            log: true,
            ..Param::linear(label, tip, range)
        }
    }

    /// Accepts only `min..=max`.
    pub fn limits(mut self, min: f32, max: f32) -> Param {
        self.min = min;
        self.max = max;
        self
    }

    /// Adds a unit suffix.
    pub fn suffix(mut self, suffix: &'static str) -> Param {
        self.suffix = suffix;
        self
    }

    /// Shows the slider for `value`; true when it changed.
    pub fn show(&self, ui: &mut egui::Ui, value: &mut f32) -> bool {
        let mut v = *value;
        let slider = Slider::new(&mut v, self.range.clone())
            .text(self.label)
            .logarithmic(self.log)
            .clamping(SliderClamping::Never)
            .suffix(self.suffix)
            .smallest_positive(1e-4);
        let resp = ui.add(slider).on_hover_text(self.tip);
        let v = if v.is_finite() {
            v.clamp(self.min, self.max)
        } else {
            *value
        };
        if resp.changed() && v != *value {
            *value = v;
            true
        } else {
            false
        }
    }
}

/// Three `DragValue`s for a vector; true when one changed.
pub fn vec3_edit(ui: &mut egui::Ui, label: &str, tip: &str, v: &mut [f32; 3], speed: f32) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        for (c, name) in v.iter_mut().zip(["x", "y", "z"]) {
            let mut x = *c;
            let r = ui
                .add(
                    DragValue::new(&mut x)
                        .speed(speed)
                        .prefix(format!("{name} "))
                        .max_decimals(4),
                )
                .on_hover_text(tip);
            if r.changed() && x.is_finite() {
                *c = x;
                changed = true;
            }
        }
        ui.label(label).on_hover_text(tip);
    });
    changed
}

/// An expansion rate `p` with its "∞" toggle; true when it changed.
pub fn expansion_edit(
    ui: &mut egui::Ui,
    label: &'static str,
    tip: &'static str,
    p: &mut f32,
) -> bool {
    let param = Param::log(label, tip, 0.1..=100.0)
        .limits(1e-3, 1e6)
        .suffix(" /s");
    infinite_or(
        ui,
        &param,
        "Infinite expansion: the blast reaches everywhere at once",
        4.0,
        p,
    )
}

/// `param` with an "∞" toggle beside it (hover text `inf_tip`): off, the value becomes
/// `finite` and the slider edits it; true when the value changed.
pub fn infinite_or(
    ui: &mut egui::Ui,
    param: &Param,
    inf_tip: &'static str,
    finite: f32,
    value: &mut f32,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut inf = *value == f32::INFINITY;
        if ui.checkbox(&mut inf, "∞").on_hover_text(inf_tip).changed() {
            *value = if inf { f32::INFINITY } else { finite };
            changed = true;
        }
        ui.add_enabled_ui(!inf, |ui| {
            let mut v = if inf { *param.range.end() } else { *value };
            if param.show(ui, &mut v) && !inf {
                *value = v;
                changed = true;
            }
        });
    });
    changed
}

/// The parameters of a blast: start, duration, attenuation and expansion (shared by
/// bombs and by the ball's collision bombs, whose start is the contact time).
pub struct BlastParams<'a> {
    /// Active duration `ε`.
    pub duration: &'a mut f32,
    /// Attenuation `a, b, c` and expansion `p`.
    pub falloff: &'a mut exploder_sim::scene::Falloff,
}

/// Shows `ε, a, b, c, p` with labels suffixed by `sub` (e.g. "₀" for the ball);
/// true when one changed.
pub fn blast_edit(ui: &mut egui::Ui, sub: &'static str, p: BlastParams<'_>) -> bool {
    let labels: [&'static str; 5] = match sub {
        "₀" => [
            "duration ε_c",
            "a₀ (1/d²)",
            "b₀ (1/d)",
            "c₀ (constant)",
            "expansion p₀",
        ],
        _ => [
            "duration ε",
            "a (1/d²)",
            "b (1/d)",
            "c (constant)",
            "expansion p",
        ],
    };
    let mut changed = Param::log(
        labels[0],
        "How long the bomb pushes; its push fades linearly to 0 over ε",
        0.01..=5.0,
    )
    .limits(1e-4, 1e4)
    .suffix(" s")
    .show(ui, p.duration);
    let exploder_sim::scene::Falloff { a, b, c, expansion } = p.falloff;
    changed |= Param::log(
        labels[1],
        "Quadratic attenuation: the push falls off as 1 / (a·d² + b·d + c)",
        0.0..=100.0,
    )
    .limits(0.0, 1e9)
    .show(ui, a);
    changed |= Param::log(
        labels[2],
        "Linear attenuation: the push falls off as 1 / (a·d² + b·d + c)",
        0.0..=100.0,
    )
    .limits(0.0, 1e9)
    .show(ui, b);
    changed |= Param::log(
        labels[3],
        "Constant attenuation, > 0: the smaller, the stronger the push near the bomb (strength ≈ 1/c at the centre)",
        1e-4..=10.0,
    )
    .limits(1e-9, 1e9)
    .show(ui, c);
    changed |= expansion_edit(
        ui,
        labels[4],
        "How fast the blast front spreads (units per second); fragments beyond it are not pushed yet",
        expansion,
    );
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn showing_a_slider_does_not_change_its_value() {
        let ctx = egui::Context::default();
        let (mut a, mut c) = (0.6f32, 0.03f32);
        for _ in 0..5 {
            let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
                Param::log("a", "", 0.0..=100.0)
                    .limits(0.0, 1e9)
                    .show(ui, &mut a);
                Param::log("c", "", 1e-4..=10.0)
                    .limits(1e-9, 1e9)
                    .show(ui, &mut c);
            });
            out.textures_delta.clear();
        }
        assert_eq!((a, c), (0.6, 0.03));
    }
}
