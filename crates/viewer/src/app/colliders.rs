//! Colliders in the viewer (docs/model.md §8): the section, the edits it makes becoming
//! the simulation's (each mesh loaded once per file and radius), "Add collider…", and
//! the markers that drag their start positions in the view.

use std::path::Path;
use std::sync::Arc;

use exploder_sim::Collider;
use exploder_sim::scene::{ColliderSpec, load_collider_shape};

use super::ExploderApp;
use crate::document::collider_path_in;
use crate::panels::colliders::ColliderAction;
use crate::viewport::Marker;

impl ExploderApp {
    /// "Colliders": open when the scene has some.
    pub(super) fn colliders_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Colliders")
            .default_open(!self.doc.scene.colliders.is_empty())
            .show(ui, |ui| {
                let action =
                    crate::panels::colliders::ui(ui, &mut self.doc.scene, &mut self.files.collider);
                if let Some(ColliderAction::Add(path)) = action {
                    self.add_collider(&path);
                }
            });
    }

    /// Adds the mesh at `path` (as typed, relative to the current folder) as a new
    /// collider: left of the mesh at its height, a third of its size, thrown through
    /// its centre in half a second. The next sync loads it (or says why it cannot).
    pub fn add_collider(&mut self, path: &Path) {
        let (lo, hi) = self.applied.bounds;
        let centre = (lo + hi) * 0.5;
        let r = ((hi - lo) * 0.5).length().max(1e-3);
        let from = centre - glam::Vec3::X * 2.0 * r;
        let mut spec = ColliderSpec::new(
            collider_path_in(&self.doc, path),
            from.to_array(),
            [4.0 * r, 0.0, 0.0],
        );
        spec.radius = r / 3.0;
        self.doc.scene.colliders.push(spec);
        self.info = Some(format!("Collider {} added", path.display()));
    }

    /// A grabbable marker at each collider's start position `X₀`, of its radius,
    /// numbered after the bombs' markers.
    pub(super) fn collider_markers(&self) -> Vec<Marker> {
        let first = self.doc.scene.bombs.len();
        let colliders = self.doc.scene.colliders.iter().enumerate();
        colliders
            .map(|(k, c)| Marker {
                index: first + k,
                centre: glam::Vec3::from_array(c.position),
                radius: c.radius,
            })
            .collect()
    }

    /// Moves collider `k`'s start position to `p` (a marker dragged in the view).
    pub(super) fn move_collider(&mut self, k: usize, p: glam::Vec3) {
        if let Some(c) = self.doc.scene.colliders.get_mut(k) {
            c.position = p.to_array();
        }
    }

    /// The colour of marker `index`: its bomb's, or past the bombs its collider's.
    pub(super) fn marker_color(&self, index: usize) -> [f32; 3] {
        let scene = &self.doc.scene;
        match index.checked_sub(scene.bombs.len()) {
            Some(k) => scene.collider_color(k),
            None => scene.bomb_color(index),
        }
    }

    /// Makes the edited colliders the simulation's: the timeline re-simulates from
    /// frame 0. A mesh that does not load is reported and the edit undone, so it is not
    /// retried every frame.
    pub(super) fn sync_colliders(&mut self) {
        if self.doc.scene.colliders == self.applied.colliders {
            return;
        }
        if let Err(e) = self.doc.scene.validate(&self.doc.path) {
            self.error = Some(e.to_string());
            return;
        }
        let colliders = match self.load_colliders() {
            Ok(c) => c,
            Err(e) => {
                self.error = Some(format!("could not load the collider: {e}"));
                self.doc.scene.colliders = self.applied.colliders.clone();
                return;
            }
        };
        match self.engine.set_colliders(colliders) {
            Ok(_) => {
                self.applied.colliders = self.doc.scene.colliders.clone();
                self.epoch += 1;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The edited colliders with their shapes: the shape in use for the same file and
    /// radius is shared, others are loaded.
    fn load_colliders(&self) -> Result<Vec<Collider>, String> {
        let in_use = self.engine.start().colliders();
        let specs = &self.doc.scene.colliders;
        (0..specs.len())
            .map(|i| {
                let spec = &specs[i];
                let same = |a: &&ColliderSpec| a.path == spec.path && a.radius == spec.radius;
                let shared = self.applied.colliders.iter().position(|a| same(&a));
                let shape = match shared.and_then(|k| in_use.get(k)) {
                    Some(c) => c.collider.shape.clone(),
                    None => {
                        let path = self.doc.collider_path(i);
                        let shape = load_collider_shape(&path, spec.radius, &self.config.load);
                        Arc::new(shape.map_err(|e| e.to_string())?)
                    }
                };
                Ok(spec.to_collider(shape))
            })
            .collect()
    }
}
