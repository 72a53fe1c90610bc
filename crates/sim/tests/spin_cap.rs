//! The angular speed cap of docs/model.md §5.6 on the CPU engine: each step does what an
//! independent f64 computation of §5.6 says, counts what it does, and no fragment ends a
//! step spinning faster than `ω_cap` (with the ground contact fused into the block loop,
//! and after the separate ground pass of a ball scene).
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use common::Lcg;
use exploder_sim::diagnostics::{angular_velocity_f64, inverse_inertia_of, orientation_f64};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Ball, Bomb, Ground, Mass, Physics, Simulation};
use glam::{DMat3, DQuat, DVec3, Vec3};

const H: f32 = 1.0 / 240.0;

/// `n` triangles around the origin, every other one a sliver (one short side), so that
/// bombs spin them fast (tiny `J`, mass ∝ area).
fn slivers(rng: &mut Lcg, n: usize) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|i| {
            let c = rng.v(1.0);
            let (a, b) = (rng.v(0.2), rng.v(0.2));
            let thin = if i % 2 == 0 { 0.02 } else { 1.0 };
            [c + a, c - a, c + b * thin]
        })
        .collect()
}

fn bombs(rng: &mut Lcg) -> Vec<Bomb> {
    (0..3)
        .map(|k| Bomb {
            origin: rng.v(1.5).to_array(),
            start: 0.02 * k as f32,
            duration: 0.25,
            a: 0.5,
            b: 0.2,
            c: 0.1,
            expansion: f32::INFINITY,
        })
        .collect()
}

fn spinning(cap: f32) -> Physics {
    Physics {
        rotation: true,
        mass: Mass::Area,
        angular_drag: 0.1,
        max_angular_speed: cap,
        ..Physics::default()
    }
}

/// The relative f32 rounding of the engines' `ω = W ℓ` for fragment `i`: a few ulps
/// times the condition of `J⁻¹` (bounded by `tr J⁻¹ · tr J`), which the
/// regularisation `J + 1e-4·tr(J)·𝟙` keeps below about 1e4 for slivers.
fn rounding(f: &Fragments, i: usize) -> f64 {
    let j = inverse_inertia_of(f, i);
    let trace = |m: DMat3| m.x_axis.x + m.y_axis.y + m.z_axis.z;
    let condition = (trace(j) * trace(j.inverse())).max(1.0);
    16.0 * f64::from(f32::EPSILON) * condition
}

/// `y' = f(y)` of a torque-free fragment's `(q, ℓ)` in f64, as docs/model.md §5.3
/// writes it: `ω = W ℓ`, `q' = ½ (0, ω) ⊗ q̂`, `ℓ' = −k_a ℓ`.
fn rates64(jinv: DMat3, ka: f64, (q, l): (DQuat, DVec3)) -> (DQuat, DVec3) {
    let qh = q.normalize();
    let r = DMat3::from_quat(qh);
    let w = r * (jinv * (r.transpose() * l));
    let v = DVec3::new(qh.x, qh.y, qh.z);
    let dv = (w * qh.w + w.cross(v)) * 0.5;
    (DQuat::from_xyzw(dv.x, dv.y, dv.z, -0.5 * w.dot(v)), l * -ka)
}

/// One RK4 step of [`rates64`], then `q ← q̂`, the step's turn limit (at most `cap·h`
/// from the start, along the great circle towards the RK4 result) and the step's cap
/// on `ℓ`. Returns the state and, over 1 where they acted, the RK4 turn over `cap·h` and
/// `|ω|` over `cap`.
fn step64(jinv: DMat3, cap: f64, ka: f64, h: f64, y: (DQuat, DVec3)) -> ((DQuat, DVec3), f64, f64) {
    let add = |(q, l): (DQuat, DVec3), (dq, dl): (DQuat, DVec3), s: f64| (q + dq * s, l + dl * s);
    let f = |y| rates64(jinv, ka, y);
    let k1 = f(y);
    let k2 = f(add(y, k1, h / 2.0));
    let k3 = f(add(y, k2, h / 2.0));
    let k4 = f(add(y, k3, h));
    let sum = (
        k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0,
        k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1,
    );
    let (q, l) = add(y, sum, h / 6.0);
    let (start, q) = (y.0, q.normalize());
    let turn = start.angle_between(q);
    let q = if turn > cap * h {
        start.slerp(if start.dot(q) < 0.0 { -q } else { q }, cap * h / turn)
    } else {
        q
    };
    let r = DMat3::from_quat(q);
    let w = (r * (jinv * (r.transpose() * l))).length();
    ((q, l * (cap / w).min(1.0)), turn / (cap * h), w / cap)
}

