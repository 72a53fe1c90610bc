//! The vertex-buffer draw path (`DrawPath::VertexBuffers`, WebGL2's): a device with
//! WebGL2's limits (no storage buffers in any stage) picks it, builds it and draws with
//! no validation error, and its picture of the two-bombs bunny covers the pixels of the
//! main path's picture in nearly the same colours, at rest and mid-explosion (shadows off:
//! the vertex path draws none).
//!
//! Without a GPU adapter the GPU tests print a notice and pass, except in CI (`CI=true`)
//! where they fail. Run them on both backends with `WGPU_BACKEND=vulkan` and `=gl`.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_engine::Engine;
use exploder_gpu::GpuContext;
use exploder_render::output::write_png;
use exploder_render::{CornerBuffer, CpuFragments, DrawPath, Image, Offscreen, View};
use exploder_sim::LoadedScene;
use exploder_tests::gpu::{failure_dir, gpu, repo_root};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

/// The two-bombs bunny (unsubdivided) with its engine at time 0; no grid or ground, so
/// that only fragments cover pixels, and no shadows (the vertex path has none).
fn bunny() -> (View, Engine) {
    let mut loaded = LoadedScene::load(&repo_root().join("assets/scenes/two_bombs.toml")).unwrap();
    loaded.scene.mesh.subdivision = 1.into();
    let built = loaded.build().unwrap();
    let mut view = View::for_built(&loaded.scene, &built, WIDTH as f32 / HEIGHT as f32);
    view.style.grid = false;
    view.style.ground = None;
    view.style.shadows = false;
    (view, Engine::cpu_engine(built.simulation))
}

/// A device on `ctx`'s adapter with WebGL2's limits: no storage buffers, 16 KiB uniform
/// blocks, 2048² textures, vertex strides of 255 bytes at most.
fn webgl2_device(ctx: &GpuContext, max_buffer_size: Option<u64>) -> (wgpu::Device, wgpu::Queue) {
    let mut limits =
        wgpu::Limits::downlevel_webgl2_defaults().using_resolution(ctx.adapter.limits());
    if let Some(max) = max_buffer_size {
        limits.max_buffer_size = max;
    }
    let desc = wgpu::DeviceDescriptor {
        label: Some("exploder test: WebGL2 limits"),
        required_limits: limits,
        ..Default::default()
    };
    pollster::block_on(ctx.adapter.request_device(&desc)).unwrap()
}

/// Which pixels differ from the top-left one (the background) by more than 2 levels in
/// some channel.
fn covered(img: &Image) -> Vec<bool> {
    let bg = img.rgba[..3].to_vec();
    img.rgba
        .chunks_exact(4)
        .map(|p| p[..3].iter().zip(&bg).any(|(a, b)| a.abs_diff(*b) > 2))
        .collect()
}

fn save(images: &[(&Image, &str)]) {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    for (img, name) in images {
        write_png(img, &dir.join(name)).unwrap();
    }
    eprintln!("wrote the frames to {}", dir.display());
}

