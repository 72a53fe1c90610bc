// Drives headless Chromium through one plan for Exploder's web tests (tests/web.rs):
//
//   node drive.mjs PLAN.json        (or `-` to read the plan from stdin)
//
// prints one JSON result on stdout and exits 0 when every step passed, 1 when the
// browser or a step failed (the result says which), 2 on a bad command line or plan.
// The plan says what to call; this script knows nothing of Exploder beyond the page's
// `ready` promise. See tests/web/README.md for the plan and result formats.
//
// Chromium: $EXPLODER_CHROMIUM, else /usr/bin/chromium.

import { readFileSync, writeFileSync } from 'node:fs';
import { resolve } from 'node:path';
import puppeteer from 'puppeteer-core';

// WebGPU on SwiftShader (Vulkan on the CPU), headless: the only adapter on a machine
// without a GPU. Without --enable-unsafe-webgpu Chromium on Linux has no adapter at all.
// ANGLE must run on SwiftShader too: with the default ANGLE the GPU process finds no
// shared-image backing for a WebGPU canvas and loses every device at the first
// configured canvas; with ANGLE on Vulkan, WebGL2 contexts fail. The developer
// features unmask GPUAdapterInfo.description, which wgpu reports as the adapter's name
// (empty otherwise).
const WEBGPU_FLAGS = [
  '--enable-unsafe-webgpu',
  '--enable-features=Vulkan',
  '--use-vulkan=swiftshader',
  '--use-webgpu-adapter=swiftshader',
  '--use-angle=swiftshader',
  '--enable-webgpu-developer-features',
];
// Root in CI containers: Chromium's sandbox refuses to start as root. Software WebGL
// (SwiftShader) is opt-in since Chromium 128; without the flag it still works today
// but logs a deprecation warning on every context.
const BASE_FLAGS = ['--no-sandbox', '--enable-unsafe-swiftshader'];

function usage(message) {
  process.stderr.write(`drive.mjs: ${message}\nusage: node drive.mjs PLAN.json|-\n`);
  process.exit(2);
}

function readPlan(arg) {
  let plan;
  try {
    plan = JSON.parse(readFileSync(arg === '-' ? 0 : arg, 'utf8'));
  } catch (e) {
    usage(`${arg}: ${e.message}`);
  }
  if (typeof plan?.url !== 'string') usage(`${arg}: the plan needs a "url" string`);
  if (plan.steps !== undefined && !Array.isArray(plan.steps)) usage(`${arg}: "steps" is a list`);
  return plan;
}

// Arguments as the page receives them: JSON values, except the objects
// {"$text": PATH} (the file as a string), {"$bytes": PATH} (a Uint8Array) and
// {"$ref": NAME} (what an earlier step kept with "as"), anywhere inside arguments.
function encodeArg(v) {
  if (Array.isArray(v)) return v.map(encodeArg);
  if (v && typeof v === 'object') {
    if (typeof v.$text === 'string') return { $text: readFileSync(v.$text, 'utf8') };
    if (typeof v.$bytes === 'string') return { $bytes: readFileSync(v.$bytes).toString('base64') };
    if (typeof v.$ref === 'string') return { $ref: v.$ref };
    return { $obj: Object.fromEntries(Object.entries(v).map(([k, x]) => [k, encodeArg(x)])) };
  }
  return v;
}

// Runs in the page: decodes the arguments, awaits the call, keeps the value under
// `as` and returns it as JSON, typed arrays as base64 of their little-endian bytes.
async function pageStep(kind, target, args, as, catching) {
  const kept = (window.__drive ??= {});
  const decode = (v) => {
    if (Array.isArray(v)) return v.map(decode);
    if (v && typeof v === 'object') {
      if ('$text' in v) return v.$text;
      if ('$bytes' in v) return Uint8Array.from(atob(v.$bytes), (c) => c.charCodeAt(0));
      if ('$ref' in v) {
        if (!(v.$ref in kept)) throw new Error(`no earlier step kept "${v.$ref}"`);
        return kept[v.$ref];
      }
      return Object.fromEntries(Object.entries(v.$obj).map(([k, x]) => [k, decode(x)]));
    }
    return v;
  };
  let value;
  if (kind === 'eval') {
    value = await (0, eval)(`(async () => (${target}))()`);
  } else {
    const path = target.split('.');
    const name = path.pop();
    let self = window.exploder;
    for (const p of path) self = self?.[p];
    if (typeof self?.[name] !== 'function') throw new Error(`exploder.${target} is not a function`);
    const call = self[name](...decode(args));
    // "catch": a rejection is the step's value, `{rejected: message, error: is an Error}`.
    value = catching
      ? await Promise.resolve(call).then(
          (v) => v,
          (e) => ({ rejected: e instanceof Error ? e.message : String(e), error: e instanceof Error }),
        )
      : await call;
  }
  if (as) kept[as] = value;
  if (value instanceof ArrayBuffer) value = new Uint8Array(value);
  if (ArrayBuffer.isView(value)) {
    const bytes = new Uint8Array(value.buffer, value.byteOffset, value.byteLength).slice();
    const size = value.BYTES_PER_ELEMENT ?? 1;
    const littleEndian = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
    if (!littleEndian) {
      for (let i = 0; i < bytes.length; i += size) bytes.subarray(i, i + size).reverse();
    }
    let bin = '';
    for (let i = 0; i < bytes.length; i += 0x8000) {
      bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
    }
    return { typed: value.constructor.name, length: value.length ?? bytes.length, base64: btoa(bin) };
  }
  // A value JSON cannot carry (a function, a cycle) comes back as its String().
  try {
    return { value: value === undefined ? null : JSON.parse(JSON.stringify(value) ?? 'null') };
  } catch {
    return { value: String(value) };
  }
}

