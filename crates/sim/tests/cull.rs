//! Culling bombs per block (issue 12) changes no bit: every simulation below is run with
//! culling on and off and must give the same fragment state, hit flags and bombs. The
//! scenes make the culling engage (more than a handful of active bombs) and cover the
//! shipped scenes, seeded random ball scenes, `p = ∞` bombs mixed in, bombs that start,
//! expire and spawn within a few steps, and a blow-up to infinities and NaN.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use exploder_sim::{Ball, Bomb, Ground, LoadedScene, Mass, Physics, Simulation};
use glam::Vec3;

/// Fragment state, rotational state, hit flags and every bomb, as bytes.
fn state_bytes(sim: &Simulation) -> Vec<u8> {
    let mut out = bytemuck::cast_slice(&sim.fragments.state).to_vec();
    out.extend_from_slice(bytemuck::cast_slice(&sim.fragments.spin));
    out.extend_from_slice(&sim.fragments.hit);
    out.extend_from_slice(bytemuck::cast_slice(sim.bombs()));
    out
}

/// Runs `sim` `steps` steps with culling on and off, checking the bytes every `every`
/// steps; returns the most bombs active at one step's start (so callers can check the
/// culling had something to cull).
fn assert_same_bits(sim: &Simulation, steps: u64, every: u64) -> usize {
    let (mut on, mut off) = (sim.clone(), sim.clone());
    on.set_cull(true);
    off.set_cull(false);
    let mut most = 0;
    for s in 0..steps {
        let t = on.time();
        most = most.max(on.bombs().iter().filter(|b| b.is_active(t)).count());
        on.step();
        off.step();
        if (s + 1) % every == 0 || s + 1 == steps {
            assert!(
                state_bytes(&on) == state_bytes(&off),
                "culling changed the bits at step {}",
                s + 1
            );
        }
    }
    most
}

fn shipped(scene: &str) -> (LoadedScene, Simulation) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(scene);
    let loaded = LoadedScene::load(&path).unwrap();
    let sim = loaded.build().unwrap().simulation;
    (loaded, sim)
}

#[test]
fn shipped_ball_scene_is_bit_for_bit_with_culling_on_and_off() {
    let (loaded, sim) = shipped("ball_collision.toml");
    let most = assert_same_bits(&sim, loaded.scene.steps_until(1.0), 40);
    assert!(
        most > 100,
        "the ball scene has many active bombs, got {most}"
    );
}

#[test]
fn rigid_ball_scene_is_bit_for_bit_with_culling_on_and_off() {
    // Rotation, mass ∝ area, gravity and a ground: culled steps carry the spin and the
    // per-fragment constants through their spatial order too.
    let (loaded, sim) = shipped("ball_collision.toml");
    let sim = sim.with_physics(Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, -1.0, 0.0],
        drag: 0.1,
        angular_drag: 0.2,
        ground: Some(Ground {
            height: -0.7,
            restitution: 0.3,
            friction: 0.5,
        }),
        ..Physics::default()
    });
    let most = assert_same_bits(&sim, loaded.scene.steps_until(1.0), 40);
    assert!(
        most > 100,
        "the ball scene has many active bombs, got {most}"
    );
    // The culled steps ran on the Morton-ordered copy, so its spin and constants count.
    let mut run = sim.clone();
    run.run_steps(loaded.scene.steps_until(1.0));
    let order = run.spatial_order_made().and_then(|o| o.ids());
    assert!(
        order.is_some(),
        "the ball scene's culled steps kept fragment order"
    );
}

#[test]
fn changing_physics_after_culled_steps_remakes_the_block_order() {
    // Uniform to area mass keeps the copy's shape but changes its constants `s_i`.
    let (loaded, sim) = shipped("ball_collision.toml");
    let uniform = Physics {
        rotation: true,
        ..Physics::default()
    };
    let area = Physics {
        mass: Mass::Area,
        ..uniform
    };
    let steps = loaded.scene.steps_until(1.0);
    let mut changed = sim.clone().with_physics(uniform);
    changed.run_steps(steps);
    assert!(changed.spatial_order_made().is_some(), "no culled step ran");
    changed.set_physics(area);
    changed.run_steps(steps);
    let mut fresh = sim.with_physics(area);
    fresh.run_steps(steps);
    assert!(state_bytes(&changed) == state_bytes(&fresh));
}

#[test]
fn shipped_bomb_scenes_are_bit_for_bit_with_culling_on_and_off() {
    for scene in ["two_bombs.toml", "debris.toml"] {
        let (loaded, sim) = shipped(scene);
        assert_same_bits(&sim, loaded.scene.steps_until(0.4), 24);
    }
}

/// A small deterministic generator (no dependency): xorshift64*.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

