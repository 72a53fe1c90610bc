//! The wasm-bindgen layer: what `www/exploder.js` calls to make `window.exploder`. Scenes
//! live in a registry on the page's one thread and are named to JavaScript by number.

use std::cell::RefCell;
use std::rc::Rc;

use std::sync::Arc;

use exploder_gpu::{BackendChoice, GpuContext};
use exploder_sim::mesh::MemoryFiles;
use js_sys::{Array, Float32Array, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::export::{GltfFiles, GltfRequest, GltfRun};
use crate::session::{WebError, WebScene};

/// The page's WebGPU device, asked for once: `None` inside when the browser gives no
/// adapter (the CPU engine then runs alone).
type Gpu = Option<(Arc<GpuContext>, String)>;

thread_local! {
    static SCENES: RefCell<Vec<Option<Slot>>> = const { RefCell::new(Vec::new()) };
    static GPU: RefCell<Option<Gpu>> = const { RefCell::new(None) };
}

/// The page's GPU context and adapter name, opened on first use.
async fn gpu() -> Gpu {
    if let Some(gpu) = GPU.with_borrow(Clone::clone) {
        return gpu;
    }
    let opened = match GpuContext::new_async(BackendChoice::Auto).await {
        Ok(ctx) => {
            let s = &ctx.summary;
            // Browsers may hide the adapter's description (wgpu's name) from pages.
            let name = if s.name.is_empty() {
                format!("{} {}", s.backend, s.device_type)
            } else {
                s.name.clone()
            };
            Some((Arc::new(ctx), name))
        }
        Err(e) => {
            web_sys::console::info_1(&format!("no WebGPU engine: {e}").into());
            None
        }
    };
    GPU.with_borrow_mut(|g| g.get_or_insert(opened).clone())
}

fn js_error(e: WebError) -> JsError {
    JsError::new(&e.to_string())
}

/// `files` (an object mapping keys to `Uint8Array`s) as in-memory files.
pub(crate) fn memory_files(files: &JsValue) -> Result<MemoryFiles, WebError> {
    let mut out = MemoryFiles::new();
    if files.is_undefined() || files.is_null() {
        return Ok(out);
    }
    let object: &Object = files
        .dyn_ref()
        .ok_or_else(|| WebError::new("files: must be an object mapping paths to Uint8Arrays"))?;
    for entry in Object::entries(object).iter() {
        let pair: Array = entry.unchecked_into();
        let key = pair.get(0).as_string().unwrap_or_default();
        let value = pair.get(1);
        let bytes: &Uint8Array = value
            .dyn_ref()
            .ok_or_else(|| WebError::new(format!("files: {key:?} must be a Uint8Array")))?;
        out.insert(&key, bytes.to_vec());
    }
    Ok(out)
}

fn set(object: &Object, key: &str, value: &JsValue) -> Result<(), JsError> {
    Reflect::set(object, &JsValue::from_str(key), value)
        .map(|_| ())
        .map_err(|_| JsError::new("could not build the result object"))
}

/// Builds the scene `scene_toml` (named `name`, default `scene.toml`) from `files` and
/// returns `{ id, fragments, engines, adapter }`.
#[wasm_bindgen(js_name = loadScene)]
pub async fn load_scene(
    scene_toml: String,
    files: JsValue,
    name: Option<String>,
) -> Result<JsValue, JsError> {
    let name = name.unwrap_or_else(|| "scene.toml".to_owned());
    let files = memory_files(&files).map_err(js_error)?;
    let scene = WebScene::load(&scene_toml, &name, files).map_err(js_error)?;
    let result = Object::new();
    set(
        &result,
        "fragments",
        &JsValue::from(scene.fragments() as f64),
    )?;
    let gpu = gpu().await;
    let engines = Array::new();
    if gpu.is_some() {
        engines.push(&JsValue::from_str("gpu"));
    }
    engines.push(&JsValue::from_str("cpu"));
    set(&result, "engines", &engines)?;
    let adapter = gpu.as_ref().map_or("none", |(_, name)| name.as_str());
    set(&result, "adapter", &JsValue::from_str(adapter))?;
    let id = SCENES.with_borrow_mut(|s| {
        s.push(Some(Rc::new(RefCell::new(Some(scene)))));
        s.len() - 1
    });
    set(&result, "id", &JsValue::from(id as f64))?;
    Ok(result.into())
}

/// Scene `id`'s slot; the scene itself is out of it while a call works on it.
type Slot = Rc<RefCell<Option<WebScene>>>;

fn slot(id: u32) -> Result<Slot, JsError> {
    SCENES
        .with_borrow(|s| s.get(id as usize).cloned().flatten())
        .ok_or_else(|| JsError::new(&format!("scene {id}: no such scene (it was dropped)")))
}

/// The corners of scene `id` at time `t` on `engine` (`"cpu"` or `"gpu"`): 9 floats
/// per fragment, in the vertex order of `exploder simulate --dump-obj`.
#[wasm_bindgen]
pub async fn positions(id: u32, t: f64, engine: String) -> Result<Float32Array, JsError> {
    let slot = slot(id)?;
    // Taken out for the call (a GPU readback awaits), so an overlapping call is refused
    // rather than stepping the same engine twice.
    let taken = slot.borrow_mut().take();
    let mut scene =
        taken.ok_or_else(|| JsError::new(&format!("scene {id}: busy with another call")))?;
    let corners = corners_of(&mut scene, t, &engine).await;
    *slot.borrow_mut() = Some(scene);
    Ok(Float32Array::from(corners?.as_slice()))
}

async fn corners_of(scene: &mut WebScene, t: f64, engine: &str) -> Result<Vec<f32>, JsError> {
    match engine {
        "cpu" => scene.cpu_positions(t).await.map_err(js_error),
        "gpu" => match gpu().await {
            Some((ctx, _)) => scene.gpu_positions(&ctx, t).await.map_err(js_error),
            None => Err(JsError::new(
                "engine: \"gpu\" needs a WebGPU adapter and the browser gives none (engines: cpu)",
            )),
        },
        other => Err(JsError::new(&format!(
            "engine: {other:?} is not an engine (\"gpu\" or \"cpu\")"
        ))),
    }
}

/// Property `key` of `options` as a whole number ≥ 0 (`None` when unset).
fn whole(options: &JsValue, key: &str) -> Result<Option<u64>, WebError> {
    let Some(v) = number(options, key)? else {
        return Ok(None);
    };
    if v.fract() != 0.0 || !(0.0..=u64::MAX as f64).contains(&v) {
        return Err(WebError::new(format!(
            "{key}: must be a whole number ≥ 0, got {v}"
        )));
    }
    Ok(Some(v as u64))
}

/// Property `key` of `options` as a number (`None` when unset).
fn number(options: &JsValue, key: &str) -> Result<Option<f64>, WebError> {
    let v = property(options, key);
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    v.as_f64()
        .map(Some)
        .ok_or_else(|| WebError::new(format!("{key}: must be a number")))
}

fn property(options: &JsValue, key: &str) -> JsValue {
    match options.is_object() {
        true => Reflect::get(options, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED),
        false => JsValue::UNDEFINED,
    }
}

/// `exportGltf`'s options as `exploder export`'s flags.
fn gltf_request(options: &JsValue) -> Result<GltfRequest, WebError> {
    let binary = property(options, "binary");
    let separate_bin = match binary.as_bool() {
        _ if binary.is_undefined() || binary.is_null() => None,
        Some(true) => None,
        Some(false) => Some(
            property(options, "binName")
                .as_string()
                .unwrap_or_else(|| "scene.bin".to_owned()),
        ),
        None => return Err(WebError::new("binary: must be true or false")),
    };
    let f32_of = |key| number(options, key).map(|v| v.map(|v| v as f32));
    Ok(GltfRequest {
        separate_bin,
        timing: exploder_export::Timing {
            frames: whole(options, "frames")?,
            duration: f32_of("duration")?,
            fps: f32_of("fps")?,
        },
        range: exploder_export::FrameRange {
            start_frame: whole(options, "startFrame")?,
            end_frame: whole(options, "endFrame")?,
        },
        thickness: f32_of("thickness")?,
        max_frames: whole(options, "maxFrames")?,
        max_size_mib: whole(options, "maxSize")?,
    })
}

/// Waits for a macrotask (`setTimeout(0)`), so that the page repaints during a long call.
async fn yield_to_page() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, 0);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

