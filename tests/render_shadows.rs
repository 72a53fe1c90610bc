//! The key light's shadows (`[render] shadows`), by oracles that need no reference image:
//! a floating fragment's shadow lies where the light's ray through it meets the ground;
//! the ground under the standing bunny darkens while the background stays as it was; bad
//! shadow keys are refused naming the key.
//!
//! Without a GPU adapter the GPU tests print a notice and pass, except in CI (`CI=true`)
//! where they fail. Run them on both backends with `WGPU_BACKEND=vulkan` and `=gl`.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::GpuContext;
use exploder_render::output::write_png;
use exploder_render::uniforms::light_directions;
use exploder_render::{Camera, CpuFragments, Image, Offscreen, Style, View};
use exploder_sim::{Fragments, LoadedScene};
use exploder_tests::cli::{assert_user_error, run_in_root};
use exploder_tests::gpu::{failure_dir, gpu, repo_root};
use glam::{Vec3, Vec4Swizzles};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

fn draw(ctx: &GpuContext, view: View, fragments: &Fragments) -> Image {
    let mut off = Offscreen::new(&ctx.adapter, &ctx.device, WIDTH, HEIGHT, view, 1).unwrap();
    let frags = CpuFragments::new(&ctx.device, &off.renderer, fragments);
    off.render(&ctx.device, &ctx.queue, frags.bindings(), &[])
        .unwrap()
}

fn luma(img: &Image, x: u32, y: u32) -> f64 {
    let i = ((y * img.width + x) * 4) as usize;
    let p = &img.rgba[i..i + 3];
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

/// Where `p` lands in the image, in pixels (x right, y down; pixel centres at +0.5).
fn project(view: &View, p: Vec3) -> (f64, f64) {
    let clip = view.camera.view_projection(WIDTH as f32 / HEIGHT as f32) * p.extend(1.0);
    let ndc = clip.xy() / clip.w;
    (
        ((ndc.x + 1.0) * 0.5 * WIDTH as f32) as f64,
        ((1.0 - ndc.y) * 0.5 * HEIGHT as f32) as f64,
    )
}

/// A view of the ground at height 0, looking down from above and in front.
fn ground_view(shadows: bool, bounds: (Vec3, Vec3)) -> View {
    View {
        camera: Camera::looking_at(Vec3::new(0.0, 4.0, 2.5), Vec3::ZERO, 40.0, bounds),
        style: Style {
            ground: Some(0.0),
            shadows,
            ..Style::default()
        },
        bounds,
        look: None,
        fragment_area: 0.0,
    }
}

#[test]
fn a_floating_fragments_shadow_lies_where_the_light_ray_meets_the_ground() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    // One level triangle 0.8 above the ground, facing up (lit by the key from above).
    let h = 0.8;
    let tri = [
        Vec3::new(-0.15, h, 0.1),
        Vec3::new(0.15, h, 0.1),
        Vec3::new(0.0, h, -0.16),
    ];
    let frags = Fragments::from_triangles(&[tri]);
    // The bounds the view is framed on (the ground square, the shadow map's reach).
    let bounds = (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 1.0, 1.0));
    let on = draw(ctx, ground_view(true, bounds), &frags);
    let off = draw(ctx, ground_view(false, bounds), &frags);
    // The shadow: pixels darker with shadows, weighted by how much darker.
    let (mut sx, mut sy, mut sw, mut n) = (0.0, 0.0, 0.0, 0);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let d = luma(&off, x, y) - luma(&on, x, y);
            if d > 4.0 {
                sx += d * (x as f64 + 0.5);
                sy += d * (y as f64 + 0.5);
                sw += d;
                n += 1;
            }
        }
    }
    assert!(n > 50, "a shadow of some size is drawn: {n} pixels");
    let (cx, cy) = (sx / sw, sy / sw);
    // The centroid of the triangle's shadow is the shadow of its centroid (an affine map):
    // the centroid moved along the key light's ray down to the ground plane, which the
    // renderer draws 2e-3 bounding radii below its height to keep it under resting debris.
    let view = ground_view(true, bounds);
    let [key, _] = light_directions(&view.camera);
    assert!(key.y > 0.1, "the key light is above: {key}");
    let c = (tri[0] + tri[1] + tri[2]) / 3.0;
    let ground = -2e-3 * exploder_render::camera::bounds_radius(bounds);
    let hit = c - key * ((c.y - ground) / key.y);
    let (ex, ey) = project(&view, hit);
    let miss = ((cx - ex).powi(2) + (cy - ey).powi(2)).sqrt();
    assert!(
        miss <= 1.0,
        "shadow centroid ({cx:.2}, {cy:.2}) vs the light ray's ground point ({ex:.2}, {ey:.2}): {miss:.2} px"
    );
    // And the fragment itself, facing the light, does not shadow itself.
    let (fx, fy) = project(&view, c);
    let (fx, fy) = (fx as u32, fy as u32);
    assert_eq!(
        luma(&on, fx, fy),
        luma(&off, fx, fy),
        "the lit fragment keeps its colour"
    );
}

