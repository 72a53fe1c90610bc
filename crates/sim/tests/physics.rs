//! docs/model.md §2–4 oracles and properties of the CPU reference.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use common::Lcg;
use exploder_sim::ball_contact::contact;
use exploder_sim::bomb::active_bombs;
use exploder_sim::forces::{fragment_acceleration, fragment_acceleration_block};
use exploder_sim::fragments::Fragments;
use exploder_sim::geometry::{Region, closest_point_on_triangle};
use exploder_sim::lanes::{F8, LaneVec3};
use exploder_sim::synthetic::{
    ORACLE_FADE_RATES, ORACLE_FRONT_EXPANSION, oracle_bomb, oracle_fade_exact,
    oracle_fade_tolerance, oracle_fragment, oracle_simulation, oracle_sum_bomb,
    oracle_sum_fragment,
};
use exploder_sim::{Ball, Bomb, Simulation};
use glam::Vec3;

#[test]
fn fade_oracle_is_integrated_exactly() {
    for substeps_per_second in ORACLE_FADE_RATES {
        let h = 1.0 / substeps_per_second as f32;
        let mut sim = oracle_simulation(vec![oracle_bomb(f32::INFINITY)], h);
        for s in 1..=2 * substeps_per_second {
            sim.step();
            let t = s as f64 / substeps_per_second as f64;
            let (x_exact, u_exact) = oracle_fade_exact(t);
            let x = sim.fragments.displacement(0);
            let u = sim.fragments.velocity(0);
            let tol = oracle_fade_tolerance(s);
            assert!(
                (x.x as f64 - x_exact).abs() < tol,
                "h={h} t={t}: x={x} want {x_exact}"
            );
            assert!(
                (u.x as f64 - u_exact).abs() < tol,
                "h={h} t={t}: u={u} want {u_exact}"
            );
            assert!(x.y.abs() < 1e-6 && x.z.abs() < 1e-6, "symmetry: {x}");
        }
    }
}

#[test]
fn fade_oracle_acceleration_magnitude() {
    let bomb = oracle_bomb(f32::INFINITY);
    let tri = oracle_fragment(1.0);
    for t in [0.0f32, 0.25, 0.5, 0.999] {
        let a = fragment_acceleration(&[bomb], t, &tri, Vec3::ZERO);
        assert!(
            (a.length() - (1.0 - t)).abs() < 1e-6,
            "t={t}: |A|={}",
            a.length()
        );
        assert!(a.y.abs() < 1e-7 && a.z.abs() < 1e-7);
    }
    assert_eq!(
        fragment_acceleration(&[bomb], 1.0, &tri, Vec3::ZERO),
        Vec3::ZERO
    );
    assert_eq!(
        fragment_acceleration(&[bomb], -0.1, &tri, Vec3::ZERO),
        Vec3::ZERO
    );
}

#[test]
fn front_oracle_nothing_moves_before_d_over_p() {
    let p = ORACLE_FRONT_EXPANSION; // the front reaches D = 1 at t = 0.5
    let h = 1.0 / 240.0;
    let mut sim = oracle_simulation(vec![oracle_bomb(p)], h);
    while sim.time() < 0.5 - h {
        sim.step();
        assert_eq!(
            sim.fragments.displacement(0),
            Vec3::ZERO,
            "t={}",
            sim.time()
        );
        assert_eq!(sim.fragments.velocity(0), Vec3::ZERO);
    }
    sim.run_steps(3);
    assert!(
        sim.fragments.velocity(0).x > 0.0,
        "moves once the front has passed"
    );
}

#[test]
fn sum_oracle_two_bombs_twice_one() {
    let b = oracle_sum_bomb();
    let tri = oracle_sum_fragment();
    for t in [0.1f32, 0.2, 0.3] {
        let one = fragment_acceleration(&[b], t, &tri, Vec3::ZERO);
        let two = fragment_acceleration(&[b, b], t, &tri, Vec3::ZERO);
        assert_ne!(one, Vec3::ZERO);
        assert_eq!(two, one * 2.0, "t={t}");
        // The fast block path too.
        let frags = Fragments::from_triangles(&[tri]);
        let (mut a1, mut a2) = (Vec::new(), Vec::new());
        active_bombs(&[b], t, &mut a1);
        active_bombs(&[b, b], t, &mut a2);
        let x = LaneVec3::<F8>::zero();
        let g1 = fragment_acceleration_block(&frags.rest[0], &x, &a1);
        let g2 = fragment_acceleration_block(&frags.rest[0], &x, &a2);
        for c in 0..3 {
            assert_eq!(g2.0[c].0[0], 2.0 * g1.0[c].0[0]);
            assert_eq!(
                g1.0[c].0[0], one[c],
                "block path equals the scalar reference"
            );
        }
    }
}

