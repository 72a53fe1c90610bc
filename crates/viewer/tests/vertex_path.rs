//! The view on a device with WebGL2's limits (no storage buffers): it takes the
//! renderer's vertex-buffer path instead of refusing to draw, says what that path leaves
//! out, shows the mesh, follows the timeline, and draws a motion-blurred scene sharp.
//!
//! Without any GPU adapter these tests are skipped, except under `CI=true`, where a
//! missing adapter is a failure.
#![allow(clippy::unwrap_used, missing_docs)]

mod support;

use egui_kittest::Harness;
use exploder_sim::LoadedScene;
use exploder_viewer::ExploderApp;
use support::*;

/// The harness as [`harness`] makes it, on a device with WebGL2's limits.
fn webgl2_harness(loaded: LoadedScene) -> Harness<'static, ExploderApp> {
    let mut setup = egui_kittest::wgpu::default_wgpu_setup();
    if let egui_wgpu::WgpuSetup::CreateNew(new) = &mut setup {
        new.device_descriptor = std::sync::Arc::new(|adapter: &wgpu::Adapter| {
            let mut d = exploder_viewer::device_descriptor(adapter);
            d.required_limits =
                wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
            d.required_features = wgpu::Features::empty();
            d
        });
    }
    let state =
        egui_kittest::wgpu::create_render_state(setup, egui_wgpu::RendererOptions::PREDICTABLE);
    assert_eq!(
        state.device.limits().max_storage_buffers_per_shader_stage,
        0
    );
    harness_on(state, loaded)
}

/// The view's pixels (below its help and notice lines) that differ from the
/// background, sampled at the view's top-right corner, by more than 8 levels.
fn mesh_pixels(h: &mut Harness<'static, ExploderApp>) -> Vec<(u32, u32)> {
    let image = h.render().unwrap();
    let rect = h.state().viewport().rect();
    let ppp = image.width() as f32 / h.ctx.content_rect().width();
    let bg = image
        .get_pixel(
            ((rect.max.x - 12.0) * ppp) as u32,
            ((rect.min.y + 60.0) * ppp) as u32,
        )
        .0;
    let xs = (rect.min.x * ppp) as u32..((rect.max.x * ppp) as u32).min(image.width());
    let ys = ((rect.min.y + 80.0) * ppp) as u32..((rect.max.y * ppp) as u32).min(image.height());
    ys.flat_map(|y| xs.clone().map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = image.get_pixel(x, y).0;
            (0..3).any(|c| p[c].abs_diff(bg[c]) > 8)
        })
        .collect()
}

#[test]
fn without_storage_buffers_the_view_draws_the_mesh_from_vertex_buffers() {
    if !have_adapter() {
        return;
    }
    let mut loaded = two_bombs();
    loaded.scene.mesh.subdivision = 1.into();
    let mut h = webgl2_harness(loaded);
    assert_eq!(h.state().viewport().error(), None);
    let summary = h.state().backend_summary();
    assert!(
        summary.ends_with(
            "; vertex-buffer draw path (no storage buffers in the vertex stage): no shadows, textures, prisms or motion blur"
        ),
        "{summary}"
    );
    let rest = mesh_pixels(&mut h);
    assert!(
        rest.len() > 20_000,
        "the bunny covers {} pixels",
        rest.len()
    );
    // At 1.5 s both bombs have thrown fragments about: the covered pixels change.
    h.state_mut().set_target_frame(90);
    settle(&mut h);
    let blown = mesh_pixels(&mut h);
    let moved = blown.iter().filter(|p| !rest.contains(p)).count();
    assert!(moved > 2_000, "only {moved} pixels newly covered at 1.5 s");
    // Motion blur is left out: the blurred frame is drawn sharp, from its middle
    // sub-frame, without an error. With 4 samples that is 1 ms past the frame, within
    // its own step: the same picture.
    let before = h.state().viewport().renders();
    let mut render = h.state().scene().render.clone().unwrap_or_default();
    render.motion_blur_samples = 4;
    h.state_mut().scene_mut().render = Some(render);
    settle(&mut h);
    assert_eq!(h.state().viewport().error(), None);
    assert!(
        h.state().viewport().renders() > before,
        "the blurred frame is drawn"
    );
    let blurred = mesh_pixels(&mut h);
    eprintln!(
        "covered: {} at rest, {} at 1.5 s ({moved} new), {} blurred",
        rest.len(),
        blown.len(),
        blurred.len()
    );
    assert!(
        blurred == blown,
        "the blurred frame is not the middle sub-frame's"
    );
}
