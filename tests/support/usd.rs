//! The USD export tests' fixtures: the grid scene exported as a text or crate layer, the
//! simulation's points at the checked frames (`simulate --until t --dump-obj`), and the
//! real readers run on a layer: Pixar's `usd-core` (the Python named by
//! `EXPLODER_USD_PYTHON`) and Blender 5.0 (`EXPLODER_BPY_PYTHON`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::cli::{run_in_root, stdout, text};
use crate::gpu::in_ci;
use crate::point_cache::{FRAGMENTS, grid_scene, obj_vertices};

/// The grid scene's frame rate.
pub const FPS: f32 = 60.0;
/// Frames exported.
pub const FRAMES: u64 = 12;
/// The frames whose points every reader compares with the simulation.
pub const CHECKED: [u64; 3] = [0, FRAMES / 2, FRAMES - 1];

/// Runs the e2e binary `bin` with `args` in the repository root.
pub fn exploder(bin: &str, args: &[&str]) -> Output {
    run_in_root(bin, args)
}

/// Exports `scene` to `out` (frames 0..FRAMES on the CPU engine, plus `extra`),
/// asserting success and the format's name in the report.
pub fn export(bin: &str, scene: &str, out: &Path, extra: &[&str]) {
    let frames = FRAMES.to_string();
    let out_s = out.display().to_string();
    let mut args = vec![
        "export", scene, "-o", &out_s, "--engine", "cpu", "--frames", &frames,
    ];
    args.extend_from_slice(extra);
    let o = exploder(bin, &args);
    assert!(o.status.success(), "{}", text(&o));
    let binary = out.extension().is_some_and(|e| e != "usda");
    let name = if binary { "(USDC)" } else { "(USDA)" };
    assert!(stdout(&o).contains(name), "{}", text(&o));
}

/// Writes the grid scene into `dir` and exports it to `dir/out/grid.EXT`; returns the
/// layer's path and the scene.
pub fn export_grid(bin: &str, dir: &Path, ext: &str) -> (PathBuf, String) {
    let scene = grid_scene(dir);
    let layer = dir.join(format!("out/grid.{ext}"));
    export(bin, &scene, &layer, &[]);
    (layer, scene)
}

/// The simulation's points of `scene` at [`CHECKED`], dumped into `dir`.
pub fn simulated(bin: &str, dir: &Path, scene: &str) -> BTreeMap<u64, Vec<[f32; 3]>> {
    let mut want = BTreeMap::new();
    for k in CHECKED {
        let path = dir.join(format!("dump-{k}.obj"));
        let t = (k as f32 / FPS).to_string();
        let p = path.display().to_string();
        let args = [
            "simulate",
            scene,
            "--engine",
            "cpu",
            "--until",
            &t,
            "--dump-obj",
            &p,
        ];
        let o = exploder(bin, &args);
        assert!(o.status.success(), "{}", text(&o));
        want.insert(k, obj_vertices(&path));
    }
    want
}

/// The f32 bit patterns of `points`.
pub fn bits(points: &[[f32; 3]]) -> Vec<u32> {
    points.iter().flatten().map(|c| c.to_bits()).collect()
}

/// The Python named by `var`, or None (skip) outside CI.
pub fn reader(var: &str) -> Option<String> {
    match std::env::var(var) {
        Ok(v) if !v.is_empty() => Some(v),
        _ if in_ci() => panic!("CI=true and {var} is not set: .ci/run sets it"),
        _ => {
            eprintln!("SKIPPED: set {var} to read the USD export with it");
            None
        }
    }
}

/// Writes what a reader must find to `dir/want.json`: the frame range, fps, point count
/// and the checked frames' points as f32 bit patterns.
pub fn want_json(dir: &Path, want: &BTreeMap<u64, Vec<[f32; 3]>>) -> PathBuf {
    let frames: serde_json::Map<String, serde_json::Value> = want
        .iter()
        .map(|(k, p)| (k.to_string(), serde_json::json!(bits(p))))
        .collect();
    let json = serde_json::json!({
        "start": 0, "end": FRAMES - 1, "fps": FPS, "points": 3 * FRAGMENTS, "frames": frames,
    });
    let path = dir.join("want.json");
    std::fs::write(&path, json.to_string()).expect("want.json is written");
    path
}

/// Runs `python -c script args…`, which must print `ok`.
pub fn run_reader(python: &str, script: &str, args: &[&Path]) {
    let o = Command::new(python)
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .expect("the reader's Python starts");
    assert!(o.status.success(), "{}", text(&o));
    assert!(stdout(&o).lines().any(|l| l == "ok"), "{}", text(&o));
}
