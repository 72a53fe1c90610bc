//! The source's look in the renderer: the checker-textured sphere shows both checker
//! colours at rest (CPU upload in-process, and the GPU engine's own buffers through
//! `exploder render`), and its interpolated normals shade it smoothly where flat shading
//! shows its facets. Scenes without a look keep their pictures (`golden.rs`). With
//! `[render] color_by = "size"` a fragment's colour follows its rest area up the ramp
//! (small dark blue, large yellow-green) and replaces the texture. Colliders are drawn
//! in their own colours where they are (docs/model.md §8).
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Command;

use exploder_gpu::GpuContext;
use exploder_render::output::read_png;
use exploder_render::{Camera, CpuFragments, Image, Offscreen, View};
use exploder_sim::LoadedScene;
use exploder_sim::scene::{BuiltScene, CameraSpec, ColorBy};
use exploder_tests::gpu::{gpu, repo_root};
use glam::Vec3;

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn textured() -> (LoadedScene, BuiltScene) {
    let loaded = LoadedScene::load(&repo_root().join("assets/scenes/textured.toml")).unwrap();
    let built = loaded.build().unwrap();
    (loaded, built)
}

/// The frame at rest, drawn from a CPU upload, with the scene's look when `look`.
fn draw(ctx: &GpuContext, loaded: &LoadedScene, built: &BuiltScene, look: bool) -> Image {
    let view = View::for_built(&loaded.scene, built, WIDTH as f32 / HEIGHT as f32);
    let view = View {
        look: view.look.filter(|_| look),
        ..view
    };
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

/// Two triangles facing the camera, area 2 left of `x = -0.4` and 1/8 right of it: the
/// mean fragment area is 17/16, so the ramp puts the large one at t ≈ 0.73 and the small
/// one below Ā/4, at t = 0.
const TWO_SIZES_OBJ: &str = "v -2.5 -1 0\nv -0.5 -1 0\nv -1.5 1 0\n\
    v 0.5 -0.25 0\nv 1.0 -0.25 0\nv 0.75 0.25 0\nf 1 2 3\nf 4 5 6\n";

fn two_sizes(dir: &std::path::Path, color_by: &str) -> (LoadedScene, BuiltScene) {
    std::fs::write(dir.join("two.obj"), TWO_SIZES_OBJ).unwrap();
    let scene = format!(
        "[mesh]\npath = \"two.obj\"\nnormalize = false\n\
         [camera]\neye = [-0.4, 0.0, 3.2]\ntarget = [-0.4, 0.0, 0.0]\nfov_y_degrees = 45.0\n\
         [render]\nbackground = [0.0, 0.0, 0.0]\ncolor_by = \"{color_by}\"\n"
    );
    let path = dir.join(format!("two_{color_by}.toml"));
    std::fs::write(&path, scene).unwrap();
    let loaded = LoadedScene::load(&path).unwrap();
    let built = loaded.build().unwrap();
    (loaded, built)
}

/// The most frequent non-black colour of the image's left and right halves: each half
/// holds one flat-shaded triangle (its edge pixels, blended with black, are rarer).
fn half_colours(img: &Image) -> [[u8; 3]; 2] {
    let mut counts = [
        std::collections::HashMap::new(),
        std::collections::HashMap::new(),
    ];
    for (i, p) in img.rgba.chunks_exact(4).enumerate() {
        let x = i as u32 % img.width;
        if p[..3] != [0, 0, 0] {
            *counts[usize::from(x >= img.width / 2)]
                .entry([p[0], p[1], p[2]])
                .or_insert(0usize) += 1;
        }
    }
    counts.map(|c| {
        let (colour, n) = c.into_iter().max_by_key(|&(_, n)| n).unwrap();
        assert!(n > 100, "{n} pixels of {colour:?}");
        colour
    })
}

#[test]
fn color_by_size_puts_the_small_fragment_low_and_the_large_one_high_on_the_ramp() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let tmp = tempfile::tempdir().unwrap();
    let (loaded, built) = two_sizes(tmp.path(), "size");
    assert_eq!(
        loaded.scene.render.as_ref().unwrap().color_by,
        ColorBy::Size
    );
    assert!((built.mean_fragment_area() - 17.0 / 16.0).abs() < 1e-4);
    let [large, small] = half_colours(&draw(ctx, &loaded, &built, false)).map(|c| c.map(i32::from));
    // Viridis: the bottom (71, 1, 85 in sRGB) is violet, blue over red over green; at
    // t ≈ 0.73 it is green (78, 196, 105), green well over blue and red. The lighting
    // (about 0.6 here) scales the channels alike.
    assert!(
        small[2] > small[0] && small[0] > small[1] + 20,
        "small: {small:?}"
    );
    assert!(
        large[1] > large[2] + 40 && large[1] > large[0] + 40,
        "large: {large:?}"
    );
    assert!(large[1] > small[1] + 100, "{large:?} vs {small:?}");
    // The default colours both in the scene's colour: only their size told them apart.
    let (loaded, built) = two_sizes(tmp.path(), "material");
    let [a, b] = half_colours(&draw(ctx, &loaded, &built, false)).map(|c| c.map(i32::from));
    assert!((0..3).all(|k| (a[k] - b[k]).abs() <= 3), "{a:?} vs {b:?}");
}

