//! `rk4_window`, the kernel that takes many steps per dispatch over a window of bombs
//! the host knows (crates/gpu/src/plan.rs), against the CPU and against `rk4_step`, the
//! one-step kernel: windows specialised to their bomb count, windows too large for
//! that (the dynamic loop), more active bombs than a window holds (the one-step kernel
//! takes over), a ball that arrives after the first steps, and an upload mid-run.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::kernels::RK4Variant;
use exploder_gpu::plan::{PLAN_MAX_BOMBS, StepPlan, UNROLLED_MAX};
use exploder_gpu::{GpuOptions, GpuSimulation};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Bomb, LoadedScene, Simulation};
use exploder_tests::gpu::{
    bounding_radius, check_parity_with, compare, gpu, in_ci, repo_root, wide_lavapipe,
};
use exploder_tests::random_scene::{Rng, random_bomb, random_mesh, random_scene};

const REL_TOL: f32 = 1e-4;

/// Every step on `rk4_step`, the one-step kernel.
fn one_step() -> GpuOptions {
    GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    }
}

/// A random mesh with `bombs` random bombs, no ball, h = 1/240.
fn scene_with_bombs(seed: u64, bombs: usize) -> Simulation {
    let mut rng = Rng::new(seed);
    let tris = random_mesh(&mut rng);
    let bombs = (0..bombs).map(|_| random_bomb(&mut rng)).collect();
    Simulation::new(Fragments::from_triangles(&tris), bombs, None, 1.0 / 240.0)
}

/// `sim` with every bomb active from t = 0 for 2 s (random strength, falloff and
/// expansion kept).
fn all_active(sim: &Simulation) -> Simulation {
    let bombs = sim
        .bombs()
        .iter()
        .map(|b| Bomb {
            start: 0.0,
            duration: 2.0,
            ..*b
        })
        .collect();
    Simulation::new(sim.fragments.clone(), bombs, None, sim.step_size())
}

/// How many of the plans covering steps `0..steps` run specialised to their bomb
/// count, and how many run the dynamic loop (as `GpuSimulation` plans them).
fn plan_kinds(sim: &Simulation, steps: u64) -> (usize, usize) {
    let (mut unrolled, mut dynamic, mut s) = (0, 0, 0);
    while s < steps {
        let left = (steps - s).min(64) as u32;
        let plan = StepPlan::new(sim.bombs(), s, sim.step_size(), left).expect("fits");
        match plan.unrolled() {
            Some(_) => unrolled += 1,
            None => dynamic += 1,
        }
        s += u64::from(plan.steps);
    }
    (unrolled, dynamic)
}

/// Both kernels after `steps`: each within tolerance of the CPU, and of each other.
fn both_kernels_match(case: &str, sim: &Simulation, steps: u64) {
    let Some(ctx) = gpu() else { return };
    for (name, opts) in [("fused", GpuOptions::default()), ("one-step", one_step())] {
        let p = check_parity_with(&ctx, &format!("{case}-{name}"), sim, steps, REL_TOL, opts)
            .unwrap_or_else(|e| panic!("{e}"));
        eprintln!(
            "{case}, {name}: worst relative error {:e}",
            p.worst_relative_error
        );
    }
    let run = |opts| {
        let mut g = GpuSimulation::with_options(&ctx, sim, opts).unwrap();
        g.run_steps(steps).unwrap();
        g.download().unwrap()
    };
    let (fused, _) = run(GpuOptions::default());
    let (one, _) = run(one_step());
    let mut reference = sim.clone();
    reference.fragments.state = one;
    let tol = REL_TOL * bounding_radius(&sim.fragments);
    let hit = sim.fragments.hit.clone();
    if let Some(m) = compare(&reference, &fused, &hit, &[], tol) {
        panic!("{case}: rk4_window differs from rk4_step:\n{}", m.report);
    }
    let same = reference.fragments.state == fused;
    eprintln!("{case}: rk4_window and rk4_step bit for bit equal: {same}");
}

#[test]
fn unrolled_windows_match_cpu_and_the_one_step_kernel() {
    // Seed 0 of the parity scenes has no ball; give it a full second.
    let (sim, steps) = random_scene(0);
    assert!(sim.ball().is_none());
    assert!(sim.bombs().len() <= exploder_gpu::plan::UNROLLED_MAX);
    assert_eq!(plan_kinds(&sim, steps).1, 0);
    both_kernels_match("unrolled", &sim, steps);
}

