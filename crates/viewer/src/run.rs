//! Opening the window: `exploder view [SCENE] [--exit-after-frames N] [--backend B]`.

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::{Arc, Mutex};

use exploder_gpu::BackendChoice;
use exploder_sim::LoadedScene;

use crate::app::{AppConfig, ExploderApp};
use crate::error::ViewerError;

/// What `exploder view` passes to [`run`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ViewOptions {
    /// The scene to open; [`default_scene_path`] when `None`.
    pub scene: Option<PathBuf>,
    /// Draw this many frames, then close with success (CI smoke runs under Xvfb).
    pub exit_after_frames: Option<u64>,
    /// Graphics API: `auto`, `vulkan`, `gl`, `metal` or `dx12` (`WGPU_BACKEND` when
    /// `None`).
    pub backend: Option<String>,
}

/// `assets/scenes/two_bombs.toml` under the current folder, or under the project
/// this crate was built from when the current folder has none.
pub fn default_scene_path() -> PathBuf {
    let rel = Path::new("assets/scenes/two_bombs.toml");
    if rel.exists() {
        return rel.to_owned();
    }
    let built_from = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel);
    if built_from.exists() {
        built_from
    } else {
        rel.to_owned()
    }
}

/// Opens the viewer on `opts.scene` and returns when the window closes.
pub fn run(opts: ViewOptions) -> Result<(), ViewerError> {
    let config = AppConfig {
        exit_after_frames: opts.exit_after_frames,
        autoplay: opts.exit_after_frames.is_some(),
        ..AppConfig::default()
    };
    run_with(opts, config)
}

/// The adapter to draw with: the best by [`exploder_gpu::context::rank`] (the
/// command line's ranking) among those that can present, honouring
/// `WGPU_ADAPTER_NAME`.
fn pick_adapter(
    adapters: &[wgpu::Adapter],
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, String> {
    let wanted = exploder_gpu::context::wanted_adapter_name();
    exploder_gpu::context::best_adapter(adapters, wanted.as_deref(), |a| {
        surface.is_none_or(|s| a.is_surface_supported(s))
    })
    .cloned()
    .ok_or_else(|| {
        let seen: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        format!(
            "no GPU adapter can draw the window (adapters: {}); install a driver, e.g. `apt-get install mesa-vulkan-drivers`",
            if seen.is_empty() { "none".into() } else { seen.join(", ") }
        )
    })
}

/// The wgpu setup of the window: the chosen backends, the adapter of [`pick_adapter`]
/// and the device of [`device_descriptor`].
fn wgpu_setup(backend: Option<&str>) -> Result<egui_wgpu::WgpuConfiguration, ViewerError> {
    let choice = backend
        .map(BackendChoice::from_str)
        .transpose()?
        .unwrap_or_default();
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends = choice.backends();
    setup.native_adapter_selector = Some(Arc::new(pick_adapter));
    setup.device_descriptor = Arc::new(crate::device_descriptor);
    let present_mode = match std::env::var("EXPLODER_PRESENT_MODE").as_deref() {
        Ok("novsync") => wgpu::PresentMode::AutoNoVsync,
        Ok("mailbox") => wgpu::PresentMode::Mailbox,
        Ok("immediate") => wgpu::PresentMode::Immediate,
        _ => wgpu::PresentMode::AutoVsync,
    };
    Ok(egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        surface: egui_wgpu::SurfaceConfig {
            present_mode,
            desired_maximum_frame_latency: Some(2),
        },
        ..Default::default()
    })
}

/// [`run`] with every [`AppConfig`] setting.
pub fn run_with(opts: ViewOptions, config: AppConfig) -> Result<(), ViewerError> {
    let path = match opts.scene {
        Some(p) => p,
        None => {
            let p = default_scene_path();
            if !p.exists() {
                return Err(ViewerError::DefaultSceneMissing(p));
            }
            p
        }
    };
    let loaded = LoadedScene::load(&path)?;
    // Fail before the window opens when the mesh is broken.
    loaded.build_with(&config.load)?;
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 720.0])
            .with_title(format!("Exploder — {}", path.display()))
            .with_drag_and_drop(true),
        wgpu_options: wgpu_setup(opts.backend.as_deref())?,
        ..Default::default()
    };
    let failure: Arc<Mutex<Option<String>>> = Arc::default();
    let slot = failure.clone();
    let result = eframe::run_native(
        "exploder",
        native,
        Box::new(
            move |cc| match ExploderApp::from_creation_context(cc, loaded, config) {
                Ok(app) => Ok(Box::new(app)),
                Err(e) => {
                    if let Ok(mut s) = slot.lock() {
                        *s = Some(e.clone());
                    }
                    Err(e.into())
                }
            },
        ),
    );
    if let Some(e) = failure.lock().ok().and_then(|mut s| s.take()) {
        return Err(ViewerError::Window(e));
    }
    result.map_err(|e| ViewerError::Window(e.to_string()))
}
