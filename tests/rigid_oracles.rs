//! docs/model.md §5's exact checks on the GPU engine (the CPU's are in crates/sim/tests):
//! angular momentum about a lone bomb is conserved (finite and infinite front), the
//! symmetric fade oracle does not turn, rotation with zero torque is §2's result,
//! gravity alone gives `x = g t²/2`, a flat drop bounces to about `e²·H`, and no vertex
//! ends a step below the ground.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::{GpuOptions, GpuSimulation};
use exploder_sim::diagnostics::kinetic_energy;
use exploder_sim::fragments::Fragments;
use exploder_sim::synthetic::{
    oracle_bomb, oracle_fade_exact, oracle_fade_tolerance, oracle_simulation,
};
use exploder_sim::{Bomb, Ground, Mass, Physics, Simulation};
use exploder_tests::gpu::{GpuLock, bounding_radius, gpu, with_state};
use exploder_tests::random_scene::random_scene;
use glam::{DVec3, Vec3};

/// Rotation with no cap but a quarter turn per step, as docs/model.md §5.6 runs §5.3's checks.
fn rotation_only() -> Physics {
    Physics {
        rotation: true,
        max_angular_speed: f32::INFINITY,
        ..Physics::default()
    }
}

/// The GPU's fragments after `steps` steps of `sim` (fused where it can, or one step
/// per dispatch).
fn run(ctx: &GpuLock, sim: &Simulation, steps: u64, opts: GpuOptions) -> Fragments {
    let mut g = GpuSimulation::with_options(ctx, sim, opts).unwrap();
    g.run_steps(steps).unwrap();
    let mut f = sim.fragments.clone();
    g.read_fragments(&mut f).unwrap();
    f
}

fn one_step() -> GpuOptions {
    GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    }
}

/// The generator of crates/sim/tests/common (the CPU's twin of this check).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }

    fn v(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * s
    }
}

/// The scene of the CPU's check (crates/sim/tests/rigid.rs): 40 triangles of size
/// about 0.2 in a unit cube beside one bomb with front speed `expansion`.
fn lone_bomb_scene(expansion: f32, physics: Physics) -> Simulation {
    let mut rng = Lcg(5);
    let centre = Vec3::new(0.5, 0.2, -0.1);
    let tris: Vec<[Vec3; 3]> = (0..40)
        .map(|_| {
            let c = centre + rng.v(1.0);
            [c + rng.v(0.2), c + rng.v(0.2), c + rng.v(0.2)]
        })
        .collect();
    let bomb = Bomb {
        origin: [0.1, -0.2, 0.05],
        start: 0.0,
        duration: 0.5,
        a: 1.0,
        b: 0.3,
        c: 0.2,
        expansion,
    };
    Simulation::new(
        Fragments::from_triangles(&tris),
        vec![bomb],
        None,
        1.0 / 240.0,
    )
    .with_physics(physics)
}

/// The largest `|(c − o) × u + ℓ| / (|c − o|·|u|)` over `f`, and the largest `|ℓ|` on
/// the same scale.
fn angular_momentum_error(f: &Fragments, o: Vec3) -> (f64, f64) {
    let (mut worst, mut spin) = (0.0f64, 0.0f64);
    for i in 0..f.len() {
        let arm = (f.centroid(i) - o).as_dvec3();
        let u = f.velocity(i).as_dvec3();
        let l = f.angular_momentum(i).as_dvec3();
        let scale = arm.length() * u.length();
        worst = worst.max((arm.cross(u) + l).length() / scale);
        spin = spin.max(l.length() / scale);
    }
    (worst, spin)
}

