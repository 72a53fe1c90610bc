//! The angular speed cap of docs/model.md §5.6 on both engines: no fragment ends a GPU step
//! spinning faster than `ω_cap` (fused kernel and one-step path, with a ball's separate
//! ground pass); the GPU follows the CPU with the cap engaged (the statistical parity of
//! rotation with a ground, the same counts to a few per cent); and on seeded random
//! rigid scenes with a ground, after the last bomb, no fragment turns more than
//! `ω_cap·h` in a step or rises above its ballistic ceiling by more than its spin can
//! lift it, CPU and GPU.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::{GpuOptions, GpuSimulation};
use exploder_sim::diagnostics::{angular_velocity_f64, orientation_f64};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Ground, Mass, Physics, Simulation};
use exploder_tests::gpu::{GpuLock, gpu, ground_parity};
use exploder_tests::random_scene::random_scene;

const G: f64 = 9.81;

/// Rotation, mass ∝ area, gravity, drag and a ground the random scenes reach early.
fn rigid_ground(cap: f32) -> Physics {
    Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, -G as f32, 0.0],
        drag: 0.2,
        angular_drag: 0.5,
        ground: Some(Ground {
            height: -1.5,
            restitution: 0.5,
            friction: 0.4,
        }),
        max_angular_speed: cap,
    }
}

fn one_step() -> GpuOptions {
    GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    }
}

/// The GPU's fragments after `n` more steps of `g`.
fn advance(g: &mut GpuSimulation, like: &Fragments, n: u64) -> Fragments {
    g.run_steps(n).unwrap();
    let mut f = like.clone();
    g.read_fragments(&mut f).unwrap();
    f
}

/// The largest `|ω| / ω_cap` at the end of each of `steps` GPU steps of `sim`.
fn worst_spin_over_cap(ctx: &GpuLock, sim: &Simulation, steps: u64, opts: GpuOptions) -> f64 {
    let cap = f64::from(sim.physics().spin_cap(sim.step_size()));
    let mut g = GpuSimulation::with_options(ctx, sim, opts).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..steps {
        let f = advance(&mut g, &sim.fragments, 1);
        for i in 0..f.len() {
            worst = worst.max(angular_velocity_f64(&f, i).length() / cap);
        }
    }
    worst
}

/// With a low cap, at every step's end `|ω| ≤ ω_cap` to f32 rounding on the GPU: the
/// fused kernel (ground contact in it), the one-step path, and a ball scene's separate
/// ground pass.
#[test]
fn no_fragment_ends_a_gpu_step_faster_than_the_cap() {
    let Some(ctx) = gpu() else { return };
    for seed in [2u64, 3] {
        let (sim, _) = random_scene(seed);
        let sim = sim.with_physics(rigid_ground(3.0));
        for (name, opts) in [("fused", GpuOptions::default()), ("one-step", one_step())] {
            let worst = worst_spin_over_cap(&ctx, &sim, 150, opts);
            eprintln!("seed {seed} {name}: worst |ω|/ω_cap = {worst}");
            assert!(worst <= 1.0 + 1e-4, "seed {seed} {name}: {worst}");
            assert!(
                worst > 0.999,
                "seed {seed} {name}: the cap engaged ({worst})"
            );
        }
    }
}

/// With the cap engaged, all but 1 % of the fragments (5 % of any one scene) agree to
/// 1e-4 × radius after 1 s, as rotation with a ground does uncapped ([`ground_parity`]),
/// the hit flags and spawned bombs exactly, and both engines count the cap's work alike.
#[test]
fn capped_random_scenes_on_a_ground_match_cpu() {
    let Some(ctx) = gpu() else { return };
    let (mut off, mut total) = (0usize, 0usize);
    let (mut cpu_capped, mut gpu_capped) = (0u64, 0u64);
    for seed in 400..416u64 {
        let (sim, steps) = random_scene(seed);
        let run = ground_parity(&ctx, seed, &sim.with_physics(rigid_ground(5.0)), steps);
        let gc = run.gpu.capped_spin_steps().unwrap();
        (off, total) = (off + run.off, total + run.view.len());
        (cpu_capped, gpu_capped) = (
            cpu_capped + run.cpu.fragments.capped_spin_steps(),
            gpu_capped + gc,
        );
    }
    eprintln!(
        "capped: {off} of {total} fragments beyond 1e-4 × radius; cap engaged {cpu_capped} \
         times on the CPU, {gpu_capped} on the GPU"
    );
    assert!(off * 100 <= total, "{off} of {total} fragments off");
    assert!(cpu_capped > 1000, "the cap engaged: {cpu_capped}");
    let gap = (cpu_capped as f64 - gpu_capped as f64).abs() / cpu_capped as f64;
    assert!(gap <= 0.05, "counts {cpu_capped} vs {gpu_capped}");
}

