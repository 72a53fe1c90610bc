//! Paper mode stays bit for bit what it was before the docs/model.md §5 extensions existed: the
//! shipped paper-mode scenes, run on the CPU reference, hash to the values recorded from
//! the code before rigid fragments were added (main at 707b05f, 2026-12-18, whose §2–4 step
//! code is fd30c7e's). If a change alters these on purpose, say why in its commit.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use exploder_sim::{LoadedScene, Simulation};

/// FNV-1a, 64 bits: enough to tell any changed bit, no dependency.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Fragment state, hit flags and every bomb, as bytes.
fn state_hash(sim: &Simulation) -> u64 {
    let mut out = bytemuck::cast_slice(&sim.fragments.state).to_vec();
    out.extend_from_slice(&sim.fragments.hit);
    out.extend_from_slice(bytemuck::cast_slice(sim.bombs()));
    fnv1a(&out)
}

fn hashes(scene: &str, seconds: &[f32]) -> Vec<u64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(scene);
    let loaded = LoadedScene::load(&path).unwrap();
    assert!(
        loaded.scene.physics().is_paper(),
        "{scene} is a paper-mode scene"
    );
    let mut sim = loaded.build().unwrap().simulation;
    seconds
        .iter()
        .map(|&t| {
            sim.run_steps(loaded.scene.steps_until(t) - sim.steps());
            state_hash(&sim)
        })
        .collect()
}

#[test]
fn paper_mode_scenes_are_bit_for_bit_as_before_rigid_fragments() {
    let got = [
        ("two_bombs.toml", hashes("two_bombs.toml", &[0.5, 1.5])),
        (
            "ball_collision.toml",
            hashes("ball_collision.toml", &[0.5, 1.5]),
        ),
    ];
    let want: [(&str, [u64; 2]); 2] = [
        (
            "two_bombs.toml",
            [0x8611_cd33_a389_083f, 0x363c_bf09_be06_7f19],
        ),
        (
            "ball_collision.toml",
            [0xb53c_b3b0_ad06_f8cb, 0x6a4c_cda0_e815_062b],
        ),
    ];
    for ((name, got), (_, want)) in got.iter().zip(want) {
        assert_eq!(
            got.as_slice(),
            want.as_slice(),
            "{name}: state hashes at 0.5 s and 1.5 s"
        );
    }
}
