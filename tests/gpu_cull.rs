//! The GPU's culled ball steps (issue 12) give the same bits as summing every pushing
//! bomb: the shipped ball scene, seeded random ball scenes with `p = ∞` bombs mixed
//! in, and bombs that start, expire and are spawned within one step. Each case also
//! checks that the culled kernel really ran (the reach grid's header, read back
//! between steps) and that the unculled run never culled.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::layout::{CULL_GRID, CULL_OFF};
use exploder_gpu::{GpuContext, GpuOptions, GpuSimulation};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Ball, Bomb, LoadedScene, Simulation};
use exploder_tests::gpu::{check_parity_with, gpu, repo_root};
use exploder_tests::random_scene::{Rng, random_ball, random_bomb, random_mesh, tilted_grid_cells};
use glam::Vec3;

/// What one GPU run left, as bits, and what its sampled reach-grid headers showed.
struct Run {
    state: Vec<u32>,
    /// The spawned bombs.
    bombs: Vec<u32>,
    hit: Vec<u8>,
    /// Samples whose last planned step read the grid.
    grid_steps: usize,
    /// Samples whose last planned step was culled in any way.
    culled_steps: usize,
    /// The most global and gridded bombs a sampled step had.
    max_global: u32,
    max_gridded: u32,
}

/// Runs `sim` for `steps` steps on `ctx` with `opts`, reading the reach grid's header
/// after every `every` steps.
fn run(ctx: &GpuContext, sim: &Simulation, steps: u64, every: u64, opts: GpuOptions) -> Run {
    let mut gpu = GpuSimulation::with_options(ctx, sim, opts).unwrap();
    let mut out = Run {
        state: Vec::new(),
        bombs: Vec::new(),
        hit: Vec::new(),
        grid_steps: 0,
        culled_steps: 0,
        max_global: 0,
        max_gridded: 0,
    };
    let mut done = 0;
    while done < steps {
        let n = every.min(steps - done);
        gpu.run_steps(n).unwrap();
        done += n;
        let h = gpu.download_cull_header().unwrap();
        out.grid_steps += usize::from(h.mode == CULL_GRID);
        out.culled_steps += usize::from(h.mode != CULL_OFF);
        if h.mode != CULL_OFF {
            out.max_global = out.max_global.max(h.global);
            out.max_gridded = out.max_gridded.max(h.gridded);
        }
    }
    let (state, bombs) = gpu.download().unwrap();
    out.state = state
        .iter()
        .flat_map(|b| b.x.iter().chain(&b.u).flatten())
        .map(|v| v.to_bits())
        .collect();
    out.bombs = bombs
        .iter()
        .flat_map(|b| {
            let [x, y, z] = b.origin;
            [x, y, z, b.start, b.duration, b.a, b.b, b.c, b.expansion]
        })
        .map(f32::to_bits)
        .collect();
    out.hit = gpu.download_hit().unwrap();
    out
}

fn culled(min_bombs: u32) -> GpuOptions {
    GpuOptions {
        cull: true,
        cull_min_bombs: min_bombs,
        ..GpuOptions::default()
    }
}

fn unculled() -> GpuOptions {
    GpuOptions {
        cull: false,
        ..GpuOptions::default()
    }
}

/// Each culled run (one per `opts`) equals the unculled one bit for bit, and the
/// unculled one never culled. Returns the culled runs.
fn same_bits(
    ctx: &GpuContext,
    case: &str,
    sim: &Simulation,
    steps: u64,
    every: u64,
    opts: &[GpuOptions],
) -> Vec<Run> {
    let plain = run(ctx, sim, steps, every, unculled());
    assert_eq!(
        plain.culled_steps, 0,
        "{case}: culling off, yet a step culled"
    );
    opts.iter()
        .map(|&o| {
            let cull = run(ctx, sim, steps, every, o);
            let case = format!("{case} (cull from {} bombs)", o.cull_min_bombs);
            assert_eq!(
                cull.bombs.len(),
                plain.bombs.len(),
                "{case}: bomb counts differ"
            );
            assert!(cull.bombs == plain.bombs, "{case}: spawned bombs differ");
            assert!(cull.hit == plain.hit, "{case}: hit flags differ");
            let diff = cull
                .state
                .iter()
                .zip(&plain.state)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                diff, 0,
                "{case}: {diff} state words differ from the unculled run"
            );
            cull
        })
        .collect()
}

#[test]
fn shipped_ball_scene_culled_equals_unculled() {
    let Some(ctx) = gpu() else { return };
    let path = repo_root().join("assets/scenes/ball_collision.toml");
    let loaded = LoadedScene::load(&path).unwrap();
    // Past 0.5 s, where a step first grids more than 256 bombs.
    let steps = loaded.scene.steps_until(0.75);
    let sim = loaded.build().unwrap().simulation;
    // The default culls only steps that no window holds (none at n = 1).
    let opts = [culled(64), culled(1)];
    for (r, o) in same_bits(&ctx, "ball_collision", &sim, steps, 8, &opts)
        .iter()
        .zip(opts)
    {
        assert!(
            r.grid_steps > 0,
            "ball_collision (cull from {} bombs): no sampled step read the grid",
            o.cull_min_bombs
        );
        // More than one workgroup's worth (256) of gridded bombs in some step.
        assert!(
            r.max_gridded > 256,
            "at most {} gridded bombs",
            r.max_gridded
        );
    }
}

