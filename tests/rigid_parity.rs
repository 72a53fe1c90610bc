//! CPU/GPU parity with the rigid extensions on (SPEC §5): the seeded random scenes of
//! `parity.rs` (a ball in half of them) with rotation, mass ∝ area, gravity and drag,
//! and again with a ground plane, run for one simulated second on both engines: every
//! current (rotated) vertex within 1e-4 × the mesh's bounding radius, the same hit
//! flags and spawned bombs. Both the fused kernel (`rigid_window`, ground contact in
//! it) and the one-step path (`rigid_step`, contact passes, `ground_contact`) are run.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::GpuOptions;
use exploder_sim::{Ground, Mass, Physics};
use exploder_tests::gpu::{check_parity_with, gpu};
use exploder_tests::random_scene::random_scene;

const REL_TOL: f32 = 1e-4;

/// Rotation, mass ∝ area, gravity, drag and angular drag.
fn rigid() -> Physics {
    Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, -9.81, 0.0],
        drag: 0.3,
        angular_drag: 0.5,
        ground: None,
    }
}

/// [`rigid`] over a ground the scenes fall onto within the second.
fn rigid_ground() -> Physics {
    Physics {
        ground: Some(Ground {
            height: -1.3,
            restitution: 0.4,
            friction: 0.6,
        }),
        ..rigid()
    }
}

/// Seeds `seeds` with `physics`, each on the default (fused where it can) path and,
/// for every fourth seed, with every step on the one-step kernels.
fn scenes_match(name: &str, seeds: std::ops::Range<u64>, physics: Physics) {
    let Some(ctx) = gpu() else { return };
    let one_step = GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    };
    let mut failures = Vec::new();
    let (mut worst, mut spawned, mut runs) = (0.0f32, 0, 0);
    for seed in seeds {
        let (sim, steps) = random_scene(seed);
        let sim = sim.with_physics(physics);
        let mut options = vec![("", GpuOptions::default())];
        if seed % 4 == 2 {
            options.push(("-one-step", one_step));
        }
        for (suffix, opts) in options {
            let case = format!("{name}-{seed}{suffix}");
            match check_parity_with(&ctx, &case, &sim, steps, REL_TOL, opts) {
                Ok(p) => {
                    worst = worst.max(p.worst_relative_error);
                    spawned += p.spawned;
                }
                Err(e) => failures.push(e),
            }
            runs += 1;
        }
    }
    eprintln!("{name}: {runs} runs, worst relative vertex error {worst:e}; {spawned} bombs spawned");
    assert!(spawned > 20, "the ball scenes should spawn bombs ({spawned})");
    assert!(
        failures.is_empty(),
        "{} of {runs} runs differ:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn rigid_random_scenes_match_cpu() {
    scenes_match("rigid", 0..24, rigid());
}

#[test]
fn rigid_random_scenes_on_a_ground_match_cpu() {
    scenes_match("rigid-ground", 100..124, rigid_ground());
}

#[test]
fn translation_with_gravity_drag_and_area_mass_matches_cpu() {
    // Rotation off: vertices are exactly r_j + x, no spin blocks; one set without
    // body blocks (mass uniform) to exercise the unit body.
    scenes_match(
        "moving",
        200..212,
        Physics {
            rotation: false,
            ..rigid_ground()
        },
    );
    scenes_match(
        "moving-uniform",
        300..308,
        Physics {
            rotation: false,
            mass: Mass::Uniform,
            ..rigid_ground()
        },
    );
}
