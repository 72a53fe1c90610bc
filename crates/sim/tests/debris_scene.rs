//! The shipped rigid-debris scene (`assets/scenes/debris.toml`, docs/model.md §5): it uses every
//! extension, no vertex ever ends a step below the ground, and within its 5 s every
//! fragment lands and the debris settles.
//!
//! "Settles" is docs/model.md §5.5's check: kinetic energy below 1e-6 of its peak within the 5 s.
//! It needs the resting contact of ARCHITECTURE.md; with docs/model.md §5.5's formulas alone the
//! fragments rock on alternating vertices near 3e-4 of the peak for ever.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;

use exploder_sim::diagnostics::kinetic_energy;
use exploder_sim::{LoadedScene, Mass, Simulation};

fn debris() -> LoadedScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/debris.toml");
    LoadedScene::load(&path).unwrap()
}

/// What a run of the whole scene saw.
struct Run {
    /// Kinetic energy after every step.
    energy: Vec<f64>,
    /// Fragments with a vertex within 1e-3 of the ground at the end.
    landed: usize,
    fragments: usize,
    /// The time a step ended with its energy below 1e-6 of the peak so far.
    rest: Option<f32>,
}

/// Runs the shipped scene over its duration, checking after every step that no vertex
/// is below the ground.
fn run() -> Run {
    let loaded = debris();
    let scene = &loaded.scene;
    let physics = scene.physics();
    assert!(physics.rotation && physics.mass == Mass::Area);
    assert!(physics.gravity[1] < 0.0 && physics.drag > 0.0);
    let ground = physics.ground.unwrap();
    assert!(ground.restitution < 1.0 && ground.friction > 0.0);
    let mut sim = loaded.build().unwrap().simulation;
    let lowest = |sim: &Simulation| {
        (0..sim.fragments.len())
            .flat_map(|i| sim.fragments.vertices(i))
            .map(|v| v.y)
            .fold(f32::INFINITY, f32::min)
    };
    assert!(
        lowest(&sim) >= ground.height,
        "the bunny starts above the ground"
    );
    let (mut energy, mut peak, mut rest) = (Vec::new(), 0.0f64, None);
    for step in 1..=scene.steps_until(scene.simulation.duration) {
        sim.step();
        let low = lowest(&sim);
        // The push-out is exact up to the rounding of `c + R ρ` (a few ulp at |y| ≈ 1).
        assert!(
            low >= ground.height - 1e-6,
            "step {step}: a vertex at y = {low} below the ground"
        );
        let ke = kinetic_energy(&sim.fragments);
        peak = peak.max(ke);
        if rest.is_none() && ke < 1e-6 * peak {
            rest = Some(sim.time());
        }
        energy.push(ke);
    }
    let f = &sim.fragments;
    let landed = (0..f.len())
        .filter(|&i| f.vertices(i).iter().any(|v| v.y < ground.height + 1e-3))
        .count();
    Run {
        energy,
        landed,
        fragments: f.len(),
        rest,
    }
}

#[test]
fn the_debris_scene_lands_and_settles() {
    let run = run();
    let peak = run.energy.iter().copied().fold(0.0, f64::max);
    assert!(peak > 1.0, "the bombs set the debris flying: {peak}");
    assert_eq!(
        run.landed, run.fragments,
        "every fragment lies on the ground"
    );
    // Over the last second (240 steps) the debris stays settled: no fragment is
    // launched again (a spinning sliver did, with too little angular drag).
    let last = &run.energy[run.energy.len() - 240..];
    let worst = last.iter().copied().fold(0.0, f64::max);
    assert!(
        worst < 1e-6 * peak,
        "kinetic energy up to {worst:.3e} in the last second, {:.1e} of its peak {peak:.3e}",
        worst / peak
    );
}

#[test]
fn the_debris_scene_comes_to_rest_as_spec_5_5_says() {
    let run = run();
    let peak = run.energy.iter().copied().fold(0.0, f64::max);
    let end = run.energy.last().copied().unwrap_or_default();
    assert!(
        run.rest.is_some(),
        "kinetic energy {end:.3e} after 5 s is {:.1e} of its peak",
        end / peak
    );
}