/// A random ball scene with 3–10 given bombs, at least one of them `p = ∞` and active
/// while the ball is in the scene.
fn random_ball_scene(seed: u64) -> (Simulation, u64) {
    let mut rng = Rng::new(seed ^ 0xc011);
    let tris = random_mesh(&mut rng);
    let mut bombs: Vec<Bomb> = (0..2 + rng.below(8))
        .map(|_| random_bomb(&mut rng))
        .collect();
    let ball = random_ball(&mut rng);
    bombs.push(Bomb {
        expansion: f32::INFINITY,
        start: ball.start,
        duration: 0.8,
        ..random_bomb(&mut rng)
    });
    let h = [1.0 / 120.0, 1.0 / 240.0][rng.below(2) as usize];
    let steps = (0.8 / h) as u64;
    (
        Simulation::new(Fragments::from_triangles(&tris), bombs, Some(ball), h),
        steps,
    )
}

#[test]
fn random_ball_scenes_with_infinite_bombs_culled_equal_unculled() {
    let Some(ctx) = gpu() else { return };
    let (mut grid_steps, mut global, mut spawned) = (0, 0, 0);
    for seed in 0..6u64 {
        let (sim, steps) = random_ball_scene(seed);
        let r = &same_bits(
            &ctx,
            &format!("random ball {seed}"),
            &sim,
            steps,
            4,
            &[culled(1)],
        )[0];
        grid_steps += r.grid_steps;
        global = global.max(r.max_global);
        spawned += r.bombs.len() / 9;
    }
    assert!(
        grid_steps > 20,
        "only {grid_steps} sampled steps read the grid"
    );
    assert!(global > 0, "no culled step had a global (p = ∞) bomb");
    assert!(spawned > 50, "the balls spawned only {spawned} bombs");
}

/// A tilted grid of small triangles, a ball through it, and bombs over it that start
/// a quarter step after a step begins and last half a step: each pushes only at the
/// middle stage of its step (started after `t0`, expired before `t1`).
fn short_bombs_scene() -> (Simulation, u64) {
    let tris: Vec<[Vec3; 3]> = tilted_grid_cells(24, Vec3::new(0.1, 0.0, 0.05))
        .into_iter()
        .flat_map(|[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    let h = 1.0f32 / 120.0;
    let mut rng = Rng::new(7);
    let bombs = (0..40)
        .map(|k| Bomb {
            origin: [
                rng.range(-1.0, 1.0),
                rng.range(-0.2, 0.2),
                rng.range(-1.0, 1.0),
            ],
            start: (10 + k) as f32 * h + 0.25 * h,
            duration: 0.5 * h,
            a: 1.0,
            b: 0.0,
            c: 0.1,
            expansion: if k % 7 == 0 { f32::INFINITY } else { 40.0 },
        })
        .collect();
    let ball = Ball {
        position: Vec3::new(-3.0, 0.0, 0.1),
        velocity: Vec3::new(12.0, 0.0, 0.0),
        radius: 0.3,
        start: 0.0,
        k: 0.5,
        duration: 0.1,
        abc: [1.0, 0.2, 0.1],
        expansion: 20.0,
    };
    (
        Simulation::new(Fragments::from_triangles(&tris), bombs, Some(ball), h),
        60,
    )
}

#[test]
fn bombs_starting_expiring_and_spawned_within_a_step_culled_equal_unculled() {
    let Some(ctx) = gpu() else { return };
    let (sim, steps) = short_bombs_scene();
    let r = &same_bits(&ctx, "short bombs", &sim, steps, 1, &[culled(1)])[0];
    let spawned = r.bombs.len() / 9;
    assert!(spawned > 20, "the ball spawned only {spawned} bombs");
    assert!(
        r.grid_steps > 20,
        "only {} steps read the grid",
        r.grid_steps
    );
    assert!(r.max_global > 0, "no culled step had a global (p = ∞) bomb");
    // `Simulation::set_cull(false)` turns the GPU's culling off too.
    let mut off = sim.clone();
    off.set_cull(false);
    let r = run(&ctx, &off, 24, 1, culled(1));
    assert_eq!(r.culled_steps, 0, "set_cull(false) did not reach the GPU");
    // And the culled GPU follows the CPU.
    check_parity_with(&ctx, "short bombs culled", &sim, steps, 1e-4, culled(1))
        .unwrap_or_else(|e| panic!("{e}"));
}
