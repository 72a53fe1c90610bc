//! `[render] thickness`: each fragment drawn as a prism along its face normal. At 0 the
//! frames are those of a scene without the key, byte for byte (CPU and GPU engines); a
//! single triangle seen exactly edge-on covers no pixel flat and a band as tall as the
//! thickness projects to with it; seen face-on its caps cover the flat triangle's pixels
//! in its colour; rigid fragments turned edge-on by their spin show the band too; bad
//! values are refused by `exploder render`, naming the key, with exit 2.
//!
//! Rendering needs a GPU adapter: without one these tests print a notice and pass,
//! except in CI (`CI=true`). Run them with `WGPU_BACKEND=vulkan` and `=gl`.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Output;

use exploder_gpu::GpuContext;
use exploder_render::output::read_png;
use exploder_render::{CpuFragments, Image, Offscreen, View};
use exploder_sim::LoadedScene;
use exploder_sim::scene::BuiltScene;
use exploder_tests::cli::run_in_root;
use exploder_tests::gpu::{gpu, repo_root};
use glam::{Quat, Vec3};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// A scene of the single triangle `obj` in `dir` (subdivision 1, no bombs, black
/// background) seen from `(0, 0, 3)` toward the origin, with `[render] extra`.
fn triangle_scene(dir: &Path, name: &str, obj: &str, extra: &str) -> (LoadedScene, BuiltScene) {
    std::fs::write(dir.join(format!("{name}.obj")), obj).expect("write the OBJ");
    let scene = format!(
        "[mesh]\npath = \"{name}.obj\"\nsubdivision = 1\nnormalize = false\n\
         [camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 45.0\n\
         [render]\nbackground = [0.0, 0.0, 0.0]\n{extra}\n"
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, scene).expect("write the scene");
    let loaded = LoadedScene::load(&path).expect("the scene loads");
    let built = loaded.build().expect("the scene builds");
    (loaded, built)
}

/// The frame at rest (or as `built`'s state has it), drawn from a CPU upload.
fn draw(ctx: &GpuContext, loaded: &LoadedScene, built: &BuiltScene) -> (Image, View) {
    let view = View::for_built(&loaded.scene, built, WIDTH as f32 / HEIGHT as f32);
    let mut off = Offscreen::new(&ctx.adapter, &ctx.device, WIDTH, HEIGHT, view.clone(), 1)
        .expect("an offscreen target");
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &built.simulation.fragments);
    let img = off
        .render(&ctx.device, &ctx.queue, frags.bindings(), &[])
        .expect("render");
    (img, view)
}

fn lit(p: &[u8]) -> bool {
    p[..3] != [0, 0, 0]
}

fn covered(img: &Image) -> usize {
    img.rgba.chunks_exact(4).filter(|p| lit(p)).count()
}

/// Lit pixels in column `x`.
fn column(img: &Image, x: u32) -> usize {
    (0..img.height)
        .filter(|&y| lit(&img.rgba[((y * img.width + x) * 4) as usize..]))
        .count()
}

/// The pixel (x, y), with fractions, that world point `p` projects to.
fn project(view: &View, p: Vec3) -> (f32, f32) {
    let clip = view.camera.view_projection(WIDTH as f32 / HEIGHT as f32) * p.extend(1.0);
    let (x, y) = (clip.x / clip.w, clip.y / clip.w);
    (
        (x * 0.5 + 0.5) * WIDTH as f32,
        (0.5 - y * 0.5) * HEIGHT as f32,
    )
}

/// The pixel height of a vertical segment of length `t` centred on `p`.
fn projected_height(view: &View, p: Vec3, t: f32) -> f32 {
    let (_, top) = project(view, p + Vec3::Y * (0.5 * t));
    let (_, bottom) = project(view, p - Vec3::Y * (0.5 * t));
    bottom - top
}

/// In the plane y = 0, normal +y, its front edge at z = 0 facing the camera.
const EDGE_ON_OBJ: &str = "v -1 0 0\nv 1 0 0\nv 0 0 -0.5\nf 1 2 3\n";

