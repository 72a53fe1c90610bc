//! Oracles of the collider contact (docs/model.md §8) that need no second
//! implementation: a sheet swept by a plane, the ball against its icosphere twin, and
//! fragments that start inside a collider.

use std::path::Path;
use std::sync::Arc;

use exploder_sim::collider::shapes::icosphere;
use exploder_sim::collider::{Collider, ColliderShape};
use exploder_sim::{Ball, Fragments, LoadedScene, Physics, Simulation};
use glam::Vec3;

const H: f32 = 1.0 / 240.0;

/// Spawned bombs whose front hardly grows: they push nothing within the tests' time.
const P0: f32 = 1e-9;

fn collider(tris: Vec<[Vec3; 3]>, position: Vec3, velocity: Vec3) -> Collider {
    Collider {
        shape: Arc::new(ColliderShape::from_triangles(tris).expect("a valid shape")),
        position,
        velocity,
        start: 0.0,
        k: 2.0,
        duration: 0.3,
        abc: [1.0, 0.0, 1.0],
        expansion: P0,
    }
}

/// A 41 × 41 sheet of small fragments in the plane `x = 0`, centroids on a grid over
/// `[-1, 1]²` in `y, z` (none within 0.02 of `±0.5`).
fn sheet() -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for i in 0..41 {
        for j in 0..41 {
            let c = Vec3::new(
                0.0,
                -1.0 + 0.05 * i as f32 + 0.0125,
                -1.0 + 0.05 * j as f32 + 0.0125,
            );
            let e = 0.01;
            tris.push([
                c + Vec3::new(0.0, -e, -e),
                c + Vec3::new(0.0, e, -e),
                c + Vec3::new(0.0, 0.0, e),
            ]);
        }
    }
    tris
}

/// The square `y, z ∈ [-0.5, 0.5]` in its plane `x = 0`, front face towards `+x`.
fn square() -> Vec<[Vec3; 3]> {
    let p = |y: f32, z: f32| Vec3::new(0.0, y, z);
    vec![
        [p(-0.5, -0.5), p(0.5, -0.5), p(0.5, 0.5)],
        [p(-0.5, -0.5), p(0.5, 0.5), p(-0.5, 0.5)],
    ]
}

fn run_sweep_oracle(physics: Physics) {
    let tris = sheet();
    let v = Vec3::new(2.0, 0.0, 0.0);
    let plane = collider(square(), Vec3::new(-1.0013, 0.0, 0.0), v);
    let mut sim = Simulation::new(Fragments::from_triangles(&tris), vec![], None, H)
        .with_physics(physics)
        .with_colliders(vec![plane.clone()]);
    let rest: Vec<Vec3> = (0..tris.len()).map(|i| sim.fragments.centroid(i)).collect();
    let inside = |c: Vec3| c.y.abs() < 0.5 && c.z.abs() < 0.5;
    // The step whose sweep takes the plane across x = 0: X(t).x ≤ 0 ≤ X(t + h).x.
    let s_hit = (0..400u64)
        .find(|&s| {
            let t = s as f32 * H;
            let t1 = (s + 1) as f32 * H;
            plane.centre(t).expect("started").x <= 0.0
                && plane.centre(t1).expect("started").x >= 0.0
        })
        .expect("the plane crosses the sheet");
    sim.run_steps(s_hit);
    assert!(
        sim.spawned_bombs().is_empty(),
        "nothing is hit before the crossing step"
    );
    sim.step();
    let expected: Vec<usize> = (0..tris.len()).filter(|&i| inside(rest[i])).collect();
    let hit: Vec<usize> = (0..tris.len())
        .filter(|&i| sim.colliders()[0].is_hit(i))
        .collect();
    assert_eq!(
        hit, expected,
        "exactly the fragments the square sweeps are hit"
    );
    assert_eq!(expected.len(), 20 * 20);
    // Each ends on the collider's plane, moved (1 − σ)·|v|·h along v.
    let (t, t1) = (s_hit as f32 * H, (s_hit + 1) as f32 * H);
    let (x0, x1) = (
        plane.centre(t).expect("started").x as f64,
        plane.centre(t1).expect("started").x as f64,
    );
    let sigma = -x0 / (x1 - x0);
    let moved = (1.0 - sigma) * 2.0 * H as f64;
    for (i, &r) in rest.iter().enumerate() {
        let c = sim.fragments.centroid(i);
        if inside(r) {
            assert!(
                (c.x as f64 - x1).abs() < 1e-6,
                "fragment {i} at x = {} off the plane at {x1}",
                c.x
            );
            assert!((c.x as f64 - moved).abs() < 1e-6);
            assert_eq!((c.y, c.z), (r.y, r.z), "moved along v only");
        } else {
            assert_eq!(c, r, "fragment {i} is not swept and does not move");
        }
    }
    // One bomb per hit, at the centroid before the move, spawned at t + h, in order.
    let bombs = sim.spawned_bombs();
    assert_eq!(bombs.len(), expected.len());
    for (b, &i) in bombs.iter().zip(&expected) {
        assert_eq!(b.origin, rest[i].to_array());
        assert_eq!(b.start, t1);
        // l = |v̂·n̂|² · |v| = 2 for a fragment facing the plane.
        assert!((b.expansion - P0 * 2.0).abs() < 1e-15);
    }
    // Too weak to move anything: later steps change nothing.
    let before: Vec<Vec3> = (0..tris.len()).map(|i| sim.fragments.centroid(i)).collect();
    sim.run_steps(100);
    let after: Vec<Vec3> = (0..tris.len()).map(|i| sim.fragments.centroid(i)).collect();
    assert_eq!(before, after);
    assert_eq!(
        sim.spawned_bombs().len(),
        expected.len(),
        "each fragment is hit once"
    );
}

