//! The GPU's culled ball steps (issue 12) give the same bits as summing every pushing
//! bomb: the shipped ball scene (also with rigid fragments), seeded random ball scenes with `p = ∞` bombs mixed
//! in, and bombs that start, expire and are spawned within one step. Each case also
//! checks that the culled kernel really ran (the reach grid's header, read back
//! between steps) and that the unculled run never culled.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::layout::{CULL_GRID, CULL_OFF, CullHeader};
use exploder_gpu::{GpuContext, GpuOptions, GpuSimulation};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Ball, Bomb, Ground, LoadedScene, Mass, Physics, Simulation};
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
    /// Steps that could not cull: their grid would not fit (`grid_fallback_steps`).
    fallbacks: u32,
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
        fallbacks: 0,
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
    if gpu.physics().rotation {
        let spin = gpu.download_spin().unwrap();
        let words = spin.iter().flat_map(|b| b.q.iter().chain(&b.l).flatten());
        out.state.extend(words.map(|v| v.to_bits()));
    }
    out.bombs = bombs
        .iter()
        .flat_map(|b| {
            let [x, y, z] = b.origin;
            [x, y, z, b.start, b.duration, b.a, b.b, b.c, b.expansion]
        })
        .map(f32::to_bits)
        .collect();
    out.hit = gpu.download_hit().unwrap();
    out.fallbacks = gpu.grid_fallback_steps().unwrap();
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
        assert_eq!(r.fallbacks, 0, "a step's grid did not fit");
    }
}

/// With room for no more than the grid's floor of entries, the steps that need more
/// sum every pushing bomb (the same bits) and are counted, so the CLI can say so.
#[test]
fn steps_whose_grid_does_not_fit_sum_every_bomb_and_are_counted() {
    let Some(ctx) = gpu() else { return };
    let path = repo_root().join("assets/scenes/ball_collision.toml");
    let loaded = LoadedScene::load(&path).unwrap();
    let steps = loaded.scene.steps_until(0.75);
    let sim = loaded.build().unwrap().simulation;
    let cramped = GpuOptions {
        cull_entries_per_bomb: 0,
        ..culled(1)
    };
    let r = &same_bits(
        &ctx,
        "ball_collision, cramped grid",
        &sim,
        steps,
        8,
        &[cramped],
    )[0];
    assert!(r.fallbacks > 10, "only {} steps fell back", r.fallbacks);
    // Early steps, with few bombs, still fit the floor and read the grid.
    assert!(r.fallbacks < steps as u32, "every step fell back");
    let plain = run(&ctx, &sim, steps, steps, unculled());
    assert_eq!(plain.fallbacks, 0, "culling off counted fallbacks");
}

/// The shipped ball scene with rigid fragments, culled from the first pushing bomb, and
/// the number of steps to run: 0.75 s.
fn rigid_ball_scene(physics: Physics) -> (Simulation, u64) {
    let path = repo_root().join("assets/scenes/ball_collision.toml");
    let loaded = LoadedScene::load(&path).unwrap();
    let steps = loaded.scene.steps_until(0.75);
    (
        loaded.build().unwrap().simulation.with_physics(physics),
        steps,
    )
}

/// The culled `rigid_step` gives the unculled one's bits, state and spin, and follows
/// the CPU: with rotation, mass ∝ area, gravity, drag and a ground in one chunk; and
/// without rotation (the other linked variant) in 60-block chunks dispatched in 2D.
#[test]
fn rigid_ball_scene_culled_equals_unculled() {
    let Some(ctx) = gpu() else { return };
    let turning = Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, -1.0, 0.0],
        drag: 0.1,
        angular_drag: 0.2,
        // Below what the debris reaches by 0.75 s: contacts would make the parity
        // check chaotic (tests/rigid_parity.rs).
        ground: Some(Ground {
            height: -3.0,
            restitution: 0.3,
            friction: 0.5,
        }),
        ..Physics::default()
    };
    let sliding = Physics {
        rotation: false,
        angular_drag: 0.0,
        ground: None,
        ..turning
    };
    let chunked = GpuOptions {
        max_binding_bytes: Some(60 * 288),
        max_workgroups_per_dimension: Some(3),
        ..culled(1)
    };
    for (case, physics, opts) in [
        ("rigid ball_collision", turning, culled(1)),
        (
            "rigid ball_collision, no rotation, chunked",
            sliding,
            chunked,
        ),
    ] {
        let (sim, steps) = rigid_ball_scene(physics);
        let r = &same_bits(&ctx, case, &sim, steps, 8, &[opts])[0];
        assert!(r.grid_steps > 0, "{case}: no sampled step read the grid");
        assert!(
            r.max_gridded > 256,
            "{case}: at most {} gridded bombs",
            r.max_gridded
        );
        check_parity_with(&ctx, case, &sim, steps, 1e-4, opts).unwrap_or_else(|e| panic!("{e}"));
    }
    let (sim, _) = rigid_ball_scene(sliding);
    let gpu = GpuSimulation::with_options(&ctx, &sim, chunked).unwrap();
    assert!(
        gpu.chunks().len() > 1,
        "one chunk: {:?}",
        gpu.chunks().len()
    );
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

