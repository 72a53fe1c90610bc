//! The viewer in a page's canvas (wasm32): `exploder.startViewer` and the handle's
//! methods, over [`exploder_viewer::web`].

use std::path::Path;
use std::sync::Arc;

use exploder_engine::EngineKind;
use exploder_sim::LoadedScene;
use exploder_sim::mesh::LoadOptions;
use exploder_viewer::web::WebHandle;
use wasm_bindgen::prelude::*;

use crate::js::memory_files;
use crate::session::WebError;

/// The running viewer of a page.
#[wasm_bindgen]
pub struct Viewer {
    handle: WebHandle,
}

fn js(e: WebError) -> JsValue {
    JsError::new(&e.to_string()).into()
}

/// Starts the viewer in the canvas with id `canvas_id` on scene `scene_toml` (named
/// `name`), its mesh read from `files`, on engine `engine` (`auto`, `cpu` or `gpu`;
/// `auto`: the GPU engine on a hardware adapter, as on the desktop).
#[wasm_bindgen(js_name = startViewer)]
pub async fn start_viewer(
    canvas_id: String,
    scene_toml: String,
    name: String,
    files: JsValue,
    engine: String,
) -> Result<Viewer, JsValue> {
    let engine: EngineKind = engine
        .parse()
        .map_err(|e: <EngineKind as std::str::FromStr>::Err| js(WebError::new(e.to_string())))?;
    let canvas = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(&canvas_id))
        .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        .ok_or_else(|| js(WebError::new(format!("no canvas with id {canvas_id:?}"))))?;
    let files = memory_files(&files).map_err(js)?;
    let loaded =
        LoadedScene::from_text(&scene_toml, Path::new(&name)).map_err(|e| js(WebError::from(e)))?;
    let options = LoadOptions {
        files: Some(Arc::new(files)),
        ..LoadOptions::default()
    };
    let handle = exploder_viewer::web::start(canvas, loaded, options, engine).await?;
    Ok(Viewer { handle })
}

#[wasm_bindgen]
impl Viewer {
    /// The engine and the adapter the viewer draws with, in words.
    pub fn describe(&self) -> Result<String, JsValue> {
        self.handle.backend()
    }

    /// Pauses and simulates to `seconds`; the frame shown.
    #[wasm_bindgen(js_name = stepTo)]
    pub fn step_to(&self, seconds: f64) -> Result<f64, JsValue> {
        self.handle.step_to(seconds).map(|f| f as f64)
    }

    /// The fragments' corners at the frame shown: a Promise of a `Float32Array`, 9
    /// floats per fragment as `exploder.positions` gives them.
    pub fn positions(&self) -> Result<js_sys::Promise, JsValue> {
        let read = self.handle.positions()?;
        Ok(wasm_bindgen_futures::future_to_promise(async move {
            let corners = read.await?;
            Ok(js_sys::Float32Array::from(&corners[..]).into())
        }))
    }

    /// Plays (`true`) or pauses the animation, as the timeline's play button does; the
    /// frame the engine is at.
    #[wasm_bindgen(js_name = setPlaying)]
    pub fn set_playing(&self, on: bool) -> Result<f64, JsValue> {
        self.handle.set_playing(on).map(|f| f as f64)
    }

    /// The frame the engine is at.
    pub fn frame(&self) -> Result<f64, JsValue> {
        self.handle.frame().map(|f| f as f64)
    }

    /// Asks for a repaint on the next animation frame.
    pub fn draw(&self) {
        self.handle.draw();
    }

    /// Frames drawn so far (grows once a requested frame is on the canvas).
    #[wasm_bindgen(js_name = framesDrawn)]
    pub fn frames_drawn(&self) -> Result<f64, JsValue> {
        self.handle.frames_drawn().map(|f| f as f64)
    }

    /// Opens scene `text` named `name` with `files`.
    #[wasm_bindgen(js_name = openScene)]
    pub fn open_scene(&self, text: &str, name: &str, files: JsValue) -> Result<(), JsValue> {
        let files = memory_files(&files).map_err(js)?;
        self.handle.open_scene(text, name, files)
    }

    /// Replaces the mesh with `mesh` (a key of `files`, added to the files held).
    #[wasm_bindgen(js_name = replaceMesh)]
    pub fn replace_mesh(&self, mesh: &str, files: JsValue) -> Result<(), JsValue> {
        let files = memory_files(&files).map_err(js)?;
        self.handle.replace_mesh(mesh, &files)
    }

    /// The scene as TOML with the current camera, for a download.
    #[wasm_bindgen(js_name = sceneToml)]
    pub fn scene_toml(&self) -> Result<String, JsValue> {
        self.handle.scene_toml()
    }

    /// The viewer's last error message, if any.
    pub fn error(&self) -> Result<Option<String>, JsValue> {
        self.handle.error()
    }
}
