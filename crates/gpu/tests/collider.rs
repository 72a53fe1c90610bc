//! The collider BVH walk of shaders/shared/collider.wesl on the GPU (through
//! `collider_probe`) against the CPU's brute force and walk (docs/model.md §8): the same
//! entries on random segments, a third aimed at a vertex or an edge midpoint, and the
//! same nodes visited.
#![allow(missing_docs)]

use exploder_gpu::collider::probe_collider_walk;
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_sim::collider::bvh::{Bvh, DEFAULT_SPLIT, MAX_DEPTH, first_entry_brute_force};
use exploder_sim::collider::shapes::{icosphere, rock_indexed};
use exploder_sim::geometry::Shear;
use glam::Vec3;

/// The device, or `None` (a skip) without an adapter outside CI.
fn ctx() -> Option<GpuContext> {
    match GpuContext::new(BackendChoice::Auto) {
        Ok(c) => Some(c),
        Err(e) if std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0") => {
            panic!("CI=true and no GPU adapter: {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

/// A small linear congruential generator (deterministic, no dependency).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    fn v(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * (2.0 * s) - Vec3::splat(s)
    }
}

/// `n` segment origins for direction `d`, aimed (back along `d`) at a vertex, an edge
/// midpoint, a face centre or anywhere near `tris`.
fn origins(tris: &[[Vec3; 3]], d: Vec3, n: usize, rng: &mut Lcg) -> Vec<Vec3> {
    (0..n)
        .map(|i| {
            let t = tris[(rng.next() * tris.len() as f32) as usize % tris.len()];
            let target = match i % 4 {
                0 => t[0],
                1 => (t[1] + t[2]) * 0.5,
                2 => (t[0] + t[1] + t[2]) / 3.0,
                _ => rng.v(1.2),
            };
            target - d * (0.2 + 0.7 * rng.next())
        })
        .collect()
}

#[test]
fn the_gpu_walk_finds_the_cpu_entries_and_visits_the_same_nodes() {
    let Some(ctx) = ctx() else { return };
    let (v, f) = rock_indexed(3, 5, 0.4);
    let rock: Vec<[Vec3; 3]> = f.iter().map(|t| t.map(|i| v[i as usize])).collect();
    let mut rng = Lcg(7);
    for (name, tris) in [("rock", rock), ("icosphere", icosphere(3, 1.0))] {
        let bvh = Bvh::build(&tris, DEFAULT_SPLIT, MAX_DEPTH).expect("the shape builds");
        let (mut hits, mut tests, mut other_triangle) = (0usize, 0usize, 0usize);
        let (mut cpu_nodes, mut gpu_nodes) = (0u64, 0u64);
        for k in 0..24 {
            // Axis-aligned directions too: their slabs have infinite `1/d`.
            let d = match k {
                0 => Vec3::new(0.0, 0.0, -2.5),
                1 => Vec3::new(1.5, 0.0, 0.0),
                2 => Vec3::new(0.0, 1.0, 1.0),
                _ => rng.v(2.0),
            };
            let sh = Shear::of(d).expect("d is not zero");
            let os = origins(&tris, d, 256, &mut rng);
            let got = probe_collider_walk(&ctx, &bvh, &sh, &os).expect("the probe runs");
            for (o, g) in os.iter().zip(&got) {
                let want = first_entry_brute_force(&tris, *o, &sh);
                let (walk, nodes) = bvh.first_entry(*o, &sh);
                assert_eq!(walk, want, "{name}: the CPU walk is the brute force");
                let found = g.entry.map(|e| e.1);
                assert_eq!(
                    found.is_some(),
                    want.is_some(),
                    "{name}: segment {o} + σ·{d}: GPU {g:?}, CPU {want:?}"
                );
                if let (Some((tri, s)), Some(w)) = (g.entry, want) {
                    // GPU division is not correctly rounded: σ within a few ulps.
                    assert!(
                        (s - w.sigma).abs() <= 1e-6 * w.sigma.max(1.0),
                        "{name}: σ {s} vs {}",
                        w.sigma
                    );
                    other_triangle += usize::from(tri != w.triangle);
                    hits += 1;
                }
                cpu_nodes += u64::from(nodes);
                gpu_nodes += u64::from(g.visited);
                tests += 1;
            }
        }
        eprintln!(
            "{name}: {tests} walks, {hits} entries, {other_triangle} on another triangle (ties); nodes CPU {cpu_nodes}, GPU {gpu_nodes}"
        );
        assert!(hits * 3 > tests, "{name}: only {hits} of {tests} enter");
        assert!(
            other_triangle * 100 <= hits,
            "{name}: {other_triangle} other triangles"
        );
        let diff = cpu_nodes.abs_diff(gpu_nodes);
        assert!(
            diff * 100 <= cpu_nodes,
            "{name}: nodes CPU {cpu_nodes}, GPU {gpu_nodes}"
        );
    }
}
