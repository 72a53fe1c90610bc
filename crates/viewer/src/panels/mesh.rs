//! "Mesh": which file, how finely it is cut into fragments (uniform `n`, or adaptive
//! under a budget, docs/model.md §7), whether it is normalised. Changes wait for
//! "Apply" (reloading and subdividing can take a moment), and the resulting fragment
//! count is shown before (an adaptive count once applied: it depends on the bombs).
//! "colour by size" (`[render] color_by`) and "thickness" (`[render] thickness`) are
//! looks, not cuts: they show at once.

use egui::{DragValue, RichText};
use exploder_sim::scene::{ColorBy, DEFAULT_MAX_FRAGMENTS, MeshSpec, RenderSpec, Subdivision};
use exploder_sim::subdivide::SubdivisionPlan;

/// The mesh settings being edited, before they are applied.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshEdit {
    /// Mesh file as typed (relative to the current folder, or absolute).
    pub path: String,
    /// Subdivision `n` (uniform).
    pub subdivision: u32,
    /// Adaptive subdivision under `budget` fragments instead of `n`.
    pub adaptive: bool,
    /// `max_fragments` of adaptive subdivision.
    pub budget: u64,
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
            subdivision: spec.subdivision.uniform_level().unwrap_or(1),
            adaptive: spec.subdivision == Subdivision::Adaptive,
            budget: spec.max_fragments.unwrap_or(DEFAULT_MAX_FRAGMENTS),
            normalize: spec.normalize,
        }
    }

    /// Sets `spec`'s subdivision keys from this edit; uniform drops the adaptive keys
    /// (a uniform scene must not set them).
    pub fn apply_to(&self, spec: &mut MeshSpec) {
        spec.normalize = self.normalize;
        if self.adaptive {
            spec.subdivision = Subdivision::Adaptive;
            spec.max_fragments = Some(self.budget);
        } else {
            spec.subdivision = Subdivision::Uniform(self.subdivision);
            spec.max_fragments = None;
            spec.max_subdivision = None;
            spec.adaptive_exponent = None;
        }
    }
}

/// What the panel shows of the mesh in use.
#[derive(Clone, Copy, Debug)]
pub struct MeshFacts {
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Fragments it was cut into.
    pub fragments: usize,
    /// An adaptive plan made for bombs that have moved since: Apply re-cuts.
    pub stale_plan: bool,
}

/// Shows the section. `applied` is the edit of the mesh in use; `render` is the scene's
/// `[render]`, whose `color_by` the size toggle sets and `thickness` its drag value. Returns true when "Apply" was
/// pressed.
pub fn ui(
    ui: &mut egui::Ui,
    edit: &mut MeshEdit,
    applied: &MeshEdit,
    facts: MeshFacts,
    render: &mut Option<RenderSpec>,
) -> bool {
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
    subdivision_rows(ui, edit, applied, facts);
    // One row for both, so the panel keeps its height.
    ui.horizontal(|ui| {
        ui.checkbox(&mut edit.normalize, "normalise")
            .on_hover_text("Centre the mesh and scale it to fit a sphere of radius 1 (bomb positions are in that space)");
        size_toggle(ui, render);
    });
    thickness_drag(ui, render);
    let pending = edit != applied || facts.stale_plan;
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
        if edit != applied && ui.button("Revert").clicked() {
            *edit = applied.clone();
        }
        if facts.stale_plan {
            ui.label("bombs moved: Apply re-cuts");
        }
    });
    apply && pending
}

/// "colour by size": `render.color_by = "size"` or the default; a `[render]` left at
/// its defaults is dropped again, so a scene without one saves without one.
fn size_toggle(ui: &mut egui::Ui, render: &mut Option<RenderSpec>) {
    let mut on = render.as_ref().is_some_and(|r| r.color_by == ColorBy::Size);
    let r = ui.checkbox(&mut on, "colour by size").on_hover_text(
        "Colour each fragment by its rest area, small dark blue to large yellow, over any \
         material (the scene's [render] color_by = \"size\")",
    );
    if r.changed() {
        let spec = render.get_or_insert_with(RenderSpec::default);
        spec.color_by = if on { ColorBy::Size } else { ColorBy::Material };
        if *spec == RenderSpec::default() {
            *render = None;
        }
    }
}

/// "thickness": `render.thickness` in scene units, ≥ 0 (0: flat fragments); a
/// `[render]` left at its defaults is dropped again, as by [`size_toggle`].
fn thickness_drag(ui: &mut egui::Ui, render: &mut Option<RenderSpec>) {
    let mut t = render.as_ref().map_or(0.0, |r| r.thickness);
    let r = ui
        .horizontal(|ui| {
            let l = ui.label("thickness");
            ui.add(
                DragValue::new(&mut t)
                    .range(0.0..=1e6)
                    .speed(0.001)
                    .max_decimals(4),
            )
            .labelled_by(l.id)
            .on_hover_text(
                "Draw each fragment as a prism this thick along its normal, in scene \
                     units (the scene's [render] thickness; 0: flat)",
            )
        })
        .inner;
    if r.changed() && t.is_finite() && t >= 0.0 {
        let spec = render.get_or_insert_with(RenderSpec::default);
        spec.thickness = t;
        if *spec == RenderSpec::default() {
            *render = None;
        }
    }
}

/// One row: "uniform n" or "adaptive, budget N", its number, and the fragment count.
fn subdivision_rows(ui: &mut egui::Ui, edit: &mut MeshEdit, applied: &MeshEdit, facts: MeshFacts) {
    let same_file = edit.path == applied.path;
    ui.horizontal(|ui| {
        let l = ui
            .label("cut")
            .on_hover_text("How the triangles are cut into fragments");
        egui::ComboBox::from_id_salt("subdivision mode")
            .selected_text(if edit.adaptive {
                "adaptive, budget N"
            } else {
                "uniform n"
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut edit.adaptive, false, "uniform n")
                    .on_hover_text("Each triangle is cut into n² fragments");
                ui.selectable_value(&mut edit.adaptive, true, "adaptive, budget N")
                    .on_hover_text(
                        "Finer near the bombs and on large faces, at most N fragments in all",
                    );
            })
            .response
            .labelled_by(l.id);
        let count = if edit.adaptive {
            ui.add(DragValue::new(&mut edit.budget).range(1..=100_000_000))
                .labelled_by(l.id);
            (*edit == *applied && !facts.stale_plan).then_some(facts.fragments as u64)
        } else {
            ui.add(DragValue::new(&mut edit.subdivision).range(1..=64))
                .labelled_by(l.id);
            let plan = SubdivisionPlan::uniform(facts.triangles, edit.subdivision);
            same_file.then_some(plan.fragment_count() as u64)
        };
        ui.label(match count {
            Some(n) => format!("= {} fragments", group_digits(n)),
            None => "(count after Apply)".to_string(),
        });
    });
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
