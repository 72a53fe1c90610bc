// window.exploder: the JavaScript API of Exploder's web build (docs/web.md).
// The module is loaded once; every call waits for it.
import init, * as wasm from "./pkg/exploder_web.js";

const ready = (async () => {
  await init();
  return true;
})();

// The shipped scenes and the files their meshes read, keyed relative to the scenes'
// folder as `load` wants them; fetched once.
let shipped = null;
async function shippedFiles() {
  if (!shipped) {
    shipped = (async () => {
      const manifest = await (await fetch("assets/manifest.json")).json();
      const base = new URL("assets/scenes/", document.baseURI);
      const files = {};
      await Promise.all(
        manifest.files.map(async (key) => {
          const response = await fetch(new URL(key, base));
          if (!response.ok) throw new Error(`${key}: ${response.status} ${response.statusText}`);
          files[key] = new Uint8Array(await response.arrayBuffer());
        }),
      );
      return { scenes: manifest.scenes, files };
    })();
  }
  return shipped;
}

const exploder = {
  ready,

  // Builds `sceneToml` (named `name` in messages, default "scene.toml") with `files`
  // (path → Uint8Array). Resolves to { fragments, engines, adapter, id }.
  async load(sceneToml, files = {}, name = undefined) {
    await ready;
    return wasm.loadScene(sceneToml, files, name);
  },

  // 9 floats per fragment at time t on "cpu" or "gpu", in `--dump-obj` order.
  async positions(scene, t, engine = "cpu") {
    await ready;
    const id = typeof scene === "number" ? scene : scene.id;
    return wasm.positions(id, t, engine);
  },

  // The scene's glTF export, byte for byte `exploder export`'s for the same options
  // ({binary, startFrame, endFrame, frames, duration, fps, thickness, maxFrames, maxSize,
  // binName, onProgress}; docs/web.md), simulated on a CPU engine of its own. Resolves to
  // a Uint8Array of the .glb, or to {gltf, bin} with binary: false.
  async exportGltf(scene, options = {}) {
    await ready;
    const id = typeof scene === "number" ? scene : scene.id;
    return wasm.exportGltf(id, options);
  },

  // Frees a scene returned by `load`.
  drop(scene) {
    wasm.dropScene(typeof scene === "number" ? scene : scene.id);
  },

  // The shipped scenes: { scenes: [file names], files: {key: Uint8Array} }.
  shipped: shippedFiles,

  // Starts the viewer in the canvas `canvasId` on shipped scene `name` with engine
  // `engine` ("auto", "cpu" or "gpu"); resolves to the viewer (describe, stepTo,
  // setPlaying, frame, positions, draw, framesDrawn, openScene, replaceMesh, sceneToml,
  // error).
  async startViewer(canvasId, name = "two_bombs.toml", engine = "auto") {
    await ready;
    const [{ files }, text] = await Promise.all([shippedFiles(), exploder.sceneText(name)]);
    const viewer = await wasm.startViewer(canvasId, text, name, files, engine);
    exploder.viewer = viewer;
    return viewer;
  },

  // The text of shipped scene `name` (e.g. "two_bombs.toml").
  async sceneText(name) {
    const response = await fetch(`assets/scenes/${encodeURIComponent(name)}`);
    if (!response.ok) throw new Error(`${name}: no such shipped scene`);
    return response.text();
  },
};

window.exploder = exploder;
export default exploder;