#[test]
fn an_edge_on_fragment_is_a_band_as_tall_as_its_thickness() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (loaded, built) = triangle_scene(tmp.path(), "flat", EDGE_ON_OBJ, "");
    assert_eq!(built.simulation.fragments.len(), 1);
    let (flat, _) = draw(ctx, &loaded, &built);
    assert!(
        covered(&flat) <= WIDTH as usize,
        "{} pixels",
        covered(&flat)
    );
    let t = 0.2;
    let (loaded, built) = triangle_scene(
        tmp.path(),
        "thick",
        EDGE_ON_OBJ,
        &format!("thickness = {t}"),
    );
    let (thick, view) = draw(ctx, &loaded, &built);
    // The front side, x in [-1, 1] at z = 0, is nearest: its height is the band's.
    let expected = projected_height(&view, Vec3::ZERO, t);
    assert!(expected > 10.0, "{expected} px");
    let (left, _) = project(&view, Vec3::new(-0.9, 0.0, 0.0));
    let (right, _) = project(&view, Vec3::new(0.9, 0.0, 0.0));
    for x in [left as u32, WIDTH / 2, right as u32] {
        let h = column(&thick, x) as f32;
        assert!(
            (h - expected).abs() <= 2.0,
            "column {x}: {h} px, expected {expected}"
        );
    }
    // Nothing lit outside the band (plus a pixel of rounding either side).
    let band = (expected / 2.0).ceil() as u32 + 1;
    let centre = HEIGHT / 2;
    for y in (0..centre - band).chain(centre + band..HEIGHT) {
        for x in 0..WIDTH {
            let i = ((y * WIDTH + x) * 4) as usize;
            assert!(!lit(&thick.rgba[i..]), "pixel ({x}, {y}) outside the band");
        }
    }
}

/// Facing the camera in the plane z = 0.
const FACE_ON_OBJ: &str = "v -1 -0.6 0\nv 1 -0.6 0\nv 0 0.9 0\nf 1 2 3\n";

#[test]
fn a_face_on_fragment_shows_its_cap_where_the_flat_one_was() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (loaded, built) = triangle_scene(tmp.path(), "flat", FACE_ON_OBJ, "");
    let (flat, _) = draw(ctx, &loaded, &built);
    let (loaded, built) = triangle_scene(tmp.path(), "thick", FACE_ON_OBJ, "thickness = 0.02");
    let (thick, _) = draw(ctx, &loaded, &built);
    let n = covered(&flat);
    assert!(n > 5000, "{n} pixels");
    let w = WIDTH as usize;
    fn at(img: &Image, x: usize, y: usize) -> &[u8] {
        let i = (y * img.width as usize + x) * 4;
        &img.rgba[i..i + 4]
    }
    // Pixels whose 5×5 neighbourhood is all inside (or all outside) the flat triangle
    // are the same with thickness: lit alike, within a level or two of lighting from
    // the cap's centre instead of the plane's; only the edge ring may differ.
    let (mut inside, mut ring) = (0, 0);
    for y in 2..HEIGHT as usize - 2 {
        for x in 2..w - 2 {
            let around = (y - 2..=y + 2).flat_map(|y| (x - 2..=x + 2).map(move |x| (x, y)));
            let lit_around = around.filter(|&(x, y)| lit(at(&flat, x, y))).count();
            let (a, b) = (at(&flat, x, y), at(&thick, x, y));
            if lit_around == 25 {
                inside += 1;
                let d = (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0);
                assert!(d <= 2, "({x}, {y}): {a:?} vs {b:?}");
            } else if lit_around == 0 {
                assert!(!lit(b), "({x}, {y}) lit outside the triangle");
            } else {
                ring += usize::from(lit(a) != lit(b));
            }
        }
    }
    assert!(inside > n / 2, "{inside} of {n}");
    // The front cap is 1 % nearer than the plane: at most a pixel ring around it.
    assert!(ring < 3 * (WIDTH as usize), "{ring} ring pixels differ");
}

/// Centroid at the origin, in the plane z = 0 at rest.
const SPUN_OBJ: &str = "v -1 -0.5 0\nv 1 -0.5 0\nv 0 1 0\nf 1 2 3\n";

/// The spun triangle: rigid fragments with rotation, turned a quarter about x (so
/// edge-on, in the plane y = 0, its apex toward the camera at z = 1).
fn spun(dir: &Path, name: &str, extra: &str) -> (LoadedScene, BuiltScene) {
    let (mut loaded, _) = triangle_scene(dir, name, SPUN_OBJ, extra);
    loaded.scene.physics = Some(exploder_sim::scene::PhysicsSpec {
        rotation: true,
        ..Default::default()
    });
    let mut built = loaded.build().expect("the rigid scene builds");
    let f = &mut built.simulation.fragments;
    assert!(f.rotates());
    f.set_spin(
        0,
        Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
        Vec3::ZERO,
    );
    (loaded, built)
}

