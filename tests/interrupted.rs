//! `exploder render` end to end when runs are cut short: SIGINT and SIGTERM mid-render
//! (exit code 130 / 143, no temporary file, every frame left decodes), `--resume`
//! finishing a stopped run to the uninterrupted run's bytes, a write that fails
//! (`error: <file>: <OS message>`, exit 1, no partial file) and the frame cap.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`). The runs are small (32×24, no MSAA, CPU engine) and the
//! signal is sent once the first frame exists, not after a fixed time.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use exploder_render::output::read_png;
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

/// Far above what any of these runs takes; only a run that ignores its signal or hangs
/// gets there.
const HANG: Duration = Duration::from_secs(120);

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_exploder-e2e")
}

fn scene() -> PathBuf {
    repo_root().join("assets/scenes/two_bombs.toml")
}

/// The arguments of a render of two_bombs into `dir`: `frames` frames of 32×24.
fn render_args(dir: &Path, frames: u64, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "render",
        &scene().display().to_string(),
        "-o",
        &dir.display().to_string(),
        "--frames",
        &frames.to_string(),
        "--size",
        "32x24",
        "--samples",
        "1",
        "--engine",
        "cpu",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn spawn(args: &[String]) -> Child {
    Command::new(bin())
        .args(args)
        .current_dir(repo_root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for `child`, killing it (and failing) if it runs into [`HANG`].
fn finish(mut child: Child, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > HANG {
            child.kill().unwrap();
            panic!("{what} did not end");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

fn run(args: &[String]) -> Output {
    finish(spawn(args), "exploder")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Waits until the first frame of `dir` exists (the frame loop is running), or the
/// child ended.
fn wait_for_first_frame(child: &mut Child, dir: &Path) {
    let start = Instant::now();
    let first = dir.join("frame_00000.png");
    while !first.exists() {
        assert!(child.try_wait().unwrap().is_none(), "ended before frame 0");
        assert!(start.elapsed() < HANG, "no frame written");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn send(child: &Child, signal: &str) {
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill {signal} failed");
}

/// A run of `frames` frames into `dir`, sent `signal` once its first frame exists.
fn render_and_signal(dir: &Path, frames: u64, signal: &str) -> Output {
    let mut child = spawn(&render_args(dir, frames, &[]));
    wait_for_first_frame(&mut child, dir);
    send(&child, signal);
    finish(child, "the signalled run")
}

/// Every entry of `dir` is a complete 32×24 frame: no temporary or partial file.
fn assert_only_whole_frames(dir: &Path, o: &Output) -> usize {
    let names = listing(dir);
    for name in &names {
        assert!(
            name.starts_with("frame_") && name.ends_with(".png") && !name.contains(".tmp"),
            "{name} left behind\n{}",
            text(o)
        );
        let img = read_png(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((img.width, img.height), (32, 24), "{name}");
    }
    names.len()
}

/// A run stopped by `signal` exits with `code`, says so, and leaves whole frames only.
fn stops_cleanly(signal: &str, name: &str, code: i32) {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // Far more frames than are written before the signal lands.
    let frames = 20_000;
    let o = render_and_signal(tmp.path(), frames, signal);
    assert_eq!(o.status.code(), Some(code), "{}", text(&o));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains(&format!("stopped by {name}: ")) && stderr.contains("--resume"),
        "{}",
        text(&o)
    );
    let written = assert_only_whole_frames(tmp.path(), &o);
    assert!((1..frames as usize).contains(&written), "{written} frames");
    assert!(
        stderr.contains(&format!(": {written} of {frames} frames written")),
        "{}",
        text(&o)
    );
}

#[test]
fn sigint_stops_a_render_cleanly_with_exit_code_130() {
    stops_cleanly("-INT", "SIGINT", 130);
}

#[test]
fn sigterm_stops_a_render_cleanly_with_exit_code_143() {
    stops_cleanly("-TERM", "SIGTERM", 143);
}

#[test]
fn resume_finishes_a_stopped_run_to_the_same_bytes() {
    let Some(_gpu) = gpu() else { return };
    // Enough frames that the signal, sent once frame 0 exists, lands before the last.
    let frames = 30;
    let whole = tempfile::tempdir().unwrap();
    let gif = |dir: &Path| dir.join("anim.gif").display().to_string();
    let o = run(&render_args(
        whole.path(),
        frames,
        &["--gif", &gif(whole.path())],
    ));
    assert!(o.status.success(), "{}", text(&o));

    let part = tempfile::tempdir().unwrap();
    let mut child = spawn(&render_args(
        part.path(),
        frames,
        &["--gif", &gif(part.path())],
    ));
    wait_for_first_frame(&mut child, part.path());
    send(&child, "-TERM");
    let o = finish(child, "the stopped run");
    assert_eq!(o.status.code(), Some(143), "{}", text(&o));
    let written = assert_only_whole_frames(part.path(), &o);
    assert!(
        written < frames as usize,
        "the GIF and some frames are missing"
    );
    // A frame cut short (as a copy interrupted by hand would leave) is rendered again.
    let first = part.path().join("frame_00000.png");
    let bytes = std::fs::read(&first).unwrap();
    std::fs::write(&first, &bytes[..bytes.len() / 2]).unwrap();

    let o = run(&render_args(
        part.path(),
        frames,
        &["--resume", "--gif", &gif(part.path())],
    ));
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(&format!(
            "rendered    {} frames",
            frames as usize - written + 1
        )),
        "{}",
        text(&o)
    );
    assert_eq!(listing(part.path()), listing(whole.path()));
    for name in listing(whole.path()) {
        assert!(
            std::fs::read(whole.path().join(&name)).unwrap()
                == std::fs::read(part.path().join(&name)).unwrap(),
            "{name} differs from the uninterrupted run's"
        );
    }
}

#[test]
fn resume_and_overwrite_cannot_be_combined() {
    let tmp = tempfile::tempdir().unwrap();
    let o = run(&render_args(tmp.path(), 2, &["--resume", "--overwrite"]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(listing(tmp.path()).is_empty());
}

#[cfg(unix)]
#[test]
fn a_failed_write_names_the_file_and_leaves_no_partial_file() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    // A file-size limit of 1 block (512 bytes in sh) under every frame's size: each
    // write fails with EFBIG, as a full disk fails with ENOSPC, and unprivileged.
    let mut args = vec![
        "-c".to_string(),
        "ulimit -f 1 && exec \"$0\" \"$@\"".to_string(),
        bin().to_string(),
    ];
    args.extend(render_args(&dir, 3, &[]));
    let o = finish(
        Command::new("sh")
            .args(&args)
            .current_dir(repo_root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
        "the run over the size limit",
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let prefix = format!("error: {}/frame_0000", dir.display());
    assert!(
        stderr.starts_with(&prefix) && stderr.ends_with(".png: File too large (os error 27)\n"),
        "{}",
        text(&o)
    );
    assert_eq!(listing(&dir), Vec::<String>::new(), "{}", text(&o));
}

#[test]
fn more_than_100000_frames_are_refused_before_anything_starts() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let o = run(&render_args(&dir, 100_001, &[]));
    assert_eq!(
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned()
        ),
        (
            Some(2),
            "error: 100001 frames requested, more than the limit of 100000; \
             pass --max-frames 100001 (or more) to render them\n"
                .to_string()
        )
    );
    assert!(!dir.exists(), "nothing was created");
    // The same through the scene's duration (2000 s at 50 frames/s, plus frame 0).
    let mut args = render_args(&dir, 1, &["--duration", "2000", "--fps", "50"]);
    let at = args.iter().position(|a| a == "--frames").unwrap();
    args.drain(at..at + 2);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("100001 frames requested"),
        "{}",
        text(&o)
    );
    // The limit is the user's to lower (or raise).
    let o = run(&render_args(&dir, 3, &["--max-frames", "2"]));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("3 frames requested, more than the limit of 2; pass --max-frames 3"),
        "{}",
        text(&o)
    );
    assert!(!dir.exists());
}

#[test]
fn a_raised_frame_cap_lets_the_run_start() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let o = run(&render_args(tmp.path(), 3, &["--max-frames", "3"]));
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        listing(tmp.path()),
        ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    );
}