/// The bunny at `n = 1` with a random ball aimed at it, random finite bombs that start
/// and expire during the run, and with `infinite` some `p = ∞` bombs mixed in.
fn random_ball_scene(seed: u64, infinite: bool) -> Simulation {
    let (_, base) = shipped("ball_collision.toml");
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let h = base.step_size();
    let target = rng.vec(-0.3, 0.3);
    let dir = rng.vec(-1.0, 1.0).normalize_or(Vec3::X);
    let speed = rng.range(2.0, 5.0);
    let ball = Ball {
        position: target - dir * rng.range(0.7, 1.0),
        velocity: dir * speed,
        radius: rng.range(0.15, 0.4),
        start: 0.0,
        k: rng.range(0.5, 3.0),
        duration: rng.range(4.0, 20.0) * h,
        abc: [
            rng.range(0.0, 30.0),
            rng.range(0.0, 1.0),
            rng.range(0.05, 1.0),
        ],
        expansion: rng.range(0.3, 3.0),
    };
    let mut bombs = Vec::new();
    for i in 0..24 {
        let expansion = if infinite && i % 6 == 0 {
            f32::INFINITY
        } else {
            rng.range(0.5, 20.0)
        };
        bombs.push(Bomb {
            origin: rng.vec(-1.0, 1.0).to_array(),
            // Starts and ends fall inside the run, some within a step of each other.
            start: (rng.range(0.0, 60.0) as u32) as f32 * h * if i % 4 == 0 { 1.0 } else { 0.5 },
            duration: rng.range(0.5, 12.0) * h,
            a: rng.range(0.0, 5.0),
            b: rng.range(0.0, 1.0),
            c: rng.range(0.1, 2.0),
            expansion,
        });
    }
    Simulation::new(base.fragments.clone(), bombs, Some(ball), h)
}

#[test]
fn seeded_random_ball_scenes_are_bit_for_bit_with_culling_on_and_off() {
    let mut spawned = 0;
    for seed in 1..=3 {
        let sim = random_ball_scene(seed, false);
        assert_same_bits(&sim, 90, 15);
        let mut s = sim.clone();
        s.run_steps(90);
        spawned += s.spawned_bombs().len();
    }
    assert!(spawned > 0, "the random balls must hit the bunny");
}

#[test]
fn infinite_front_bombs_mixed_in_are_bit_for_bit_with_culling_on_and_off() {
    for seed in 4..=5 {
        let sim = random_ball_scene(seed, true);
        assert!(
            sim.given_bombs()
                .iter()
                .any(|b| b.expansion == f32::INFINITY),
            "the scene mixes in p = ∞ bombs"
        );
        assert_same_bits(&sim, 70, 10);
    }
}

#[test]
fn bombs_starting_expiring_and_spawning_step_by_step_keep_the_bits() {
    // Short-lived bombs (one to three steps), many starting at once, while the ball
    // spawns more: every step the lists the index is built over change.
    let (_, base) = shipped("ball_collision.toml");
    let h = base.step_size();
    let mut bombs = Vec::new();
    for i in 0..40 {
        let x = (i as f32 / 40.0) * 2.0 - 1.0;
        bombs.push(Bomb {
            origin: [x, 0.1 * (i % 5) as f32, -0.2],
            start: (i % 8) as f32 * h,
            duration: (1 + i % 3) as f32 * h,
            a: 1.0,
            b: 0.0,
            c: 0.5,
            expansion: 40.0,
        });
    }
    let ball = Ball {
        position: Vec3::new(-0.9, 0.0, 0.05),
        velocity: Vec3::new(6.0, 0.0, 0.0),
        radius: 0.3,
        start: 0.0,
        k: 2.0,
        duration: 3.0 * h,
        abc: [20.0, 0.0, 0.2],
        expansion: 8.0,
    };
    let sim = Simulation::new(base.fragments.clone(), bombs, Some(ball), h);
    assert_same_bits(&sim, 40, 1);
}

#[test]
fn a_blow_up_to_infinities_and_nan_keeps_the_bits() {
    // c a subnormal float: accelerations overflow to infinity, states to
    // NaN; blocks whose boxes are not finite take every bomb, as without culling.
    let (_, base) = shipped("two_bombs.toml");
    let h = base.step_size();
    let bombs: Vec<Bomb> = (0..12)
        .map(|i| Bomb {
            origin: [0.2 * (i % 4) as f32 - 0.3, 0.1 * (i / 4) as f32, 0.0],
            start: 0.0,
            duration: 1.0,
            a: 0.0,
            b: 0.0,
            c: if i == 0 { 1e-44 } else { 1.0 },
            expansion: 10.0,
        })
        .collect();
    let sim = Simulation::new(base.fragments.clone(), bombs, None, h);
    assert_same_bits(&sim, 12, 3);
    let mut s = sim.clone();
    s.run_steps(12);
    let bad = s
        .fragments
        .state
        .iter()
        .flat_map(|b| b.x.iter().flatten())
        .filter(|v| !v.is_finite())
        .count();
    assert!(
        bad > 0,
        "the scene must blow up for this test to mean anything"
    );
}

#[test]
fn culled_blocks_sum_within_twice_the_non_zero_terms_on_the_ball_scene() {
    // Issue 12's efficiency limit, on the CPU engine's own blocks (spatial order):
    // face order misses it at n = 1 (docs/performance-culling.md has the figures).
    let (loaded, mut sim) = shipped("ball_collision.toml");
    let mut counts = exploder_sim::term_counts::TermCounts::default();
    for s in 0..loaded.scene.steps_until(2.0) {
        if s % 4 == 0 {
            counts.add(sim.next_step_term_counts());
        }
        sim.step();
    }
    let (summed, nonzero) = (
        counts.summed_per_fragment_step(),
        counts.nonzero_per_fragment_step(),
    );
    assert!(nonzero > 0.5, "the ball pushes little: {nonzero}");
    assert!(summed >= nonzero, "{summed} < {nonzero}");
    assert!(
        summed <= 2.0 * nonzero,
        "{summed} summed, {nonzero} non-zero"
    );
}