async function runStep(page, step, timeoutMs) {
  if (typeof step.screenshot === 'string') {
    const target = step.selector ? await page.$(step.selector) : page;
    if (!target) throw new Error(`no element matches ${step.selector}`);
    await target.screenshot({ path: step.screenshot, type: 'png' });
    return { screenshot: step.screenshot };
  }
  if (typeof step.wait === 'string') {
    await page.waitForFunction(step.wait, { timeout: step.timeout_ms ?? timeoutMs, polling: 50 });
    return { value: true };
  }
  if (Array.isArray(step.click)) {
    // A real mouse press and release at page pixel (x, y), as a user's click.
    const [x, y] = step.click;
    await page.mouse.click(x, y);
    return { value: true };
  }
  if (Array.isArray(step.drop)) {
    // Files dragged from the desktop and dropped at page pixel (x, y): the browser's own
    // drag events, with real File objects, as from a file manager.
    const [x, y] = step.drop;
    const data = { items: [], files: (step.files ?? []).map((f) => resolve(f)), dragOperationsMask: 1 };
    await page.mouse.dragEnter({ x, y }, data);
    await page.mouse.dragOver({ x, y }, data);
    await page.mouse.drop({ x, y }, data);
    return { value: true };
  }
  if (typeof step.upload === 'string') {
    // The files picked in the <input type=file> matching the selector (its change event fires).
    const input = await page.$(step.upload);
    if (!input) throw new Error(`no element matches ${step.upload}`);
    // Normalised: Chromium picks no file for a path with `..` in it.
    await input.uploadFile(...(step.files ?? []).map((f) => resolve(f)));
    return { value: true };
  }
  const [kind, target] =
    typeof step.call === 'string' ? ['call', step.call] :
    typeof step.eval === 'string' ? ['eval', step.eval] : [null, null];
  if (!kind) throw new Error('a step has one of "call", "eval", "wait", "click", "drop", "upload", "screenshot"');
  const args = encodeArg(step.args ?? []);
  if (!Array.isArray(args)) throw new Error('"args" is a list');
  const r = await page.evaluate(pageStep, kind, target, args, step.as ?? null, step.catch === true);
  if (r.base64 === undefined) return r;
  const bytes = Buffer.from(r.base64, 'base64');
  const out = { typed: r.typed, length: r.length, bytes: bytes.length };
  if (typeof step.out === 'string') {
    writeFileSync(step.out, bytes);
    out.out = step.out;
  }
  return out;
}

// Console errors, uncaught exceptions and failed requests, except the favicon that
// Chromium asks every page for.
function watch(page, log) {
  const isFavicon = (url) => /\/favicon\.ico(\?|$)/.test(url ?? '');
  page.on('console', (m) => {
    const entry = { type: m.type(), text: m.text(), url: m.location()?.url ?? null };
    log.console.push(entry);
    if (m.type() === 'error' && !isFavicon(entry.url)) log.console_errors.push(entry);
  });
  page.on('pageerror', (e) => log.page_errors.push(String(e?.stack ?? e)));
  page.on('requestfailed', (r) => {
    if (!isFavicon(r.url())) log.failed_requests.push({ url: r.url(), error: r.failure()?.errorText ?? null });
  });
  page.on('response', (r) => {
    if (r.status() >= 400 && !isFavicon(r.url())) log.failed_requests.push({ url: r.url(), status: r.status() });
  });
}

async function main() {
  if (process.argv.length !== 3) usage('one argument: the plan');
  const plan = readPlan(process.argv[2]);
  const timeoutMs = plan.timeout_ms ?? 60000;
  const executablePath = process.env.EXPLODER_CHROMIUM || '/usr/bin/chromium';
  const args = [...BASE_FLAGS, ...(plan.webgpu ? WEBGPU_FLAGS : []), ...(plan.flags ?? [])];
  const log = {
    ok: false, browser: null, flags: args, timings_ms: {}, steps: [],
    console: [], console_errors: [], page_errors: [], failed_requests: [],
  };
  const clock = performance.now();
  const lap = (name) => { log.timings_ms[name] = Math.round(performance.now() - clock); };
  let browser;
  try {
    browser = await puppeteer.launch({
      executablePath, headless: true, protocolTimeout: timeoutMs,
      // Chromium's own stderr, for debugging a failed launch or a crashed GPU process.
      dumpio: Boolean(process.env.EXPLODER_DRIVE_DUMPIO),
      defaultViewport: plan.viewport ?? { width: 800, height: 600 },
      // A copy: puppeteer takes --enable-features out of the list it is given.
      args: [...args],
    });
    log.browser = await browser.version();
    lap('launch');
    const page = await browser.newPage();
    page.setDefaultTimeout(timeoutMs);
    watch(page, log);
    await page.goto(plan.url, { waitUntil: 'load' });
    lap('load');
    // A module script may define window.exploder after the load event.
    const ready = plan.ready === undefined ? 'window.exploder.ready' : plan.ready;
    if (ready !== null) {
      await page.waitForFunction(`(() => { try { return (${ready}) !== undefined; } catch { return false; } })()`, { polling: 20 });
      log.ready = (await page.evaluate(pageStep, 'eval', ready, [], null)).value ?? null;
      lap('ready');
    }
    for (const [i, step] of (plan.steps ?? []).entries()) {
      try {
        log.steps.push(await runStep(page, step, timeoutMs));
      } catch (e) {
        log.failed_step = i;
        throw e;
      }
    }
    lap('steps');
    log.ok = true;
  } catch (e) {
    log.error = String(e?.message ?? e);
  } finally {
    await browser?.close().catch(() => {});
  }
  process.stdout.write(`${JSON.stringify(log)}\n`);
  process.exitCode = log.ok ? 0 : 1;
}

await main();