#[test]
fn every_unrolled_bomb_count_matches_cpu() {
    // Each count has its own specialised pipeline, whose window slots are written out
    // one by one (shaders/sim/rk4_window.wesl): run every count on 64 fused steps.
    let Some(ctx) = gpu() else { return };
    for n in 1..=UNROLLED_MAX {
        let sim = all_active(&scene_with_bombs(40 + n as u64, n));
        let plan = StepPlan::new(sim.bombs(), 0, sim.step_size(), 64).expect("fits");
        assert_eq!((plan.unrolled(), plan.steps), (Some(n), 64), "{n} bombs");
        let p = check_parity_with(
            &ctx,
            &format!("unrolled-{n}"),
            &sim,
            64,
            REL_TOL,
            GpuOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(p.worst_relative_error <= REL_TOL, "{n} bombs: {p:?}");
    }
}

#[test]
fn dynamic_windows_match_cpu_and_the_one_step_kernel() {
    // 48 bombs with random timing: many windows exceed the unrolled size.
    let sim = scene_with_bombs(7, 48);
    let (unrolled, dynamic) = plan_kinds(&sim, 240);
    assert!(
        dynamic > 0 && unrolled > 0,
        "{unrolled} unrolled, {dynamic} dynamic plans"
    );
    both_kernels_match("dynamic", &sim, 240);
}

#[test]
fn more_active_bombs_than_a_window_holds_fall_back_to_one_step() {
    // More bombs than a plan holds, all active from t = 0: no window fits, every step
    // is `rk4_step`.
    let mut sim = scene_with_bombs(3, PLAN_MAX_BOMBS + 20);
    let bombs: Vec<Bomb> = sim
        .bombs()
        .iter()
        .map(|b| Bomb {
            start: 0.0,
            duration: 1.0,
            ..*b
        })
        .collect();
    sim = Simulation::new(sim.fragments.clone(), bombs, None, sim.step_size());
    assert!(
        StepPlan::new(sim.bombs(), 0, sim.step_size(), 64).is_none(),
        "the test needs a step that no window holds"
    );
    both_kernels_match("overfull", &sim, 24);
}

#[test]
fn a_late_ball_switches_to_the_one_step_kernel_and_keeps_parity() {
    // Odd seeds have a ball; pick one that starts after several fused steps.
    let (sim, steps) = (1..40)
        .step_by(2)
        .map(random_scene)
        .find(|(s, _)| s.ball().is_some_and(|b| b.start > 0.1))
        .expect("a seeded scene with a late ball");
    let Some(ctx) = gpu() else { return };
    let p = check_parity_with(
        &ctx,
        "late-ball",
        &sim,
        steps,
        REL_TOL,
        GpuOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "late ball: worst relative error {:e}, {} bombs spawned",
        p.worst_relative_error, p.spawned
    );
    assert!(p.spawned > 0, "the ball should hit something");
}

#[test]
fn an_upload_mid_run_restarts_from_host_known_bombs_with_parity() {
    let Some(ctx) = gpu() else { return };
    // A ball scene from step 0: every step is planned on the GPU, bombs get spawned.
    let (sim, steps) = (1..40)
        .step_by(2)
        .map(random_scene)
        .find(|(s, _)| s.ball().is_some_and(|b| b.start < 0.05))
        .expect("a seeded scene with an early ball");
    let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
    g.run_steps(steps / 2).unwrap();
    // Restart from the CPU's state half-way through: its spawned bombs are known to the
    // host again, so steps with the ball off can take the fused kernel.
    let mut cpu = sim.clone();
    cpu.run_steps(steps / 2);
    g.upload(&cpu).unwrap();
    assert_eq!(g.steps(), cpu.steps());
    g.run_steps(steps / 2).unwrap();
    cpu.run_steps(steps / 2);
    let (state, spawned) = g.download().unwrap();
    let hit = g.download_hit().unwrap();
    let tol = REL_TOL * bounding_radius(&sim.fragments);
    if let Some(m) = compare(&cpu, &state, &hit, &spawned, tol) {
        panic!("after upload the GPU differs from the CPU:\n{}", m.report);
    }
    eprintln!(
        "upload mid-run: {} given bombs, {} spawned",
        sim.bombs().len(),
        spawned.len()
    );
}

#[test]
fn kernel_variants_agree_bit_for_bit() {
    // Subgroup or plain window sums, four fragment lanes per `rk4_window` thread or one:
    // the same operations in the same order, so the same bits.
    let Some(ctx) = gpu() else { return };
    let subgroups = ctx.subgroup_window();
    if !subgroups {
        // GL has no subgroups, GPUs use the plain sums, and lavapipe on a CPU without
        // 256-bit vectors has subgroups of 4: only the lane counts to compare.
        assert!(
            !(in_ci() && wide_lavapipe(&ctx)),
            "lavapipe on Vulkan should sum dynamic windows with subgroups"
        );
        eprintln!("no subgroup window on {}", ctx.summary);
    }
    let path = repo_root().join("assets/scenes/ball_collision.toml");
    let ball = LoadedScene::load(&path)
        .unwrap()
        .build()
        .unwrap()
        .simulation;
    let mut configs = vec![(false, true), (false, false)];
    if subgroups {
        configs.extend([(true, true), (true, false)]);
    }
    // Unrolled windows (2 bombs), host-planned dynamic ones (24 bombs, all active: no
    // unrolled plans, whose pipelines do not depend on the variant), and GPU-planned
    // ones with the hundreds of bombs that the ball spawns.
    let crowd = all_active(&scene_with_bombs(7, 24));
    assert_eq!(plan_kinds(&crowd, 240), (0, 4));
    for (case, sim, steps) in [
        ("2 bombs", scene_with_bombs(5, 2), 120),
        ("24 bombs", crowd, 240),
        ("ball", ball, 240),
    ] {
        let run = |(subgroup_window, four_lanes): (bool, bool)| {
            let opts = GpuOptions {
                subgroup_window,
                four_lanes: Some(four_lanes),
                ..GpuOptions::default()
            };
            let mut g = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
            let want = if subgroup_window {
                RK4Variant::Subgroup
            } else {
                RK4Variant::Plain
            };
            assert_eq!((g.rk4_variant(), g.four_lanes()), (want, four_lanes));
            g.run_steps(steps).unwrap();
            g.download().unwrap()
        };
        let first = run(configs[0]);
        for &c in &configs[1..] {
            assert!(
                run(c) == first,
                "{case}: (subgroup sums, four lanes) = {c:?} differs from {:?}",
                configs[0]
            );
        }
        eprintln!(
            "{case}: {} spawned bombs, same bits in {} configurations",
            first.1.len(),
            configs.len()
        );
    }
}
