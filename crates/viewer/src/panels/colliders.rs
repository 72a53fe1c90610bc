//! "Colliders" (docs/model.md §8): meshes thrown at the object. Each row shows a
//! collider's file in its colour with its start position, velocity, radius and start
//! time; "Add collider…" adds a mesh file as a new one.

use std::path::PathBuf;

use egui::RichText;
use exploder_sim::Scene;

use super::bombs::color32;
use super::files::path_row;
use super::{Param, vec3_edit};

/// What the section asked for besides editing the colliders in place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ColliderAction {
    /// Add the mesh at this path (as typed) as a new collider.
    Add(PathBuf),
}

/// Shows the section; `add` is the path field of "Add collider…".
pub fn ui(ui: &mut egui::Ui, scene: &mut Scene, add: &mut String) -> Option<ColliderAction> {
    if scene.colliders.is_empty() {
        ui.label("No colliders: add a mesh to throw it at the object.");
    }
    let mut remove = None;
    for i in 0..scene.colliders.len() {
        let color = color32(scene.collider_color(i));
        let c = &mut scene.colliders[i];
        ui.push_id(("collider", i), |ui| {
            ui.horizontal(|ui| {
                let name = c.path.file_name().map_or_else(
                    || c.path.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                );
                ui.label(RichText::new(format!("collider {i}: {name}")).color(color))
                    .on_hover_text(c.path.display().to_string());
                if ui
                    .small_button("✖")
                    .on_hover_text("Remove this collider")
                    .clicked()
                {
                    remove = Some(i);
                }
            });
            vec3_edit(
                ui,
                "start X₀",
                "Where the collider's centre is at its start time (it is drawn there before)",
                &mut c.position,
                0.01,
            );
            vec3_edit(
                ui,
                "velocity v",
                "Constant velocity (units per second); the collider is not slowed",
                &mut c.velocity,
                0.01,
            );
            Param::log(
                "radius",
                "The bounding radius the mesh is scaled to",
                0.01..=2.0,
            )
            .limits(1e-4, 1e4)
            .show(ui, &mut c.radius);
            Param::linear("start t₀", "When the collider appears", 0.0..=5.0)
                .limits(-1e4, 1e4)
                .suffix(" s")
                .show(ui, &mut c.start);
        });
        ui.separator();
    }
    if let Some(i) = remove {
        scene.colliders.remove(i);
    }
    path_row(
        ui,
        "mesh",
        add,
        "rock.obj",
        "Add collider…",
        "Add this mesh (.obj, .gltf, .glb) as a collider, thrown at the object from its left",
    )
    .then(|| ColliderAction::Add(PathBuf::from(add.trim())))
}