#[test]
fn a_plane_sweeping_a_sheet_hits_exactly_what_it_sweeps_and_leaves_it_on_its_surface() {
    run_sweep_oracle(Physics::default());
}

#[test]
fn the_sweep_oracle_holds_with_rigid_fragments() {
    run_sweep_oracle(Physics {
        rotation: true,
        ..Physics::default()
    });
}

fn bunny(subdivision: u32) -> Simulation {
    let text = format!("[mesh]\npath = \"bunny.obj\"\nsubdivision = {subdivision}\n");
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scene.toml"
    ));
    let scene = exploder_sim::Scene::from_toml_str(&text, path).expect("a valid scene");
    let loaded = LoadedScene {
        scene,
        path: path.to_owned(),
    };
    loaded.build().expect("the bunny builds").simulation
}

/// Fragments hit by a ball and by an icosphere collider of the same radius and path.
fn ball_and_icosphere_hits(subdivision: u32) -> (usize, usize, usize) {
    let (x0, v, r) = (Vec3::new(-2.2, 0.0, 0.05), Vec3::new(3.0, 0.0, 0.0), 0.3);
    let steps = (1.5 / H) as u64;
    let ball = Ball {
        position: x0,
        velocity: v,
        radius: r,
        start: 0.0,
        k: 2.0,
        duration: 0.3,
        abc: [1.0, 0.0, 1.0],
        expansion: P0,
    };
    let base = bunny(subdivision);
    let n = base.fragments.len();
    let mut with_ball = Simulation::new(base.fragments.clone(), vec![], Some(ball), H);
    with_ball.run_steps(steps);
    let mut with_sphere = Simulation::new(base.fragments, vec![], None, H)
        .with_colliders(vec![collider(icosphere(3, r), x0, v)]);
    with_sphere.run_steps(steps);
    let by_ball: Vec<bool> = (0..n).map(|i| with_ball.fragments.is_hit(i)).collect();
    let by_sphere: Vec<bool> = (0..n)
        .map(|i| with_sphere.colliders()[0].is_hit(i))
        .collect();
    let both = by_ball
        .iter()
        .zip(&by_sphere)
        .filter(|(a, b)| **a && **b)
        .count();
    (
        by_ball.iter().filter(|h| **h).count(),
        by_sphere.iter().filter(|h| **h).count(),
        both,
    )
}

#[test]
fn a_ball_and_its_icosphere_twin_hit_nearly_the_same_fragments() {
    // The ball hits a fragment whose triangle comes within R of its centre; the
    // icosphere one whose centroid it sweeps: they differ by a fringe about a fragment
    // wide, which shrinks as the fragments do.
    for (n, tolerance) in [(1, 0.12), (3, 0.06)] {
        let (ball, sphere, both) = ball_and_icosphere_hits(n);
        eprintln!("n = {n}: ball {ball}, icosphere {sphere}, both {both}");
        assert!(sphere > 100, "n = {n}: the icosphere hits {sphere}");
        assert!(sphere <= ball, "n = {n}: the fringe is on the ball's side");
        let rel = (ball - sphere) as f64 / ball as f64;
        assert!(rel < tolerance, "n = {n}: ball {ball}, icosphere {sphere}");
        assert!(
            both as f64 >= 0.99 * sphere as f64,
            "n = {n}: {both} of {sphere} in common"
        );
    }
}

#[test]
fn a_collider_never_hits_what_it_starts_around() {
    let base = bunny(2);
    let n = base.fragments.len();
    let (x0, r) = (Vec3::new(0.1, 0.0, 0.0), 0.5);
    let sphere = collider(icosphere(3, r), x0, Vec3::new(2.0, 0.0, 0.0));
    let mut sim = Simulation::new(base.fragments, vec![], None, H).with_colliders(vec![sphere]);
    let start: Vec<Vec3> = (0..n).map(|i| sim.fragments.centroid(i)).collect();
    sim.run_steps((1.0 / H) as u64);
    let hit = |i: usize| sim.colliders()[0].is_hit(i);
    // Inside the inscribed sphere of the icosphere (radius > 0.497) at t = 0.
    let inside: Vec<usize> = (0..n)
        .filter(|&i| (start[i] - x0).length() < 0.49)
        .collect();
    assert!(inside.len() > 1000, "{} start inside", inside.len());
    assert!(
        inside.iter().all(|&i| !hit(i)),
        "a fragment it starts around is hit"
    );
    // Ahead of it, outside, in its path: hit.
    let ahead: Vec<usize> = (0..n)
        .filter(|&i| {
            let d = start[i] - x0;
            d.x > 0.52 && d.y * d.y + d.z * d.z < 0.4 * 0.4
        })
        .collect();
    let missed: Vec<Vec3> = ahead
        .iter()
        .filter(|&&i| !hit(i))
        .map(|&i| start[i] - x0)
        .collect();
    assert!(
        ahead.len() > 50 && missed.is_empty(),
        "{} ahead, missed {missed:?}",
        ahead.len()
    );
}
