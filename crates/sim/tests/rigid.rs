//! docs/model.md §5's exact checks on the CPU engine: conserved angular momentum about a lone
//! bomb, the symmetric fade oracle, zero torque, gravity alone, the ground's bounce,
//! no vertex below the ground, debris at rest, and paper mode unchanged.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use common::Lcg;
use exploder_sim::diagnostics::kinetic_energy;
use exploder_sim::fragments::Fragments;
use exploder_sim::physics::{Ground, Mass, Physics};
use exploder_sim::synthetic::{
    ORACLE_FRONT_EXPANSION, oracle_bomb, oracle_fade_exact, oracle_fade_tolerance,
    oracle_simulation,
};
use exploder_sim::{Bomb, Simulation};
use glam::{DVec3, Vec3};

const G: [f32; 3] = [0.0, -9.81, 0.0];

/// Rotation with no cap but a quarter turn per step: docs/model.md §5.3's exact checks are run
/// so (§5.6), and their spins stay below `(π/4)/h`.
fn rotating() -> Physics {
    Physics {
        rotation: true,
        max_angular_speed: f32::INFINITY,
        ..Physics::default()
    }
}

/// `count` triangles of size about `size` in a cube of side `spread` around `centre`.
fn debris(rng: &mut Lcg, count: usize, centre: Vec3, spread: f32, size: f32) -> Vec<[Vec3; 3]> {
    (0..count)
        .map(|_| {
            let c = centre + rng.v(spread);
            [c + rng.v(size), c + rng.v(size), c + rng.v(size)]
        })
        .collect()
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The largest `|(c − o) × u + ℓ| / (|c − o|·|u|)` over the fragments of `sim`.
fn angular_momentum_error(sim: &Simulation, o: Vec3) -> (f64, f64) {
    let f = &sim.fragments;
    let (mut worst, mut spin) = (0.0f64, 0.0f64);
    for i in 0..f.len() {
        let arm = d(f.centroid(i)) - d(o);
        let u = d(f.velocity(i));
        let l = d(f.angular_momentum(i));
        let total = arm.cross(u) + l;
        worst = worst.max(total.length() / (arm.length() * u.length()));
        spin = spin.max(l.length() / (arm.length() * u.length()));
    }
    (worst, spin)
}

fn assert_lone_bomb_conserves_angular_momentum(expansion: f32) {
    let mut rng = Lcg(5);
    let tris = debris(&mut rng, 40, Vec3::new(0.5, 0.2, -0.1), 1.0, 0.2);
    let bomb = Bomb {
        origin: [0.1, -0.2, 0.05],
        start: 0.0,
        duration: 0.5,
        a: 1.0,
        b: 0.3,
        c: 0.2,
        expansion,
    };
    let physics = Physics {
        mass: Mass::Area,
        ..rotating()
    };
    let mut sim = Simulation::new(
        Fragments::from_triangles(&tris),
        vec![bomb],
        None,
        1.0 / 240.0,
    )
    .with_physics(physics);
    let mut spin = 0.0f64;
    for step in 0..180 {
        sim.step();
        let (err, s) = angular_momentum_error(&sim, bomb.origin());
        spin = spin.max(s);
        assert!(
            err <= 1e-6,
            "p = {expansion}, step {step}: relative error {err:e}"
        );
    }
    // The check is not empty: the bomb really turns the fragments.
    assert!(
        spin > 1e-3,
        "ℓ is a real part of the angular momentum: {spin:e}"
    );
}

#[test]
fn angular_momentum_about_a_lone_bomb_is_conserved_infinite_front() {
    assert_lone_bomb_conserves_angular_momentum(f32::INFINITY);
}

#[test]
fn angular_momentum_about_a_lone_bomb_is_conserved_finite_front() {
    assert_lone_bomb_conserves_angular_momentum(3.0);
}

#[test]
fn the_symmetric_fade_oracle_does_not_turn_and_follows_the_closed_form() {
    for rate in exploder_sim::synthetic::ORACLE_FADE_RATES {
        let h = 1.0 / rate as f32;
        let mut sim =
            oracle_simulation(vec![oracle_bomb(f32::INFINITY)], h).with_physics(rotating());
        let steps = rate + rate / 2; // 1.5 s: fading, then coasting
        let mut worst_l = 0.0f32;
        for _ in 0..steps {
            sim.step();
            worst_l = worst_l.max(sim.fragments.angular_momentum(0).length());
        }
        let (x, u) = oracle_fade_exact(sim.time() as f64);
        let tol = oracle_fade_tolerance(steps);
        let got_x = f64::from(sim.fragments.displacement(0).x);
        let got_u = f64::from(sim.fragments.velocity(0).x);
        assert!((got_x - x).abs() <= tol, "rate {rate}: x {got_x} vs {x}");
        assert!((got_u - u).abs() <= tol, "rate {rate}: u {got_u} vs {u}");
        assert!(worst_l <= 1e-7, "rate {rate}: |ℓ| = {worst_l:e}");
    }
}

#[test]
fn rotation_with_zero_torque_gives_the_translating_result() {
    // Gravity and drag push every fragment as a whole: no torque, so rotation on
    // must give exactly the rotation-off motion, and no turn.
    let mut rng = Lcg(9);
    let tris = debris(&mut rng, 21, Vec3::ZERO, 1.0, 0.2);
    let moving = Physics {
        gravity: G,
        drag: 0.3,
        ..Physics::default()
    };
    let new = |p: Physics| {
        Simulation::new(Fragments::from_triangles(&tris), vec![], None, 1.0 / 240.0).with_physics(p)
    };
    let (mut a, mut b) = (
        new(moving),
        new(Physics {
            rotation: true,
            ..moving
        }),
    );
    a.run_steps(100);
    b.run_steps(100);
    for i in 0..tris.len() {
        assert_eq!(
            a.fragments.displacement(i),
            b.fragments.displacement(i),
            "{i}"
        );
        assert_eq!(a.fragments.velocity(i), b.fragments.velocity(i), "{i}");
        assert_eq!(b.fragments.angular_momentum(i), Vec3::ZERO);
        assert_eq!(b.fragments.orientation(i), glam::Quat::IDENTITY);
    }
    assert!(a.fragments.velocity(0).y < -1.0, "gravity acted");
    // And the fade oracle, whose torque vanishes by symmetry, moves as in paper mode.
    let h = 1.0 / 240.0;
    let mut paper = oracle_simulation(vec![oracle_bomb(ORACLE_FRONT_EXPANSION)], h);
    let mut turning = paper.clone().with_physics(rotating());
    paper.run_steps(300);
    turning.run_steps(300);
    let gap = paper.fragments.displacement(0) - turning.fragments.displacement(0);
    assert!(gap.length() <= 1e-6, "{gap}");
    assert!(paper.fragments.displacement(0).x > 0.05);
}

#[test]
fn gravity_alone_gives_half_g_t_squared() {
    let mut rng = Lcg(3);
    let tris = debris(&mut rng, 10, Vec3::ZERO, 1.0, 0.1);
    for rotation in [false, true] {
        let physics = Physics {
            rotation,
            gravity: [0.5, -9.81, 2.0],
            ..Physics::default()
        };
        let mut sim = Simulation::new(Fragments::from_triangles(&tris), vec![], None, 1.0 / 240.0)
            .with_physics(physics);
        sim.run_steps(480);
        let t = f64::from(sim.time());
        for i in 0..tris.len() {
            let x = d(sim.fragments.displacement(i));
            let want = d(Vec3::from_array(physics.gravity)) * (t * t / 2.0);
            assert!(
                (x - want).length() <= 1e-5 * want.length(),
                "{rotation} {i}: {x} vs {want}"
            );
        }
    }
}

/// A flat (horizontal) fragment at height `y_g + h0` above a ground with restitution
/// `e`, dropped under gravity: the top of its first bounce.
fn flat_bounce(rotation: bool, e: f32, h0: f32) -> f32 {
    let c = Vec3::new(0.0, h0, 0.0);
    let tri = [
        c + Vec3::new(0.1, 0.0, 0.0),
        c + Vec3::new(-0.05, 0.0, 0.08),
        c + Vec3::new(-0.05, 0.0, -0.08),
    ];
    let physics = Physics {
        rotation,
        gravity: G,
        ground: Some(Ground {
            height: 0.0,
            restitution: e,
            friction: 0.5,
        }),
        ..Physics::default()
    };
    let mut sim = Simulation::new(Fragments::from_triangles(&[tri]), vec![], None, 1e-3)
        .with_physics(physics);
    let (mut bounced, mut top) = (false, f32::NEG_INFINITY);
    for _ in 0..3000 {
        sim.step();
        let u = sim.fragments.velocity(0);
        bounced |= u.y > 0.0;
        if bounced {
            top = top.max(sim.fragments.centroid(0).y);
            if u.y < 0.0 {
                break;
            }
        }
    }
    assert!(bounced, "the fragment bounced");
    top
}

#[test]
fn a_flat_drop_bounces_to_about_e_squared_h() {
    for rotation in [false, true] {
        for e in [0.3f32, 0.7] {
            let top = flat_bounce(rotation, e, 1.0);
            let want = e * e;
            assert!(
                (top - want).abs() <= 0.05 * want,
                "rotation {rotation}, e = {e}: bounced to {top}, e²H = {want}"
            );
        }
    }
}

/// `count` equilateral fragments of side about `size` (±20 %), turned at random, in a
/// cube of side `spread` around `centre`: debris of similar pieces, as a subdivided
/// mesh gives.
fn even_debris(
    rng: &mut Lcg,
    count: usize,
    centre: Vec3,
    spread: f32,
    size: f32,
) -> Vec<[Vec3; 3]> {
    (0..count)
        .map(|_| {
            let c = centre + rng.v(spread);
            let side = size * (0.8 + 0.4 * rng.next());
            let a = rng.v(1.0).normalize_or(Vec3::X);
            let b = a.any_orthonormal_vector();
            let r = side / 3f32.sqrt();
            let dir = |deg: f32| {
                let t = deg.to_radians();
                (a * t.cos() + b * t.sin()) * r
            };
            [c + dir(0.0), c + dir(120.0), c + dir(240.0)]
        })
        .collect()
}

fn debris_scene(seed: u64, ground: Ground) -> Simulation {
    let mut rng = Lcg(seed);
    let tris = even_debris(&mut rng, 300, Vec3::new(0.0, 0.2, 0.0), 1.2, 0.1);
    let bombs = vec![
        Bomb {
            origin: [0.1, 0.0, 0.0],
            start: 0.0,
            duration: 0.2,
            a: 1.0,
            b: 0.1,
            c: 0.2,
            expansion: 8.0,
        },
        Bomb {
            origin: [-0.3, 0.3, 0.2],
            start: 0.05,
            duration: 0.2,
            a: 1.0,
            b: 0.0,
            c: 0.3,
            expansion: f32::INFINITY,
        },
    ];
    let physics = Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: G,
        drag: 0.1,
        angular_drag: 0.5,
        ground: Some(ground),
        ..Physics::default()
    };
    Simulation::new(Fragments::from_triangles(&tris), bombs, None, 1.0 / 240.0)
        .with_physics(physics)
}

