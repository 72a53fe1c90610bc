//! "Ball": a ball at constant velocity that smashes the mesh; every fragment it
//! touches spawns a bomb at the contact point (the paper's collision via explosion).

use exploder_sim::Scene;
use exploder_sim::scene::BallSpec;

use super::{BlastParams, Param, blast_edit, vec3_edit};

/// Shows the section; true when the ball changed.
pub fn ui(ui: &mut egui::Ui, scene: &mut Scene) -> bool {
    let mut on = scene.ball.is_some();
    let mut changed = false;
    if ui
        .checkbox(&mut on, "Ball")
        .on_hover_text(
            "Throw a ball through the mesh: each fragment it touches is pushed out and explodes",
        )
        .changed()
    {
        scene.ball = on.then(BallSpec::default);
        changed = true;
    }
    let Some(ball) = scene.ball.as_mut() else {
        return changed;
    };
    changed |= vec3_edit(
        ui,
        "position C₀",
        "Where the ball is at its start time",
        &mut ball.position,
        0.01,
    );
    changed |= vec3_edit(
        ui,
        "velocity v",
        "Constant velocity (units per second); the ball is not slowed",
        &mut ball.velocity,
        0.01,
    );
    changed |= Param::log("radius R", "Radius of the ball", 0.01..=2.0)
        .limits(1e-4, 1e4)
        .show(ui, &mut ball.radius);
    changed |= Param::linear("start t₀", "When the ball appears", 0.0..=5.0)
        .limits(-1e4, 1e4)
        .suffix(" s")
        .show(ui, &mut ball.start);
    changed |= Param::linear("k", "Exponent k of |v·n|^k (v, n: unit velocity and normal): higher k makes glancing hits weaker than head-on ones", 0.0..=8.0)
        .limits(0.0, 1e3)
        .show(ui, &mut ball.k);
    changed |= blast_edit(
        ui,
        "₀",
        BlastParams {
            duration: &mut ball.duration,
            falloff: &mut ball.falloff,
        },
    );
    changed
}
