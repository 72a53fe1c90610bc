//! The browser's entry point (wasm32): the viewer in a page's canvas through
//! `eframe::WebRunner`, on the device the desktop viewer asks for
//! ([`crate::device_descriptor`]), WebGPU where the browser has it, else WebGL 2 (where
//! the 3D view takes the renderer's vertex-buffer path, `exploder_render::DrawPath`: no
//! shadows, textures, prisms or motion blur). The engine follows the desktop's rule: the
//! GPU engine on WebGPU with a hardware adapter (or when asked for), else the CPU
//! engine, single-threaded; WebGL 2 has no compute, so there it is always the CPU's.
//!
//! The page's own JS API (`#[wasm_bindgen]`) lives in `crates/web`; this module gives it
//! [`start`] and a [`WebHandle`] of plain Rust methods.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

use eframe::wasm_bindgen::JsValue;
use eframe::web_sys::HtmlCanvasElement;
use exploder_sim::LoadedScene;
use exploder_sim::mesh::{LoadOptions, MemoryFiles};

use crate::app::{AppConfig, ExploderApp};

/// The running viewer of a page.
pub struct WebHandle {
    runner: eframe::WebRunner,
    ctx: Rc<RefCell<Option<egui::Context>>>,
}

/// The app as the page's runner holds it: [`ExploderApp`] reachable from the handle
/// (`eframe::WebRunner::app_mut`, which needs `as_any_mut`, a wasm32-only method).
struct PageApp(ExploderApp);

impl eframe::App for PageApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.0.ui(ui);
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
}

/// eframe's wgpu setup for a page: WebGPU first (in a secure context), WebGL 2 when the
/// browser has no WebGPU adapter, and the viewer's device on either.
fn web_options() -> eframe::WebOptions {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
    setup.device_descriptor = Arc::new(crate::device_descriptor);
    eframe::WebOptions {
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Starts the viewer in `canvas` on `loaded`, reading its mesh and colliders under
/// `options` (a page hands its files in [`LoadOptions::files`]), on `engine`. Fails
/// when the graphics cannot start or the scene does not build (the message says why).
pub async fn start(
    canvas: HtmlCanvasElement,
    loaded: LoadedScene,
    options: LoadOptions,
    engine: exploder_engine::EngineKind,
) -> Result<WebHandle, JsValue> {
    let config = AppConfig {
        load: options,
        engine,
        ..AppConfig::default()
    };
    let ctx: Rc<RefCell<Option<egui::Context>>> = Rc::default();
    let slot = ctx.clone();
    let runner = eframe::WebRunner::new();
    runner
        .start(
            canvas,
            web_options(),
            Box::new(move |cc| {
                slot.replace(Some(cc.egui_ctx.clone()));
                let app = ExploderApp::from_creation_context(cc, loaded, config)?;
                Ok(Box::new(PageApp(app)))
            }),
        )
        .await?;
    Ok(WebHandle { runner, ctx })
}

/// Why the handle cannot reach the app.
fn gone() -> JsValue {
    JsValue::from_str("the viewer has stopped (it panicked or was destroyed)")
}

impl WebHandle {
    /// Runs `f` on the app and asks for a repaint; fails once the viewer has stopped.
    fn with_app<R>(&self, f: impl FnOnce(&mut ExploderApp) -> R) -> Result<R, JsValue> {
        let r = {
            let mut app = self.runner.app_mut::<PageApp>().ok_or_else(gone)?;
            f(&mut app.0)
        };
        self.draw();
        Ok(r)
    }

    /// The engine and adapter in use, e.g. `"cpu engine; adapter … (BrowserWebGpu)"`, or
    /// why the 3D view is not drawn.
    pub fn backend(&self) -> Result<String, JsValue> {
        self.with_app(|app| app.backend_summary())
    }

    /// Pauses at the frame nearest `seconds` and simulates to it at once; returns that
    /// frame. The picture follows on the next drawn frame ([`Self::frames_drawn`]).
    pub fn step_to(&self, seconds: f64) -> Result<u64, JsValue> {
        self.with_app(|app| app.seek(seconds))
    }

    /// The three corners of every fragment at the frame shown, 9 floats each in the
    /// vertex order of `exploder simulate --dump-obj`; with the GPU engine a device copy
    /// made now and read once the page's event loop has run.
    pub fn positions(
        &self,
    ) -> Result<
        impl std::future::Future<Output = Result<Vec<f32>, JsValue>> + 'static + use<>,
        JsValue,
    > {
        let read = self.with_app(|app| app.engine().fragments_later())?;
        let read = read.map_err(|e| JsValue::from_str(&e))?;
        Ok(async move {
            let f = read.await.map_err(|e| JsValue::from_str(&e))?;
            Ok(exploder_engine::corners(&f))
        })
    }

    /// Plays (`true`) or pauses the animation; returns the frame the engine is at.
    pub fn set_playing(&self, on: bool) -> Result<u64, JsValue> {
        self.with_app(|app| {
            app.set_playing(on);
            app.frame()
        })
    }

    /// The frame the engine is at.
    pub fn frame(&self) -> Result<u64, JsValue> {
        self.with_app(|app| app.frame())
    }

    /// Asks for a frame to be drawn (on the page's next animation frame).
    pub fn draw(&self) {
        if let Some(ctx) = self.ctx.borrow().as_ref() {
            ctx.request_repaint();
        }
    }

    /// UI frames drawn so far: a frame asked for by [`Self::draw`] is on the canvas once
    /// this has grown.
    pub fn frames_drawn(&self) -> Result<u64, JsValue> {
        self.with_app(|app| app.frames_drawn())
    }

    /// Opens scene `text` named `name` (its mesh and colliders are looked up in `files`
    /// relative to `name`'s folder); on failure the previous scene stays and the error
    /// is returned.
    pub fn open_scene(&self, text: &str, name: &str, files: MemoryFiles) -> Result<(), JsValue> {
        self.with_app(|app| {
            app.open_text(text, Path::new(name), Arc::new(files))
                .then_some(())
                .ok_or_else(|| JsValue::from_str(app.error().unwrap_or("could not open")))
        })?
    }

    /// Replaces the mesh by `mesh` (a key of `files`, relative to the scene's folder),
    /// keeping the bombs; `files` join those held.
    pub fn replace_mesh(&self, mesh: &str, files: &MemoryFiles) -> Result<(), JsValue> {
        self.with_app(|app| {
            app.replace_mesh(Path::new(mesh), files)
                .then_some(())
                .ok_or_else(|| JsValue::from_str(app.error().unwrap_or("could not open")))
        })?
    }

    /// The scene with the current camera as TOML, for a download.
    pub fn scene_toml(&self) -> Result<String, JsValue> {
        self.with_app(|app| app.scene_toml())
    }

    /// The error the viewer shows, if any.
    pub fn error(&self) -> Result<Option<String>, JsValue> {
        self.with_app(|app| app.error().map(str::to_owned))
    }

    /// Whether the viewer panicked (the canvas then stays as it was).
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// Stops the viewer and frees its canvas.
    pub fn destroy(&self) {
        self.runner.destroy();
    }
}
