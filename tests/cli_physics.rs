//! `exploder` end to end with the rigid-fragment tables (docs/model.md §5): clear errors
//! for every bad value, what `info` shows of them, and the spin cap's count in
//! `simulate --json`.
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Output;

use exploder_tests::cli::{assert_user_error, run_in_root, stderr, stdout, success_json};
use exploder_tests::gpu::repo_root;

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// Runs `exploder args` (which must succeed) and parses its one-line JSON output.
fn json(args: &[&str]) -> serde_json::Value {
    success_json(&exploder(args))
}

/// The shipped debris scene spins slivers past the default cap of 50 rad/s while the
/// bombs push: `capped_spin_steps` says how often the cap shaped it.
#[test]
fn simulate_json_counts_the_capped_spin_steps() {
    let v = json(&[
        "simulate",
        "assets/scenes/debris.toml",
        "--until",
        "0.6",
        "--engine",
        "cpu",
        "--json",
    ]);
    let capped = v["capped_spin_steps"].as_u64().unwrap();
    assert!(capped > 100, "{v}");
    // At most a step's end and a ground impulse per fragment and step.
    assert!(capped < 2 * 3674 * 144, "{v}");
}

/// A scene with a valid mesh line and `tables` (the §5 tables, one value bad).
fn rigid_scene(tables: &str) -> String {
    format!("[mesh]\npath = \"x.obj\"\n{tables}")
}

/// The §5 tables with every key set.
const RIGID_TABLES: &str = "[physics]
rotation = true
mass = \"area\"
gravity = [0.0, -9.81, 0.0]
drag = 0.1
angular_drag = 0.2
max_angular_speed = 30.0

[ground]
height = -1.0
restitution = 0.3
friction = 0.5
";

/// One bad value of each kind (out of range, NaN, infinite, bad word, unknown key) and what
/// its error must name. The library's tests (crates/sim/tests/scene.rs) check every bad
/// value; these check that the command line reports them as user errors.
const BAD_RIGID: &[(&str, &str, &str)] = &[
    (
        "restitution = 0.3",
        "restitution = 1.5",
        "ground.restitution",
    ),
    ("height = -1.0", "height = nan", "ground.height"),
    (
        "gravity = [0.0, -9.81, 0.0]",
        "gravity = [inf, 0.0, 0.0]",
        "physics.gravity",
    ),
    (
        "max_angular_speed = 30.0",
        "max_angular_speed = 0.0",
        "physics.max_angular_speed",
    ),
    (
        "mass = \"area\"",
        "mass = \"heavy\"",
        "expected `uniform` or `area`",
    ),
    ("friction = 0.5", "friction = 0.5\nbounce = 0.2", "bounce"),
];

#[test]
fn every_bad_physics_or_ground_value_gives_a_clear_error_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (from, to, what)) in BAD_RIGID.iter().enumerate() {
        assert!(RIGID_TABLES.contains(from), "{from}");
        let path = dir.path().join(format!("bad_rigid_{i}.toml"));
        std::fs::write(&path, rigid_scene(&RIGID_TABLES.replacen(from, to, 1))).unwrap();
        let file = path.to_str().unwrap();
        for sub in ["simulate", "info"] {
            let o = exploder(&[sub, file]);
            assert_user_error(&o, file, what);
        }
    }
}

#[test]
fn info_shows_physics_ground_and_memory_per_fragment() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo_root().join("assets/bunny.obj"),
        dir.path().join("bunny.obj"),
    )
    .unwrap();
    let path = dir.path().join("rigid.toml");
    std::fs::write(
        &path,
        format!("[mesh]\npath = \"bunny.obj\"\n{RIGID_TABLES}"),
    )
    .unwrap();
    let o = exploder(&["info", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("physics      rotation, mass ∝ area"), "{out}");
    assert!(out.contains("gravity [0.0, -9.81, 0.0]"), "{out}");
    assert!(
        out.contains("ground       y = -1, restitution 0.3, friction 0.5"),
        "{out}"
    );
    assert!(
        out.contains(
            "spin cap     30.0 rad/s (max_angular_speed 30 rad/s; a quarter turn per step 188.5 rad/s)"
        ),
        "{out}"
    );
    // The spin block's eighth row, the cap count, is 4 bytes per rotating fragment.
    assert!(
        out.contains("memory       120.1 bytes per fragment"),
        "{out}"
    );
    assert!(
        out.contains("gpu memory   121.0 bytes per fragment"),
        "{out}"
    );
    let o = exploder(&["info", "assets/scenes/two_bombs.toml"]);
    let out = stdout(&o);
    assert!(out.contains("physics      paper mode"), "{out}");
    assert!(out.contains("ground       none"), "{out}");
    assert!(
        out.contains("memory       60.1 bytes per fragment"),
        "{out}"
    );
    assert!(
        out.contains("gpu memory   61.0 bytes per fragment, 3.4 MiB"),
        "{out}"
    );
    // A ball scene's culled steps hold a spatially ordered copy: 60.125 + 68.125 bytes.
    let o = exploder(&["info", "assets/scenes/ball_collision.toml"]);
    let out = stdout(&o);
    assert!(
        out.contains("memory       128.2 bytes per fragment"),
        "{out}"
    );
    // On the GPU: 61 + 40 for the spawned-bomb slot and spawn strength, and the grid.
    assert!(
        out.contains("gpu memory   705.0 bytes per fragment (604.0 of them the reach grid)"),
        "{out}"
    );
}
