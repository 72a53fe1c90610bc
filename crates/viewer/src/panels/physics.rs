//! "Physics": the rigid-fragment extensions of docs/model.md §5 (rotation from torque, mass ∝
//! area, gravity, drag, the angular speed cap, the ground plane). Edits go to the scene's `[physics]` and
//! `[ground]` tables through [`Scene::set_physics`], so saving writes them; the app
//! re-simulates from time 0, since every one of them acts from the start.

use exploder_sim::physics::DEFAULT_MAX_ANGULAR_SPEED;
use exploder_sim::scene::GroundSpec;
use exploder_sim::{Mass, Physics, Scene};

use super::{Param, infinite_or, vec3_edit};

/// Standard gravity, for the "Earth" button (scene units are metres then).
const EARTH: [f32; 3] = [0.0, -9.81, 0.0];

/// Shows the section; true when the physics changed.
pub fn ui(ui: &mut egui::Ui, scene: &mut Scene) -> bool {
    let mut p = scene.physics();
    let changed = edit(ui, &mut p);
    if changed {
        scene.set_physics(&p);
    }
    changed
}

/// The controls over `p`; true when one changed it.
fn edit(ui: &mut egui::Ui, p: &mut Physics) -> bool {
    let mut changed = ui
        .checkbox(&mut p.rotation, "rotation")
        .on_hover_text("Fragments turn from the torque of the bombs (rigid triangles)")
        .changed();
    ui.horizontal(|ui| {
        ui.label("mass").on_hover_text(
            "Uniform: every fragment gets the same push (the paper). Area: mass ∝ area, small pieces fly faster",
        );
        for (mass, name) in [(Mass::Uniform, "uniform"), (Mass::Area, "area")] {
            if ui.selectable_label(p.mass == mass, name).clicked() && p.mass != mass {
                p.mass = mass;
                changed = true;
            }
        }
    });
    ui.horizontal(|ui| {
        changed |= vec3_edit(
            ui,
            "gravity g",
            "Acceleration of every fragment (scene units per s²)",
            &mut p.gravity,
            0.05,
        );
        if ui
            .small_button("Earth")
            .on_hover_text("g = (0, −9.81, 0)")
            .clicked()
            && p.gravity != EARTH
        {
            p.gravity = EARTH;
            changed = true;
        }
    });
    changed |= Param::log(
        "drag k_d",
        "Air drag on velocity: u' gains −k_d·u",
        0.0..=10.0,
    )
    .limits(0.0, 1e6)
    .suffix(" /s")
    .show(ui, &mut p.drag);
    changed |= Param::log(
        "angular drag k_a",
        "Drag on spin: ℓ' gains −k_a·ℓ",
        0.0..=10.0,
    )
    .limits(0.0, 1e6)
    .suffix(" /s")
    .show(ui, &mut p.angular_drag);
    if p.rotation {
        changed |= spin_cap_edit(ui, p);
    }
    changed | ground_edit(ui, p)
}

/// `max_angular_speed` (docs/model.md §5.6), with "∞" for no cap beyond a quarter turn per step.
fn spin_cap_edit(ui: &mut egui::Ui, p: &mut Physics) -> bool {
    let param = Param::log(
        "max angular speed ω_max",
        "No fragment spins faster than this (nor turns more than π/4 in one step): \
         slivers no longer strobe, and landed debris stays down",
        1.0..=1000.0,
    )
    .limits(1e-3, 1e6)
    .suffix(" rad/s");
    infinite_or(
        ui,
        &param,
        "No cap but a quarter turn per step",
        DEFAULT_MAX_ANGULAR_SPEED,
        &mut p.max_angular_speed,
    )
}

/// The ground checkbox and, when on, its height, restitution and friction.
fn ground_edit(ui: &mut egui::Ui, p: &mut Physics) -> bool {
    let mut on = p.ground.is_some();
    let mut changed = false;
    if ui
        .checkbox(&mut on, "ground")
        .on_hover_text(
            "A floor at y = height that fragments land on, bounce off and slide to rest on",
        )
        .changed()
    {
        p.ground = on.then(|| GroundSpec::default().to_ground());
        changed = true;
    }
    let Some(g) = p.ground.as_mut() else {
        return changed;
    };
    changed |= Param::linear("height", "y of the ground plane", -3.0..=3.0)
        .limits(-1e6, 1e6)
        .show(ui, &mut g.height);
    changed |= Param::linear(
        "restitution e",
        "Bounciness: 0 stops a falling fragment dead, 1 bounces it back to its height",
        0.0..=1.0,
    )
    .limits(0.0, 1.0)
    .show(ui, &mut g.restitution);
    changed |= Param::linear(
        "friction μ",
        "Coulomb friction of the ground: how quickly sliding fragments stop",
        0.0..=2.0,
    )
    .limits(0.0, 1e6)
    .show(ui, &mut g.friction);
    changed
}