#[test]
fn a_device_with_webgl2_limits_draws_the_bunny_from_vertex_buffers_like_the_main_path() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (view, mut engine) = bunny();
    let (device, queue) = webgl2_device(ctx, None);
    assert_eq!(
        DrawPath::for_device(&ctx.adapter, &device),
        DrawPath::VertexBuffers
    );
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut flat = Offscreen::with_path(
        &device,
        1,
        WIDTH,
        HEIGHT,
        view.clone(),
        1,
        DrawPath::VertexBuffers,
    )
    .unwrap();
    let mut corners = CornerBuffer::new();
    assert!(pollster::block_on(scope.pop()).is_none(), "pipelines built");
    let mut main = Offscreen::with_samples(&ctx.device, 1, WIDTH, HEIGHT, view, 1).unwrap();
    let mut frames = Vec::new();
    // t = 0 and t = 1 s (after the first bomb).
    for step in [0, (1.0 / engine.cpu().step_size()).round() as u64] {
        engine.advance_to_step(step).unwrap();
        corners.upload(&device, &queue, &engine.corners().unwrap());
        assert_eq!(corners.fragments(), engine.cpu().fragments.len());
        let b = flat.render_corners(&device, &queue, &corners, &[]).unwrap();
        let fragments = CpuFragments::new(&ctx.device, &main.renderer, &engine.cpu().fragments);
        let a = main
            .render(&ctx.device, &ctx.queue, fragments.bindings(), &[])
            .unwrap();
        frames.push((a, b));
    }
    for (k, (a, b)) in frames.iter().enumerate() {
        let (ma, mb) = (covered(a), covered(b));
        let count = ma.iter().filter(|&&c| c).count();
        let differ = ma.iter().zip(&mb).filter(|(x, y)| x != y).count();
        // Mean difference over the pixels both cover, per channel.
        let (mut sum, mut both) = (0u64, 0u64);
        for (i, _) in ma
            .iter()
            .zip(&mb)
            .enumerate()
            .filter(|(_, (x, y))| **x && **y)
        {
            let (pa, pb) = (&a.rgba[i * 4..i * 4 + 3], &b.rgba[i * 4..i * 4 + 3]);
            sum += pa
                .iter()
                .zip(pb)
                .map(|(x, y)| u64::from(x.abs_diff(*y)))
                .sum::<u64>();
            both += 3;
        }
        let mean = sum as f64 / both.max(1) as f64;
        let ok = count > 3_000 && differ * 100 <= count && mean <= 1.0;
        if !ok {
            save(&[
                (a, &format!("main_{k}.png")),
                (b, &format!("vertex_path_{k}.png")),
            ]);
        }
        assert!(count > 3_000, "frame {k}: the bunny covers {count} pixels");
        assert!(
            differ * 100 <= count,
            "frame {k}: {differ} of {count} covered pixels differ in coverage"
        );
        eprintln!("frame {k}: {count} pixels covered, {differ} differ, colours by {mean:.3}");
        assert!(
            mean <= 1.0,
            "frame {k}: colours differ by {mean:.2} levels on average"
        );
    }
    // The explosion moved fragments: the vertex path's two frames differ in coverage.
    let (b0, b1) = (&frames[0].1, &frames[1].1);
    let moved = covered(b0)
        .iter()
        .zip(covered(b1))
        .filter(|(x, y)| **x != *y)
        .count();
    assert!(
        moved > 2_000,
        "only {moved} pixels changed coverage from t = 0 to 1 s"
    );
}

/// The vertex path's picture of `corners` on `device`, and the buffers they took.
fn draw_corners(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    view: &View,
    corners: &[f32],
) -> (Image, usize) {
    let path = DrawPath::VertexBuffers;
    let mut off = Offscreen::with_path(device, 1, WIDTH, HEIGHT, view.clone(), 1, path).unwrap();
    let mut buffer = CornerBuffer::new();
    buffer.upload(device, queue, corners);
    let image = off.render_corners(device, queue, &buffer, &[]).unwrap();
    (image, buffer.buffers())
}

#[test]
fn corners_past_the_devices_buffer_size_are_split_into_buffers_that_draw_the_same_picture() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (view, engine) = bunny();
    let corners = engine.corners().unwrap();
    // 3 674 fragments of 120 bytes: two buffers under 400 000 bytes (the readback of a
    // 320 × 240 frame still fits).
    assert_eq!(corners.len(), 9 * 3_674);
    let (small, small_queue) = webgl2_device(ctx, Some(400_000));
    let (large, large_queue) = webgl2_device(ctx, None);
    let (split, two) = draw_corners(&small, &small_queue, &view, &corners);
    let (whole, one) = draw_corners(&large, &large_queue, &view, &corners);
    assert_eq!((two, one), (2, 1));
    assert!(covered(&whole).iter().filter(|&&c| c).count() > 3_000);
    assert!(
        split.rgba == whole.rgba,
        "the split buffers draw another picture"
    );
}
