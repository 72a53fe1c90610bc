//! What the viewer tests share: the harness on a software adapter, input helpers and
//! a point-to-triangle distance.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use egui::accesskit::Role;
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use exploder_sim::LoadedScene;
use exploder_viewer::{AppConfig, ExploderApp};
use glam::Vec3;

pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped scene, by a path relative to the crate (the tests' working folder), so
/// the snapshot shows the same paths wherever the project is checked out.
pub fn two_bombs() -> LoadedScene {
    LoadedScene::load(Path::new("../../assets/scenes/two_bombs.toml")).unwrap()
}

/// True when a wgpu adapter exists; without one, skips (prints why) or, under
/// `CI=true`, fails.
pub fn have_adapter() -> bool {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    if !adapters.is_empty() {
        return true;
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    assert!(
        !ci,
        "no GPU adapter under CI=true: install mesa-vulkan-drivers (lavapipe)"
    );
    eprintln!("skipped: no GPU adapter (install mesa-vulkan-drivers)");
    false
}

/// The harness on kittest's software-first adapter choice, with the device the
/// viewer asks for; the app draws on the same device the harness renders with.
pub fn harness(loaded: LoadedScene) -> Harness<'static, ExploderApp> {
    let mut setup = egui_kittest::wgpu::default_wgpu_setup();
    if let egui_wgpu::WgpuSetup::CreateNew(new) = &mut setup {
        new.device_descriptor = std::sync::Arc::new(exploder_viewer::device_descriptor);
    }
    let state =
        egui_kittest::wgpu::create_render_state(setup, egui_wgpu::RendererOptions::PREDICTABLE);
    harness_on(state, loaded)
}

/// The harness drawing with `state`'s device, the app on the same device, settled.
pub fn harness_on(
    state: egui_wgpu::RenderState,
    loaded: LoadedScene,
) -> Harness<'static, ExploderApp> {
    let app = ExploderApp::new(Some(state.clone()), loaded, AppConfig::default()).unwrap();
    let mut h = Harness::builder()
        .with_size([1280.0, 720.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            state,
        ))
        .build_ui_state(|ui, app: &mut ExploderApp| app.ui(ui), app);
    settle(&mut h);
    h
}

/// Applies pending edits, simulates to the target frame and lays the UI out again.
pub fn settle(h: &mut Harness<'static, ExploderApp>) {
    for _ in 0..2 {
        h.state_mut().settle();
        h.run_steps(2);
    }
}

pub fn click_at(h: &mut Harness<'static, ExploderApp>, pos: Pos2) {
    h.event(Event::PointerMoved(pos));
    h.run_steps(1);
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::default(),
        });
    }
    h.run_steps(2);
}

/// Replaces the text of the text field labelled `label` and clicks `button`.
pub fn enter_path(h: &mut Harness<'static, ExploderApp>, label: &str, path: &Path, button: &str) {
    // The Files section sits low in the side panel: scrolled into view first.
    h.get_by_role_and_label(Role::TextInput, label)
        .scroll_to_me();
    h.run_steps(1);
    let field = h.get_by_role_and_label(Role::TextInput, label);
    field.focus();
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, label)
        .type_text(&path.display().to_string());
    h.run_steps(1);
    h.get_by_label(button).scroll_to_me();
    h.run_steps(1);
    h.get_by_label(button).click();
    h.run_steps(2);
    settle(h);
}

/// Distance from `p` to the triangle `(a, b, c)` (closest point by region, after
/// Ericson, "Real-Time Collision Detection" §5.1.5).
pub fn point_triangle_distance(p: Vec3, [a, b, c]: [Vec3; 3]) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return p.distance(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return p.distance(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return p.distance(a + ab * (d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return p.distance(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return p.distance(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return p.distance(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    p.distance(a + ab * (vb * denom) + ac * (vc * denom))
}

/// A snapshot with the Stats section masked (timings differ from run to run). Up to
/// 0.2 % of the pixels may differ: lavapipe (Vulkan) and llvmpipe (GL) rasterise a
/// few triangle edges differently.
pub fn snapshot(h: &mut Harness<'static, ExploderApp>, name: &str) {
    let stats = h.get_by_label("Stats").rect();
    let side = h.state().viewport().rect().min.x;
    h.mask(egui::Rect::from_min_max(
        Pos2::new(0.0, stats.min.y),
        Pos2::new(side, 720.0),
    ));
    let options = egui_kittest::SnapshotOptions::new().max_failed_pixels(1800);
    h.snapshot_options(name, &options);
}

/// A file dropped on the window, as the windowing integration hands it over.
#[derive(Debug)]
pub struct Dropped(pub PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}
