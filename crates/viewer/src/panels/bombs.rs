//! "Bombs": the list (add, duplicate, remove, select) and the selected bomb's
//! parameters.

use egui::{Color32, RichText};
use exploder_sim::Scene;
use exploder_sim::scene::{BombSpec, Falloff};

use super::{BlastParams, Param, blast_edit, vec3_edit};

/// The parameters a new bomb starts with when none is selected to copy from: a
/// strong, short blast that visibly tears a normalised mesh apart.
pub fn default_bomb(position: [f32; 3], start: f32) -> BombSpec {
    BombSpec {
        position,
        start,
        duration: 0.5,
        falloff: Falloff {
            a: 0.6,
            b: 0.0,
            c: 0.03,
            expansion: 3.0,
        },
        color: None,
    }
}

/// Adds a bomb at `position` starting at `start`, with the parameters of the selected
/// bomb when there is one (else [`default_bomb`]), its own palette colour, and selects
/// it.
pub fn add_bomb(scene: &mut Scene, selected: &mut Option<usize>, position: [f32; 3], start: f32) {
    let i = scene.bombs.len();
    let mut b = match selected.and_then(|s| scene.bombs.get(s)) {
        Some(s) => BombSpec {
            position,
            start,
            ..s.clone()
        },
        None => default_bomb(position, start),
    };
    b.color = Some(exploder_sim::scene::default_bomb_color(i));
    scene.bombs.push(b);
    *selected = Some(i);
}

/// The egui colour of a linear RGB colour.
pub fn color32(c: [f32; 3]) -> Color32 {
    let [r, g, b] = c;
    egui::Rgba::from_rgb(r, g, b).into()
}

/// Shows the section; true when the scene's bombs changed. `now` is the current time
/// (a new bomb starts then); `spawned` is how many bombs the ball has set off by then.
pub fn ui(
    ui: &mut egui::Ui,
    scene: &mut Scene,
    selected: &mut Option<usize>,
    now: f32,
    spawned: usize,
) -> bool {
    let mut changed = false;
    if selected.is_some_and(|s| s >= scene.bombs.len()) {
        *selected = None;
    }
    ui.horizontal(|ui| {
        if ui
            .button("➕ Add")
            .on_hover_text("Add a bomb at the centre of the mesh, starting now. Tip: click the mesh in the view to add one on its surface.")
            .clicked()
        {
            add_bomb(scene, selected, [0.0; 3], now);
            changed = true;
        }
        ui.add_enabled_ui(selected.is_some(), |ui| {
            if ui.button("⎘ Duplicate").on_hover_text("Copy the selected bomb (same place and parameters)").clicked()
                && let Some(s) = *selected
                && let Some(b) = scene.bombs.get(s).cloned()
            {
                let i = scene.bombs.len();
                scene.bombs.push(BombSpec {
                    color: Some(exploder_sim::scene::default_bomb_color(i)),
                    ..b
                });
                *selected = Some(i);
                changed = true;
            }
            if ui.button("🗑 Remove").on_hover_text("Remove the selected bomb (Delete key)").clicked()
                && let Some(s) = *selected
            {
                changed |= remove_bomb(scene, selected, s);
            }
        });
    });
    if scene.bombs.is_empty() {
        // A ball scene has no bombs of its own but is not bomb-less: say where they come from.
        let hint = if scene.ball.is_some() {
            format!(
                "The ball sets off its own bombs where it hits ({spawned} so far); \
                 click the mesh to add yours."
            )
        } else {
            "No bombs yet: click the mesh in the view to place one.".to_owned()
        };
        ui.label(RichText::new(hint).italics());
    }
    for i in 0..scene.bombs.len() {
        let b = &scene.bombs[i];
        let color = color32(scene.bomb_color(i));
        let text = format!(
            "Bomb {}   t {:.2} s   ε {:.2} s",
            i + 1,
            b.start,
            b.duration
        );
        ui.horizontal(|ui| {
            ui.label(RichText::new("⏺").color(color));
            if ui
                .selectable_label(*selected == Some(i), text)
                .on_hover_text("Select this bomb")
                .clicked()
            {
                *selected = Some(i);
            }
        });
    }
    if let Some(s) = *selected
        && let Some(b) = scene.bombs.get_mut(s)
    {
        ui.separator();
        ui.label(RichText::new(format!("Bomb {}", s + 1)).strong());
        changed |= bomb_edit(ui, b, s);
    }
    changed
}

/// Removes bomb `i`, fixing the selection; true when one was removed.
pub fn remove_bomb(scene: &mut Scene, selected: &mut Option<usize>, i: usize) -> bool {
    if i >= scene.bombs.len() {
        return false;
    }
    scene.bombs.remove(i);
    *selected = if scene.bombs.is_empty() {
        None
    } else {
        Some(i.min(scene.bombs.len() - 1))
    };
    true
}

fn bomb_edit(ui: &mut egui::Ui, b: &mut BombSpec, index: usize) -> bool {
    let mut changed = vec3_edit(
        ui,
        "position",
        "Centre of the bomb (normalised mesh space: the mesh fits in a sphere of radius 1). Drag its marker in the view to move it.",
        &mut b.position,
        0.01,
    );
    changed |= Param::linear("start t", "When the bomb goes off", 0.0..=5.0)
        .limits(-1e4, 1e4)
        .suffix(" s")
        .show(ui, &mut b.start);
    changed |= blast_edit(
        ui,
        "",
        BlastParams {
            duration: &mut b.duration,
            falloff: &mut b.falloff,
        },
    );
    ui.horizontal(|ui| {
        let mut rgb = b
            .color
            .unwrap_or_else(|| exploder_sim::scene::default_bomb_color(index));
        if ui
            .color_edit_button_rgb(&mut rgb)
            .on_hover_text("Marker colour")
            .changed()
        {
            b.color = Some(rgb.map(|c| c.clamp(0.0, 1.0)));
            changed = true;
        }
        ui.label("colour");
    });
    changed
}
