//! The CPU reference gives bit-for-bit the same state for any number of threads, on every
//! shipped scene: work is split by blocks, never by thread, and spawned bombs are appended
//! in fragment order.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use exploder_sim::{Bomb, LoadedScene, Simulation};

/// Simulated time per scene: long enough for both shipped scenes' bombs to go off and the
/// ball to spawn bombs.
const SECONDS: f32 = 1.0;

/// The bytes of the whole simulation state: fragment state, hit flags, every bomb.
fn state_bytes(sim: &Simulation) -> Vec<u8> {
    let mut out = bytemuck::cast_slice(&sim.fragments.state).to_vec();
    out.extend_from_slice(&sim.fragments.hit);
    for b in sim.bombs() {
        let Bomb {
            origin,
            start,
            duration,
            a,
            b,
            c,
            expansion,
        } = *b;
        for x in origin
            .into_iter()
            .chain([start, duration, a, b, c, expansion])
        {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

fn run_with_threads(loaded: &LoadedScene, threads: usize) -> (Vec<u8>, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = loaded.build().unwrap().simulation;
        sim.run_steps(loaded.scene.steps_until(SECONDS));
        (state_bytes(&sim), sim.spawned_bombs().len())
    })
}

#[test]
fn every_shipped_scene_is_bit_for_bit_the_same_on_1_2_and_3_threads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 2, "{scenes:?}");
    let mut spawned_somewhere = false;
    for path in &scenes {
        let loaded = LoadedScene::load(path).unwrap();
        let (one, spawned) = run_with_threads(&loaded, 1);
        spawned_somewhere |= spawned > 0;
        for threads in [2, 3] {
            let (many, n) = run_with_threads(&loaded, threads);
            assert_eq!(
                n,
                spawned,
                "{}: spawned bombs on {threads} threads",
                path.display()
            );
            assert!(
                one == many,
                "{}: {threads} threads differ from 1 at byte {:?}",
                path.display(),
                one.iter().zip(&many).position(|(a, b)| a != b)
            );
        }
    }
    assert!(
        spawned_somewhere,
        "no scene spawned bombs, so contact order went untested"
    );
}
