//! docs/model.md §7 adaptive planning: the budget, determinism, monotonicity in bomb
//! strength, γ = 0, tiling, and the edge cases (no bombs, a budget below the triangle
//! count, a bomb at a centroid).
#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]

use exploder_sim::subdivide::adaptive::{areas, lambda_star, strengths, weights};
use exploder_sim::subdivide::{AdaptiveParams, SubdivisionPlan, plan_adaptive, subdivide};
use exploder_sim::{Bomb, Mesh};
use glam::Vec3;

fn bomb(origin: [f32; 3], a: f32, c: f32) -> Bomb {
    Bomb {
        origin,
        start: 0.0,
        duration: 0.4,
        a,
        b: 0.0,
        c,
        expansion: 4.0,
    }
}

/// `n` separate triangles of varied size and shape scattered in the unit ball.
fn scattered(n: usize, seed: u64) -> Mesh {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((s >> 40) as f32) / (1u64 << 24) as f32
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in 0..n as u32 {
        let c = Vec3::new(next(), next(), next()) * 2.0 - Vec3::ONE;
        let size = 0.01 + 0.09 * next();
        let e1 = Vec3::new(1.0, next() - 0.5, next() - 0.5) * size;
        let e2 = Vec3::new(next() - 0.5, 1.0, next() - 0.5) * size;
        positions.extend([c, c + e1, c + e2]);
        triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    Mesh {
        positions,
        triangles,
        ..Mesh::default()
    }
}

/// `n` right triangles of legs 0.125 along the x axis, one every 0.25: exact in `f32`,
/// so their areas are equal to the bit.
fn row(n: usize) -> Mesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in 0..n as u32 {
        let x = 0.25 * t as f32;
        positions.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 0.125, 0.0, 0.0),
            Vec3::new(x, 0.125, 0.0),
        ]);
        triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    Mesh {
        positions,
        triangles,
        ..Mesh::default()
    }
}

fn params(max_fragments: u64, max_subdivision: u32, exponent: f64) -> AdaptiveParams {
    AdaptiveParams {
        max_fragments,
        max_subdivision,
        exponent,
    }
}

fn levels(plan: &SubdivisionPlan) -> Vec<u32> {
    (0..plan.triangles()).map(|t| plan.level(t)).collect()
}

#[test]
fn the_count_never_passes_the_budget_and_comes_within_5_percent() {
    let mesh = scattered(2000, 7);
    let bombs = [
        bomb([0.5, 0.1, -0.1], 0.12, 0.04),
        bomb([-0.4, -0.1, 0.2], 0.12, 0.04),
    ];
    for budget in [2000, 2500, 5000, 20_000, 77_777, 200_000, 1_000_000] {
        for gamma in [0.0, 1.0, 2.5] {
            let p = plan_adaptive(&mesh, &bombs, &params(budget, 64, gamma));
            let count = p.plan.fragment_count() as u64;
            assert!(!p.over_budget);
            assert!(count <= budget, "N = {budget}, γ = {gamma}: {count}");
            assert!(
                count as f64 >= 0.95 * budget as f64,
                "N = {budget}, γ = {gamma}: {count} is more than 5 % below"
            );
        }
    }
    // Unreachable: every triangle at n_max still fits.
    let p = plan_adaptive(&mesh, &bombs, &params(1_000_000, 4, 1.0));
    assert_eq!(p.plan.fragment_count(), 2000 * 16);
}

#[test]
fn planning_is_bit_for_bit_deterministic_on_any_thread_count() {
    let mesh = scattered(3000, 11);
    let bombs = [
        bomb([0.2, 0.3, 0.0], 0.5, 0.05),
        bomb([-0.6, 0.0, 0.1], 0.1, 0.02),
    ];
    let p = params(60_000, 64, 1.0);
    let reference = levels(&plan_adaptive(&mesh, &bombs, &p).plan);
    let w: Vec<u64> = weights(&mesh, &bombs, 1.0)
        .iter()
        .map(|w| w.to_bits())
        .collect();
    for threads in [1, 2, 5] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (again, w2) = pool.install(|| {
            (
                levels(&plan_adaptive(&mesh, &bombs, &p).plan),
                weights(&mesh, &bombs, 1.0)
                    .iter()
                    .map(|w| w.to_bits())
                    .collect::<Vec<_>>(),
            )
        });
        assert_eq!(again, reference, "{threads} threads");
        assert_eq!(w2, w, "{threads} threads");
    }
}

#[test]
fn fragments_are_never_larger_nearer_the_strongest_bomb() {
    let mesh = row(40);
    let bombs = [
        bomb([-0.1, 0.0, 0.0], 1.0, 0.05),
        bomb([20.0, 5.0, 0.0], 0.1, 1.0),
    ];
    for gamma in [0.5, 1.0, 3.0] {
        let p = plan_adaptive(&mesh, &bombs, &params(4000, 64, gamma));
        let area = areas(&mesh);
        let frag: Vec<f64> = (0..40)
            .map(|t| area[t] / (p.plan.level(t) as f64).powi(2))
            .collect();
        let s = strengths(&mesh, &bombs);
        assert!(area.iter().all(|&a| a == area[0]));
        for i in 0..40 {
            for j in 0..40 {
                if s[i] > s[j] {
                    assert!(frag[i] <= frag[j], "γ = {gamma}: {i} nearer than {j}");
                }
            }
        }
        assert!(
            p.plan.level(0) > p.plan.level(39),
            "γ = {gamma}: {:?}",
            levels(&p.plan)
        );
    }
}