#[test]
fn color_by_size_replaces_the_texture() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (mut loaded, built) = textured();
    let textured_picture = draw(ctx, &loaded, &built, true);
    loaded.scene.render.as_mut().unwrap().color_by = ColorBy::Size;
    let by_size = draw(ctx, &loaded, &built, true);
    // The same picture without texture coordinates or materials: the ramp ignores them.
    let mut plain = built.clone();
    let look = std::sync::Arc::make_mut(plain.look.as_mut().unwrap());
    look.uv = None;
    look.runs.clear();
    let untextured = draw(ctx, &loaded, &plain, true);
    assert!(by_size.rgba == untextured.rgba, "the texture shows through");
    let (orange, blue) = checker_pixels(&textured_picture.rgba);
    assert!(orange > 0 && blue > 0);
    assert!(by_size.rgba != textured_picture.rgba);
}

/// `tests/scenes/two_colliders.toml` seen from in front, its first collider green and
/// its second (red, not started yet) where it will appear: a scene in `dir` naming the
/// meshes by absolute path.
fn green_and_red_colliders(dir: &std::path::Path) -> (std::path::PathBuf, [Vec3; 2]) {
    let src = repo_root().join("tests/scenes/two_colliders.toml");
    let mut scene = LoadedScene::load(&src).expect("the test scene loads").scene;
    scene.mesh.path = repo_root().join("assets/bunny.obj");
    for c in &mut scene.colliders {
        c.path = repo_root().join("assets/meshes/rock.obj");
    }
    scene.colliders[0].color = Some([0.1, 0.8, 0.1]);
    scene.camera = Some(CameraSpec {
        eye: [0.0, 0.7, 6.0],
        target: [0.0, 0.7, 0.0],
        fov_y_degrees: 45.0,
    });
    let path = dir.join("colliders.toml");
    let text = scene.to_toml_string();
    std::fs::write(&path, text).expect("write the scene");
    let at = scene.colliders.iter().map(|c| Vec3::from_array(c.position));
    let at: Vec<Vec3> = at.collect();
    (path, [at[0], at[1]])
}

/// The pixel of `img` that world point `p` projects to under the scene's camera.
fn pixel_of(img: &Image, scene: &exploder_sim::Scene, p: Vec3) -> [u8; 3] {
    let spec = scene.camera.as_ref().expect("a camera");
    let aspect = img.width as f32 / img.height as f32;
    let bounds = (Vec3::splat(-1.0), Vec3::splat(1.0));
    let camera = Camera::looking_at(
        spec.eye.into(),
        spec.target.into(),
        spec.fov_y_degrees,
        bounds,
    );
    let clip = camera.view_projection(aspect) * p.extend(1.0);
    let (x, y) = (clip.x / clip.w, clip.y / clip.w);
    let px = ((x * 0.5 + 0.5) * img.width as f32) as usize;
    let py = ((0.5 - y * 0.5) * img.height as f32) as usize;
    let i = (py * img.width as usize + px) * 4;
    [img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]]
}

/// `exploder render` (the shared frame loop) draws each collider's triangles in its own
/// colour, lit: the pixel at the centre of each is of its hue, and a frame of the same
/// scene without colliders has no pixel of either hue.
#[test]
fn exploder_render_draws_colliders_in_their_colours() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (scene, [green_at, red_at]) = green_and_red_colliders(tmp.path());
    let render = |scene: &std::path::Path, out: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
            .args(["render", &scene.display().to_string(), "-o"])
            .arg(tmp.path().join(out))
            .args(["--frames", "1", "--size", "320x180", "--engine", "cpu"])
            .output()
            .expect("run exploder");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read_png(&tmp.path().join(out).join("frame_00000.png")).expect("the frame")
    };
    let img = render(&scene, "with");
    let loaded = LoadedScene::load(&scene).expect("the scene loads");
    let green = |p: [u8; 3]| p[1] > 60 && i32::from(p[1]) > 2 * i32::from(p[0].max(p[2]));
    let red = |p: [u8; 3]| p[0] > 60 && i32::from(p[0]) > 2 * i32::from(p[1].max(p[2]));
    let centre = pixel_of(&img, &loaded.scene, green_at);
    assert!(green(centre), "the first collider's centre: {centre:?}");
    let centre = pixel_of(&img, &loaded.scene, red_at);
    assert!(red(centre), "the second, before its start: {centre:?}");
    let count = |img: &Image, hue: &dyn Fn([u8; 3]) -> bool| {
        img.rgba
            .chunks_exact(4)
            .filter(|p| hue([p[0], p[1], p[2]]))
            .count()
    };
    // A rock of radius 0.35 six units away covers some hundreds of pixels.
    assert!(count(&img, &green) > 300, "{} green", count(&img, &green));
    let mut bare = loaded.scene.clone();
    bare.colliders.clear();
    let bare_path = tmp.path().join("bare.toml");
    std::fs::write(&bare_path, bare.to_toml_string()).expect("write");
    let img = render(&bare_path, "without");
    assert_eq!((count(&img, &green), count(&img, &red)), (0, 0));
}
