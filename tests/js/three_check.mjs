// Loads an Exploder export with three.js's GLTFLoader (parsed from an ArrayBuffer:
// node has no fetch of file URLs), drives an AnimationMixer to each time of a check
// list and compares every fragment's world-space vertices with `exploder simulate
// --until t --dump-obj` dumps.
//
//   node three_check.mjs FILE.glb CHECKS.json
//
// CHECKS.json: {"rest": "t0.obj", "tolerance": 1e-5, "checks": [
//   {"t": 0.5, "obj": "a.obj"},                                  at a frame's time
//   {"t": 0.51, "between": ["a.obj", "b.obj"], "alpha": 0.6}]}   between two frames
// At a frame's time the vertices must equal that frame's dump. Between frames the
// export's LINEAR keys apply: the reference is the two frames' dumps interpolated the
// way glTF defines it (centroid lerp, rotation slerp, rotations recovered from the
// dumped corners and the rest corners). Errors are measured in units of the rest
// mesh's bounding radius; any above `tolerance` fails (exit 1). Prints one JSON line.
import fs from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const [file, checksFile] = process.argv.slice(2);
const spec = JSON.parse(fs.readFileSync(checksFile, "utf8"));

function readObj(path) {
  const v = [];
  for (const line of fs.readFileSync(path, "utf8").split("\n")) {
    if (line.startsWith("v ")) {
      const [, x, y, z] = line.trim().split(/\s+/);
      v.push(new THREE.Vector3(+x, +y, +z));
    }
  }
  return v;
}

const bytes = fs.readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const started = performance.now();
const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(buffer, "", resolve, reject)
);
const loadMs = performance.now() - started;

// Fragment i is the node named fragment_i.
const meshes = [];
gltf.scene.traverse((o) => {
  const m = /^fragment_(\d+)$/.exec(o.name);
  if (m && o.isMesh) meshes[+m[1]] = o;
});
const rest = readObj(spec.rest);
const n = rest.length / 3;
if (meshes.length !== n || meshes.some((m) => !m)) {
  console.error(`${file}: ${meshes.length} fragment meshes, the dump has ${n} fragments`);
  process.exit(1);
}
const box = new THREE.Box3().setFromPoints(rest);
const centre = box.getCenter(new THREE.Vector3());
const radius = Math.max(...rest.map((p) => p.distanceTo(centre)));

const mixer = new THREE.AnimationMixer(gltf.scene);
const action = mixer.clipAction(gltf.animations[0]);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;
action.play();

// The centroid and rotation of fragment i in a dump, from its corners and the rest ones.
function pose(dump, i) {
  const c = new THREE.Vector3();
  const r = [0, 1, 2].map((j) => rest[3 * i + j]);
  const m = r[0].clone().add(r[1]).add(r[2]).multiplyScalar(1 / 3);
  const d = [0, 1, 2].map((j) => dump[3 * i + j]);
  c.copy(d[0]).add(d[1]).add(d[2]).multiplyScalar(1 / 3);
  const basis = (a, b) => {
    const u = a.clone(), w = b.clone();
    return new THREE.Matrix4().makeBasis(u, w, u.clone().cross(w));
  };
  const p = basis(r[0].clone().sub(m), r[1].clone().sub(m));
  const q = basis(d[0].clone().sub(c), d[1].clone().sub(c));
  const rot = q.multiply(p.invert());
  return { c, q: new THREE.Quaternion().setFromRotationMatrix(rot), m };
}

function expected(check) {
  if (check.obj) return readObj(check.obj);
  const [a, b] = check.between.map(readObj);
  const out = [];
  for (let i = 0; i < n; i++) {
    const pa = pose(a, i), pb = pose(b, i);
    const c = pa.c.clone().lerp(pb.c, check.alpha);
    const q = new THREE.Quaternion().slerpQuaternions(pa.q, pb.q, check.alpha);
    for (let j = 0; j < 3; j++) {
      out.push(rest[3 * i + j].clone().sub(pa.m).applyQuaternion(q).add(c));
    }
  }
  return out;
}

const results = [];
let failed = false;
let mixerMs = 0;
const v = new THREE.Vector3();
for (const check of spec.checks) {
  const want = expected(check);
  const t0 = performance.now();
  // A time at or past the clip's end pauses a LoopOnce action (clamped at its last
  // key); un-pause it so that the next setTime moves it again.
  action.paused = false;
  mixer.setTime(check.t);
  gltf.scene.updateMatrixWorld(true);
  mixerMs += performance.now() - t0;
  let worst = 0;
  for (let i = 0; i < n; i++) {
    const pos = meshes[i].geometry.attributes.position;
    for (let j = 0; j < 3; j++) {
      v.fromBufferAttribute(pos, j).applyMatrix4(meshes[i].matrixWorld);
      worst = Math.max(worst, v.distanceTo(want[3 * i + j]) / radius);
    }
  }
  const ok = worst <= spec.tolerance;
  failed ||= !ok;
  results.push({ t: check.t, kind: check.obj ? "frame" : "between", error: worst, ok });
}
console.log(JSON.stringify({
  file, fragments: n, radius, load_ms: loadMs,
  mixer_ms_per_check: mixerMs / spec.checks.length, results,
}));
process.exit(failed ? 1 : 0);