/// The lowest vertex of any fragment.
fn lowest(sim: &Simulation) -> f32 {
    let f = &sim.fragments;
    (0..f.len())
        .flat_map(|i| f.vertices(i))
        .map(|v| v.y)
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn no_vertex_ends_a_step_below_the_ground() {
    let ground = Ground {
        height: -0.8,
        restitution: 0.4,
        friction: 0.6,
    };
    let mut sim = debris_scene(17, ground);
    assert!(
        lowest(&sim) > ground.height,
        "the debris starts above the ground"
    );
    let mut touching = 0;
    for step in 0..600 {
        sim.step();
        let low = lowest(&sim);
        // The push-out is exact up to the rounding of `c + R ρ` (a few ulp at |y| ≈ 1).
        assert!(
            low >= ground.height - 1e-6,
            "step {step}: a vertex at {low}"
        );
        touching = touching.max(
            (0..sim.fragments.len())
                .filter(|&i| {
                    sim.fragments
                        .vertices(i)
                        .iter()
                        .any(|v| v.y < ground.height + 1e-3)
                })
                .count(),
        );
    }
    assert!(touching > 100, "debris lies on the ground: {touching}");
}

#[test]
fn debris_comes_to_rest_on_a_ground_with_friction() {
    let ground = Ground {
        height: -0.8,
        restitution: 0.3,
        friction: 0.5,
    };
    let mut sim = debris_scene(29, ground);
    let mut peak = 0.0f64;
    let mut at_rest = None;
    for step in 0..(5 * 240) {
        sim.step();
        let ke = kinetic_energy(&sim.fragments);
        peak = peak.max(ke);
        if ke < 1e-6 * peak {
            at_rest = Some(step);
            break;
        }
    }
    let ke = kinetic_energy(&sim.fragments);
    assert!(peak > 1.0e-3, "the bombs set the debris moving: {peak}");
    assert!(
        at_rest.is_some(),
        "kinetic energy {ke:e} of peak {peak:e} after 5 s"
    );
}

#[test]
fn a_physics_with_all_defaults_is_paper_mode_bit_for_bit() {
    let mut rng = Lcg(41);
    let tris = debris(&mut rng, 50, Vec3::ZERO, 1.0, 0.1);
    let bombs = vec![oracle_bomb(2.0), exploder_sim::synthetic::oracle_sum_bomb()];
    let new = || {
        Simulation::new(
            Fragments::from_triangles(&tris),
            bombs.clone(),
            None,
            1.0 / 240.0,
        )
    };
    let mut before = new();
    let mut with = new().with_physics(Physics::default());
    assert!(with.physics().is_paper());
    assert!(with.fragments.spin.is_empty() && with.fragments.body.is_empty());
    before.run_steps(120);
    with.run_steps(120);
    assert_eq!(
        bytemuck::cast_slice::<_, u32>(&before.fragments.state),
        bytemuck::cast_slice::<_, u32>(&with.fragments.state)
    );
    assert!(before.fragments.velocity(0).length() > 0.0);
}
