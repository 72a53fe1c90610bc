// The page: the viewer in #viewer on the scene named by ?scene=NAME (default
// two_bombs.toml), a menu of the shipped scenes, files opened or dropped, and the scene
// saved as TOML. window.exploder (exploder.js) is the API underneath.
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

async function open(viewer, fileList) {
  const files = await read(fileList);
  const names = Object.keys(files);
  const scene = names.find((n) => n.endsWith(".toml"));
  const mesh = names.find((n) => /\.(obj|gltf|glb)$/i.test(n));
  if (scene) {
    viewer.openScene(new TextDecoder().decode(files[scene]), scene, files);
  } else if (mesh) {
    viewer.replaceMesh(mesh, files);
  } else {
    throw new Error("open a scene (.toml) or a mesh (.obj, .gltf, .glb)");
  }
  const error = viewer.error();
  say(error ? `error: ${error}` : viewer.describe());
}

try {
  await exploder.ready;
  const { scenes } = await exploder.shipped();
  const wanted = new URLSearchParams(location.search).get("scene") ?? "two_bombs.toml";
  const name = scenes.includes(wanted) ? wanted : "two_bombs.toml";
  for (const s of scenes) menu.add(new Option(s.replace(/\.toml$/, ""), s, false, s === name));
  const viewer = await exploder.startViewer("viewer", name);
  say(viewer.describe());

  menu.addEventListener("change", async () => {
    const url = new URL(location.href);
    url.searchParams.set("scene", menu.value);
    history.replaceState(null, "", url);
    const { files } = await exploder.shipped();
    viewer.openScene(await exploder.sceneText(menu.value), menu.value, files);
    say(viewer.describe());
  });
  const input = document.getElementById("open");
  document.getElementById("open-button").addEventListener("click", () => input.click());
  input.addEventListener("change", () => open(viewer, input.files).catch((e) => say(`error: ${e.message}`)));
  document.getElementById("save").addEventListener("click", () => {
    const link = document.createElement("a");
    link.href = URL.createObjectURL(new Blob([viewer.sceneToml()], { type: "application/toml" }));
    link.download = menu.value || "scene.toml";
    link.click();
    URL.revokeObjectURL(link.href);
  });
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
