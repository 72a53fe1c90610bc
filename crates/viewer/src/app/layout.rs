//! The window's panels: the side panel's sections in their order, the stats they show,
//! and the timeline bar.

use egui::RichText;

use super::ExploderApp;
use crate::export::ExportJob;

impl ExploderApp {
    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.add_space(4.0);
        ui.heading("Exploder");
        ui.label(
            RichText::new(
                "Click the mesh to place a bomb, then press Space (or ▶ Play) to blow it up.",
            )
            .color(ui.visuals().strong_text_color()),
        );
        self.messages(ui);
        egui::CollapsingHeader::new("Bombs")
            .default_open(true)
            .show(ui, |ui| {
                let now = self.engine.frame() as f32 / self.doc.scene.simulation.fps;
                let spawned = self.spawned.len();
                crate::panels::bombs::ui(ui, &mut self.doc.scene, &mut self.selected, now, spawned);
            });
        if self.physics_first {
            self.physics_section(ui);
        }
        if self.colliders_first {
            self.colliders_section(ui);
        }
        egui::CollapsingHeader::new("Mesh")
            .default_open(true)
            .show(ui, |ui| {
                let facts = self.applied.mesh_facts(&self.doc.scene);
                if crate::panels::mesh::ui(
                    ui,
                    &mut self.mesh_edit,
                    &self.applied.mesh_edit(),
                    facts,
                    &mut self.doc.scene.render,
                ) {
                    self.apply_mesh_edit();
                }
            });
        egui::CollapsingHeader::new("Ball")
            .default_open(false)
            .show(ui, |ui| {
                crate::panels::ball::ui(ui, &mut self.doc.scene);
            });
        egui::CollapsingHeader::new("Simulation")
            .default_open(true)
            .show(ui, |ui| {
                let gpu = self.viewport.render_state().is_some() && crate::platform::GPU_ENGINE;
                let change =
                    crate::panels::simulation::ui(ui, &mut self.doc.scene, self.engine.kind(), gpu);
                if let Some(kind) = change.engine {
                    self.switch_engine(kind);
                }
            });
        egui::CollapsingHeader::new("Files")
            .default_open(true)
            .show(ui, |ui| {
                let progress = self.export.as_ref().map(ExportJob::progress);
                if let Some(action) =
                    crate::panels::files::ui(ui, &mut self.files, progress.as_ref())
                {
                    self.file_action(action, ui.ctx());
                }
            });
        egui::CollapsingHeader::new("Stats")
            .default_open(true)
            .show(ui, |ui| {
                crate::panels::stats::ui(ui, &self.stats());
            });
        egui::CollapsingHeader::new("Look")
            .default_open(false)
            .show(ui, |ui| {
                crate::panels::look::ui(ui, &mut self.doc.scene.render)
            });
        if !self.physics_first {
            self.physics_section(ui);
        }
        if !self.colliders_first {
            self.colliders_section(ui);
        }
    }

    /// "Physics" (docs/model.md §5): open when the scene uses it.
    fn physics_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Physics")
            .default_open(self.physics_first)
            .show(ui, |ui| {
                crate::panels::physics::ui(ui, &mut self.doc.scene);
            });
    }

    fn stats(&self) -> crate::panels::stats::Stats {
        crate::panels::stats::Stats {
            fragments: self.engine.fragment_count(),
            given_bombs: self.doc.scene.bombs.len(),
            spawned_bombs: self.spawned.len(),
            step_time: self.engine.step_time(),
            frame_time: self.timing.frame,
            ui_time: self.timing.work,
            keyframes: {
                let k = self.engine.keyframes();
                Some((k.len(), k.memory(), k.interval()))
            },
            pending_frames: self.pending_frames(),
            adapter: self.viewport.render_state().map(|r| {
                let i = r.adapter.get_info();
                format!("{} ({:?})", i.name, i.backend)
            }),
        }
    }

    pub(super) fn timeline_bar(&mut self, ui: &mut egui::Ui) {
        let frames = self.doc.scene.frame_count();
        let fps = self.doc.scene.simulation.fps;
        let pending = self.pending_frames();
        let input = crate::panels::timeline_bar::ui(
            ui,
            self.playing,
            &mut self.looping,
            self.target,
            frames,
            fps,
            pending,
        );
        if input.toggle_play {
            self.toggle_play();
        }
        if input.reset {
            self.reset_time();
        }
        if input.step != 0 {
            self.step_frames(input.step);
        }
        if let Some(f) = input.scrub {
            self.playing = false;
            self.set_target_frame(f);
        }
    }
}
