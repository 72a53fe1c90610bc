//! The source's look in the renderer: the checker-textured sphere shows both checker
//! colours at rest (CPU upload in-process, and the GPU engine's own buffers through
//! `exploder render`), and its interpolated normals shade it smoothly where flat shading
//! shows its facets. Scenes without a look keep their pictures (`golden.rs`).
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Command;

use exploder_gpu::GpuContext;
use exploder_render::output::read_png;
use exploder_render::{CpuFragments, Image, Offscreen, View};
use exploder_sim::LoadedScene;
use exploder_sim::scene::BuiltScene;
use exploder_tests::gpu::{gpu, repo_root};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn textured() -> (LoadedScene, BuiltScene) {
    let loaded = LoadedScene::load(&repo_root().join("assets/scenes/textured.toml")).unwrap();
    let built = loaded.build().unwrap();
    (loaded, built)
}

/// The frame at rest, drawn from a CPU upload, with the scene's look when `look`.
fn draw(ctx: &GpuContext, loaded: &LoadedScene, built: &BuiltScene, look: bool) -> Image {
    let view = View::for_scene(
        &loaded.scene,
        built.mesh.bounds(),
        WIDTH as f32 / HEIGHT as f32,
    )
    .with_look(built.look.clone().filter(|_| look));
    let mut off = Offscreen::new(&ctx.adapter, &ctx.device, WIDTH, HEIGHT, view, 1).unwrap();
    let mut frags = CpuFragments::new(&ctx.device, &off.renderer, &built.simulation.fragments);
    if let Some(l) = &off.view.look {
        frags.attach_look(&ctx.device, &ctx.queue, &off.renderer, &l.0);
    }
    off.render(&ctx.device, &ctx.queue, frags.bindings(), &[])
        .unwrap()
}

/// Pixels whose hue is the checker's orange (230, 110, 30) and blue (30, 90, 210), at
/// any brightness the lighting gives them: the dominant channel at least twice the
/// other end, and bright enough to tell.
fn checker_pixels(rgba: &[u8]) -> (usize, usize) {
    let (mut orange, mut blue) = (0, 0);
    for p in rgba.chunks_exact(4) {
        let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
        if r > 60 && r > 2 * b && g < r {
            orange += 1;
        }
        if b > 60 && b > 2 * r && g < b {
            blue += 1;
        }
    }
    (orange, blue)
}

#[test]
fn the_checker_sphere_shows_both_colours_at_rest() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (loaded, built) = textured();
    let total = (WIDTH * HEIGHT) as usize;
    let (orange, blue) = checker_pixels(&draw(ctx, &loaded, &built, true).rgba);
    // The sphere covers about a sixth of the frame; each colour about half of it.
    for (name, n) in [("orange", orange), ("blue", blue)] {
        assert!(n > total / 40, "{name}: {n} of {total} pixels");
    }
    assert!(
        orange.abs_diff(blue) < (orange + blue) / 2,
        "{orange} vs {blue}"
    );
    // Without its look the same frame has neither colour: it is the texture's.
    let (orange, blue) = checker_pixels(&draw(ctx, &loaded, &built, false).rgba);
    assert_eq!((orange, blue), (0, 0));
}

/// The fraction of sphere pixels (all neighbours off the background colour) where the
/// luminance bends by more than 8-bit rounding explains: the absolute second
/// difference along the row or the column over 4 levels. Creases of flat facets do;
/// smooth shading bends that much only in its small specular highlight.
fn crease(img: &Image, background: [u8; 3]) -> f64 {
    let w = img.width as usize;
    let px = |x: usize, y: usize| &img.rgba[(y * w + x) * 4..(y * w + x) * 4 + 4];
    let lum = |x, y| {
        let p = px(x, y);
        0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
    };
    let on = |x, y| px(x, y)[..3] != background;
    let (mut bent, mut count) = (0, 0);
    for y in 1..img.height as usize - 1 {
        for x in 1..w - 1 {
            if (x - 1..=x + 1).all(|x| (y - 1..=y + 1).all(|y| on(x, y))) {
                let row = lum(x - 1, y) - 2.0 * lum(x, y) + lum(x + 1, y);
                let col = lum(x, y - 1) - 2.0 * lum(x, y) + lum(x, y + 1);
                bent += usize::from(row.abs().max(col.abs()) > 4.0);
                count += 1;
            }
        }
    }
    assert!(count > 2000, "{count} sphere pixels");
    bent as f64 / count as f64
}

#[test]
fn interpolated_normals_shade_the_sphere_without_facets() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (mut loaded, mut built) = textured();
    // One colour, no ground, no grid, fragments that only translate: only the
    // normals differ between the two pictures.
    let look = std::sync::Arc::make_mut(built.look.as_mut().unwrap());
    look.uv = None;
    look.runs.clear();
    loaded.scene.ground = None;
    loaded.scene.physics = None;
    loaded.scene.render.as_mut().unwrap().grid = false;
    built.simulation = loaded.build().unwrap().simulation;
    let flat = draw(ctx, &loaded, &built, false);
    // The top left corner is background (as the target stores the clear colour).
    let bg = [flat.rgba[0], flat.rgba[1], flat.rgba[2]];
    let flat = crease(&flat, bg);
    let smooth = crease(&draw(ctx, &loaded, &built, true), bg);
    assert!(flat > 0.1, "flat shading shows its facets: {flat}");
    assert!(smooth < flat / 5.0, "smooth {smooth} vs flat {flat}");
}

#[test]
fn exploder_render_draws_the_look_from_the_gpu_engine() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let scene = repo_root().join("assets/scenes/textured.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args(["render", &scene.display().to_string(), "-o"])
        .arg(tmp.path())
        .args(["--frames", "1", "--size", "320x180", "--engine", "gpu"])
        .args(["--samples", "1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = read_png(&tmp.path().join("frame_00000.png")).unwrap();
    let (orange, blue) = checker_pixels(&img.rgba);
    let total = (WIDTH * HEIGHT) as usize;
    assert!(orange > total / 40 && blue > total / 40, "{orange}, {blue}");
}
