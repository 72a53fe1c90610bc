//! The SIMD bodies against the scalar reference, bit for bit: the force seam's
//! per-vertex bomb sums and the RK4 block step, through the dispatched lanes (AVX2
//! where the CPU has it) and the portable lanes.
#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]

mod common;

use common::Lcg;
use exploder_sim::Bomb;
use exploder_sim::bomb::{ActiveBomb, active_bombs};
use exploder_sim::forces::{bomb_acceleration, bomb_sums, bomb_sums_block};
use exploder_sim::fragments::{Fragments, LANES};
use exploder_sim::ground_contact::{GroundStep, ground_contact};
use exploder_sim::lanes::{LaneKernel, LaneVec3, Lanes, run_dispatched, run_portable};
use exploder_sim::physics::{Ground, Mass, Physics};
use exploder_sim::pose::{Body, v3, vec3};
use exploder_sim::rigid_step::{Rigid, WholeForces, moving_fragment, rigid_fragment};
use exploder_sim::rigid_window::{StepConsts, rigid_window, rigid_window_portable};
use exploder_sim::rk4_step::Motion;
use exploder_sim::rk4_step::rk4_fragment;
use exploder_sim::rk4_window::{rk4_window, rk4_window_portable};
use exploder_sim::stage::StageTimes;
use exploder_sim::window_plan::StageBombs;
use glam::Vec3;

/// `count` fragments of size about `size` scattered in a cube of side 2.
fn random_triangles(rng: &mut Lcg, count: usize, size: f32) -> Vec<[Vec3; 3]> {
    (0..count)
        .map(|_| {
            let c = rng.v(2.0);
            [c + rng.v(size), c + rng.v(size), c + rng.v(size)]
        })
        .collect()
}

/// `count` bombs with random attenuation; bomb 0 reaches everywhere at once, the
/// others have a front; bomb `k` starts at `start_step·k` and lasts `duration`.
fn random_bombs(rng: &mut Lcg, count: usize, start_step: f32, duration: f32) -> Vec<Bomb> {
    (0..count)
        .map(|i| Bomb {
            origin: rng.v(1.0).to_array(),
            start: start_step * i as f32,
            duration,
            a: rng.next(),
            b: rng.next(),
            c: 0.01 + rng.next(),
            expansion: if i == 0 { f32::INFINITY } else { 3.0 },
        })
        .collect()
}

fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// [`bomb_sums_block`] at the vertices `q` (rows per vertex) as a body over lanes.
struct Sums<'a> {
    bombs: &'a [ActiveBomb],
    q: [[[f32; LANES]; 3]; 3],
}

impl LaneKernel for Sums<'_> {
    type Output = [[[f32; LANES]; 3]; 3];
    #[inline(always)]
    fn run<L: Lanes>(self) -> Self::Output {
        let q = self.q.map(|rows| LaneVec3::<L>::from_rows(&rows));
        bomb_sums_block(self.bombs, &q).map(LaneVec3::to_rows)
    }
}

#[test]
fn bomb_sums_per_vertex_equal_scalar_g_k_bitwise() {
    let mut rng = Lcg(11);
    let tris = random_triangles(&mut rng, 21, 0.3);
    let mut bombs = random_bombs(&mut rng, 10, 0.02, 0.15);
    // A vertex on a bomb's centre (d = 0: that bomb adds nothing there).
    bombs[3].origin = tris[5][1].to_array();
    let mut frags = Fragments::from_triangles(&tris);
    for i in 0..tris.len() {
        frags.set_state(i, rng.v(0.2), Vec3::ZERO);
    }
    let mut active = Vec::new();
    let mut pushed = 0;
    for t in [0.0f32, 0.01, 0.05, 0.1, 0.17, 0.3] {
        active_bombs(&bombs, t, &mut active);
        for (b, state) in frags.state.iter().enumerate() {
            let rest = &frags.rest[b].r;
            // q_ij = r_ij + x_i, row by row as the block path forms it.
            let q = [0, 1, 2].map(|j| {
                [0, 1, 2].map(|c| std::array::from_fn(|l| rest[3 * j + c][l] + state.x[c][l]))
            });
            let dispatched = run_dispatched(Sums { bombs: &active, q });
            let portable = run_portable(Sums { bombs: &active, q });
            assert_eq!(dispatched, portable, "t={t} block {b}");
            for lane in 0..LANES.min(tris.len() - b * LANES) {
                let i = b * LANES + lane;
                let vertices = frags.vertices(i);
                let scalar = bomb_sums(&bombs, t, &vertices);
                for j in 0..3 {
                    let mut by_hand = Vec3::ZERO;
                    for bomb in &bombs {
                        by_hand += bomb_acceleration(bomb, t, vertices[j]);
                    }
                    assert_eq!(
                        bits(scalar[j]),
                        bits(by_hand),
                        "t={t} fragment {i} vertex {j}"
                    );
                    let lanes = Vec3::from_array([0, 1, 2].map(|c| portable[j][c][lane]));
                    assert_eq!(
                        bits(lanes),
                        bits(scalar[j]),
                        "t={t} fragment {i} vertex {j}"
                    );
                    pushed += usize::from(scalar[j] != Vec3::ZERO);
                }
            }
        }
    }
    assert!(pushed > 100, "the bombs push most vertices: {pushed}");
}