/// Scene `id`'s glTF export (`exploder export`'s bytes for the same options) on a CPU
/// engine of its own: a `Uint8Array` of the `.glb`, or `{ gltf, bin }` with
/// `binary: false`. `options.onProgress(simulated, frames)` is called as it goes.
#[wasm_bindgen(js_name = exportGltf)]
pub async fn export_gltf(id: u32, options: JsValue) -> Result<JsValue, JsError> {
    let request = gltf_request(&options).map_err(js_error)?;
    let progress = property(&options, "onProgress")
        .dyn_into::<js_sys::Function>()
        .ok();
    let slot = slot(id)?;
    let taken = slot.borrow_mut().take();
    let scene =
        taken.ok_or_else(|| JsError::new(&format!("scene {id}: busy with another call")))?;
    let files = run_export(&scene, &request, progress.as_ref()).await;
    *slot.borrow_mut() = Some(scene);
    match files.map_err(js_error)? {
        GltfFiles::Glb(glb) => Ok(Uint8Array::from(glb.as_slice()).into()),
        GltfFiles::Gltf { json, bin } => {
            let result = Object::new();
            set(&result, "gltf", &Uint8Array::from(json.as_slice()))?;
            set(&result, "bin", &Uint8Array::from(bin.as_slice()))?;
            Ok(result.into())
        }
    }
}

/// Steps `request`'s export frame by frame, yielding to the page about every 50 ms.
async fn run_export(
    scene: &WebScene,
    request: &GltfRequest,
    progress: Option<&js_sys::Function>,
) -> Result<GltfFiles, WebError> {
    let mut run = GltfRun::new(scene, request)?;
    let mut since = js_sys::Date::now();
    while run.step()? {
        if js_sys::Date::now() - since > 50.0 {
            if let Some(f) = progress {
                let (k, n) = (run.simulated() as f64, run.frames() as f64);
                let _ = f.call2(&JsValue::NULL, &k.into(), &n.into());
            }
            yield_to_page().await;
            since = js_sys::Date::now();
        }
    }
    run.finish()
}

/// Forgets scene `id` (its memory is freed).
#[wasm_bindgen(js_name = dropScene)]
pub fn drop_scene(id: u32) {
    SCENES.with_borrow_mut(|s| {
        if let Some(slot) = s.get_mut(id as usize) {
            *slot = None;
        }
    });
}
