//! Time of docs/model.md §7's adaptive planning and of subdividing by its plan: a
//! latitude-longitude sphere of about 100k triangles, two bombs, a budget of 1M
//! fragments (`cargo run --release -p exploder-sim --example adaptive_plan -- [BUDGET]`).
//! Prints the best of five runs.

use std::time::Instant;

use exploder_sim::subdivide::{AdaptiveParams, plan_adaptive, subdivide};
use exploder_sim::{Bomb, Mesh};
use glam::Vec3;

/// The unit sphere cut into `rings × segments` quads, two triangles each.
fn sphere(rings: u32, segments: u32) -> Mesh {
    let mut positions = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    let mut triangles = Vec::new();
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * row + s, r * row + s + 1);
            let (c, d) = (a + row, b + row);
            // The pole rows' zero-area halves are left out, as loading drops them.
            if r > 0 {
                triangles.push([a, b, c]);
            }
            if r + 1 < rings {
                triangles.push([b, d, c]);
            }
        }
    }
    Mesh {
        positions,
        triangles,
        ..Mesh::default()
    }
}

fn bomb(origin: [f32; 3]) -> Bomb {
    Bomb {
        origin,
        start: 0.0,
        duration: 0.4,
        a: 0.12,
        b: 0.0,
        c: 0.04,
        expansion: 3.0,
    }
}

fn main() {
    let budget: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mesh = sphere(225, 224);
    let bombs = [bomb([0.55, 0.1, -0.1]), bomb([-0.45, -0.1, 0.2])];
    let params = AdaptiveParams {
        max_fragments: budget,
        max_subdivision: 64,
        exponent: 1.0,
    };
    let (mut plan_s, mut cut_s, mut fragments) = (f64::MAX, f64::MAX, 0);
    for _ in 0..5 {
        let t = Instant::now();
        let planned = plan_adaptive(&mesh, &bombs, &params);
        let planned_at = t.elapsed().as_secs_f64();
        let frags = subdivide(&mesh, &planned.plan);
        let total = t.elapsed().as_secs_f64();
        plan_s = plan_s.min(planned_at);
        cut_s = cut_s.min(total - planned_at);
        fragments = frags.len();
    }
    println!(
        "{} triangles → {fragments} fragments (budget {budget}): planning {:.1} ms, subdividing {:.1} ms, together {:.1} ms",
        mesh.triangles.len(),
        plan_s * 1e3,
        cut_s * 1e3,
        (plan_s + cut_s) * 1e3
    );
}