#[test]
fn a_rigid_fragment_turned_edge_on_shows_its_thickness() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (loaded, built) = spun(tmp.path(), "flat", "");
    let corners = built.simulation.fragments.vertices(0);
    let apex = corners
        .into_iter()
        .max_by(|a, b| a.z.total_cmp(&b.z))
        .expect("three corners");
    assert!((apex - Vec3::Z).length() < 1e-5, "apex at {apex}");
    let (flat, _) = draw(ctx, &loaded, &built);
    assert!(
        covered(&flat) <= WIDTH as usize,
        "{} pixels",
        covered(&flat)
    );
    let t = 0.15;
    let (loaded, built) = spun(tmp.path(), "thick", &format!("thickness = {t}"));
    let (thick, view) = draw(ctx, &loaded, &built);
    // The apex, nearest to the camera, gives the tallest column: the side faces meet
    // there in a vertical edge of length t.
    let (x, _) = project(&view, apex);
    let expected = projected_height(&view, apex, t);
    let h = column(&thick, x as u32) as f32;
    assert!((h - expected).abs() <= 2.0, "{h} px, expected {expected}");
    assert!(
        covered(&thick) > 20 * WIDTH as usize / 4,
        "{}",
        covered(&thick)
    );
}

/// two_bombs, unsubdivided, its mesh named by absolute path, with `render_extra` added
/// to its `[render]`, written into `dir`.
fn two_bombs_with(dir: &Path, name: &str, render_extra: &str) -> PathBuf {
    let src = repo_root().join("assets/scenes/two_bombs.toml");
    let mut scene = LoadedScene::load(&src).expect("two_bombs loads").scene;
    scene.mesh.path = repo_root().join("assets/bunny.obj");
    scene.mesh.subdivision = 1.into();
    let text = scene.to_toml_string();
    assert!(text.contains("[render]\n"), "{text}");
    let text = text.replacen("[render]\n", &format!("[render]\n{render_extra}\n"), 1);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write the scene");
    path
}

/// `exploder render` of `scene` for 3 frames from t = 0.4 (the bunny already blown
/// apart), 160×120 with `engine`; the frames' bytes.
fn render_bytes(dir: &Path, scene: &Path, engine: &str) -> Vec<Vec<u8>> {
    let out = dir.join(format!(
        "{}-{engine}",
        scene
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene")
    ));
    let o = exploder(&[
        "render",
        &scene.display().to_string(),
        "-o",
        &out.display().to_string(),
        "--frames",
        "30",
        "--size",
        "160x120",
        "--engine",
        engine,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    [0, 15, 29]
        .iter()
        .map(|k| {
            let p = out.join(format!("frame_{k:05}.png"));
            let img = read_png(&p).expect("a frame");
            img.rgba
        })
        .collect()
}

#[test]
fn thickness_zero_draws_the_frames_of_a_scene_without_the_key() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let plain = two_bombs_with(tmp.path(), "plain", "");
    let zero = two_bombs_with(tmp.path(), "zero", "thickness = 0.0");
    let thick = two_bombs_with(tmp.path(), "thick", "thickness = 0.03");
    for engine in ["cpu", "gpu"] {
        let a = render_bytes(tmp.path(), &plain, engine);
        let b = render_bytes(tmp.path(), &zero, engine);
        assert!(a == b, "{engine}: thickness 0 changed the frames");
        let c = render_bytes(tmp.path(), &thick, engine);
        for (k, (a, c)) in a.iter().zip(&c).enumerate() {
            assert!(a != c, "{engine}: frame {k} the same with thickness 0.03");
        }
    }
}

#[test]
fn bad_thickness_values_are_refused_naming_the_key() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for bad in ["-0.1", "nan", "inf"] {
        let scene = two_bombs_with(tmp.path(), "bad", &format!("thickness = {bad}"));
        let out = tmp.path().join("frames").display().to_string();
        let o = exploder(&["render", &scene.display().to_string(), "-o", &out]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        let expected = format!("error: {}: render.thickness", scene.display());
        assert!(err.contains(&expected), "{bad}: {err}");
        assert!(!tmp.path().join("frames").exists(), "{bad}: frames written");
    }
}