/// The two-bombs bunny at rest (unsubdivided) on a ground at its feet.
fn standing_bunny(shadows: bool) -> (View, Fragments) {
    let mut loaded = LoadedScene::load(&repo_root().join("assets/scenes/two_bombs.toml")).unwrap();
    loaded.scene.mesh.subdivision = 1.into();
    let built = loaded.build().unwrap();
    let bounds = built.mesh.bounds();
    let mut view = View::for_built(&loaded.scene, &built, WIDTH as f32 / HEIGHT as f32);
    view.style.ground = Some(bounds.0.y);
    view.style.shadows = shadows;
    (view, built.simulation.fragments)
}

#[test]
fn the_ground_under_the_standing_bunny_darkens_and_the_background_does_not_change() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (view_on, frags) = standing_bunny(true);
    let (view_off, _) = standing_bunny(false);
    let on = draw(ctx, view_on.clone(), &frags);
    let off = draw(ctx, view_off, &frags);
    // The shadow: pixels clearly darker with shadows than without.
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0u32);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            if luma(&off, x, y) - luma(&on, x, y) > 10.0 {
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
                n += 1;
            }
        }
    }
    if n < 200 {
        let dir = failure_dir();
        std::fs::create_dir_all(&dir).unwrap();
        write_png(&on, &dir.join("bunny_shadows_on.png")).unwrap();
        write_png(&off, &dir.join("bunny_shadows_off.png")).unwrap();
        eprintln!("wrote the two frames to {}", dir.display());
    }
    assert!(
        n >= 200,
        "the bunny casts a shadow of some size: {n} pixels"
    );
    // It falls away from the light: from the bunny's feet, toward where the light's ray
    // through its middle meets the ground.
    let (lo, hi) = view_on.bounds;
    let feet = Vec3::new((lo.x + hi.x) * 0.5, lo.y, (lo.z + hi.z) * 0.5);
    let [key, _] = light_directions(&view_on.camera);
    let mid = Vec3::new(feet.x, (lo.y + hi.y) * 0.5, feet.z);
    let (ax, ay) = project(&view_on, feet);
    let (bx, by) = project(&view_on, mid - key * ((mid.y - lo.y) / key.y));
    let (cx, cy) = (sx / n as f64 - ax, sy / n as f64 - ay);
    let along = cx * (bx - ax) + cy * (by - ay);
    assert!(
        along > 0.0,
        "the shadow's centre ({cx:.1}, {cy:.1}) from the feet lies away from the light ({:.1}, {:.1})",
        bx - ax,
        by - ay
    );
    // The background (the top rows, above the horizon) is byte for byte the same.
    let row = (WIDTH * 4) as usize;
    assert_eq!(
        &on.rgba[..row * 10],
        &off.rgba[..row * 10],
        "background unchanged"
    );
    // Shadows only darken: no pixel gets brighter than without them.
    let brighter = (0..HEIGHT)
        .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
        .filter(|&(x, y)| luma(&on, x, y) > luma(&off, x, y) + 0.5)
        .count();
    assert_eq!(brighter, 0, "pixels brighter with shadows");
}

#[test]
fn bad_shadow_keys_are_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let bunny = repo_root().join("assets/bunny.obj");
    let cases = [
        ("shadow_resolution = 1000", "render.shadow_resolution"),
        ("shadow_resolution = 0", "render.shadow_resolution"),
        ("shadow_resolution = 16384", "render.shadow_resolution"),
        ("shadow_softness = -1.0", "render.shadow_softness"),
        ("shadow_softness = 9.0", "render.shadow_softness"),
        ("shadow_softness = nan", "render.shadow_softness"),
        ("shadows = 1", "shadows"),
    ];
    for (i, (line, key)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.toml"));
        let scene = format!(
            "[mesh]\npath = {:?}\n[[bomb]]\nposition = [0, 0, 0]\n[render]\n{line}\n",
            bunny.to_str().unwrap()
        );
        std::fs::write(&path, scene).unwrap();
        let p = path.to_str().unwrap();
        let o = run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), &["simulate", p]);
        assert_user_error(&o, p, key);
    }
}
