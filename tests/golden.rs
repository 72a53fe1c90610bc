//! Golden images of the shipped scenes, and the renderer's agreements: CPU and GPU
//! engines draw the same frame; frame 0 equals the unsubdivided mesh.
//!
//! References live in `tests/golden/<scene>_t<time>.png` (160×120). Software
//! rasterisers differ in a few edge pixels (lavapipe vs llvmpipe, MSAA patterns), so an
//! image matches when its mean channel difference and its share of clearly different
//! pixels stay within [`TOLERANCE`]. On a mismatch the test writes `<name>.new.png`
//! and `<name>.diff.png` to `target/golden/` and says where.
//! `EXPLODER_UPDATE_GOLDEN=1` rewrites the references instead of comparing.
//!
//! Without a GPU adapter these tests print a notice and pass, except in CI (`CI=true`)
//! where they fail. Run them on both backends with `WGPU_BACKEND=vulkan` and `=gl`.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};

use exploder_engine::Engine;
use exploder_gpu::{GpuContext, GpuSimulation};
use exploder_render::compare::{Tolerance, diff, diff_image};
use exploder_render::frame_loop::{
    DEFAULT_MAX_FRAMES, Existing, FrameJob, frame_file_name, render_frames,
};
use exploder_render::output::{read_png, write_png};
use exploder_render::{
    ChunkBinding, CpuFragments, Image, MotionBlur, Offscreen, View, frame_spheres,
};
use exploder_sim::scene::RenderSpec;
use exploder_sim::{Bomb, Fragments, LoadedScene, Scene, Simulation};
use exploder_tests::gpu::{gpu, repo_root};
use glam::Vec3;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;

/// Mean channel difference ≤ 0.1 (of 255) and at most 5 of the 19 200 pixels (0.03 %)
/// differing by more than 24 in some channel. Measured (Mesa 22.3): lavapipe vs
/// llvmpipe GL differ by a mean of at most 0.004 with no pixel over 24, the CPU and GPU
/// engines by nothing; a missing bomb marker is 14 pixels over 24 and a mean of 0.028
/// ([`the_tolerance_catches_a_missing_marker`]).
const TOLERANCE: Tolerance = Tolerance {
    mean_abs: 0.1,
    threshold: 24,
    over_fraction: 5.5 / (WIDTH * HEIGHT) as f64,
};

fn scene_path(name: &str) -> PathBuf {
    repo_root()
        .join("assets/scenes")
        .join(format!("{name}.toml"))
}

fn golden_dir() -> PathBuf {
    repo_root().join("tests/golden")
}

/// `target/golden/`, where mismatches are written.
fn failure_dir() -> PathBuf {
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("target"))
        .join("golden");
    std::fs::create_dir_all(&dir).unwrap();
    dir.canonicalize().unwrap_or(dir)
}

