//! "Files": open a scene or mesh by path (or drop it on the window), save the scene
//! as TOML, export the animation as PNG frames.

use std::path::PathBuf;

use crate::export::Progress;

/// The text fields of the section.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileFields {
    /// Scene or mesh to open.
    pub open: String,
    /// Where to save the scene.
    pub save: String,
    /// Folder for exported frames.
    pub export_dir: String,
    /// Mesh to add as a collider (the Colliders section's path field).
    pub collider: String,
}

/// What the section asked for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FileAction {
    /// Open this scene (`.toml`) or mesh.
    Open(PathBuf),
    /// Save the scene here.
    Save(PathBuf),
    /// Export PNG frames into this folder.
    Export(PathBuf),
    /// Export into this folder, replacing the frames there.
    ExportReplacing(PathBuf),
    /// Stop the running export.
    CancelExport,
}

/// A labelled path field with its button; true when the button was clicked (or Enter
/// pressed in the field) with a path in it.
pub(crate) fn path_row(
    ui: &mut egui::Ui,
    label: &str,
    field: &mut String,
    hint: &str,
    button: &str,
    tip: &str,
) -> bool {
    let mut go = false;
    ui.horizontal(|ui| {
        let l = ui.add_sized([56.0, 18.0], egui::Label::new(label));
        // Right to left: the button first, the field takes what is left.
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            go |= ui.button(button).on_hover_text(tip).clicked();
            let r = ui
                .add(
                    egui::TextEdit::singleline(field)
                        .hint_text(hint)
                        .desired_width(f32::INFINITY),
                )
                .labelled_by(l.id);
            go |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        });
    });
    go && !field.trim().is_empty()
}

/// Shows the section; `export` is the running or last export.
pub fn ui(
    ui: &mut egui::Ui,
    fields: &mut FileFields,
    export: Option<&Progress>,
) -> Option<FileAction> {
    let mut action = None;
    if path_row(
        ui,
        "open",
        &mut fields.open,
        "scene.toml or mesh.obj",
        "Open",
        "Open a scene (.toml) or a mesh (.obj, .gltf, .glb; keeps the bombs). You can also drop a file on the window.",
    ) {
        action = Some(FileAction::Open(PathBuf::from(fields.open.trim())));
    }
    if path_row(
        ui,
        "save to",
        &mut fields.save,
        "path/to/scene.toml",
        "Save",
        "Save the scene (with the current camera) as TOML that `exploder simulate` / `render` read",
    ) {
        action = Some(FileAction::Save(PathBuf::from(fields.save.trim())));
    }
    let running = export.is_some_and(|p| !p.finished);
    // After a refusal because frames exist, the same folder's button replaces them.
    let export_dir = PathBuf::from(fields.export_dir.trim());
    let replace = export.is_some_and(|p| p.refused && p.dir == export_dir);
    let (button, tip) = if replace {
        (
            "Replace",
            "Render every frame again, replacing the frames in this folder",
        )
    } else {
        (
            "Export",
            "Render every frame of the animation to PNG files in this folder, in the background",
        )
    };
    ui.add_enabled_ui(!running, |ui| {
        if path_row(
            ui,
            "export to",
            &mut fields.export_dir,
            "folder for frame_00000.png …",
            button,
            tip,
        ) {
            let dir = PathBuf::from(fields.export_dir.trim());
            action = Some(if replace && dir == export_dir {
                FileAction::ExportReplacing(dir)
            } else {
                FileAction::Export(dir)
            });
        }
    });
    if let Some(p) = export
        && progress_row(ui, p, running)
    {
        action = Some(FileAction::CancelExport);
    }
    action
}

/// The export's progress bar (or its error), with a Cancel button while it runs;
/// whether Cancel was clicked.
fn progress_row(ui: &mut egui::Ui, p: &Progress, running: bool) -> bool {
    ui.horizontal(|ui| {
        let frac = if p.total > 0 {
            p.done as f32 / p.total as f32
        } else {
            0.0
        };
        let text = match (&p.error, p.finished) {
            (Some(e), _) => format!("export failed: {e}"),
            (None, true) if p.cancelled => format!("export cancelled after {} frames", p.done),
            (None, true) => format!("exported {} frames", p.done),
            (None, false) => format!("frame {} / {}", p.done, p.total),
        };
        if p.error.is_none() {
            ui.add(egui::ProgressBar::new(frac).desired_width(120.0).text(text));
        } else {
            ui.colored_label(ui.visuals().error_fg_color, text);
        }
        running && ui.button("Cancel").clicked()
    })
    .inner
}
