//! CPU/GPU parity with the rigid extensions on (docs/model.md §5): the seeded random scenes of
//! `parity.rs` (a ball in half of them) with rotation, mass ∝ area, gravity and drag,
//! and again with a ground plane, run for one simulated second on both engines: every
//! current (rotated) vertex within 1e-4 × the mesh's bounding radius (with rotation and
//! a ground: all but 1 %, see that test), the same hit flags and spawned bombs. Both the fused kernel (`rigid_window`, ground contact in
//! it) and the one-step path (`rigid_step`, contact passes, `ground_contact`) are run.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::kernels::RK4Variant;
use exploder_gpu::{GpuOptions, GpuSimulation};
use exploder_sim::{Ground, Mass, Physics};
use exploder_tests::gpu::{
    check_parity_with, gpu, ground_parity, in_ci, repo_root, wide_lavapipe, with_state,
};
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
        ..Physics::default()
    }
}

/// [`rigid`] over a ground the scenes reach within the second.
fn rigid_ground() -> Physics {
    Physics {
        ground: Some(Ground {
            height: -3.0,
            restitution: 0.5,
            friction: 0.4,
        }),
        ..rigid()
    }
}

/// Seeds `seeds` with `physics`, each on the default (fused where it can) path and,
/// for every fourth seed, with every step on the one-step kernels; at least
/// `min_spawned` bombs spawned in all.
fn scenes_match(name: &str, seeds: std::ops::Range<u64>, physics: Physics, min_spawned: usize) {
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
    eprintln!(
        "{name}: {runs} runs, worst relative vertex error {worst:e}; {spawned} bombs spawned"
    );
    assert!(
        spawned >= min_spawned,
        "the ball scenes should spawn bombs ({spawned})"
    );
    assert!(
        failures.is_empty(),
        "{} of {runs} runs differ:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn rigid_random_scenes_match_cpu() {
    scenes_match("rigid", 0..24, rigid(), 20);
}

/// Fragments that spin and land do not keep parity to the vertex ([`ground_parity`]):
/// all but 1 % of the fragments (5 % of any one scene) must agree to 1e-4 × radius
/// after 1 s, and the hit flags and spawned bombs exactly.
#[test]
fn rigid_random_scenes_on_a_ground_match_cpu() {
    let Some(ctx) = gpu() else { return };
    let (mut off, mut total, mut spawned) = (0usize, 0usize, 0usize);
    for seed in 100..124u64 {
        let (sim, steps) = random_scene(seed);
        let run = ground_parity(&ctx, seed, &sim.with_physics(rigid_ground()), steps);
        off += run.off;
        total += run.view.len();
        spawned += run.cpu.spawned_bombs().len();
    }
    eprintln!(
        "rigid-ground: {off} of {total} fragments beyond 1e-4 × radius; {spawned} bombs spawned"
    );
    assert!(
        spawned >= 20,
        "the ball scenes should spawn bombs ({spawned})"
    );
    assert!(off * 100 <= total, "{off} of {total} fragments off");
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
        5,
    );
    scenes_match(
        "moving-uniform",
        300..308,
        Physics {
            rotation: false,
            mass: Mass::Uniform,
            ..rigid_ground()
        },
        1,
    );
}

#[test]
fn adaptive_two_bombs_with_rotation_matches_cpu() {
    // Per-triangle levels (docs/model.md §7): fragments of many sizes, so area masses
    // and inertias differ from fragment to fragment.
    let Some(ctx) = gpu() else { return };
    let path = repo_root().join("assets/scenes/two_bombs_adaptive.toml");
    let loaded = exploder_sim::LoadedScene::load(&path).unwrap();
    let built = loaded.build().unwrap();
    assert!(built.plan.uniform_level().is_none());
    let sim = built.simulation.with_physics(rigid());
    let steps = loaded.scene.steps_until(1.0);
    let p = check_parity_with(
        &ctx,
        "adaptive-rigid",
        &sim,
        steps,
        REL_TOL,
        GpuOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "adaptive rigid: worst relative vertex error {:e}",
        p.worst_relative_error
    );
}

/// `rigid_window`'s software variant (crates/gpu/src/variant.rs: subgroup sums, the
/// ground contact skipped where no fragment of a subgroup is near the plane) against
/// the plain kernel: the same bits, on scenes that reach the ground, with a ball in
/// half of them.
#[test]
fn rigid_window_variants_agree_bit_for_bit() {
    let Some(ctx) = gpu() else { return };
    if !ctx.subgroup_window() {
        assert!(
            !(in_ci() && wide_lavapipe(&ctx)),
            "lavapipe on Vulkan should run the software variant"
        );
        eprintln!("no software variant on {}", ctx.summary);
        return;
    }
    // A ground that the fragments reach early and stay on (no bounce).
    let height = -1.0;
    let physics = Physics {
        ground: Some(Ground {
            height,
            restitution: 0.0,
            friction: 0.5,
        }),
        ..rigid()
    };
    let (mut landed, mut total) = (0, 0);
    for seed in 100..108u64 {
        let (sim, steps) = random_scene(seed);
        let sim = sim.with_physics(physics);
        let run = |subgroup_window: bool| {
            let opts = GpuOptions {
                subgroup_window,
                ..GpuOptions::default()
            };
            let mut g = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
            let want = [RK4Variant::Plain, RK4Variant::Subgroup][usize::from(subgroup_window)];
            assert_eq!(g.rk4_variant(), want);
            g.run_steps(steps).unwrap();
            let (state, bombs) = g.download().unwrap();
            (state, bombs, g.download_spin().unwrap())
        };
        let plain = run(false);
        assert!(run(true) == plain, "seed {seed}: the variants differ");
        let view = with_state(&sim.fragments, &plain.0, &plain.2);
        let n = sim.fragments.len();
        landed += (0..n)
            .filter(|&i| view.vertices(i).iter().any(|v| v.y < height + 0.01))
            .count();
        total += n;
    }
    eprintln!("variants agree; {landed} of {total} fragments on the ground");
    assert!(
        landed * 2 >= total,
        "too few fragments reached the ground ({landed} of {total})"
    );
}