/// Steps `tris` under `bombs` through the dispatched lanes, the portable lanes and the
/// scalar reference, asserting the same bits after every step.
fn assert_block_steps_equal_scalar(tris: &[[Vec3; 3]], bombs: &[Bomb], steps: u64) -> Fragments {
    let mut frags = Fragments::from_triangles(tris);
    let mut portable = frags.clone();
    let h = 1.0 / 240.0;
    let mut stage = StageBombs::default();
    for s in 0..steps {
        let st = StageTimes::of_step(s, h);
        let expected: Vec<(Vec3, Vec3)> = (0..tris.len())
            .map(|i| {
                rk4_fragment(
                    bombs,
                    &st,
                    &frags.rest_vertices(i),
                    frags.displacement(i),
                    frags.velocity(i),
                )
            })
            .collect();
        stage.prepare(bombs, &st);
        rk4_window(&mut frags, &stage, &st);
        rk4_window_portable(&mut portable, &stage, &st);
        assert_eq!(
            bytemuck::cast_slice::<_, u32>(&frags.state),
            bytemuck::cast_slice::<_, u32>(&portable.state),
            "SIMD dispatch and portable path, step {s}"
        );
        for (i, (x, u)) in expected.iter().enumerate() {
            assert_eq!(
                bits(frags.displacement(i)),
                bits(*x),
                "step {s} fragment {i}"
            );
            assert_eq!(bits(frags.velocity(i)), bits(*u), "step {s} fragment {i}");
        }
    }
    frags
}

#[test]
fn block_step_equals_scalar_reference_bitwise() {
    let mut rng = Lcg(7);
    let tris = random_triangles(&mut rng, 37, 0.1);
    let bombs = random_bombs(&mut rng, 3, 0.01, 0.3);
    let frags = assert_block_steps_equal_scalar(&tris, &bombs, 40);
    assert!(frags.velocity(0).length() > 0.0);
}

#[test]
fn block_step_equals_scalar_reference_bitwise_as_bombs_start_and_end() {
    // More bombs than lanes, each pushing for 0.05 s and starting 0.02 s after the
    // last; one centred on a rest vertex (d = 0 at the first stage).
    let mut rng = Lcg(23);
    let tris = random_triangles(&mut rng, 29, 0.2);
    let mut bombs = random_bombs(&mut rng, 11, 0.02, 0.05);
    bombs[0].origin = tris[2][0].to_array();
    let frags = assert_block_steps_equal_scalar(&tris, &bombs, 70);
    assert!((0..tris.len()).all(|i| frags.velocity(i).length() > 0.0));
}

/// Steps `tris` under `bombs` with `physics` through the dispatched lanes (ground
/// contact fused into the block loop), the portable lanes and the scalar references
/// ([`rigid_fragment`] / [`moving_fragment`], then the separate ground pass), asserting
/// the same bits after every step. Returns the fragments and how many ground contacts
/// happened.
fn assert_rigid_steps_equal_scalar(
    tris: &[[Vec3; 3]],
    bombs: &[Bomb],
    physics: &Physics,
    steps: u64,
) -> (Fragments, usize) {
    let mut frags = Fragments::from_triangles(tris);
    frags.set_physics(physics);
    let mut portable = frags.clone();
    let mut scalar = frags.clone();
    let h = 1.0 / 240.0;
    let forces = WholeForces::of(physics, h);
    let ground = GroundStep::of(physics, h);
    let mut stage = StageBombs::default();
    let mut contacts = 0;
    for s in 0..steps {
        let st = StageTimes::of_step(s, h);
        scalar_step(
            &mut scalar,
            tris.len(),
            bombs,
            &st,
            &forces,
            physics.rotation,
        );
        if let Some(gs) = &ground {
            let before = scalar.state.clone();
            ground_contact(&mut scalar, gs);
            contacts += (0..tris.len())
                .filter(|&i| {
                    let (b, l) = (i / LANES, i % LANES);
                    before[b].x[1][l] != scalar.state[b].x[1][l]
                })
                .count();
        }
        stage.prepare(bombs, &st);
        let step = StepConsts {
            bombs: &stage,
            h,
            forces,
            ground,
        };
        rigid_window(&mut frags, step);
        rigid_window_portable(&mut portable, step);
        assert_eq!(
            bytemuck::cast_slice::<_, u32>(&frags.state),
            bytemuck::cast_slice::<_, u32>(&portable.state),
            "dispatched and portable: x, u after step {s}"
        );
        assert_eq!(
            bytemuck::cast_slice::<_, u32>(&frags.spin),
            bytemuck::cast_slice::<_, u32>(&portable.spin),
            "dispatched and portable: q, ℓ after step {s}"
        );
        // Padding lanes move in the block loop only; compare the real fragments.
        assert_lanes_equal(&frags, &scalar, tris.len(), s);
    }
    (frags, contacts)
}

