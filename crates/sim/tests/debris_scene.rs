//! The shipped rigid-debris scene (`assets/scenes/debris.toml`, SPEC §5): it uses every
//! extension, its debris lands and comes to rest within its 5 s (kinetic energy below
//! 1e-6 of its peak, SPEC §5.5), and no vertex ever ends a step below the ground.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;

use exploder_sim::{LoadedScene, Mass, Simulation};
use glam::{DMat3, DQuat, DVec3};

fn debris() -> LoadedScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/debris.toml");
    LoadedScene::load(&path).unwrap()
}

/// Kinetic energy `Σ m_i (½|u|² + ½ ℓ·ω)` with `m_i` ∝ area (mass = "area") and
/// `ω = R J⁻¹ Rᵀ ℓ` (`ℓ` is per unit mass), in f64.
fn kinetic_energy(sim: &Simulation) -> f64 {
    let f = &sim.fragments;
    (0..f.len())
        .map(|i| {
            let [a, b, c] = f.rest_vertices(i).map(|v| v.as_dvec3());
            let mass = 0.5 * (b - a).cross(c - a).length();
            let u = f.velocity(i).as_dvec3();
            let l = f.angular_momentum(i).as_dvec3();
            let j = &f.body[i / 8].jinv;
            let e = |k: usize| f64::from(j[k][i % 8]);
            let jinv = DMat3::from_cols(
                DVec3::new(e(0), e(3), e(4)),
                DVec3::new(e(3), e(1), e(5)),
                DVec3::new(e(4), e(5), e(2)),
            );
            let rot = DMat3::from_quat(
                DQuat::from_array(f.orientation(i).to_array().map(f64::from)).normalize(),
            );
            let w = rot * (jinv * (rot.transpose() * l));
            mass * 0.5 * (u.length_squared() + l.dot(w))
        })
        .sum()
}

#[test]
fn the_debris_scene_lands_and_comes_to_rest() {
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
    let steps = scene.steps_until(scene.simulation.duration);
    let (mut peak, mut rest, mut landed) = (0.0f64, None, 0usize);
    for step in 1..=steps {
        sim.step();
        let low = lowest(&sim);
        // The push-out is exact up to the rounding of `c + R ρ` (a few ulp at |y| ≈ 1).
        assert!(
            low >= ground.height - 1e-6,
            "step {step}: a vertex at y = {low} below the ground"
        );
        let ke = kinetic_energy(&sim);
        peak = peak.max(ke);
        if step % 60 == 0 {
            eprintln!(
                "t = {:.2} s: kinetic energy {ke:.3e} ({:.1e} of peak)",
                sim.time(),
                ke / peak
            );
        }
        if rest.is_none() && ke < 1e-6 * peak {
            rest = Some(sim.time());
        }
    }
    let ke = kinetic_energy(&sim);
    landed = landed.max(
        (0..sim.fragments.len())
            .filter(|&i| {
                sim.fragments
                    .vertices(i)
                    .iter()
                    .any(|v| v.y < ground.height + 1e-3)
            })
            .count(),
    );
    eprintln!(
        "peak {peak:.3e}, at rest from {rest:?} s, {landed} of {} fragments on the ground",
        sim.fragments.len()
    );
    assert!(peak > 1e-2, "the bombs set the debris moving: {peak}");
    assert!(
        landed * 10 > sim.fragments.len() * 9,
        "{landed} of {} fragments lie on the ground",
        sim.fragments.len()
    );
    assert!(
        rest.is_some(),
        "kinetic energy {ke:.3e} after {} s is {:.1e} of its peak {peak:.3e}",
        sim.time(),
        ke / peak
    );
}

