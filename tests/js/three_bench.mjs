// How three.js under node copes with an export (a benchmark, not a test): the time to
// parse the file with GLTFLoader, then per frame the AnimationMixer update plus the
// world-matrix update of every fragment, over every key of the clip. No rendering
// (node has no WebGL): a browser adds one draw call per fragment on top.
//
//   node three_bench.mjs FILE.glb [--indexed]
//
// three.js binds each track by searching the scene tree for its node by name
// (PropertyBinding.findNode), so binding a clip of N node tracks costs O(N²): minutes
// at 10k fragments. --indexed first replaces that search with a name → node map,
// the workaround the README gives.
import fs from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const file = process.argv[2];
const indexed = process.argv.includes("--indexed");
const t0 = performance.now();
const bytes = fs.readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const t1 = performance.now();
const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(buffer, "", resolve, reject)
);
const t2 = performance.now();
if (indexed) indexNodes(gltf.scene);
const clip = gltf.animations[0];
const mixer = new THREE.AnimationMixer(gltf.scene);
mixer.clipAction(clip).play();
const keys = clip.tracks[0].times.length;
const dt = keys > 1 ? clip.duration / (keys - 1) : 0;
mixer.update(0);
gltf.scene.updateMatrixWorld(true);
const t3 = performance.now();
for (let k = 1; k < keys; k++) {
  mixer.update(dt);
  gltf.scene.updateMatrixWorld(true);
}
const t4 = performance.now();
let meshes = 0;
gltf.scene.traverse((o) => { if (o.isMesh) meshes++; });
console.log(JSON.stringify({
  file, indexed, bytes: bytes.length, fragments: meshes, keys, tracks: clip.tracks.length,
  read_ms: t1 - t0, parse_ms: t2 - t1, first_frame_ms: t3 - t2,
  frame_ms: (t4 - t3) / Math.max(keys - 1, 1),
  heap_mib: process.memoryUsage().heapUsed / 2 ** 20,
  rss_mib: process.memoryUsage().rss / 2 ** 20,
}));

/** Looks nodes up by name in a map built once, instead of a tree search per track. */
function indexNodes(scene) {
  const byName = new Map();
  scene.traverse((o) => byName.set(o.name, o));
  const search = THREE.PropertyBinding.findNode;
  THREE.PropertyBinding.findNode = (root, name) => byName.get(name) ?? search(root, name);
}