fn updating() -> bool {
    std::env::var("EXPLODER_UPDATE_GOLDEN").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// A scene ready to render with the CPU engine.
struct Fixture {
    loaded: LoadedScene,
    sim: Simulation,
    bounds: (Vec3, Vec3),
}

fn fixture(name: &str) -> Fixture {
    fixture_with(name, |_| {})
}

/// The scene `name` with `tweak` applied before it is built.
fn fixture_with(name: &str, tweak: impl Fn(&mut Scene)) -> Fixture {
    let mut loaded = LoadedScene::load(&scene_path(name)).unwrap();
    tweak(&mut loaded.scene);
    let built = loaded.build().unwrap();
    Fixture {
        bounds: built.mesh.bounds(),
        sim: built.simulation,
        loaded,
    }
}

impl Fixture {
    fn offscreen(&self, ctx: &GpuContext) -> Offscreen {
        let view = View::for_scene(
            &self.loaded.scene,
            self.bounds,
            WIDTH as f32 / HEIGHT as f32,
        );
        Offscreen::new(&ctx.adapter, &ctx.device, WIDTH, HEIGHT, view, 1).unwrap()
    }

    fn spheres(
        &self,
        off: &Offscreen,
        time: f32,
        spawned: &[Bomb],
    ) -> Vec<exploder_render::Sphere> {
        frame_spheres(
            &off.view.style,
            off.view.scale(),
            time,
            self.sim.given_bombs(),
            |i| self.loaded.scene.bomb_color(i),
            spawned,
            self.sim.ball(),
        )
    }

    /// Steps the CPU simulation to `t` and renders it.
    fn render_cpu_at(
        &mut self,
        ctx: &GpuContext,
        off: &mut Offscreen,
        frags: &CpuFragments,
        t: f32,
    ) -> Image {
        let target = self.loaded.scene.steps_until(t);
        self.sim.run_steps(target.saturating_sub(self.sim.steps()));
        frags.upload_state(&ctx.queue, &self.sim.fragments);
        let spheres = self.spheres(off, self.sim.time(), self.sim.spawned_bombs());
        off.render(&ctx.device, &ctx.queue, frags.bindings(), &spheres)
            .unwrap()
    }
}

/// Compares `image` with `expected`; on a mismatch writes `<name>.new.png` and
/// `<name>.diff.png` to `target/golden/` and returns the message.
fn check_image(name: &str, image: &Image, expected: &Image, tol: Tolerance) -> Result<(), String> {
    let d = diff(image, expected, tol.threshold).ok_or_else(|| {
        format!(
            "{name}: size {}×{}, expected {}×{}",
            image.width, image.height, expected.width, expected.height
        )
    })?;
    eprintln!(
        "{name}: mean |Δ| {:.3}, max {}, {:.3} % over {}",
        d.mean_abs,
        d.max,
        d.over_fraction * 100.0,
        d.threshold
    );
    if tol.accepts(&d) {
        return Ok(());
    }
    let dir = failure_dir();
    let new = dir.join(format!("{name}.new.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    write_png(image, &new).unwrap();
    write_png(&diff_image(image, expected), &diff_path).unwrap();
    Err(format!(
        "{name}: differs: mean |Δ| {:.3} (limit {}), {:.3} % of pixels over {} (limit {:.3} %); \
         wrote {} and {}",
        d.mean_abs,
        tol.mean_abs,
        d.over_fraction * 100.0,
        d.threshold,
        tol.over_fraction * 100.0,
        new.display(),
        diff_path.display()
    ))
}

/// Compares `image` with the reference `<name>.png` or, when updating, rewrites it.
fn compare_or_update(name: &str, image: &Image) -> Result<(), String> {
    let reference = golden_dir().join(format!("{name}.png"));
    if updating() {
        std::fs::create_dir_all(golden_dir()).unwrap();
        write_png(image, &reference).unwrap();
        eprintln!("updated {}", reference.display());
        return Ok(());
    }
    let expected = read_png(&reference)
        .map_err(|e| format!("{e} (run with EXPLODER_UPDATE_GOLDEN=1 to create it)"))
        .unwrap();
    check_image(name, image, &expected, TOLERANCE)
}

/// Renders `scene` at `times` with the CPU engine and compares with (or, when
/// updating, rewrites) the references.
fn golden(scene: &str, times: &[f32]) {
    golden_variant(scene, "", times, |_| {});
}

/// [`golden`] for `scene` changed by `tweak`, its references named
/// `<scene><variant>_t<time>.png`.
fn golden_variant(scene: &str, variant: &str, times: &[f32], tweak: impl Fn(&mut Scene)) {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let mut fx = fixture_with(scene, tweak);
    let mut off = fx.offscreen(ctx);
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &fx.sim.fragments);
    let mut failures = Vec::new();
    for &t in times {
        let image = fx.render_cpu_at(ctx, &mut off, &frags, t);
        let name = format!("{scene}{variant}_t{t:.2}");
        failures.extend(compare_or_update(&name, &image).err());
    }
    assert!(
        failures.is_empty(),
        "on {}:\n{}",
        ctx.summary,
        failures.join("\n")
    );
}

#[test]
fn golden_two_bombs() {
    // Before the red bomb; the red bomb's push under way; both bombs at work.
    golden("two_bombs", &[0.0, 0.6, 1.2]);
}

#[test]
fn golden_ball_collision() {
    // Ball approaching; ball inside the bunny; fragments flying.
    golden("ball_collision", &[0.0, 0.6, 1.0]);
}

/// The render settings of `scene`, its `[render]` table made when absent.
fn render_of(scene: &mut Scene) -> &mut RenderSpec {
    scene.render.get_or_insert_with(RenderSpec::default)
}

#[test]
fn golden_debris_with_shadows_and_thickness_and_without() {
    // Standing on the ground before the bombs; debris in flight as slabs (the scene's
    // thickness), casting shadows.
    golden("debris", &[0.0, 0.35]);
    // Each switched off on its own, then both: the look before shadows and thickness.
    golden_variant("debris", "_flat", &[0.35], |s| render_of(s).thickness = 0.0);
    golden_variant("debris", "_no_shadows", &[0.35], |s| {
        render_of(s).shadows = false
    });
    golden_variant("debris", "_flat_no_shadows", &[0.0, 0.35], |s| {
        let r = render_of(s);
        (r.shadows, r.thickness) = (false, 0.0);
    });
}

#[test]
fn golden_two_bombs_without_shadows() {
    golden_variant("two_bombs", "_no_shadows", &[0.6], |s| {
        render_of(s).shadows = false;
    });
}

/// Frame `k` of `scene` at `fps` through the frame loop (which draws motion blur's
/// sub-frames), with the scene's `[render]` changed by `tweak`.
fn frame_loop_image(
    ctx: &GpuContext,
    scene: &str,
    fps: f32,
    k: u64,
    tweak: impl Fn(&mut RenderSpec),
) -> Image {
    let mut loaded = LoadedScene::load(&scene_path(scene)).unwrap();
    tweak(render_of(&mut loaded.scene));
    let built = loaded.build().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let job = FrameJob {
        dir: dir.path().to_owned(),
        frames: k + 1,
        first: k,
        fps,
        view: View::for_built(&loaded.scene, &built, WIDTH as f32 / HEIGHT as f32),
        motion_blur: MotionBlur::of_scene(&loaded.scene),
        scene: loaded.scene,
        size: (WIDTH, HEIGHT),
        samples: 4,
        gif: None,
        existing: Existing::Refuse,
        max_frames: DEFAULT_MAX_FRAMES,
        profile: false,
    };
    let mut engine = Engine::cpu_engine(built.simulation);
    render_frames(ctx, &mut engine, &job, &mut ()).unwrap();
    read_png(&dir.path().join(frame_file_name(k))).unwrap()
}

#[test]
fn golden_debris_with_and_without_motion_blur() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    // At 20 frames/s a half-frame shutter spans 6 of the scene's 1/240 s steps: frame 8
    // (0.4 s) blurred over 7 distinct sub-frames, and the same frame sharp.
    let mut failures = Vec::new();
    for (name, samples) in [("debris_blur8_f20_t0.40", 8), ("debris_blur1_f20_t0.40", 1)] {
        let image = frame_loop_image(ctx, "debris", 20.0, 8, |r| r.motion_blur_samples = samples);
        failures.extend(compare_or_update(name, &image).err());
    }
    assert!(
        failures.is_empty(),
        "on {}:\n{}",
        ctx.summary,
        failures.join("\n")
    );
}

/// The GPU engine's frame, drawn straight from its buffers, equals the CPU engine's.
fn engines_agree(scene: &str, t: f32) {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let mut fx = fixture(scene);
    let mut off = fx.offscreen(ctx);
    let mut g = GpuSimulation::new(ctx, &fx.sim).unwrap();
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &fx.sim.fragments);
    let cpu = fx.render_cpu_at(ctx, &mut off, &frags, t);
    g.run_steps(fx.sim.steps()).unwrap();
    let bombs = g.download_bombs().unwrap();
    let given = fx.sim.given_bombs().len();
    let spheres = fx.spheres(&off, g.time(), &bombs[given..]);
    let chunks: Vec<ChunkBinding> = g
        .chunks()
        .iter()
        .map(|c| ChunkBinding::new(&ctx.device, &off.renderer, &c.rest, &c.state, c.fragments))
        .collect();
    let gpu_image = off
        .render(&ctx.device, &ctx.queue, &chunks, &spheres)
        .unwrap();
    check_image(
        &format!("{scene}_engines_t{t:.2}"),
        &gpu_image,
        &cpu,
        TOLERANCE,
    )
    .unwrap();
}

