// A stand-in for the web build's `window.exploder` (tests/web.rs drives it through
// drive.mjs): the same calls, with positions from a WGSL compute shader on "gpu" and
// from the same formula in JS on "cpu", so a test can ask for exact equality.
// Positions: 9 floats per fragment, value i is (i + 0.5) * 2 + t in f32.
// The canvas shows green when drawn by WebGPU, blue when drawn by WebGL2.

const SHADER = /* wgsl */ `
struct Params { t: f32, n: u32 }
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> input: array<f32>;
@group(0) @binding(2) var<storage, read_write> output: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
  if (id.x < params.n) {
    output[id.x] = input[id.x] * 2.0 + params.t;
  }
}
`;

const canvas = document.getElementById('view');
let gpu = null;

async function initWebGpu() {
  const adapter = await navigator.gpu?.requestAdapter();
  if (!adapter) return null;
  const device = await adapter.requestDevice();
  device.lost.then((l) => console.error(`WebGPU device lost: ${l.reason} ${l.message}`));
  device.addEventListener('uncapturederror', (e) => console.error(`WebGPU: ${e.error.message}`));
  const info = adapter.info ?? {};
  const name = info.description || [info.vendor, info.architecture].filter(Boolean).join(' ');
  const ctx = canvas.getContext('webgpu');
  const format = navigator.gpu.getPreferredCanvasFormat();
  ctx.configure({ device, format, alphaMode: 'opaque' });
  const enc = device.createCommandEncoder();
  enc.beginRenderPass({
    colorAttachments: [{
      view: ctx.getCurrentTexture().createView(),
      clearValue: { r: 0, g: 1, b: 0, a: 1 }, loadOp: 'clear', storeOp: 'store',
    }],
  }).end();
  device.queue.submit([enc.finish()]);
  const module = device.createShaderModule({ code: SHADER });
  const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
  return { adapter, device, pipeline, name: name || 'unnamed adapter' };
}

function drawWebGl2() {
  const gl = canvas.getContext('webgl2', { preserveDrawingBuffer: true });
  if (!gl) throw new Error('neither WebGPU nor WebGL2');
  gl.clearColor(0, 0, 1, 1);
  gl.clear(gl.COLOR_BUFFER_BIT);
}

function inputs(fragments) {
  return Float32Array.from({ length: fragments * 9 }, (_, i) => i + 0.5);
}

async function gpuPositions(fragments, t) {
  const { device, pipeline } = gpu;
  const input = inputs(fragments);
  const usage = GPUBufferUsage;
  const buf = (size, u) => device.createBuffer({ size, usage: u });
  const params = buf(16, usage.UNIFORM | usage.COPY_DST);
  const src = buf(input.byteLength, usage.STORAGE | usage.COPY_DST);
  const dst = buf(input.byteLength, usage.STORAGE | usage.COPY_SRC);
  const read = buf(input.byteLength, usage.MAP_READ | usage.COPY_DST);
  const p = new ArrayBuffer(16);
  new Float32Array(p, 0, 1)[0] = t;
  new Uint32Array(p, 4, 1)[0] = input.length;
  device.queue.writeBuffer(params, 0, p);
  device.queue.writeBuffer(src, 0, input);
  const group = device.createBindGroup({
    layout: pipeline.getBindGroupLayout(0),
    entries: [params, src, dst].map((buffer, binding) => ({ binding, resource: { buffer } })),
  });
  const enc = device.createCommandEncoder();
  const pass = enc.beginComputePass();
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, group);
  pass.dispatchWorkgroups(Math.ceil(input.length / 64));
  pass.end();
  enc.copyBufferToBuffer(dst, 0, read, 0, input.byteLength);
  device.queue.submit([enc.finish()]);
  await read.mapAsync(GPUMapMode.READ);
  const out = new Float32Array(read.getMappedRange().slice(0));
  read.unmap();
  return out;
}

function cpuPositions(fragments, t) {
  return inputs(fragments).map((v) => Math.fround(v * 2) + Math.fround(t));
}

async function init() {
  gpu = await initWebGpu();
  if (!gpu) drawWebGl2();
}

window.exploder = {
  ready: init(),
  // The stub's scene: `fragments = N` in the TOML (default 2). `files` maps names to
  // Uint8Arrays; their total size comes back so a test can check they arrived.
  async load(sceneToml, files = {}) {
    const m = /^\s*fragments\s*=\s*(\d+)/m.exec(sceneToml);
    const fragments = m ? Number(m[1]) : 2;
    const fileBytes = Object.values(files).reduce((n, f) => n + f.byteLength, 0);
    return { fragments, engines: gpu ? ['cpu', 'gpu'] : ['cpu'], adapter: gpu ? gpu.name : 'none', fileBytes };
  },
  async positions(scene, t, engine) {
    if (engine === 'gpu') {
      if (!gpu) throw new Error('no WebGPU adapter: the gpu engine is unavailable');
      return gpuPositions(scene.fragments, t);
    }
    if (engine !== 'cpu') throw new Error(`unknown engine ${engine}`);
    return cpuPositions(scene.fragments, t);
  },
};
