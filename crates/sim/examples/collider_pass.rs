//! The collider contact pass on the CPU (docs/model.md §8): tests per second and BVH
//! nodes visited per test, for rocks of growing triangle count thrown through the bunny
//! cut into about a million fragments, and the BVH's build time by split rule. Numbers
//! go to docs/performance-collider.md.
//!
//! `cargo run --release -p exploder-sim --example collider_pass [SUBDIVISION]`

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use exploder_sim::collider::bvh::{Bvh, MAX_DEPTH, Split};
use exploder_sim::collider::shapes::rock_indexed;
use exploder_sim::collider::{Collider, ColliderShape};
use exploder_sim::collider_contact::{ColliderState, collider_contact};
use exploder_sim::stage::StageTimes;
use exploder_sim::{LoadedScene, Scene};
use glam::Vec3;

const H: f32 = 1.0 / 240.0;

fn main() {
    let n: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(17);
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scene.toml"
    ));
    let text = format!("[mesh]\npath = \"bunny.obj\"\nsubdivision = {n}\n");
    let loaded = LoadedScene {
        scene: Scene::from_toml_str(&text, path).expect("a valid scene"),
        path: path.to_owned(),
    };
    let mut frags = loaded
        .build()
        .expect("the bunny builds")
        .simulation
        .fragments;
    println!(
        "{} fragments (bunny, n = {n}), {} threads",
        frags.len(),
        rayon::current_num_threads()
    );
    println!(
        "| triangles | split | build ms | depth | nodes | bunny: tests/s (M) | nodes/test | hits | shell: tests/s (M) | nodes/test |"
    );
    println!("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for level in [3, 5, 6, 7] {
        let (v, f) = rock_indexed(level, 0x2026_1224, 0.35);
        let tris: Vec<[Vec3; 3]> = f.iter().map(|t| t.map(|i| v[i as usize] * 0.35)).collect();
        let mut shell = shell(&tris, frags.len());
        for split in [
            Split::Binned(8),
            Split::Binned(16),
            Split::Binned(32),
            Split::Sweep,
        ] {
            if split == Split::Sweep && tris.len() > 100_000 {
                continue;
            }
            let t0 = Instant::now();
            let bvh = Bvh::build(&tris, split, MAX_DEPTH).expect("within the depth bound");
            let build_ms = t0.elapsed().as_secs_f64() * 1e3;
            let mut shape = ColliderShape::from_triangles(tris.clone()).expect("a valid shape");
            shape.bvh = bvh;
            let (depth, nodes) = (shape.bvh.depth, shape.bvh.nodes.len());
            let shape = Arc::new(shape);
            let path: Vec<f32> = (0..16).map(|k| -1.2 + 2.4 * k as f32 / 15.0).collect();
            let (rate, per_test, hits) = pass_rate(&mut frags, &shape, &path);
            let (dense_rate, dense_per_test, _) = pass_rate(&mut shell, &shape, &[0.0; 4]);
            println!(
                "| {} | {split:?} | {build_ms:.1} | {depth} | {nodes} | {rate:.1} | {per_test:.2} | {hits} | {dense_rate:.1} | {dense_per_test:.1} |",
                tris.len()
            );
        }
    }
}

/// `n` small fragments whose centroids lie on the rock's surface, shifted by up to one
/// step of its motion (the rock at the origin): every test walks down to leaves, the
/// walk's worst case.
fn shell(rock: &[[Vec3; 3]], n: usize) -> exploder_sim::Fragments {
    let mut s = 0x5eed_u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 40) as f32) / (1u64 << 24) as f32
    };
    let tris: Vec<[Vec3; 3]> = (0..n)
        .map(|_| {
            let t = rock[(rnd() * rock.len() as f32) as usize % rock.len()];
            let (u, w) = (rnd(), rnd());
            let (u, w) = if u + w > 1.0 {
                (1.0 - u, 1.0 - w)
            } else {
                (u, w)
            };
            let p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * w;
            let c = p + Vec3::new(6.0 * H * (rnd() * 2.0 - 1.0), 0.0, 0.0);
            let e = 0.002;
            [
                c + Vec3::new(-e, -e, 0.0),
                c + Vec3::new(e, -e, 0.0),
                c + Vec3::new(0.0, 2.0 * e, 0.0),
            ]
        })
        .collect();
    exploder_sim::Fragments::from_triangles(&tris)
}

/// The pass with the rock centred at each `x` of `path` (fresh hit flags each time, so
/// every fragment is tested): million tests per second, nodes per
/// test, and hits per pass.
fn pass_rate(
    frags: &mut exploder_sim::Fragments,
    shape: &Arc<ColliderShape>,
    path: &[f32],
) -> (f64, f64, u64) {
    let (mut secs, mut tests, mut nodes, mut hits) = (0.0, 0u64, 0u64, 0u64);
    for &x in path {
        let collider = Collider {
            shape: shape.clone(),
            position: Vec3::new(x, 0.0, 0.05),
            velocity: Vec3::new(6.0, 0.0, 0.0),
            start: 0.0,
            k: 2.0,
            duration: 0.2,
            abc: [20.0, 0.0, 0.2],
            expansion: 1.0,
        };
        // The fastest of three runs: the machine may be shared.
        let mut best = f64::INFINITY;
        let mut c = Default::default();
        for _ in 0..3 {
            let mut state = ColliderState::new(collider.clone(), frags.len());
            let saved = frags.state.clone();
            let mut bombs = Vec::new();
            let t0 = Instant::now();
            c = collider_contact(frags, &mut state, &StageTimes::of_step(0, H), &mut bombs);
            best = best.min(t0.elapsed().as_secs_f64());
            frags.state.copy_from_slice(&saved);
        }
        secs += best;
        tests += c.tests;
        nodes += c.nodes;
        hits += c.hits;
    }
    (
        tests as f64 / secs / 1e6,
        nodes as f64 / tests as f64,
        hits / path.len() as u64,
    )
}