#[test]
fn cpu_and_gpu_engines_render_the_same_frame() {
    engines_agree("two_bombs", 0.8);
    engines_agree("ball_collision", 0.8);
}

#[test]
fn frame_zero_equals_the_unsubdivided_mesh() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let mut fx = fixture("two_bombs");
    assert!(
        fx.loaded.scene.mesh.subdivision.uniform_level() > Some(1),
        "the scene must subdivide for this test to mean something"
    );
    let mut off = fx.offscreen(ctx);
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &fx.sim.fragments);
    let frame0 = fx.render_cpu_at(ctx, &mut off, &frags, 0.0);
    let built = fx.loaded.build().unwrap();
    let mesh = &built.mesh;
    let tris: Vec<[Vec3; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect();
    let whole = Fragments::from_triangles(&tris);
    assert!(whole.len() < fx.sim.fragments.len());
    let whole_frags = CpuFragments::new(&ctx.device, &off.renderer, &whole);
    let spheres = fx.spheres(&off, 0.0, &[]);
    let image = off
        .render(&ctx.device, &ctx.queue, whole_frags.bindings(), &spheres)
        .unwrap();
    check_image("two_bombs_unsubdivided", &frame0, &image, TOLERANCE).unwrap();
}

#[test]
fn the_tolerance_catches_a_missing_marker() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let mut fx = fixture("two_bombs");
    let mut off = fx.offscreen(ctx);
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &fx.sim.fragments);
    let with_markers = fx.render_cpu_at(ctx, &mut off, &frags, 0.0);
    let spheres = fx.spheres(&off, 0.0, &[]);
    // Without the red marker, which is in plain view.
    let image = off
        .render(&ctx.device, &ctx.queue, frags.bindings(), &spheres[1..])
        .unwrap();
    let d = diff(&image, &with_markers, TOLERANCE.threshold).unwrap();
    assert!(
        !TOLERANCE.accepts(&d),
        "a missing marker passes the tolerance: {d:?}"
    );
}

