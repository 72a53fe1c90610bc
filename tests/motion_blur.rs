//! Motion blur (`[render] motion_blur_samples`, `shutter`, `render --motion-blur`): a
//! static frame is byte for byte the unblurred one; off is today's frame; a moving
//! frame is the weighted mean in linear light of its sub-frames drawn on their own;
//! a chunk of a blurred run is those frames of the whole run; bad values are refused
//! naming the key.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Output;

use exploder_engine::Engine;
use exploder_render::frame_loop::{DEFAULT_MAX_FRAMES, Existing, FrameJob, render_frames};
use exploder_render::motion_blur::SubFrame;
use exploder_render::output::read_png;
use exploder_render::{Image, MotionBlur, View};
use exploder_sim::LoadedScene;
use exploder_tests::cli::{assert_user_error, run_in_root, stderr, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// The two-bombs scene (bombs at 0.2 s and 0.9 s; 60 frames/s, 4 substeps: h = 1/240 s).
fn two_bombs() -> LoadedScene {
    LoadedScene::load(&repo_root().join("assets/scenes/two_bombs.toml"))
        .expect("the shipped two-bombs scene loads")
}

/// Frames `first..frames` of two-bombs at `fps` output frames per second with `blur`,
/// 96×64 without MSAA, simulated by the CPU engine, into `dir`.
fn render_job(dir: &Path, fps: f32, (first, frames): (u64, u64), blur: MotionBlur) -> Vec<Image> {
    let ctx = gpu().expect("callers check for an adapter first");
    let loaded = two_bombs();
    let built = loaded.build().expect("two-bombs builds");
    let job = FrameJob {
        dir: dir.to_owned(),
        frames,
        first,
        fps,
        view: View::for_scene(&loaded.scene, built.mesh.bounds(), 1.5),
        scene: loaded.scene,
        size: (96, 64),
        samples: 1,
        gif: None,
        existing: Existing::Refuse,
        max_frames: DEFAULT_MAX_FRAMES,
        profile: false,
        motion_blur: blur,
    };
    let mut engine = Engine::cpu_engine(built.simulation);
    let r = render_frames(&ctx, &mut engine, &job, &mut ()).expect("the frames render");
    assert_eq!(r.frames, frames - first);
    (first..frames)
        .map(|k| read_png(&dir.join(format!("frame_{k:05}.png"))).expect("a frame PNG"))
        .collect()
}

fn blur(samples: u32, shutter: f32) -> MotionBlur {
    MotionBlur { samples, shutter }
}

#[test]
fn a_static_frame_with_blur_is_byte_for_byte_the_frame_without() {
    if gpu().is_none() {
        return;
    }
    let tmp = tempfile::tempdir().expect("a temporary folder");
    // Frame 6 at 60 frames/s is 0.1 s, before the first bomb (0.2 s): its eight samples
    // land on three steps (weights 1/4, 1/2, 1/4) of one unchanged state.
    let on = blur(8, 0.5);
    let subs = on.sub_frames(&two_bombs().scene, 60.0, 6);
    assert_eq!(
        subs,
        [
            SubFrame { step: 23, count: 2 },
            SubFrame { step: 24, count: 4 },
            SubFrame { step: 25, count: 2 }
        ]
    );
    let sharp = render_job(&tmp.path().join("off"), 60.0, (6, 7), MotionBlur::default());
    let blurred = render_job(&tmp.path().join("on"), 60.0, (6, 7), on);
    assert!(sharp[0] == blurred[0], "the static frame changed with blur");
    // Seven samples (weights of sevenths) round back to the same bytes too.
    let seven = render_job(&tmp.path().join("seven"), 60.0, (6, 7), blur(7, 1.0));
    assert!(
        sharp[0] == seven[0],
        "the static frame changed with 7 samples"
    );
}

/// sRGB decode of an 8-bit code (IEC 61966-2-1).
fn decode(c: u8) -> f64 {
    let v = c as f64 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// sRGB encode to the nearest 8-bit code.
fn encode(l: f64) -> u8 {
    let l = l.clamp(0.0, 1.0);
    let v = if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (v * 255.0).round() as u8
}

#[test]
fn a_moving_frame_is_the_weighted_mean_of_its_sub_frames_in_linear_light() {
    if gpu().is_none() {
        return;
    }
    let tmp = tempfile::tempdir().expect("a temporary folder");
    // Frame 5 at 10 frames/s is 0.5 s, step 120, while the red bomb pushes. A half-frame
    // shutter is 12 steps: 16 samples land on 13 steps, three of them twice.
    let on = blur(16, 0.5);
    let subs = on.sub_frames(&two_bombs().scene, 10.0, 5);
    let (lo, hi) = (subs[0].step, subs[subs.len() - 1].step);
    assert_eq!((subs.len(), lo, hi), (13, 114, 126), "{subs:?}");
    assert_eq!(subs.iter().filter(|f| f.count == 2).count(), 3, "{subs:?}");
    let blurred = render_job(&tmp.path().join("on"), 10.0, (5, 6), on).remove(0);
    // Unblurred frames at 240 frames/s are one per step.
    let steps = render_job(
        &tmp.path().join("steps"),
        240.0,
        (lo, hi + 1),
        MotionBlur::default(),
    );
    let image = |step: u64| &steps[(step - lo) as usize];
    let sharp = image(120);
    let moved = sharp
        .rgba
        .chunks(4)
        .zip(blurred.rgba.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        moved >= 50,
        "only {moved} pixels differ from the sharp frame"
    );
    let mut worst = 0;
    for (i, &got) in blurred.rgba.iter().enumerate() {
        let mean: f64 = subs
            .iter()
            .map(|f| f.count as f64 / 16.0 * decode(image(f.step).rgba[i]))
            .sum();
        // Alpha is stored linear; colour channels are sRGB.
        let want = if i % 4 == 3 {
            (mean * 255.0).round() as u8
        } else {
            encode(mean)
        };
        worst = worst.max(got.abs_diff(want));
    }
    assert!(worst <= 1, "a channel is {worst} codes from the mean");
}

/// A folder with the two-bombs scene (its mesh beside it) and `extra` lines appended
/// to its `[render]` table; returns the scene's path.
fn scene_with(dir: &Path, extra: &str) -> PathBuf {
    let bunny = dir.join("bunny.obj");
    if !bunny.exists() {
        std::fs::copy(repo_root().join("assets/bunny.obj"), &bunny).expect("copy the bunny");
    }
    let text = std::fs::read_to_string(repo_root().join("assets/scenes/two_bombs.toml"))
        .expect("read two-bombs");
    let text = text.replace("path = \"../bunny.obj\"", "path = \"bunny.obj\"");
    let n = std::fs::read_dir(dir).map_or(0, |d| d.count());
    let path = dir.join(format!("scene{n}.toml"));
    std::fs::write(&path, format!("{text}{extra}\n")).expect("write the scene");
    path
}

/// `render` of `scene`: frames `a..=b` of a 6-frame run at 10 frames/s, 64×48, into
/// `out`, plus `extra` arguments.
fn render(scene: &Path, out: &Path, engine: &str, (a, b): (u32, u32), extra: &[&str]) {
    let (scene, out) = (scene.display().to_string(), out.display().to_string());
    let (a, b) = (a.to_string(), b.to_string());
    let mut args = vec![
        "render",
        &scene,
        "-o",
        &out,
        "--frames",
        "6",
        "--fps",
        "10",
        "--start-frame",
        &a,
        "--end-frame",
        &b,
        "--size",
        "64x48",
        "--samples",
        "1",
        "--engine",
        engine,
    ];
    args.extend_from_slice(extra);
    let o = exploder(&args);
    assert!(o.status.success(), "{}", text(&o));
}

fn same_frames(a: &Path, b: &Path, frames: std::ops::RangeInclusive<u32>) {
    for k in frames {
        let name = format!("frame_{k:05}.png");
        let (x, y) = (
            std::fs::read(a.join(&name)).expect("a frame"),
            std::fs::read(b.join(&name)).expect("a frame"),
        );
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn off_is_byte_for_byte_a_render_without_the_key() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let plain = scene_with(tmp.path(), "");
    let base = tmp.path().join("base");
    render(&plain, &base, "cpu", (0, 5), &[]);
    for (i, (extra, args)) in [
        ("motion_blur_samples = 0", &[][..]),
        ("motion_blur_samples = 1\nshutter = 0.25", &[][..]),
        ("motion_blur_samples = 8", &["--motion-blur", "0"][..]),
        ("", &["--motion-blur", "1"][..]),
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp.path().join(format!("off{i}"));
        render(&scene_with(tmp.path(), extra), &out, "cpu", (0, 5), args);
        same_frames(&base, &out, 0..=5);
    }
    // And on, the moving frames change (frame 3 is 0.3 s, the red bomb pushing).
    let on = tmp.path().join("on");
    render(&plain, &on, "cpu", (3, 3), &["--motion-blur", "8"]);
    let (x, y) = (
        read_png(&base.join("frame_00003.png")).expect("frame 3"),
        read_png(&on.join("frame_00003.png")).expect("frame 3"),
    );
    assert!(x != y, "--motion-blur 8 left a moving frame unchanged");
}

fn chunk_is_the_whole_run(engine: &str) {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    // At 10 frames/s a half-frame shutter is 12 steps: 8 distinct sub-frames a frame.
    let scene = scene_with(tmp.path(), "motion_blur_samples = 8");
    let (whole, chunk) = (tmp.path().join("whole"), tmp.path().join("chunk"));
    render(&scene, &whole, engine, (0, 5), &["--profile"]);
    render(&scene, &chunk, engine, (3, 4), &[]);
    assert_eq!(listing(&chunk), ["frame_00003.png", "frame_00004.png"]);
    same_frames(&whole, &chunk, 3..=4);
}

#[test]
fn a_blurred_chunk_is_the_whole_runs_frames_cpu_engine() {
    chunk_is_the_whole_run("cpu");
}

#[test]
fn a_blurred_chunk_is_the_whole_runs_frames_gpu_engine() {
    chunk_is_the_whole_run("gpu");
}

#[test]
fn profile_counts_the_sub_frames_drawn() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = scene_with(tmp.path(), "");
    let out = tmp.path().join("out");
    let (s, o) = (scene.display().to_string(), out.display().to_string());
    let args = [
        "render",
        &s,
        "-o",
        &o,
        "--frames",
        "3",
        "--fps",
        "10",
        "--size",
        "32x24",
        "--engine",
        "cpu",
        "--motion-blur",
        "4",
        "--profile",
    ];
    let run = exploder(&args);
    assert!(run.status.success(), "{}", text(&run));
    // 24 steps a frame, samples 4.5 and 1.5 steps either side of the frame's step:
    // frame 0's two samples before t = 0 are step 0, one sub-frame; frames 1 and 2
    // have 4 distinct sub-frames each.
    assert!(
        text(&run).contains("drawn     11 images for 3 frames"),
        "{}",
        text(&run)
    );
}

#[test]
fn bad_values_are_refused_naming_the_key() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for (extra, key) in [
        ("motion_blur_samples = 65", "render.motion_blur_samples"),
        ("shutter = 0", "render.shutter"),
        ("shutter = 0.0", "render.shutter"),
        ("shutter = 1.5", "render.shutter"),
        ("shutter = -0.5", "render.shutter"),
        ("shutter = nan", "render.shutter"),
        ("shutter = inf", "render.shutter"),
    ] {
        let scene = scene_with(tmp.path(), extra);
        let name = scene.display().to_string();
        let o = exploder(&[
            "render",
            &name,
            "-o",
            &tmp.path().join("x").display().to_string(),
        ]);
        assert_user_error(&o, &name, key);
    }
    // A negative count is not a u32: TOML's error names the key too.
    let scene = scene_with(tmp.path(), "motion_blur_samples = -1");
    let o = exploder(&["render", &scene.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(stderr(&o).contains("motion_blur_samples"), "{}", stderr(&o));
    let plain = scene_with(tmp.path(), "");
    for bad in ["abc", "65", "-1", "2.5", ""] {
        let arg = format!("--motion-blur={bad}");
        let o = exploder(&["render", &plain.display().to_string(), &arg]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "--motion-blur {bad}: {}",
            text(&o)
        );
        assert!(stderr(&o).contains("--motion-blur"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
}
