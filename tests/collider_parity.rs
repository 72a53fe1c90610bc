//! CPU/GPU parity of the collider contact pass (docs/model.md §8): seeded random scenes
//! (the meshes and bombs of `parity.rs`, a ball in half of them) with one or two
//! colliders (an icosphere or a rock) flying through, in paper mode and rigid with
//! rotation, run for one simulated second on both engines: the same hit flags (the
//! ball's and each collider's), the same spawned bombs (start and duration exactly, the
//! origin, a centroid, within the vertex tolerance, `a`, `b`, `c`, `p` within 1e-5
//! relative), every vertex within 1e-4 × the mesh's bounding radius, and the GPU's BVH
//! nodes visited within 1 % of the CPU's.
#![allow(missing_docs)]

use std::sync::Arc;

use exploder_gpu::{GpuOptions, GpuSimulation};
use exploder_sim::collider::shapes::{icosphere, rock_indexed};
use exploder_sim::collider::{Collider, ColliderShape};
use exploder_sim::{Bomb, LoadedScene, Mass, Physics, Simulation};
use exploder_tests::gpu::{bounding_radius, compare_rigid, gpu, ground_parity, repo_root};
use exploder_tests::random_scene::{Rng, random_scene};
use glam::Vec3;

const REL_TOL: f32 = 1e-4;

/// A collider that flies through the middle of the scene from a random side.
fn random_collider(rng: &mut Rng, rock: bool) -> Collider {
    let radius = rng.range(0.3, 0.7);
    let tris = if rock {
        let (v, f) = rock_indexed(2, u64::from(rng.next_u32()), 0.3);
        f.iter()
            .map(|t| t.map(|i| v[i as usize] * radius))
            .collect()
    } else {
        icosphere(2, radius)
    };
    let shape = ColliderShape::from_triangles(tris).expect("the collider builds");
    let dir = rng.dir();
    let speed = rng.range(3.0, 8.0);
    Collider {
        shape: Arc::new(shape),
        position: rng.cube(0.4) - dir * 3.0,
        velocity: dir * speed,
        start: rng.range(0.0, 0.3),
        k: [0.0, 0.5, 1.0, 2.0][rng.below(4) as usize],
        duration: rng.range(0.1, 0.5),
        abc: [
            rng.range(0.0, 2.0),
            rng.range(0.0, 0.5),
            rng.range(0.02, 0.3),
        ],
        expansion: if rng.below(4) == 0 {
            f32::INFINITY
        } else {
            rng.range(2.0, 40.0)
        },
    }
}

/// Scene `seed` of `random_scene` with one collider (two for seeds divisible by 3).
fn collider_scene(seed: u64, physics: Physics) -> (Simulation, u64) {
    let (sim, steps) = random_scene(seed);
    let mut rng = Rng::new(seed ^ 0xc011);
    let colliders = (0..1 + usize::from(seed.is_multiple_of(3)))
        .map(|k| random_collider(&mut rng, (seed + k as u64).is_multiple_of(2)))
        .collect();
    (sim.with_physics(physics).with_colliders(colliders), steps)
}

/// Rotation, mass ∝ area and drag; no gravity, which would take the fragments out of
/// the colliders' way.
fn rigid() -> Physics {
    Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, 0.0, 0.0],
        drag: 0.3,
        angular_drag: 0.5,
        ground: None,
        ..Physics::default()
    }
}

/// What one run measured.
struct Run {
    spawned: usize,
    collider_hits: u64,
    cpu_nodes: u64,
    gpu_nodes: u64,
}

fn close(a: f32, b: f32) -> bool {
    a == b || (a - b).abs() <= 1e-5 * a.abs().max(b.abs())
}

/// Whether two spawned bombs differ beyond the tolerances: the origin is a centroid,
/// which carries the state's rounding differences (checked by `compare_rigid`).
fn bomb_differs(c: &Bomb, g: &Bomb) -> bool {
    c.start != g.start
        || c.duration != g.duration
        || !close(c.a, g.a)
        || !close(c.b, g.b)
        || !close(c.c, g.c)
        || !close(c.expansion, g.expansion)
}