/// What [`landing`] measured: the largest rise above a fragment's allowed height
/// (negative: every fragment stayed below it), and the largest turn in one step over
/// `ω_cap·h`.
struct Landing {
    rise: f64,
    turn: f64,
}

/// Fragment `i`'s highest allowed centroid height from `f`, taken when the last bomb has
/// ended: its ballistic ceiling `y + max(u_y, 0)²/(2|g|)` plus what its spin could lift
/// it, `(ω_cap·max_j|ρ_j|)²/(2|g|)` (docs/model.md §5.6), plus the push-out of one step at
/// the speed it could have then, `h·(|u| + ω_cap·max_j|ρ_j|)`, which moves it without
/// a velocity.
fn ceiling(f: &Fragments, i: usize, cap: f64, h: f64) -> f64 {
    let c = f.centroid(i).as_dvec3();
    let m = f.rest_centroid(i).as_dvec3();
    let reach = f
        .rest_vertices(i)
        .iter()
        .map(|v| (v.as_dvec3() - m).length())
        .fold(0.0, f64::max);
    let u = f.velocity(i).as_dvec3();
    let spin = cap * reach;
    c.y + u.y.max(0.0).powi(2) / (2.0 * G) + spin * spin / (2.0 * G) + h * (u.length() + spin)
}

/// Runs `sim` past its last bomb through `advance` (steps → fragments then), then for
/// `after` steps checks every sixth pair of consecutive steps: the turn of each fragment
/// against `ω_cap·h` and its centroid against its [`ceiling`].
fn landing(sim: &Simulation, after: u64, mut advance: impl FnMut(u64) -> Fragments) -> Landing {
    let h = sim.step_size();
    let cap = f64::from(sim.physics().spin_cap(h));
    let end = sim
        .given_bombs()
        .iter()
        .map(|b| b.start + b.duration)
        .fold(0.0f32, f32::max);
    let start = advance((end / h).ceil() as u64 + 1);
    let top: Vec<f64> = (0..start.len())
        .map(|i| ceiling(&start, i, cap, f64::from(h)))
        .collect();
    let mut out = Landing {
        rise: f64::NEG_INFINITY,
        turn: 0.0,
    };
    for _ in 0..after / 6 {
        let a = advance(5);
        let b = advance(1);
        for (i, top) in top.iter().enumerate() {
            out.rise = out.rise.max(b.centroid(i).y as f64 - top);
            let turn = orientation_f64(&a, i).angle_between(orientation_f64(&b, i));
            out.turn = out.turn.max(turn / (cap * f64::from(h)));
        }
    }
    out
}

/// The scenes of the landing checks: the ball-free random scenes (even seeds), each a
/// mesh in the unit ball and 1–8 bombs that end within 1.4 s, default cap.
fn landing_scenes() -> impl Iterator<Item = (u64, Simulation)> {
    (500..512u64)
        .step_by(2)
        .map(|seed| (seed, random_scene(seed).0.with_physics(rigid_ground(50.0))))
}

fn assert_landed(name: &str, seed: u64, l: &Landing) {
    eprintln!(
        "{name} seed {seed}: rise above the allowed height {:.3}, turn/(ω_cap·h) {:.4}",
        l.rise, l.turn
    );
    assert!(
        l.rise <= 0.0,
        "{name} seed {seed}: rose {} too high",
        l.rise
    );
    assert!(
        l.turn <= 1.02,
        "{name} seed {seed}: turned {}·ω_cap·h",
        l.turn
    );
}

#[test]
fn debris_lands_and_stays_down_on_cpu() {
    for (seed, sim) in landing_scenes() {
        let mut cpu = sim.clone();
        let l = landing(&sim, 480, |n| {
            cpu.run_steps(n);
            cpu.fragments.clone()
        });
        assert_landed("cpu", seed, &l);
    }
}

#[test]
fn debris_lands_and_stays_down_on_gpu() {
    let Some(ctx) = gpu() else { return };
    for (seed, sim) in landing_scenes() {
        let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
        let l = landing(&sim, 480, |n| advance(&mut g, &sim.fragments, n));
        assert_landed("gpu", seed, &l);
    }
}