#[test]
fn closest_point_all_seven_regions() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = Vec3::Z;
    let cases = [
        (
            Vec3::new(0.2, 0.2, 0.5),
            Vec3::new(0.2, 0.2, 0.0),
            Region::Face,
            0.0,
        ),
        (
            Vec3::new(0.5, -0.3, 0.2),
            Vec3::new(0.5, 0.0, 0.0),
            Region::Edge(0),
            0.3,
        ),
        (
            Vec3::new(0.8, 0.8, 0.1),
            Vec3::new(0.5, 0.5, 0.0),
            Region::Edge(1),
            0.3 * 2f32.sqrt(),
        ),
        (
            Vec3::new(-0.3, 0.5, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
            Region::Edge(2),
            0.3,
        ),
        (
            Vec3::new(-0.5, -0.5, 0.3),
            Vec3::ZERO,
            Region::Vertex(0),
            0.5 * 2f32.sqrt(),
        ),
        (
            Vec3::new(1.5, -0.2, 0.0),
            Vec3::X,
            Region::Vertex(1),
            (0.25f32 + 0.04).sqrt(),
        ),
        (
            Vec3::new(-0.1, 1.5, -0.4),
            Vec3::Y,
            Region::Vertex(2),
            (0.01f32 + 0.25).sqrt(),
        ),
    ];
    for (p, q_want, region_want, e_want) in cases {
        let (q, region, e) = closest_point_on_triangle(p, &tri, n);
        assert!((q - q_want).length() < 1e-6, "{p}: Q={q}, want {q_want}");
        assert_eq!(region, region_want, "{p}");
        assert!((e - e_want).abs() < 1e-6, "{p}: e={e}, want {e_want}");
    }
}

#[test]
fn push_out_leaves_fragment_exactly_outside() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = Vec3::Z;
    for (c, r) in [
        (Vec3::new(0.2, 0.2, 0.1), 0.25f32),
        (Vec3::new(0.2, 0.2, -0.05), 0.25),
        (Vec3::new(0.5, -0.1, 0.1), 0.2),
        (Vec3::new(-0.1, -0.1, 0.05), 0.2),
        (Vec3::new(0.3, 0.3, 0.0), 0.1),
    ] {
        let (_, push) = contact(&tri, n, c, r, Vec3::new(0.0, 0.0, -1.0)).expect("contact");
        let moved = tri.map(|v| v + n * push);
        let (q, _, _) = closest_point_on_triangle(c, &moved, n);
        let dist = (q - c).length();
        assert!(
            (dist - r).abs() < 1e-6,
            "C={c}: distance {dist} after push, want {r}"
        );
        // Moved away from the centre: the ball's side of the plane is kept.
        let h0 = (c - tri[0]).dot(n);
        let h1 = (c - moved[0]).dot(n);
        assert!(h0 == 0.0 || h0.signum() == h1.signum());
    }
    assert!(contact(&tri, n, Vec3::new(0.2, 0.2, 0.3), 0.25, Vec3::Z).is_none());
}

