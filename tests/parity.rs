//! CPU/GPU parity: the GPU simulation must follow the CPU reference to float rounding.
//!
//! 52 seeded random scenes (small meshes built in code, 1–8 bombs with random timing
//! and parameters including `p = +inf`, a ball in half of them) and the two shipped
//! scenes are run for one simulated second on both; every vertex must be within
//! 1e-4 × the mesh's bounding radius, the hit flags equal, and the spawned bombs the
//! same (count, start, origin within the tolerance). On a difference both states are
//! written as OBJ under `target/parity-failures/`.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_sim::LoadedScene;
use exploder_tests::gpu::{check_parity, gpu, repo_root};
use exploder_tests::random_scene::random_scene;

const REL_TOL: f32 = 1e-4;

#[test]
fn random_scenes_match_cpu() {
    let Some(ctx) = gpu() else { return };
    let mut failures = Vec::new();
    let mut worst = 0.0f32;
    let mut spawned = 0;
    for seed in 0..52u64 {
        let (sim, steps) = random_scene(seed);
        match check_parity(&ctx, &format!("random-{seed}"), &sim, steps, REL_TOL) {
            Ok(p) => {
                worst = worst.max(p.worst_relative_error);
                spawned += p.spawned;
            }
            Err(e) => failures.push(e),
        }
    }
    eprintln!(
        "52 random scenes: worst relative vertex error {worst:e}; {spawned} bombs spawned by balls"
    );
    assert!(
        spawned > 50,
        "the ball scenes should exercise contacts (only {spawned} bombs spawned)"
    );
    assert!(
        failures.is_empty(),
        "{} of 52 scenes differ:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

fn shipped(name: &str) {
    let Some(ctx) = gpu() else { return };
    let path = repo_root().join("assets/scenes").join(name);
    let loaded = LoadedScene::load(&path).unwrap();
    let steps = loaded.scene.steps_until(1.0);
    let sim = loaded.build().unwrap().simulation;
    let case = name.trim_end_matches(".toml");
    let p = check_parity(&ctx, case, &sim, steps, REL_TOL).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{name}: worst relative vertex error {:e}, {} bombs spawned",
        p.worst_relative_error, p.spawned
    );
}

#[test]
fn two_bombs_scene_matches_cpu() {
    shipped("two_bombs.toml");
}

#[test]
fn two_bombs_adaptive_scene_matches_cpu() {
    shipped("two_bombs_adaptive.toml");
}

#[test]
fn ball_collision_scene_matches_cpu() {
    shipped("ball_collision.toml");
}
