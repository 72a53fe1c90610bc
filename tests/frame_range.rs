//! `render --start-frame A --end-frame B`: chunks of a run are byte for byte the
//! frames of one whole run (the simulation runs from t = 0 through the frames before
//! the chunk without drawing them), on both engines; `--resume` works within a chunk;
//! a GIF of a chunk and ranges outside the run are refused.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;
use std::process::Output;

use exploder_tests::cli::{run_in_root, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// Renders frames `a..=b` of a 20-frame run of the rigid debris into `dir`.
fn render(dir: &Path, engine: &str, a: u32, b: u32, extra: &[&str]) -> Output {
    let scene = repo_root().join("assets/scenes/debris.toml");
    let (scene, dir) = (scene.display().to_string(), dir.display().to_string());
    let (a, b) = (a.to_string(), b.to_string());
    let mut args = vec![
        "render",
        &scene,
        "-o",
        &dir,
        "--frames",
        "20",
        "--start-frame",
        &a,
        "--end-frame",
        &b,
        "--size",
        "64x48",
        "--engine",
        engine,
    ];
    args.extend_from_slice(extra);
    exploder(&args)
}

fn rendered(dir: &Path, engine: &str, a: u32, b: u32) {
    let o = render(dir, engine, a, b, &[]);
    assert!(o.status.success(), "{}", text(&o));
}

fn frame_names(range: std::ops::RangeInclusive<u32>) -> Vec<String> {
    range.map(|k| format!("frame_{k:05}.png")).collect()
}

fn chunks_are_the_whole_run(engine: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, a, b) = (
        tmp.path().join("whole"),
        tmp.path().join("a"),
        tmp.path().join("b"),
    );
    rendered(&whole, engine, 0, 19);
    rendered(&a, engine, 0, 9);
    rendered(&b, engine, 10, 19);
    assert_eq!(listing(&a), frame_names(0..=9));
    assert_eq!(listing(&b), frame_names(10..=19));
    for name in frame_names(0..=19) {
        let chunk = if a.join(&name).exists() { &a } else { &b };
        assert!(
            std::fs::read(whole.join(&name)).unwrap() == std::fs::read(chunk.join(&name)).unwrap(),
            "{engine}: {name} of the chunk differs from the whole run's"
        );
    }
    // A resumed chunk renders only what is missing, and the same bytes.
    let f15 = b.join("frame_00015.png");
    std::fs::remove_file(&f15).unwrap();
    let o = render(&b, engine, 10, 19, &["--resume"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(9 complete frames kept)"),
        "{}",
        text(&o)
    );
    assert_eq!(
        std::fs::read(&f15).unwrap(),
        std::fs::read(whole.join("frame_00015.png")).unwrap()
    );
}

#[test]
fn chunks_of_frames_are_the_whole_runs_frames_on_the_cpu_engine() {
    let Some(_gpu) = gpu() else { return };
    chunks_are_the_whole_run("cpu");
}

#[test]
fn chunks_of_frames_are_the_whole_runs_frames_on_the_gpu_engine() {
    let Some(_gpu) = gpu() else { return };
    chunks_are_the_whole_run("gpu");
}

#[test]
fn bad_ranges_and_a_gif_of_a_chunk_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let gif = tmp.path().join("x.gif").display().to_string();
    let cases: [(u32, u32, &[&str], &str); 3] = [
        (0, 20, &[], "--end-frame: the run has frames 0 to 19"),
        (9, 8, &[], "--start-frame: must be at most the end frame 8"),
        (0, 9, &["--gif", &gif], "--gif: a GIF needs the whole run"),
    ];
    for (a, b, extra, needle) in cases {
        let o = render(tmp.path(), "cpu", a, b, extra);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(needle),
            "{}",
            text(&o)
        );
    }
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
}
