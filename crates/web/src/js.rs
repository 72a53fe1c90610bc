//! The wasm-bindgen layer: what `www/exploder.js` calls to make `window.exploder`. Scenes
//! live in a registry on the page's one thread and are named to JavaScript by number.

use std::cell::RefCell;
use std::rc::Rc;

use exploder_sim::mesh::MemoryFiles;
use js_sys::{Array, Float32Array, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::session::{WebError, WebScene};

thread_local! {
    static SCENES: RefCell<Vec<Option<Rc<RefCell<WebScene>>>>> = const { RefCell::new(Vec::new()) };
}

fn js_error(e: WebError) -> JsError {
    JsError::new(&e.to_string())
}

/// `files` (an object mapping keys to `Uint8Array`s) as in-memory files.
fn memory_files(files: &JsValue) -> Result<MemoryFiles, WebError> {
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
    let engines = Array::new();
    engines.push(&JsValue::from_str("cpu"));
    set(&result, "engines", &engines)?;
    set(&result, "adapter", &JsValue::from_str("none"))?;
    let id = SCENES.with_borrow_mut(|s| {
        s.push(Some(Rc::new(RefCell::new(scene))));
        s.len() - 1
    });
    set(&result, "id", &JsValue::from(id as f64))?;
    Ok(result.into())
}

fn scene(id: u32) -> Result<Rc<RefCell<WebScene>>, JsError> {
    SCENES
        .with_borrow(|s| s.get(id as usize).cloned().flatten())
        .ok_or_else(|| JsError::new(&format!("scene {id}: no such scene (it was dropped)")))
}

/// The corners of scene `id` at time `t` on `engine` (`"cpu"` or `"gpu"`): 9 floats
/// per fragment, in the vertex order of `exploder simulate --dump-obj`.
#[wasm_bindgen]
pub async fn positions(id: u32, t: f64, engine: String) -> Result<Float32Array, JsError> {
    let scene = scene(id)?;
    let mut scene = scene
        .try_borrow_mut()
        .map_err(|_| JsError::new(&format!("scene {id}: busy with another call")))?;
    let corners = match engine.as_str() {
        "cpu" => scene.cpu_positions(t).map_err(js_error)?,
        other => {
            return Err(JsError::new(&format!(
                "engine: {other:?} is not available here (engines: cpu)"
            )));
        }
    };
    Ok(Float32Array::from(corners.as_slice()))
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