#[test]
fn gamma_zero_gives_near_uniform_fragment_areas() {
    let mesh = scattered(500, 3);
    let bombs = [bomb([0.0, 0.0, 0.0], 1.0, 0.01)];
    let p = params(400_000, 1024, 0.0);
    let w = weights(&mesh, &bombs, 0.0);
    assert_eq!(w, areas(&mesh), "γ = 0 weighs by area alone");
    let lambda = lambda_star(&w, &p);
    let plan = plan_adaptive(&mesh, &bombs, &p).plan;
    let mut sizes = Vec::new();
    for (t, a) in areas(&mesh).into_iter().enumerate() {
        let n = plan.level(t) as f64;
        let f = a / (n * n);
        // n = ceil(sqrt(λ A)) puts A/n² in ((1 − 1/n)²/λ, 1/λ].
        assert!(f * lambda <= 1.0 + 1e-12, "{t}: {}", f * lambda);
        assert!(
            f * lambda > (1.0 - 1.0 / n).powi(2),
            "{t}: n = {n}, {}",
            f * lambda
        );
        sizes.push(f);
    }
    let (lo, hi) = sizes
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), &f| (lo.min(f), hi.max(f)));
    assert!(hi / lo < 1.5, "fragment areas from {lo} to {hi}");
}

#[test]
fn the_fragments_of_each_triangle_tile_it() {
    let mesh = scattered(200, 5);
    let bombs = [bomb([0.3, 0.0, 0.0], 0.5, 0.05)];
    let plan = plan_adaptive(&mesh, &bombs, &params(20_000, 64, 1.0)).plan;
    let frags = subdivide(&mesh, &plan);
    assert_eq!(frags.len(), plan.fragment_count());
    let area = areas(&mesh);
    for t in 0..plan.triangles() {
        let sum: f64 = plan
            .fragments_of(t)
            .map(|f| {
                let v = frags.rest_vertices(f).map(|p| p.as_dvec3());
                0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length()
            })
            .sum();
        assert!(
            (sum - area[t]).abs() <= 1e-5 * area[t],
            "{t}: {sum} vs {}",
            area[t]
        );
        let n = plan.level(t) as usize;
        assert_eq!(plan.fragments_of(t).len(), n * n);
    }
}

#[test]
fn without_bombs_the_levels_follow_area_alone() {
    let mesh = row(30);
    let p = plan_adaptive(&mesh, &[], &params(3000, 64, 1.0));
    assert!(strengths(&mesh, &[]).iter().all(|&s| s == 1.0));
    let l = levels(&p.plan);
    assert!(
        l.iter().all(|&n| n == l[0]),
        "equal areas, equal levels: {l:?}"
    );
    assert_eq!(l[0], 10, "30 · 10² = 3000");
    let mesh = scattered(400, 9);
    let p = plan_adaptive(&mesh, &[], &params(40_000, 64, 1.0));
    let area = areas(&mesh);
    for i in 0..400 {
        for j in 0..400 {
            if area[i] > area[j] {
                assert!(p.plan.level(i) >= p.plan.level(j));
            }
        }
    }
}

#[test]
fn a_budget_below_the_triangle_count_cuts_nothing_and_warns() {
    let mesh = scattered(300, 1);
    let p = params(299, 64, 1.0);
    let planned = plan_adaptive(&mesh, &[bomb([0.0; 3], 1.0, 0.05)], &p);
    assert!(planned.over_budget);
    assert_eq!(levels(&planned.plan), vec![1; 300]);
    let w = planned.warning(&p).unwrap();
    assert!(
        w.contains("300 triangles") && w.contains("max_fragments = 299"),
        "{w}"
    );
    // Exactly the triangle count fits: every n_T = 1 too, without the warning.
    let planned = plan_adaptive(&mesh, &[bomb([0.0; 3], 1.0, 0.05)], &params(300, 64, 1.0));
    assert!(!planned.over_budget);
    assert_eq!(planned.plan.fragment_count(), 300);
    assert_eq!(planned.warning(&p), None);
}

#[test]
fn a_bomb_at_a_centroid_has_strength_one_over_c() {
    let mesh = Mesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(8.0, 0.0, 0.0),
            Vec3::new(5.0, 3.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [3, 4, 5]],
        ..Mesh::default()
    };
    let bombs = [bomb([1.0, 1.0, 0.0], 0.12, 0.04)];
    let s = strengths(&mesh, &bombs);
    assert_eq!(s[0], 1.0 / 0.04f32 as f64, "d = 0");
    let d = 5.0f64;
    assert_eq!(s[1], 1.0 / (0.12f32 as f64 * d * d + 0.04f32 as f64));
    let plan = plan_adaptive(&mesh, &bombs, &params(100, 64, 1.0)).plan;
    assert!(plan.level(0) > plan.level(1), "{:?}", levels(&plan));
    assert!(plan.fragment_count() <= 100);
}