/// One step of the first `n` fragments of `scalar` through the scalar twins
/// (`rigid_fragment` with rotation, `moving_fragment` without).
fn scalar_step(
    scalar: &mut Fragments,
    n: usize,
    bombs: &[Bomb],
    st: &StageTimes,
    forces: &WholeForces,
    rotation: bool,
) {
    for i in 0..n {
        let (b, l) = (i / LANES, i % LANES);
        let rest = scalar.rest_vertices(i);
        let mass = scalar.body.get(b).map_or(1.0, |body| body.s[l]);
        let (x, u) = (scalar.displacement(i), scalar.velocity(i));
        if rotation {
            let jinv = std::array::from_fn(|k| scalar.body[b].jinv[k][l]);
            let body = Body::new(&rest.map(v3), mass, jinv);
            let y = Rigid {
                x: v3(x),
                u: v3(u),
                q: scalar.orientation(i).to_array(),
                l: v3(scalar.angular_momentum(i)),
            };
            let (y, capped) = rigid_fragment(bombs, st, &body, forces, y);
            scalar.set_state(i, vec3(y.x), vec3(y.u));
            scalar.set_spin(i, glam::Quat::from_array(y.q), vec3(y.l));
            if capped {
                scalar.spin[b].capped[l] += 1.0;
            }
        } else {
            let y = moving_fragment(bombs, st, &rest, mass, forces, Motion { x, u });
            scalar.set_state(i, y.x, y.u);
        }
    }
}

/// The first `n` fragments of `a` and `b` have the same `x`, `u`, `q` and `ℓ` bits
/// after step `s`.
fn assert_lanes_equal(a: &Fragments, b: &Fragments, n: usize, s: u64) {
    for i in 0..n {
        let q = |f: &Fragments| f.orientation(i).to_array().map(f32::to_bits);
        assert_eq!(
            bits(a.displacement(i)),
            bits(b.displacement(i)),
            "x: step {s} fragment {i}"
        );
        assert_eq!(
            bits(a.velocity(i)),
            bits(b.velocity(i)),
            "u: step {s} fragment {i}"
        );
        assert_eq!(q(a), q(b), "q: step {s} fragment {i}");
        assert_eq!(
            bits(a.angular_momentum(i)),
            bits(b.angular_momentum(i)),
            "ℓ: step {s} fragment {i}"
        );
        assert_eq!(
            a.capped_steps(i),
            b.capped_steps(i),
            "cap count: step {s} fragment {i}"
        );
    }
}

fn rigid_physics(rotation: bool, mass: Mass) -> Physics {
    Physics {
        rotation,
        mass,
        gravity: [0.3, -30.0, 0.1],
        drag: 0.2,
        angular_drag: 0.4,
        ground: Some(Ground {
            height: -0.7,
            restitution: 0.5,
            friction: 0.4,
        }),
        ..Physics::default()
    }
}

#[test]
fn rigid_block_step_equals_scalar_reference_bitwise() {
    let mut rng = Lcg(31);
    let tris = random_triangles(&mut rng, 45, 0.3);
    let mut bombs = random_bombs(&mut rng, 4, 0.02, 0.2);
    bombs[1].origin = tris[3][2].to_array();
    let (frags, contacts) =
        assert_rigid_steps_equal_scalar(&tris, &bombs, &rigid_physics(true, Mass::Area), 90);
    assert!(contacts > 20, "the ground was hit: {contacts}");
    let turned = (0..tris.len())
        .filter(|&i| frags.angular_momentum(i).length() > 1e-3)
        .count();
    assert!(turned > 30, "fragments turn: {turned}");
}

/// The angular speed cap (docs/model.md §5.6) engaged at a step's end and after ground impulses:
/// the SIMD bodies' `min`, `max` and counts equal the scalar reference's.
#[test]
fn capped_rigid_block_step_equals_scalar_reference_bitwise() {
    let mut rng = Lcg(43);
    let tris = random_triangles(&mut rng, 45, 0.3);
    let bombs = random_bombs(&mut rng, 4, 0.02, 0.2);
    let physics = Physics {
        max_angular_speed: 2.0,
        ..rigid_physics(true, Mass::Area)
    };
    let (frags, contacts) = assert_rigid_steps_equal_scalar(&tris, &bombs, &physics, 90);
    assert!(contacts > 20, "the ground was hit: {contacts}");
    let capped = frags.capped_spin_steps();
    assert!(capped > 500, "the cap engaged: {capped} times");
}

#[test]
fn translating_block_step_with_extras_equals_scalar_reference_bitwise() {
    let mut rng = Lcg(37);
    let tris = random_triangles(&mut rng, 27, 0.3);
    let bombs = random_bombs(&mut rng, 3, 0.02, 0.2);
    for mass in [Mass::Uniform, Mass::Area] {
        let (frags, contacts) =
            assert_rigid_steps_equal_scalar(&tris, &bombs, &rigid_physics(false, mass), 90);
        assert!(contacts > 10, "{mass:?}: the ground was hit: {contacts}");
        assert!(frags.spin.is_empty());
    }
}
