//! "Simulation": frame rate, substeps, length of the animation and the engine.

use egui::DragValue;
use exploder_sim::Scene;

use exploder_engine::EngineKind;

/// What the section changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimulationChange {
    /// fps, substeps or duration changed.
    pub timing: bool,
    /// Another engine was picked.
    pub engine: Option<EngineKind>,
}

/// The engine's name in the UI.
pub fn label(kind: EngineKind) -> &'static str {
    match kind {
        EngineKind::Auto => "Auto",
        EngineKind::Cpu => "CPU",
        EngineKind::Gpu => "GPU",
    }
}

/// Shows the section. `engine` is the engine in use; `gpu_available` whether the GPU
/// engine can be picked.
pub fn ui(
    ui: &mut egui::Ui,
    scene: &mut Scene,
    engine: EngineKind,
    gpu_available: bool,
) -> SimulationChange {
    let mut out = SimulationChange::default();
    let sim = &mut scene.simulation;
    egui::Grid::new("simulation grid").num_columns(2).show(ui, |ui| {
        let l = ui.label("fps").on_hover_text("Frames per second of the animation");
        out.timing |= ui
            .add(DragValue::new(&mut sim.fps).range(1.0..=480.0).speed(1.0))
            .labelled_by(l.id)
            .changed();
        ui.end_row();
        let l = ui.label("substeps").on_hover_text("RK4 steps per frame: more is more accurate and slower");
        out.timing |= ui.add(DragValue::new(&mut sim.substeps).range(1..=64)).labelled_by(l.id).changed();
        ui.end_row();
        let l = ui.label("duration").on_hover_text("Length of the animation");
        out.timing |= ui
            .add(DragValue::new(&mut sim.duration).range(0.0..=120.0).speed(0.05).suffix(" s"))
            .labelled_by(l.id)
            .changed();
        ui.end_row();
        ui.label("engine").on_hover_text(
            "CPU: the reference, with keyframes (quickest on a software GPU). GPU: the compute kernels on this window's device.",
        );
        ui.horizontal(|ui| {
            for kind in [EngineKind::Cpu, EngineKind::Gpu] {
                let enabled = kind == EngineKind::Cpu || gpu_available;
                let r = ui
                    .add_enabled(enabled, egui::Button::selectable(engine == kind, label(kind)))
                    .on_disabled_hover_text("Needs the wgpu device of the window");
                if r.clicked() && engine != kind {
                    out.engine = Some(kind);
                }
            }
        });
        ui.end_row();
    });
    out
}