/// Runs `sim` for `steps` steps on both engines and compares them.
fn run(case: &str, sim: &Simulation, steps: u64, opts: GpuOptions) -> Result<Run, String> {
    let Some(ctx) = gpu() else {
        return Err("no GPU".into());
    };
    let e =
        |what: &'static str| move |err: exploder_gpu::GpuError| format!("{case}: {what}: {err}");
    let mut g = GpuSimulation::with_options(&ctx, sim, opts).map_err(e("upload"))?;
    let mut cpu = sim.clone();
    g.run_steps(steps).map_err(e("run"))?;
    cpu.run_steps(steps);
    let (state, spawned) = g.download().map_err(e("download"))?;
    let hit = g.download_hit().map_err(e("download"))?;
    let spin = g.download_spin().map_err(e("download"))?;
    let tol = REL_TOL * bounding_radius(&sim.fragments).max(f32::MIN_POSITIVE);
    if let Some(m) = compare_rigid(&cpu, &state, &spin, &hit, &spawned, tol) {
        return Err(format!("{case}: {}", m.report));
    }
    for (k, (c, b)) in cpu.spawned_bombs().iter().zip(&spawned).enumerate() {
        if bomb_differs(c, b) {
            return Err(format!("{case}: spawned bomb {k}: CPU {c:?}, GPU {b:?}"));
        }
    }
    let gpu_hits = g.download_collider_hits().map_err(e("download"))?;
    let mut collider_hits = 0;
    for (k, (c, gh)) in cpu.colliders().iter().zip(&gpu_hits).enumerate() {
        if c.hit != *gh {
            return Err(format!("{case}: collider {k}'s hit flags differ"));
        }
        let padded = c.hit.iter().map(|h| u64::from(h.count_ones())).sum::<u64>();
        collider_hits += padded - (c.hit.len() * 8 - sim.fragments.len()) as u64;
    }
    // The engine's readback puts the collider hit flags back into a `Simulation`.
    let mut back = sim.clone();
    g.read_state(&mut back).map_err(e("read_state"))?;
    if back
        .colliders()
        .iter()
        .zip(cpu.colliders())
        .any(|(b, c)| b.hit != c.hit)
    {
        return Err(format!("{case}: read_state's collider hit flags differ"));
    }
    let cpu_nodes = cpu.collider_counts().nodes;
    let gpu_nodes = g.collider_nodes_visited().map_err(e("download"))?;
    if cpu_nodes.abs_diff(gpu_nodes) * 100 > cpu_nodes {
        return Err(format!(
            "{case}: BVH nodes visited: CPU {cpu_nodes}, GPU {gpu_nodes}"
        ));
    }
    Ok(Run {
        spawned: spawned.len(),
        collider_hits,
        cpu_nodes,
        gpu_nodes,
    })
}

fn scenes_match(name: &str, seeds: std::ops::Range<u64>, physics: Physics) {
    if gpu().is_none() {
        return;
    }
    let one_step = GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    };
    let mut failures = Vec::new();
    let (mut spawned, mut hits, mut cpu_nodes, mut gpu_nodes) = (0, 0, 0, 0);
    for seed in seeds {
        let (sim, steps) = collider_scene(seed, physics);
        let opts = if seed % 4 == 1 {
            one_step
        } else {
            GpuOptions::default()
        };
        match run(&format!("{name}-{seed}"), &sim, steps, opts) {
            Ok(r) => {
                eprintln!("{name}-{seed}: {} collider hits", r.collider_hits);
                spawned += r.spawned;
                hits += r.collider_hits;
                cpu_nodes += r.cpu_nodes;
                gpu_nodes += r.gpu_nodes;
            }
            Err(e) => failures.push(e),
        }
    }
    eprintln!(
        "{name}: {hits} collider hits, {spawned} bombs spawned; BVH nodes CPU {cpu_nodes}, GPU {gpu_nodes}"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(
        hits > 50,
        "{name}: the colliders should hit fragments ({hits})"
    );
}

#[test]
fn paper_collider_scenes_match_cpu() {
    scenes_match("collider-paper", 0..4, Physics::default());
}

#[test]
fn rigid_collider_scenes_with_rotation_match_cpu() {
    scenes_match("collider-rigid", 10..14, rigid());
}

/// A collider that starts at rest sweeps nothing; one that starts after the run neither.
#[test]
fn a_resting_or_late_collider_spawns_nothing_on_either_engine() {
    let (sim, steps) = collider_scene(3, Physics::default());
    let mut colliders: Vec<Collider> = sim.colliders().iter().map(|c| c.collider.clone()).collect();
    colliders[0].velocity = Vec3::ZERO;
    colliders[0].position = Vec3::ZERO;
    colliders[1].start = 5.0;
    let sim = sim.with_colliders(colliders);
    match run("collider-idle", &sim, steps, GpuOptions::default()) {
        Ok(r) => assert_eq!((r.collider_hits, r.gpu_nodes), (0, 0)),
        Err(e) if e == "no GPU" => {}
        Err(e) => panic!("{e}"),
    }
}

/// The shipped rock-through-the-bunny scene (rotation, a ground) until the rock has
/// passed (0.5 s): as `ground_parity` allows (spinning slivers turn rounding into
/// visible differences of `q`), with the same hit flags, the same spawned bombs and the
/// same BVH nodes visited.
#[test]
fn the_shipped_collider_scene_matches_cpu() {
    let Some(ctx) = gpu() else { return };
    let path = repo_root().join("assets/scenes/collider.toml");
    let loaded = LoadedScene::load(&path).expect("the scene loads");
    let steps = loaded.scene.steps_until(0.5);
    let sim = loaded.build().expect("the scene builds").simulation;
    let run = ground_parity(&ctx, 0, &sim, steps);
    let hits = run.gpu.download_collider_hits().expect("download");
    assert_eq!(hits[0], run.cpu.colliders()[0].hit, "collider hit flags");
    let nodes = run.gpu.collider_nodes_visited().expect("download");
    assert_eq!(nodes, run.cpu.collider_counts().nodes);
    eprintln!(
        "collider.toml: {} of {} fragments beyond 1e-4 × radius, {} bombs spawned, {nodes} BVH nodes",
        run.off,
        run.view.len(),
        run.cpu.spawned_bombs().len()
    );
    assert!(!run.cpu.spawned_bombs().is_empty());
}
