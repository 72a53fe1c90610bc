//! Large scenes: a scene larger than one (forced small) storage binding is split into
//! chunks of whole blocks, with dispatches split over two dimensions, and gives the same
//! result as an unchunked run, bit for bit (and the CPU's to rounding). Also: a bounded
//! spawned-bomb buffer reports its overflow instead of dropping bombs.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::{GpuContext, GpuError, GpuOptions, GpuSimulation};
use exploder_sim::fragments::Fragments;
use exploder_sim::subdivide::subdivide_triangle;
use exploder_sim::{Ball, Bomb, Simulation};
use exploder_tests::gpu::{bounding_radius, compare, gpu};
use glam::Vec3;

/// A slightly wavy 20 × 20 grid in the y = 0 plane at level 2: 3200 fragments, 400
/// blocks. A ball drops through it and two bombs go off.
fn big_scene() -> Simulation {
    let n = 20;
    let p = |a: u32, b: u32| {
        let (x, z) = (
            a as f32 / n as f32 * 2.0 - 1.0,
            b as f32 / n as f32 * 2.0 - 1.0,
        );
        Vec3::new(x, 0.05 * (3.0 * x).sin() * (2.0 * z).cos(), z)
    };
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            subdivide_triangle(&[a, b, c], 2, |t| tris.push(t));
            subdivide_triangle(&[a, c, d], 2, |t| tris.push(t));
        }
    }
    let bombs = vec![
        Bomb {
            origin: [0.5, -0.3, 0.2],
            start: 0.1,
            duration: 0.4,
            a: 1.0,
            b: 0.1,
            c: 0.05,
            expansion: 20.0,
        },
        Bomb {
            origin: [-0.4, 0.2, -0.5],
            start: 0.3,
            duration: 0.3,
            a: 0.5,
            b: 0.0,
            c: 0.1,
            expansion: f32::INFINITY,
        },
    ];
    let ball = Ball {
        position: Vec3::new(0.13, 2.0, -0.07),
        velocity: Vec3::new(0.3, -6.0, 0.2),
        radius: 0.3,
        start: 0.0,
        k: 2.0,
        duration: 0.3,
        abc: [4.0, 0.0, 1.0],
        expansion: 30.0,
    };
    Simulation::new(
        Fragments::from_triangles(&tris),
        bombs,
        Some(ball),
        1.0 / 120.0,
    )
}

#[test]
fn chunked_run_equals_unchunked_run() {
    let Some(ctx) = gpu() else { return };
    let sim = big_scene();
    let steps = 96;
    let mut whole = GpuSimulation::new(&ctx, &sim).unwrap();
    assert_eq!(whole.chunks().len(), 1);
    // 60 blocks per chunk: 7 chunks, the last one short; at most 3 workgroups per
    // dimension, so every dispatch is 2D with surplus workgroups.
    let opts = GpuOptions {
        max_binding_bytes: Some(60 * 288),
        max_workgroups_per_dimension: Some(3),
        ..GpuOptions::default()
    };
    let mut chunked = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
    let chunks = chunked.chunks();
    assert_eq!(chunks.len(), 7);
    assert_eq!(
        chunks.iter().map(|c| c.fragments).sum::<u32>() as usize,
        sim.fragments.len()
    );
    assert!(
        chunks
            .windows(2)
            .all(|w| w[1].first_fragment == w[0].first_fragment + 8 * w[0].blocks)
    );
    // The chunks made are the ones the limits planned.
    let planned: Vec<(u64, u64)> = chunks
        .iter()
        .map(|c| (u64::from(c.first_fragment / 8), u64::from(c.blocks)))
        .collect();
    assert_eq!(chunked.limits().chunks, planned);
    assert_eq!(chunked.limits().max_dim, 3);

    whole.run_steps(steps).unwrap();
    chunked.run_steps(steps).unwrap();
    let (ws, wb) = whole.download().unwrap();
    let (cs, cb) = chunked.download().unwrap();
    eprintln!("{} bombs spawned", wb.len());
    assert!(
        wb.len() > 20,
        "the ball should spawn bombs in several chunks, got {}",
        wb.len()
    );
    assert_eq!(
        whole.download_hit().unwrap(),
        chunked.download_hit().unwrap()
    );
    assert_eq!(wb, cb, "spawned bombs, in order");
    assert_eq!(ws, cs, "fragment state");

    // read_state gives the CPU simulation the same progress.
    let mut back = sim.clone();
    chunked.read_state(&mut back).unwrap();
    assert_eq!(back.steps(), steps);
    assert_eq!(back.fragments.state, cs);
    assert_eq!(back.spawned_bombs(), &cb[..]);

    wide_chunks_run_in_2d(&ctx, &sim, steps);

    // And both follow the CPU.
    let mut cpu = sim.clone();
    cpu.run_steps(steps);
    let tol = 1e-4 * bounding_radius(&sim.fragments);
    let hit = chunked.download_hit().unwrap();
    if let Some(m) = compare(&cpu, &cs, &hit, &cb, tol) {
        panic!("chunked GPU run differs from the CPU:\n{}", m.report);
    }
}

#[test]
fn bounded_spawn_capacity_is_an_error_not_a_loss() {
    let Some(ctx) = gpu() else { return };
    let sim = big_scene();
    let opts = GpuOptions {
        max_spawned_bombs: Some(5),
        ..GpuOptions::default()
    };
    let mut g = GpuSimulation::with_options(&ctx, &sim, opts).unwrap();
    assert_eq!(g.bomb_capacity(), 2 + 5);
    match g.run_steps(96) {
        Err(GpuError::SpawnCapacity { needed, max }) => {
            assert_eq!(max, 7);
            assert!(needed > max, "needed {needed}");
        }
        other => panic!("expected SpawnCapacity, got {other:?}"),
    }
    assert!(matches!(
        g.spawned_bomb_count(),
        Err(GpuError::SpawnCapacity { .. })
    ));
}

/// 100-block chunks: `rk4_window` (one thread per four lanes) needs 4 workgroups per
/// chunk, so it too runs 2D with surplus workgroups: planned on the GPU (the ball
/// is on from t = 0) and, without the ball, planned on the host.
fn wide_chunks_run_in_2d(ctx: &GpuContext, sim: &Simulation, steps: u64) {
    let no_ball = Simulation::new(
        sim.fragments.clone(),
        sim.bombs().to_vec(),
        None,
        sim.step_size(),
    );
    for scene in [sim, &no_ball] {
        let opts = GpuOptions {
            max_binding_bytes: Some(100 * 288),
            max_workgroups_per_dimension: Some(3),
            ..GpuOptions::default()
        };
        let mut wide = GpuSimulation::with_options(ctx, scene, opts).unwrap();
        assert!(wide.chunks().iter().any(|c| c.blocks == 100));
        let mut one = GpuSimulation::new(ctx, scene).unwrap();
        wide.run_steps(steps).unwrap();
        one.run_steps(steps).unwrap();
        assert!(wide.download().unwrap() == one.download().unwrap());
    }
}