#[test]
fn references_exist_for_every_case() {
    if updating() {
        return;
    }
    let names = [
        "two_bombs_t0.00",
        "two_bombs_t0.60",
        "two_bombs_t1.20",
        "ball_collision_t0.00",
        "ball_collision_t0.60",
        "ball_collision_t1.00",
        "two_bombs_no_shadows_t0.60",
        "debris_t0.00",
        "debris_t0.35",
        "debris_flat_t0.35",
        "debris_no_shadows_t0.35",
        "debris_flat_no_shadows_t0.00",
        "debris_flat_no_shadows_t0.35",
        "debris_blur8_f20_t0.40",
        "debris_blur1_f20_t0.40",
    ];
    // Every reference in the folder is one of these (none left behind by a rename).
    let mut files: Vec<String> = std::fs::read_dir(golden_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".png"))
        .collect();
    files.sort();
    let mut expected: Vec<String> = names.iter().map(|n| format!("{n}.png")).collect();
    expected.sort();
    assert_eq!(files, expected, "references in tests/golden/");
    for n in names {
        let p: &Path = &golden_dir().join(format!("{n}.png"));
        let img = read_png(p).unwrap();
        assert_eq!((img.width, img.height), (WIDTH, HEIGHT), "{}", p.display());
    }
}