/// Whether `b` pushes a vertex of `v` at time `t` (`0 < d ≤` its reach then).
fn pushes_at(b: &Bomb, t: f32, v: &[Vec3; 3]) -> bool {
    let Some(reach) = b.pushing_reach(t) else {
        return false;
    };
    let o = Vec3::from(b.origin);
    v.iter().any(|q| {
        let d = (*q - o).length();
        d > 0.0 && d <= reach
    })
}

/// The reach grid itself, on the shipped ball scene at `n = 2` with wide spheres
/// gridded: at each step from 176 to 190 every cell list is strictly ascending, and
/// each bomb that pushes a vertex of a (one-cell) fragment at the step's start is in
/// that fragment's cell. The grid build of one workgroup that looped over bombs
/// between barriers lost whole SIMD groups' entries on lavapipe at step 182 here,
/// leaving stale duplicates.
#[test]
fn reach_grid_cells_are_ascending_and_complete_at_n2() {
    let Some(ctx) = gpu() else { return };
    let mut loaded =
        LoadedScene::load(&repo_root().join("assets/scenes/ball_collision.toml")).unwrap();
    loaded.scene.mesh.subdivision = 2.into();
    let mut sim = loaded.build().unwrap().simulation;
    let given = sim.bombs().len();
    // The grid as it was when the bug showed: spheres up to 16 times the mean `R + M`
    // gridded, `M` just over the 95th percentile of the rest boxes' widths.
    let mut widths: Vec<f32> = (0..sim.fragments.len())
        .map(|i| {
            let v = sim.fragments.rest_vertices(i);
            (v[0].max(v[1]).max(v[2]) - v[0].min(v[1]).min(v[2])).max_element()
        })
        .collect();
    widths.sort_by(f32::total_cmp);
    let opts = GpuOptions {
        cull_wide: 16,
        cull_margin: Some(widths[(widths.len() - 1) * 95 / 100] * 1.0625),
        ..GpuOptions::default()
    };
    let mut gpu = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
    let (mut done, mut grids, mut pairs) = (175u64, 0, 0usize);
    let (mut checked, mut skipped) = (0usize, 0usize);
    gpu.run_steps(done).unwrap();
    while done < 190 {
        let (state, bombs) = gpu.download().unwrap();
        sim.overwrite(&state, &[], None, &bombs[given..], done);
        gpu.run_steps(1).unwrap();
        let h = gpu.download_cull_header().unwrap();
        let cells = gpu.download_cull_cells().unwrap();
        if h.mode == CULL_GRID {
            grids += 1;
            let c = check_grid_step(&sim, &h, &cells, done + 1);
            (pairs, checked, skipped) = (pairs + c.0, checked + c.1, skipped + c.2);
        }
        done += 1;
    }
    assert_eq!(grids, 15, "only {grids} of 15 steps read the grid");
    assert!(pairs > 10_000, "only {pairs} pushing pairs checked");
    assert!(
        skipped * 10 < checked,
        "{skipped} of {checked} fragments wider than M"
    );
}

/// The checks of [`reach_grid_cells_are_ascending_and_complete_at_n2`] on one step's
/// grid `cells` (header `h`), `sim` holding the state the step started from. Returns
/// the pushing pairs found, and the fragments checked and skipped (wider than `M`).
fn check_grid_step(
    sim: &Simulation,
    h: &CullHeader,
    cells: &[Vec<u32>],
    step: u64,
) -> (usize, usize, usize) {
    for (c, list) in cells.iter().enumerate() {
        assert!(
            list.windows(2).all(|w| w[0] < w[1]),
            "step {step}: cell {c} is not strictly ascending: {list:?}"
        );
    }
    let corner = Vec3::from(h.corner);
    let dims = glam::UVec3::from(h.dims);
    let (mut pairs, mut checked, mut skipped) = (0, 0, 0);
    for i in (0..sim.fragments.len()).step_by(5) {
        let v = sim.fragments.vertices(i);
        let lo = v[0].min(v[1]).min(v[2]);
        let w = v[0].max(v[1]).max(v[2]) - lo;
        checked += 1;
        if w.max_element() > h.margin {
            skipped += 1;
            continue;
        }
        let k = ((lo - corner) * h.inv_cell).floor();
        let k = k.clamp(Vec3::ZERO, (dims - 1).as_vec3()).as_uvec3();
        let list = &cells[((k.z * dims.y + k.y) * dims.x + k.x) as usize];
        for (b, bomb) in sim.bombs().iter().enumerate() {
            if pushes_at(bomb, sim.time(), &v) {
                pairs += 1;
                assert!(
                    list.binary_search(&(b as u32)).is_ok(),
                    "step {step}: bomb {b} pushes fragment {i} but is not in its cell"
                );
            }
        }
    }
    (pairs, checked, skipped)
}
