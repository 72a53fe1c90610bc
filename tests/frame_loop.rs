//! The frame loop of `exploder render` and the viewer's export
//! (`exploder_render::frame_loop`) driven directly: file names, progress reports,
//! cancellation, the overwrite rule checked before anything renders.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;

use exploder_engine::Engine;
use exploder_render::View;
use exploder_render::frame_loop::{
    DEFAULT_MAX_FRAMES, Existing, FrameJob, FrameLoopError, FrameProgress, render_frames,
};
use exploder_render::output::read_png;
use exploder_render::sink::GifOptions;
use exploder_sim::LoadedScene;
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

/// Records every report; cancels once `cancel_after` frames are done.
#[derive(Default)]
struct Record {
    reports: Vec<(u64, u64)>,
    cancel_after: Option<u64>,
}

impl FrameProgress for Record {
    fn frame_done(&mut self, done: u64, total: u64) {
        self.reports.push((done, total));
    }

    fn cancelled(&self) -> bool {
        self.cancel_after
            .is_some_and(|n| self.reports.last().is_some_and(|r| r.0 >= n))
    }
}

/// The two-bombs scene's CPU engine and a job of `frames` frames of 48×32 into `dir`.
fn setup(dir: &Path, frames: u64) -> (Engine, FrameJob) {
    let loaded = LoadedScene::load(&repo_root().join("assets/scenes/two_bombs.toml")).unwrap();
    let built = loaded.build().unwrap();
    let job = FrameJob {
        dir: dir.to_owned(),
        frames,
        first: 0,
        fps: 20.0,
        view: View::for_scene(&loaded.scene, built.mesh.bounds(), 1.5),
        scene: loaded.scene,
        size: (48, 32),
        samples: 1,
        gif: None,
        existing: Existing::Refuse,
        max_frames: DEFAULT_MAX_FRAMES,
        profile: true,
        motion_blur: exploder_render::MotionBlur::default(),
    };
    (Engine::cpu_engine(built.simulation), job)
}

#[test]
fn frames_are_numbered_reported_and_stepped_by_the_output_rate() {
    let Some(ctx) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let (mut engine, job) = setup(tmp.path(), 3);
    let mut rec = Record::default();
    let r = render_frames(&ctx, &mut engine, &job, &mut rec).unwrap();
    assert_eq!((r.frames, r.cancelled, r.samples), (3, false, 1));
    assert_eq!(rec.reports, [(1, 3), (2, 3), (3, 3)]);
    assert_eq!(
        listing(tmp.path()),
        ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    );
    for name in listing(tmp.path()) {
        let img = read_png(&tmp.path().join(name)).unwrap();
        assert_eq!((img.width, img.height), (48, 32));
    }
    // The last frame is at 2 / 20 s: the scene's steps up to there, not 3 frames' worth.
    assert_eq!(engine.steps(), job.scene.steps_until(0.1));
}

#[test]
fn a_cancelled_run_writes_what_it_rendered_and_no_gif() {
    let Some(ctx) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let (mut engine, mut job) = setup(tmp.path(), 8);
    let gif = tmp.path().join("a.gif");
    job.gif = Some(GifOptions::for_fps(gif.clone(), job.fps, 48));
    let mut rec = Record {
        cancel_after: Some(1),
        ..Record::default()
    };
    let r = render_frames(&ctx, &mut engine, &job, &mut rec).unwrap();
    assert!(r.cancelled);
    assert!((1..8).contains(&r.frames), "{} frames", r.frames);
    assert!(!gif.exists(), "the GIF of a cancelled run is dropped");
    let names = listing(tmp.path());
    assert_eq!(names.len() as u64, r.frames, "{names:?}");
    for (k, name) in names.iter().enumerate() {
        assert_eq!(name, &format!("frame_{k:05}.png"));
        read_png(&tmp.path().join(name)).unwrap();
    }
}

#[test]
fn existing_outputs_are_refused_before_anything_renders() {
    let Some(ctx) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("frame_00001.png"), b"precious").unwrap();
    let (mut engine, mut job) = setup(tmp.path(), 3);
    let mut rec = Record::default();
    let e = render_frames(&ctx, &mut engine, &job, &mut rec).unwrap_err();
    assert!(
        matches!(&e, FrameLoopError::Exists { first, more: 0 } if first.ends_with("frame_00001.png")),
        "{e:?}"
    );
    assert!(rec.reports.is_empty());
    assert_eq!(engine.steps(), 0, "nothing simulated");
    assert_eq!(listing(tmp.path()), ["frame_00001.png"]);
    job.existing = Existing::Replace;
    render_frames(&ctx, &mut engine, &job, &mut rec).unwrap();
    assert_eq!(
        read_png(&tmp.path().join("frame_00001.png")).unwrap().width,
        48
    );
}

#[test]
fn a_resumed_run_keeps_good_frames_and_ends_with_the_same_bytes_and_gif() {
    let Some(ctx) = gpu() else { return };
    let whole = tempfile::tempdir().unwrap();
    let (mut engine, mut job) = setup(whole.path(), 6);
    job.gif = Some(GifOptions::for_fps(whole.path().join("a.gif"), job.fps, 48));
    render_frames(&ctx, &mut engine, &job, &mut Record::default()).unwrap();

    // Frames 0, 1 and 4 kept from "before"; 2 missing, 3 cut short, 5 another size.
    let part = tempfile::tempdir().unwrap();
    let copy = |k: u64| {
        let name = format!("frame_{k:05}.png");
        std::fs::copy(whole.path().join(&name), part.path().join(&name)).unwrap();
    };
    for k in [0, 1, 4] {
        copy(k);
    }
    let three = std::fs::read(whole.path().join("frame_00003.png")).unwrap();
    std::fs::write(
        part.path().join("frame_00003.png"),
        &three[..three.len() / 2],
    )
    .unwrap();
    std::fs::copy(
        repo_root().join("tests/golden/two_bombs_t0.00.png"),
        part.path().join("frame_00005.png"),
    )
    .unwrap();
    let (mut engine, mut resumed) = setup(part.path(), 6);
    resumed.gif = Some(GifOptions::for_fps(part.path().join("a.gif"), job.fps, 48));
    resumed.existing = Existing::Resume;
    let mut rec = Record::default();
    let r = render_frames(&ctx, &mut engine, &resumed, &mut rec).unwrap();
    assert_eq!((r.frames, r.kept, r.cancelled), (3, 3, false));
    assert_eq!(rec.reports.last(), Some(&(6, 6)));
    assert_eq!(engine.steps(), job.scene.steps_until(5.0 / 20.0));
    assert_eq!(listing(part.path()), listing(whole.path()));
    for name in listing(whole.path()) {
        assert!(
            std::fs::read(whole.path().join(&name)).unwrap()
                == std::fs::read(part.path().join(&name)).unwrap(),
            "{name} differs from the uninterrupted run's"
        );
    }
}