#[test]
fn collision_spawns_the_bomb_of_spec_section_4_once() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y]; // normal +z
    let v = Vec3::new(3.0, 0.0, -4.0); // |v| = 5, v̂·n = -0.8
    let h = 0.01f32;
    let target = Vec3::new(0.2, 0.2, 0.1);
    let ball = Ball {
        position: target - v * h,
        velocity: v,
        radius: 0.25,
        start: 0.0,
        k: 2.0,
        duration: 0.3,
        abc: [1.0, 0.5, 0.05],
        expansion: 4.0,
    };
    let mut sim = Simulation::new(Fragments::from_triangles(&[tri]), vec![], Some(ball), h);
    assert_eq!(sim.step(), 1);
    let b = sim.spawned_bombs()[0];
    let l = 0.64f32 * 5.0;
    let close = |got: f32, want: f32| (got - want).abs() <= 1e-5 * want.abs().max(1.0);
    assert!(
        (b.origin() - Vec3::new(0.2, 0.2, 0.0)).length() < 1e-5,
        "o = Q: {:?}",
        b.origin
    );
    assert!(close(b.start, h) && close(b.duration, 0.3));
    assert!(
        close(b.a, 1.0 / l) && close(b.b, 0.5 / l) && close(b.c, 0.05 / l),
        "{b:?}"
    );
    assert!(close(b.expansion, 4.0 * l), "{b:?}");
    assert!(sim.fragments.is_hit(0));
    // The ball keeps moving into the fragment, which is never hit twice.
    sim.run_steps(30);
    assert_eq!(sim.spawned_bombs().len(), 1);
}

#[test]
fn spawned_bombs_are_in_fragment_order() {
    // A row of fragments along x; a wide ball hits all of them at once.
    let tris: Vec<[Vec3; 3]> = (0..20)
        .map(|i| {
            let x = i as f32 * 0.05;
            [
                Vec3::new(x, 0.0, 0.0),
                Vec3::new(x + 0.04, 0.0, 0.0),
                Vec3::new(x, 0.04, 0.0),
            ]
        })
        .collect();
    let ball = Ball {
        position: Vec3::new(0.5, 0.0, 2.0),
        velocity: Vec3::new(0.0, 0.0, -10.0),
        radius: 1.9,
        start: 0.0,
        k: 1.0,
        duration: 0.3,
        abc: [1.0, 0.0, 0.05],
        expansion: 4.0,
    };
    let mut sim = Simulation::new(Fragments::from_triangles(&tris), vec![], Some(ball), 0.01);
    sim.run_steps(5);
    let xs: Vec<f32> = sim.spawned_bombs().iter().map(|b| b.origin[0]).collect();
    assert!(xs.len() > 10, "{xs:?}");
    assert!(
        xs.windows(2).all(|w| w[0] < w[1]),
        "ordered by fragment index: {xs:?}"
    );
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let mut rng = Lcg(42);
    let tris: Vec<[Vec3; 3]> = (0..5000)
        .map(|_| {
            let c = rng.v(2.0);
            [c + rng.v(0.05), c + rng.v(0.05), c + rng.v(0.05)]
        })
        .collect();
    let bombs = vec![
        Bomb {
            origin: [0.3, 0.0, 0.0],
            start: 0.0,
            duration: 0.4,
            a: 1.0,
            b: 0.0,
            c: 0.05,
            expansion: 4.0,
        },
        Bomb {
            origin: [-0.3, 0.2, 0.0],
            start: 0.1,
            duration: 0.4,
            a: 1.0,
            b: 0.1,
            c: 0.05,
            expansion: f32::INFINITY,
        },
    ];
    let ball = Ball {
        position: Vec3::new(-2.0, 0.0, 0.0),
        velocity: Vec3::new(6.0, 0.0, 0.0),
        radius: 0.3,
        start: 0.0,
        k: 2.0,
        duration: 0.3,
        abc: [1.0, 0.0, 0.05],
        expansion: 4.0,
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut sim = Simulation::new(
            Fragments::from_triangles(&tris),
            bombs.clone(),
            Some(ball),
            1.0 / 240.0,
        );
        pool.install(|| sim.run_steps(120));
        sim
    };
    let (a, b) = (run(1), run(2));
    assert!(!a.spawned_bombs().is_empty());
    assert_eq!(a.spawned_bombs(), b.spawned_bombs());
    for i in 0..tris.len() {
        assert_eq!(
            a.fragments.displacement(i).to_array().map(f32::to_bits),
            b.fragments.displacement(i).to_array().map(f32::to_bits)
        );
        assert_eq!(
            a.fragments.velocity(i).to_array().map(f32::to_bits),
            b.fragments.velocity(i).to_array().map(f32::to_bits)
        );
    }
}
