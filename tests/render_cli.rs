//! `exploder render` end to end: frames and GIF written, file safety (no overwrite
//! without `--overwrite`, checked before rendering; no partial file after a failure;
//! nothing else in the folder touched) and clear errors for bad arguments.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Output;

use exploder_render::output::read_png;
use exploder_tests::cli::{run_in_root, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

fn scene() -> String {
    repo_root()
        .join("assets/scenes/two_bombs.toml")
        .display()
        .to_string()
}

/// `render` of two_bombs, small and short, into `dir`, plus `extra` arguments.
fn render(dir: &Path, frames: u32, extra: &[&str]) -> Output {
    let dir = dir.display().to_string();
    let frames = frames.to_string();
    let mut args = vec![
        "render",
        scene_str(),
        "-o",
        &dir,
        "--frames",
        &frames,
        "--size",
        "64x48",
        "--engine",
        "cpu",
    ];
    args.extend_from_slice(extra);
    exploder(&args)
}

fn scene_str() -> &'static str {
    static S: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    S.get_or_init(scene)
}

fn frame(dir: &Path, k: u32) -> PathBuf {
    dir.join(format!("frame_{k:05}.png"))
}

#[test]
fn render_writes_numbered_frames_and_a_gif() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let gif = tmp.path().join("anim.gif");
    let o = render(
        tmp.path(),
        3,
        &["--gif", &gif.display().to_string(), "--profile"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        listing(tmp.path()),
        [
            "anim.gif",
            "frame_00000.png",
            "frame_00001.png",
            "frame_00002.png"
        ]
    );
    for k in 0..3 {
        let img = read_png(&frame(tmp.path(), k)).unwrap();
        assert_eq!((img.width, img.height), (64, 48));
    }
    let head = std::fs::read(&gif).unwrap();
    assert!(head.starts_with(b"GIF89a"), "not a GIF");
    let out = String::from_utf8_lossy(&o.stdout);
    for key in [
        "rendered    3 frames of 64×48 (",
        "adapter",
        "frames/s",
        "simulate",
        "readback",
        "encode",
    ] {
        assert!(out.contains(key), "summary lacks {key:?}:\n{}", text(&o));
    }
}

#[test]
fn the_gpu_engine_renders_too() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().display().to_string();
    let o = exploder(&[
        "render",
        scene_str(),
        "-o",
        &dir,
        "--duration",
        "0.05",
        "--fps",
        "20",
        "--size",
        "32x24",
        "--engine",
        "gpu",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(listing(tmp.path()), ["frame_00000.png", "frame_00001.png"]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("engine      gpu"),
        "{}",
        text(&o)
    );
}

#[test]
fn existing_frames_are_kept_without_overwrite_and_replaced_with_it() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(frame(tmp.path(), 1), b"precious").unwrap();
    std::fs::write(tmp.path().join("notes.txt"), b"mine").unwrap();
    let o = render(tmp.path(), 3, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("frame_00001.png") && err.contains("--overwrite"),
        "{}",
        text(&o)
    );
    // Refused before rendering anything.
    assert_eq!(listing(tmp.path()), ["frame_00001.png", "notes.txt"]);
    assert_eq!(std::fs::read(frame(tmp.path(), 1)).unwrap(), b"precious");

    let o = render(tmp.path(), 3, &["--overwrite"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        listing(tmp.path()),
        [
            "frame_00000.png",
            "frame_00001.png",
            "frame_00002.png",
            "notes.txt"
        ]
    );
    assert_eq!(read_png(&frame(tmp.path(), 1)).unwrap().width, 64);
    assert_eq!(
        std::fs::read(tmp.path().join("notes.txt")).unwrap(),
        b"mine"
    );
}

#[test]
fn an_existing_gif_is_kept_without_overwrite() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let gif = tmp.path().join("a.gif");
    std::fs::write(&gif, b"old").unwrap();
    let o = render(tmp.path(), 2, &["--gif", &gif.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(listing(tmp.path()), ["a.gif"]);
}

#[test]
fn a_failed_run_leaves_no_partial_file() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // A folder where frame 2 should go: writing it fails mid-run, even with --overwrite.
    std::fs::create_dir(frame(tmp.path(), 2)).unwrap();
    let gif = tmp.path().join("a.gif");
    let o = render(
        tmp.path(),
        4,
        &["--overwrite", "--gif", &gif.display().to_string()],
    );
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("frame_00002.png"),
        "{}",
        text(&o)
    );
    for name in listing(tmp.path()) {
        assert!(
            !name.starts_with('.'),
            "temporary file left behind: {name}\n{}",
            text(&o)
        );
        assert_ne!(name, "a.gif", "a GIF of a failed run was left behind");
        let p = tmp.path().join(&name);
        if p.is_file() {
            // Whatever frame is there is complete.
            assert_eq!(read_png(&p).unwrap().width, 64, "{name}");
        }
    }
}

#[test]
fn bad_arguments_are_user_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().display().to_string();
    let o = exploder(&["render", scene_str(), "-o", &dir, "--size", "0x10"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--size"),
        "{}",
        text(&o)
    );
    let o = exploder(&["render", scene_str(), "-o", &dir, "--frames", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = exploder(&["render", "no/such/scene.toml", "-o", &dir]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).starts_with("error: no/such/scene.toml"),
        "{}",
        text(&o)
    );
    assert!(listing(tmp.path()).is_empty());
}
