//! The side panel's message lines: the error, the load warning and the last info, each
//! dismissable.

use egui::{Color32, RichText};

use super::ExploderApp;

impl ExploderApp {
    /// Shows the messages there are.
    pub(super) fn messages(&mut self, ui: &mut egui::Ui) {
        if let Some(e) = self.error.clone() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new(format!("⚠ {e}")).color(ui.visuals().error_fg_color));
                if ui.small_button("✖").on_hover_text("Dismiss").clicked() {
                    self.error = None;
                }
            });
        }
        if let Some(w) = self.warning.clone() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new(format!("⚠ {w}")).color(ui.visuals().warn_fg_color));
                if ui.small_button("✖").on_hover_text("Dismiss").clicked() {
                    self.warning = None;
                }
            });
        }
        if let Some(i) = self.info.clone() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new(i).color(Color32::from_rgb(110, 200, 120)));
                if ui.small_button("✖").on_hover_text("Dismiss").clicked() {
                    self.info = None;
                }
            });
        }
    }
}