#[test]
fn angular_momentum_about_a_lone_bomb_is_conserved_on_gpu() {
    let Some(ctx) = gpu() else { return };
    for expansion in [f32::INFINITY, 3.0] {
        for mass in [Mass::Area, Mass::Uniform] {
            let physics = Physics {
                mass,
                ..rotation_only()
            };
            let sim = lone_bomb_scene(expansion, physics);
            let o = sim.bombs()[0].origin();
            for (name, opts) in [("fused", GpuOptions::default()), ("one-step", one_step())] {
                let mut g = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
                let mut f = sim.fragments.clone();
                let (mut worst, mut spin) = (0.0f64, 0.0f64);
                // Checked every 6 steps over 180 steps, as the CPU's every step.
                for _ in 0..30 {
                    g.run_steps(6).unwrap();
                    g.read_fragments(&mut f).unwrap();
                    let (err, s) = angular_momentum_error(&f, o);
                    worst = worst.max(err);
                    spin = spin.max(s);
                }
                eprintln!("p={expansion} {mass:?} {name}: worst {worst:e}, largest ℓ {spin:e}");
                assert!(worst <= 1e-6, "p={expansion} {mass:?} {name}: {worst:e}");
                assert!(spin > 1e-3, "the bomb turns the fragments: {spin:e}");
            }
        }
    }
}

#[test]
fn symmetric_fade_oracle_does_not_turn_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let h = 1.0 / 240.0;
    let sim = oracle_simulation(vec![oracle_bomb(f32::INFINITY)], h).with_physics(rotation_only());
    let paper = oracle_simulation(vec![oracle_bomb(f32::INFINITY)], h);
    for steps in [120u64, 240, 360] {
        let f = run(&ctx, &sim, steps, GpuOptions::default());
        let l = f.angular_momentum(0);
        assert!(l.length() <= 1e-7, "{steps} steps: ℓ = {l}");
        let (x_exact, u_exact) = oracle_fade_exact(steps as f64 * f64::from(h));
        let tol = oracle_fade_tolerance(steps);
        let (x, u) = (f.displacement(0), f.velocity(0));
        assert!(
            (f64::from(x.x) - x_exact).abs() < tol,
            "{steps}: x = {x}, want {x_exact}"
        );
        assert!(
            (f64::from(u.x) - u_exact).abs() < tol,
            "{steps}: u = {u}, want {u_exact}"
        );
        // Rotation on with zero torque is §2's result: the paper-mode run's vertices.
        let p = run(&ctx, &paper, steps, GpuOptions::default());
        for (a, b) in f.vertices(0).iter().zip(p.vertices(0)) {
            assert!((*a - b).length() <= 1e-6, "{steps}: {a} vs paper {b}");
        }
    }
}

#[test]
fn gravity_alone_gives_half_g_t_squared_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let g = [0.5f32, -9.81, 0.25];
    let (base, _) = random_scene(0);
    let tris: Vec<[Vec3; 3]> = (0..base.fragments.len().min(64))
        .map(|i| base.fragments.rest_vertices(i))
        .collect();
    for rotation in [false, true] {
        let physics = Physics {
            rotation,
            gravity: g,
            ..Physics::default()
        };
        let sim = Simulation::new(
            Fragments::from_triangles(&tris),
            Vec::new(),
            None,
            1.0 / 120.0,
        )
        .with_physics(physics);
        for (name, opts) in [("fused", GpuOptions::default()), ("one-step", one_step())] {
            let f = run(&ctx, &sim, 120, opts);
            let t = 1.0f64;
            let want = DVec3::from_array(g.map(f64::from)) * (t * t / 2.0);
            for i in 0..f.len() {
                let x = f.displacement(i).as_dvec3();
                assert!(
                    (x - want).length() < 2e-5,
                    "rotation {rotation} {name}: x = {x}, want {want}"
                );
                assert_eq!(f.orientation(i).to_array(), [0.0, 0.0, 0.0, 1.0]);
            }
        }
    }
}

/// A horizontal square of two fragments at height `y`, as triangles.
fn flat_square(y: f32) -> Vec<[Vec3; 3]> {
    let p = |x: f32, z: f32| Vec3::new(x, y, z);
    vec![
        [p(-0.1, -0.1), p(0.1, 0.1), p(0.1, -0.1)],
        [p(-0.1, -0.1), p(-0.1, 0.1), p(0.1, 0.1)],
    ]
}

