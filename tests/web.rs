//! The web build's test harness in real headless Chromium, against the stub page in
//! `tests/web/stub` (a plain-JS `window.exploder` with the web build's calls): WebGPU on
//! SwiftShader runs a WGSL compute shader whose readback is exact, and without the
//! WebGPU flags there is no adapter while WebGL2 still draws and a wasm module streams
//! from the server. Also the static file server's answers. Without Chromium the browser tests print a skip notice; under CI
//! they fail.
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)]

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;

use exploder_render::output::read_png;
use exploder_tests::gpu::repo_root;
use exploder_tests::web::{StaticServer, chromium, drive, mime_type};
use serde_json::json;

const FRAGMENTS: usize = 3;
const T: f32 = 0.25;
const OBJ: &[u8] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

fn stub() -> StaticServer {
    StaticServer::serve(&repo_root().join("tests/web/stub"))
}

/// The stub's positions as little-endian f32: value i is (i + 0.5) * 2 + t.
fn expected_positions() -> Vec<u8> {
    (0..FRAGMENTS * 9)
        .flat_map(|i| ((i as f32 + 0.5) * 2.0 + T).to_le_bytes())
        .collect()
}

/// Writes the stub's scene and mesh into `dir`; returns the plan's `load` step.
fn load_step(dir: &Path) -> serde_json::Value {
    let (scene, obj) = (dir.join("scene.toml"), dir.join("mesh.obj"));
    std::fs::write(&scene, format!("fragments = {FRAGMENTS}\n")).unwrap();
    std::fs::write(&obj, OBJ).unwrap();
    json!({
        "call": "load",
        "args": [{"$text": scene}, {"mesh.obj": {"$bytes": obj}}],
        "as": "scene",
    })
}

fn positions_step(engine: &str, out: &Path) -> serde_json::Value {
    json!({"call": "positions", "args": [{"$ref": "scene"}, T, engine], "out": out})
}

/// The RGBA of the centre pixel of the PNG at `path`, which must be `size` square.
fn centre_pixel(path: &Path, size: u32) -> [u8; 4] {
    let image = read_png(path).unwrap();
    assert_eq!((image.width, image.height), (size, size));
    let i = ((size / 2 * size + size / 2) * 4) as usize;
    image.rgba[i..i + 4].try_into().unwrap()
}

const WEBGL2: &str = "!!document.createElement('canvas').getContext('webgl2')";
/// `add.wasm` (41 bytes: `add(i32, i32) -> i32`) compiled while it streams, which
/// Chromium allows only for `application/wasm`.
const WASM_ADD: &str =
    "(await WebAssembly.instantiateStreaming(fetch('add.wasm'))).instance.exports.add(2, 3)";
const ADAPTER: &str = "navigator.gpu ? await navigator.gpu.requestAdapter() : null";

#[test]
fn webgpu_on_swiftshader_computes_exactly() {
    let Some(browser) = chromium() else { return };
    let server = stub();
    let dir = tempfile::tempdir().unwrap();
    let (gpu, cpu, shot) = (
        dir.path().join("gpu.bin"),
        dir.path().join("cpu.bin"),
        dir.path().join("canvas.png"),
    );
    let plan = json!({
        "url": server.url("index.html"),
        "webgpu": true,
        "steps": [
            load_step(dir.path()),
            positions_step("gpu", &gpu),
            positions_step("cpu", &cpu),
            {"eval": WEBGL2},
            {"screenshot": shot, "selector": "#view"},
        ],
    });
    let r = drive(&browser, &plan);
    r.assert_clean();
    let loaded = r.value(0);
    assert_eq!(loaded["fragments"], FRAGMENTS, "{}", r.output);
    assert_eq!(loaded["engines"], json!(["cpu", "gpu"]), "{}", r.output);
    assert_eq!(loaded["fileBytes"], OBJ.len(), "the mesh arrived whole");
    // GPUAdapterInfo.description, unmasked by the driver's WebGPU developer features.
    let adapter = loaded["adapter"].as_str().unwrap();
    assert!(adapter.contains("SwiftShader"), "{}", r.output);
    let bytes = (FRAGMENTS * 9 * 4) as u64;
    assert_eq!(
        r.result["steps"][1],
        json!({"typed": "Float32Array", "length": FRAGMENTS * 9, "bytes": bytes, "out": gpu})
    );
    assert_eq!(std::fs::read(&gpu).unwrap(), expected_positions());
    assert_eq!(std::fs::read(&cpu).unwrap(), expected_positions());
    assert_eq!(r.value(3), true, "WebGL2 beside WebGPU: {}", r.output);
    assert_eq!(
        centre_pixel(&shot, 64),
        [0, 255, 0, 255],
        "WebGPU drew green"
    );
    eprintln!("adapter {adapter}; timings {}", r.result["timings_ms"]);
}

