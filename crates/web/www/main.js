// The page: window.exploder, then the viewer in #viewer on the scene named by
// ?scene=NAME (default two_bombs.toml).
import exploder from "./exploder.js";

const status = document.getElementById("status");
try {
  await exploder.ready;
  const params = new URLSearchParams(location.search);
  const name = params.get("scene") ?? "two_bombs.toml";
  const viewer = await exploder.startViewer?.("viewer", name);
  status.textContent = viewer ? viewer.describe() : "ready";
  window.exploderStatus = status.textContent;
} catch (e) {
  status.textContent = `error: ${e.message}`;
  window.exploderStatus = status.textContent;
  console.error(e);
}