/// Torque-free fragments given spins of up to eight times the cap, stepped by the
/// engine and, from the engine's state before each step, by an independent f64
/// computation of docs/model.md §5.6 ([`step64`]): the same `q` and `ℓ` to f32 rounding,
/// and the step counted exactly where the turn limit or the cap acted.
#[test]
fn capped_steps_match_an_f64_computation_of_section_5_6() {
    let mut rng = Lcg(5);
    let tris: Vec<[Vec3; 3]> = (0..24)
        .map(|_| {
            let c = rng.v(2.0);
            [c + rng.v(0.3), c + rng.v(0.3), c + rng.v(0.3)]
        })
        .collect();
    let (cap, ka) = (20.0f32, 0.3f32);
    let physics = Physics {
        angular_drag: ka,
        ..spinning(cap)
    };
    let mut sim =
        Simulation::new(Fragments::from_triangles(&tris), vec![], None, H).with_physics(physics);
    for i in 0..tris.len() {
        let j = inverse_inertia_of(&sim.fragments, i);
        let dir = rng.v(2.0).as_dvec3().normalize();
        // ℓ whose |ω| is up to 8 × cap (many fragments capped in their first steps).
        let w = (j * dir).length();
        let l = dir * (f64::from(cap) * 8.0 * f64::from(rng.next()) / w);
        sim.fragments.set_spin(i, glam::Quat::IDENTITY, l.as_vec3());
    }
    let (mut capped, mut steps) = (0u64, 0u64);
    for s in 0..90 {
        let before = sim.fragments.clone();
        sim.step();
        for i in 0..tris.len() {
            let j = inverse_inertia_of(&before, i);
            let y = (
                orientation_f64(&before, i),
                before.angular_momentum(i).as_dvec3(),
            );
            let ((q, l), turned, over) = step64(j, f64::from(cap), f64::from(ka), f64::from(H), y);
            let tol = rounding(&before, i);
            let turn = orientation_f64(&sim.fragments, i).angle_between(q);
            assert!(turn <= tol, "q: step {s} fragment {i}: off by {turn:e} rad");
            let got = sim.fragments.angular_momentum(i).as_dvec3();
            assert!(
                (got - l).length() <= tol * l.length(),
                "ℓ: step {s} fragment {i}: {got} vs {l} (tolerance {tol:e})"
            );
            let counted = sim.fragments.capped_steps(i) - before.capped_steps(i);
            let acted = turned.max(over);
            if acted > 1.0 + tol {
                assert_eq!(
                    counted, 1,
                    "step {s} fragment {i}: {turned}, {over} not counted"
                );
                capped += 1;
            } else if acted < 1.0 - tol {
                assert_eq!(
                    counted, 0,
                    "step {s} fragment {i}: {turned}, {over} counted"
                );
            }
            steps += 1;
        }
    }
    // Each fragment above the cap at first, then again where precession raises |ω|.
    assert!(capped > 40, "the cap engaged {capped} of {steps} times");
    assert!(capped < steps, "and not everywhere: {capped} of {steps}");
}

/// `|ω| ≤ ω_cap` at every step's end, to f32 rounding, for every fragment of `sim`;
/// returns how often the cap engaged.
fn assert_capped_every_step(mut sim: Simulation, steps: u64) -> u64 {
    let cap = f64::from(sim.physics().spin_cap(sim.step_size()));
    let mut worst = 0.0f64;
    for s in 0..steps {
        sim.step();
        for i in 0..sim.fragments.len() {
            let w = angular_velocity_f64(&sim.fragments, i).length();
            worst = worst.max(w);
            let tol = rounding(&sim.fragments, i);
            assert!(w <= cap * (1.0 + tol), "step {s} fragment {i}: |ω| = {w}");
        }
    }
    let capped = sim.fragments.capped_spin_steps();
    eprintln!("cap {cap}: worst |ω| {worst}, {capped} capped");
    capped
}

fn on_the_ground(cap: f32) -> Physics {
    Physics {
        gravity: [0.0, -9.81, 0.0],
        ground: Some(Ground {
            height: -0.6,
            restitution: 0.4,
            friction: 0.5,
        }),
        ..spinning(cap)
    }
}

#[test]
fn no_fragment_ends_a_step_faster_than_the_cap() {
    for cap in [3.0, 40.0] {
        let mut rng = Lcg(11);
        let tris = slivers(&mut rng, 60);
        let bombs = bombs(&mut rng);
        let sim = Simulation::new(Fragments::from_triangles(&tris), bombs, None, H)
            .with_physics(on_the_ground(cap));
        assert!(assert_capped_every_step(sim, 300) > 100, "cap {cap}");
    }
}

/// With a ball the ground contact is its own pass after the ball's: the impulse's `ℓ`
/// is capped there too.
#[test]
fn no_fragment_ends_a_ball_step_faster_than_the_cap() {
    let mut rng = Lcg(17);
    let tris = slivers(&mut rng, 60);
    let ball = Ball {
        position: Vec3::new(-3.0, 0.0, 0.0),
        velocity: Vec3::new(8.0, 0.0, 0.0),
        radius: 0.4,
        start: 0.0,
        k: 1.0,
        duration: 0.2,
        abc: [0.5, 0.2, 0.05],
        expansion: 20.0,
    };
    let sim = Simulation::new(Fragments::from_triangles(&tris), vec![], Some(ball), H)
        .with_physics(on_the_ground(4.0));
    let capped = assert_capped_every_step(sim, 300);
    assert!(capped > 50, "{capped}");
}

/// The count is the sum of the per-fragment counts, is 0 without rotation, and goes
/// back to 0 with the state.
#[test]
fn the_cap_count_resets_with_the_state() {
    let mut rng = Lcg(23);
    let tris = slivers(&mut rng, 30);
    let bombs = bombs(&mut rng);
    let mut sim = Simulation::new(Fragments::from_triangles(&tris), bombs, None, H)
        .with_physics(spinning(2.0));
    sim.run_steps(60);
    assert!(sim.fragments.capped_spin_steps() > 0);
    sim.reset();
    assert_eq!(sim.fragments.capped_spin_steps(), 0);
    sim.set_physics(Physics {
        rotation: false,
        ..spinning(2.0)
    });
    sim.run_steps(60);
    assert_eq!(sim.fragments.capped_spin_steps(), 0);
}
