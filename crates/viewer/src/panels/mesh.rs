//! "Mesh": which file, how finely it is cut into fragments, whether it is normalised.
//! Changes wait for "Apply" (reloading and subdividing can take a moment), and the
//! resulting fragment count is shown before.

use egui::{DragValue, RichText};
use exploder_sim::scene::MeshSpec;
use exploder_sim::subdivide::SubdivisionPlan;

/// The mesh settings being edited, before they are applied.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshEdit {
    /// Mesh file as typed (relative to the current folder, or absolute).
    pub path: String,
    /// Subdivision `n`.
    pub subdivision: u32,
    /// Normalise to the unit sphere.
    pub normalize: bool,
}

impl MeshEdit {
    /// The edit of an applied mesh whose file is `resolved` (shown relative to the
    /// current folder when they share more than the root).
    pub fn of(spec: &MeshSpec, resolved: &std::path::Path) -> MeshEdit {
        let shown = match std::env::current_dir() {
            Ok(cwd) => crate::document::relative_to(resolved, &cwd),
            Err(_) => resolved.to_owned(),
        };
        MeshEdit {
            path: shown.display().to_string(),
            subdivision: spec.subdivision,
            normalize: spec.normalize,
        }
    }
}

/// Shows the section. `applied` is the edit of the mesh in use, `triangles` its
/// triangle count. Returns true when "Apply" was pressed.
pub fn ui(ui: &mut egui::Ui, edit: &mut MeshEdit, applied: &MeshEdit, triangles: usize) -> bool {
    let mut apply = false;
    ui.horizontal(|ui| {
        let l = ui
            .label("mesh file")
            .on_hover_text("Mesh file: .obj, .gltf or .glb");
        let r = ui
            .add(egui::TextEdit::singleline(&mut edit.path).desired_width(f32::INFINITY))
            .labelled_by(l.id);
        apply |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
    });
    ui.horizontal(|ui| {
        let l = ui
            .label("subdivision n")
            .on_hover_text("Each triangle is cut into n² fragments");
        ui.add(DragValue::new(&mut edit.subdivision).range(1..=64))
            .labelled_by(l.id);
        let same_file = edit.path == applied.path;
        let plan = SubdivisionPlan::uniform(triangles, edit.subdivision);
        let count = plan.fragment_count() as u64;
        let text = if same_file {
            format!("= {} fragments", group_digits(count))
        } else {
            "(count after Apply)".to_string()
        };
        ui.label(text);
    });
    ui.checkbox(&mut edit.normalize, "normalise")
        .on_hover_text("Centre the mesh and scale it to fit a sphere of radius 1 (bomb positions are in that space)");
    let pending = edit != applied;
    ui.horizontal(|ui| {
        let label = if pending {
            RichText::new("Apply").strong()
        } else {
            RichText::new("Apply")
        };
        apply |= ui
            .add_enabled(pending, egui::Button::new(label))
            .on_hover_text("Reload and subdivide the mesh with these settings")
            .clicked();
        if pending && ui.button("Revert").clicked() {
            *edit = applied.clone();
        }
    });
    apply && pending
}

/// `1234567` as `1 234 567`.
pub fn group_digits(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}