/// Also the driver's report of a failing step: the gpu engine without an adapter.
#[test]
fn without_webgpu_flags_no_adapter_but_webgl2() {
    let Some(browser) = chromium() else { return };
    let server = stub();
    let dir = tempfile::tempdir().unwrap();
    let (cpu, shot) = (dir.path().join("cpu.bin"), dir.path().join("canvas.png"));
    let plan = json!({
        "url": server.url("/"),
        "webgpu": false,
        "steps": [
            load_step(dir.path()),
            positions_step("cpu", &cpu),
            {"eval": ADAPTER},
            {"eval": WEBGL2},
            {"screenshot": shot, "selector": "#view"},
            {"eval": WASM_ADD},
            positions_step("gpu", &dir.path().join("none.bin")),
        ],
    });
    let r = drive(&browser, &plan);
    assert_eq!(r.result["ok"], false, "{}", r.output);
    assert_eq!(r.result["failed_step"], 6, "{}", r.output);
    let error = r.result["error"].as_str().unwrap();
    assert!(error.contains("no WebGPU adapter"), "{}", r.output);
    assert_eq!(r.result["steps"].as_array().unwrap().len(), 6);
    assert_eq!(r.result["console_errors"], json!([]), "{}", r.output);
    let loaded = r.value(0);
    assert_eq!(loaded["adapter"], "none", "{}", r.output);
    assert_eq!(loaded["engines"], json!(["cpu"]), "{}", r.output);
    assert_eq!(std::fs::read(&cpu).unwrap(), expected_positions());
    assert_eq!(
        r.value(2),
        &serde_json::Value::Null,
        "no adapter: {}",
        r.output
    );
    assert_eq!(r.value(3), true, "WebGL2: {}", r.output);
    assert_eq!(
        centre_pixel(&shot, 64),
        [0, 0, 255, 255],
        "WebGL2 drew blue"
    );
    assert!(!dir.path().join("none.bin").exists());
}

/// The status line, headers and body of `request` sent to `server`.
fn http(server: &StaticServer, request: &str) -> (String, Vec<u8>) {
    let addr = server
        .url("")
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_owned();
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(request.as_bytes()).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    (head, raw[split + 4..].to_vec())
}

#[test]
fn static_server_answers() {
    let server = stub();
    let js = std::fs::read(repo_root().join("tests/web/stub/stub.js")).unwrap();
    let (head, body) = http(&server, "GET /stub.js?v=1 HTTP/1.1\r\nHost: x\r\n\r\n");
    assert!(head.starts_with("HTTP/1.1 200 OK\r\n"), "{head}");
    assert!(
        head.contains("\r\nContent-Type: text/javascript; charset=utf-8\r\n"),
        "{head}"
    );
    assert!(
        head.contains(&format!("\r\nContent-Length: {}\r\n", js.len())),
        "{head}"
    );
    assert_eq!(body, js);
    let (head, body) = http(&server, "HEAD /%69ndex.html HTTP/1.1\r\n\r\n");
    assert!(
        head.contains("Content-Type: text/html; charset=utf-8"),
        "{head}"
    );
    assert!(body.is_empty());
    let (head, body) = http(&server, "GET / HTTP/1.1\r\n\r\n");
    assert!(head.starts_with("HTTP/1.1 200 OK"), "{head}");
    assert_eq!(
        body,
        std::fs::read(repo_root().join("tests/web/stub/index.html")).unwrap()
    );
    for missing in [
        "/nothing.wasm",
        "/../drive.mjs",
        "/%2e%2e/drive.mjs",
        "/%zz",
    ] {
        let (head, _) = http(&server, &format!("GET {missing} HTTP/1.1\r\n\r\n"));
        assert!(
            head.starts_with("HTTP/1.1 404 Not Found"),
            "{missing}: {head}"
        );
    }
    let (head, _) = http(&server, "POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
    assert!(head.starts_with("HTTP/1.1 405"), "{head}");
    let types = [
        ("a/exploder_web_bg.wasm", "application/wasm"),
        ("exploder_web.js", "text/javascript; charset=utf-8"),
        ("scene.TOML", "application/toml"),
        ("frame.png", "image/png"),
        ("mesh.obj", "model/obj"),
        ("index.html", "text/html; charset=utf-8"),
        ("README", "application/octet-stream"),
    ];
    for (name, want) in types {
        assert_eq!(mime_type(Path::new(name)), want, "{name}");
    }
}
