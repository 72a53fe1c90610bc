// The page: the viewer in #viewer on the scene named by ?scene=NAME (default
// two_bombs.toml), a menu of the shipped scenes, files opened or dropped, and the scene
// saved as TOML or exported as glTF. window.exploder (exploder.js) is the API underneath.
import exploder from "./exploder.js";

const status = document.getElementById("status");
const menu = document.getElementById("scene");
const say = (text) => {
  status.textContent = text;
  status.title = text;
  window.exploderStatus = text;
};

// Files the user gave, as path → Uint8Array (by name: a dropped OBJ names its .mtl and
// textures relative to itself, and they arrive side by side).
async function read(fileList) {
  const files = {};
  for (const f of fileList) files[f.name] = new Uint8Array(await f.arrayBuffer());
  return files;
}

// The scene the viewer shows: its name (the .glb is named after it) and the files its
// mesh reads, for "Export glTF" (the text is the viewer's, with any edits).
const current = { name: "two_bombs.toml", files: {} };

async function open(viewer, fileList) {
  const files = await read(fileList);
  Object.assign(current.files, files);
  const names = Object.keys(files);
  const scene = names.find((n) => n.endsWith(".toml"));
  const mesh = names.find((n) => /\.(obj|gltf|glb)$/i.test(n));
  if (scene) {
    viewer.openScene(new TextDecoder().decode(files[scene]), scene, files);
    current.name = scene;
  } else if (mesh) {
    viewer.replaceMesh(mesh, files);
  } else {
    throw new Error("open a scene (.toml) or a mesh (.obj, .gltf, .glb)");
  }
  const error = viewer.error();
  say(error ? `error: ${error}` : viewer.describe());
}

// Offers `bytes` as a file named `name`.
function download(bytes, name, type) {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(new Blob([bytes], { type }));
  link.download = name;
  link.click();
  URL.revokeObjectURL(link.href);
}

// The viewer's scene as `exploder export` writes it (the .glb), simulated on a CPU
// engine of its own while the status line counts the frames.
async function exportGltf(viewer, button) {
  button.disabled = true;
  const stem = current.name.replace(/\.toml$/, "");
  try {
    const scene = await exploder.load(viewer.sceneToml(), current.files, current.name);
    try {
      const onProgress = (k, n) => say(`exporting ${stem}.glb: frame ${k} of ${n}`);
      const glb = await exploder.exportGltf(scene, { binary: true, onProgress });
      download(glb, `${stem}.glb`, "model/gltf-binary");
      say(`exported ${stem}.glb (${(glb.length / (1 << 20)).toFixed(1)} MiB)`);
    } finally {
      exploder.drop(scene);
    }
  } catch (e) {
    say(`error: ${e.message}`);
  } finally {
    button.disabled = false;
  }
}

try {
  await exploder.ready;
  const { scenes } = await exploder.shipped();
  const params = new URLSearchParams(location.search);
  const wanted = params.get("scene") ?? "two_bombs.toml";
  const name = scenes.includes(wanted) ? wanted : "two_bombs.toml";
  for (const s of scenes) menu.add(new Option(s.replace(/\.toml$/, ""), s, false, s === name));
  current.name = name;
  current.files = { ...(await exploder.shipped()).files };
  const viewer = await exploder.startViewer("viewer", name, params.get("engine") ?? "auto");
  say(viewer.describe());

  menu.addEventListener("change", async () => {
    const url = new URL(location.href);
    url.searchParams.set("scene", menu.value);
    history.replaceState(null, "", url);
    const { files } = await exploder.shipped();
    viewer.openScene(await exploder.sceneText(menu.value), menu.value, files);
    current.name = menu.value;
    say(viewer.describe());
  });
  const input = document.getElementById("open");
  document.getElementById("open-button").addEventListener("click", () => input.click());
  input.addEventListener("change", () => open(viewer, input.files).catch((e) => say(`error: ${e.message}`)));
  document.getElementById("save").addEventListener("click", () => {
    download(viewer.sceneToml(), menu.value || "scene.toml", "application/toml");
  });
  const exportButton = document.getElementById("export");
  exportButton.addEventListener("click", () => exportGltf(viewer, exportButton));
  addEventListener("dragover", (e) => {
    e.preventDefault();
    document.body.classList.add("dragging");
  });
  addEventListener("dragleave", () => document.body.classList.remove("dragging"));
  addEventListener("drop", (e) => {
    e.preventDefault();
    document.body.classList.remove("dragging");
    open(viewer, e.dataTransfer.files).catch((err) => say(`error: ${err.message}`));
  });
} catch (e) {
  say(`error: ${e.message}`);
  console.error(e);
}