#[test]
fn flat_drop_bounces_to_e_squared_h_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let (height, e) = (1.0f32, 0.6f32);
    for rotation in [false, true] {
        let physics = Physics {
            rotation,
            gravity: [0.0, -9.81, 0.0],
            ground: Some(Ground {
                height: 0.0,
                restitution: e,
                friction: 0.5,
            }),
            ..Physics::default()
        };
        let sim = Simulation::new(
            Fragments::from_triangles(&flat_square(height)),
            Vec::new(),
            None,
            1.0 / 480.0,
        )
        .with_physics(physics);
        let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
        let mut f = sim.fragments.clone();
        // Falls 0.45 s, bounces, rises 0.27 s: the peak after the bounce, every 4 steps.
        let (mut bounced, mut peak, mut lowest) = (false, 0.0f32, f32::INFINITY);
        for _ in 0..160 {
            g.run_steps(4).unwrap();
            g.read_fragments(&mut f).unwrap();
            let y = f.centroid(0).y;
            let vy = f.velocity(0).y;
            lowest = lowest.min(y);
            bounced |= vy > 0.0;
            if bounced {
                peak = peak.max(y);
            }
        }
        let want = e * e * height;
        eprintln!("rotation {rotation}: bounce peak {peak}, e²H = {want}, lowest {lowest}");
        assert!(lowest >= -1e-6, "below the ground: {lowest}");
        assert!(
            (peak - want).abs() < 0.05 * want,
            "rotation {rotation}: peak {peak}, want about {want}"
        );
        assert!(
            f.angular_momentum(0).length() < 1e-6,
            "a flat landing does not spin"
        );
    }
}

#[test]
fn no_vertex_ends_a_step_below_the_ground_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let ground = Ground {
        height: -0.8,
        restitution: 0.3,
        friction: 0.8,
    };
    for seed in [0u64, 2, 3, 6] {
        let (sim, _) = random_scene(seed);
        let physics = Physics {
            rotation: true,
            mass: Mass::Area,
            gravity: [0.0, -9.81, 0.0],
            ground: Some(ground),
            ..Physics::default()
        };
        let sim = sim.with_physics(physics);
        let tol = 1e-5 * bounding_radius(&sim.fragments);
        for opts in [GpuOptions::default(), one_step()] {
            let mut g = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
            let mut touching = 0;
            // After every step for the first 60, then every 8 steps to 1.5 s.
            for k in 0..100 {
                g.run_steps(if k < 60 { 1 } else { 8 }).unwrap();
                let state = g.download_state().unwrap();
                let spin = g.download_spin().unwrap();
                let f = with_state(&sim.fragments, &state, &spin);
                for i in 0..f.len() {
                    for v in f.vertices(i) {
                        assert!(
                            v.y >= ground.height - tol,
                            "seed {seed} step {}: fragment {i} at {v}",
                            g.steps()
                        );
                        if v.y < ground.height + tol {
                            touching += 1;
                        }
                    }
                }
            }
            assert!(touching > 0, "seed {seed}: the scene reaches the ground");
        }
    }
}

/// docs/model.md §5.5 with the resting contact of ARCHITECTURE.md: the shipped debris scene
/// (`e < 1`, `μ > 0`) comes to rest on the GPU, kinetic energy below 1e-6 of its peak
/// within its 5 s (the CPU's twin is in crates/sim/tests/debris_scene.rs).
#[test]
fn the_debris_scene_comes_to_rest_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenes/debris.toml");
    let loaded = exploder_sim::LoadedScene::load(&path).unwrap();
    let steps = loaded.scene.steps_until(loaded.scene.simulation.duration);
    let sim = loaded.build().unwrap().simulation;
    let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
    let (mut peak, mut rest, mut f) = (0.0f64, None, sim.fragments.clone());
    // Every 6 steps (40 a second): the peak is at least as high as sampled here.
    while g.steps() < steps {
        g.run_steps(6.min(steps - g.steps())).unwrap();
        g.read_fragments(&mut f).unwrap();
        let ke = kinetic_energy(&f);
        peak = peak.max(ke);
        if rest.is_none() && ke < 1e-6 * peak {
            rest = Some(g.steps());
        }
    }
    let end = kinetic_energy(&f);
    assert!(peak > 1.0, "the bombs set the debris flying: {peak}");
    assert!(
        rest.is_some() && end < 1e-6 * peak,
        "kinetic energy {end:.3e} after 5 s, {:.1e} of its peak {peak:.3e}",
        end / peak
    );
}
