//! The GPU simulation is bit-for-bit the same run to run on one adapter: the same scene run
//! twice gives the same state, hit flags and spawned bombs, byte for byte.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::GpuSimulation;
use exploder_sim::LoadedScene;
use exploder_tests::gpu::{gpu, repo_root};

/// Simulated time: the ball of `ball_collision.toml` spawns bombs before it.
const SECONDS: f32 = 1.0;

fn run(ctx: &exploder_gpu::GpuContext, loaded: &LoadedScene) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let sim = loaded.build().unwrap().simulation;
    let mut gpu = GpuSimulation::new(ctx, &sim).unwrap();
    gpu.run_steps(loaded.scene.steps_until(SECONDS)).unwrap();
    let (state, bombs) = gpu.download().unwrap();
    let hit = gpu.download_hit().unwrap();
    let bombs: Vec<u8> = bombs
        .iter()
        .flat_map(|b| {
            b.origin
                .into_iter()
                .chain([b.start, b.duration, b.a, b.b, b.c, b.expansion])
                .flat_map(f32::to_le_bytes)
        })
        .collect();
    let state: Vec<u8> = state
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .chain(&s.u)
                .flatten()
                .flat_map(|v| v.to_le_bytes())
        })
        .collect();
    (state, hit, bombs)
}

#[test]
fn every_shipped_scene_gives_the_same_bytes_twice_on_the_gpu() {
    let Some(ctx) = gpu() else { return };
    for name in ["two_bombs.toml", "ball_collision.toml"] {
        let loaded = LoadedScene::load(&repo_root().join("assets/scenes").join(name)).unwrap();
        let first = run(&ctx, &loaded);
        let second = run(&ctx, &loaded);
        assert!(!first.0.is_empty(), "{name}: no state");
        assert!(
            first.0 == second.0,
            "{name}: fragment state differs run to run"
        );
        assert_eq!(first.1, second.1, "{name}: hit flags differ run to run");
        assert_eq!(first.2, second.2, "{name}: bombs differ run to run");
    }
}
