//! The web build's tests: a static file server for a site folder and headless Chromium
//! driven by `tests/web/drive.mjs` (puppeteer-core). Chromium is `EXPLODER_CHROMIUM`,
//! else `/usr/bin/chromium`; without it a test prints a skip notice, under CI it fails.
//! Missing npm packages are installed once per run (`npm ci` in `tests/web`).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::cli::text;
use crate::gpu::{in_ci, repo_root};

/// The `Content-Type` a file is served with, by its extension: browsers refuse
/// `WebAssembly.instantiateStreaming` without `application/wasm` and module scripts
/// without a JavaScript type.
pub fn mime_type(path: &Path) -> &'static str {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("html" | "htm") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("json" | "map") => "application/json",
        Some("css") => "text/css; charset=utf-8",
        Some("toml") => "application/toml",
        Some("obj") => "model/obj",
        Some("mtl") => "model/mtl",
        Some("glb") => "model/gltf-binary",
        Some("png") => "image/png",
        Some("jpg" | "jpeg") => "image/jpeg",
        Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// A folder served over HTTP on `127.0.0.1` (a secure context, as WebGPU needs) at a
/// free port, one thread per connection, until dropped.
pub struct StaticServer {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl StaticServer {
    /// Serves `root`: `GET`/`HEAD` of its files, `index.html` for a folder, 404 for
    /// anything else and for paths that leave `root`.
    pub fn serve(root: &Path) -> StaticServer {
        let listener = TcpListener::bind("127.0.0.1:0").expect("a free port on 127.0.0.1");
        let addr = listener.local_addr().expect("the bound address");
        let stop = Arc::new(AtomicBool::new(false));
        let (root, flag) = (root.to_owned(), Arc::clone(&stop));
        let thread = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if flag.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(stream) = stream else { continue };
                let root = root.clone();
                // Chromium opens several connections at once: none may wait for another.
                std::thread::spawn(move || {
                    let _ = respond(&root, stream);
                });
            }
        });
        StaticServer {
            addr,
            stop,
            thread: Some(thread),
        }
    }

    /// `http://127.0.0.1:PORT/` followed by `path` (without its leading slash).
    pub fn url(&self, path: &str) -> String {
        format!("http://{}/{}", self.addr, path.trim_start_matches('/'))
    }
}

impl Drop for StaticServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wakes the accept loop so that it sees the flag.
        let _ = TcpStream::connect(self.addr);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Decodes `%XX` escapes; None for a bad escape or a path that is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The file under `root` that the request target names, if it stays inside `root`.
fn resolve(root: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next().unwrap_or_default();
    let path = percent_decode(path)?;
    let mut file = root.to_owned();
    for c in Path::new(path.trim_start_matches('/')).components() {
        match c {
            Component::Normal(part) => file.push(part),
            Component::CurDir => {}
            _ => return None,
        }
    }
    if file.is_dir() {
        file.push("index.html");
    }
    file.is_file().then_some(file)
}

fn respond(root: &Path, mut stream: TcpStream) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request = String::new();
    reader.read_line(&mut request)?;
    // The headers say nothing this server needs; each response closes its connection.
    let mut line = String::new();
    while reader.read_line(&mut line)? > 2 {
        line.clear();
    }
    let mut parts = request.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let (status, kind, body) = match method {
        "GET" | "HEAD" => match resolve(root, target).map(|f| (std::fs::read(&f), f)) {
            Some((Ok(bytes), f)) => ("200 OK", mime_type(&f), bytes),
            _ => ("404 Not Found", "text/plain", b"not found\n".to_vec()),
        },
        _ => (
            "405 Method Not Allowed",
            "text/plain",
            b"GET or HEAD\n".to_vec(),
        ),
    };
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if method != "HEAD" {
        stream.write_all(&body)?;
    }
    stream.flush()?;
    // Drains what the client still sends so that closing does not reset the connection.
    stream.shutdown(Shutdown::Write)?;
    let _ = reader.read_to_end(&mut Vec::new());
    Ok(())
}

/// The packages `lockfile` (a `package-lock.json`) lists, without the root package:
/// what npm's record of an installed tree, `node_modules/.package-lock.json`, lists.
fn locked_packages(lockfile: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(lockfile).ok()?;
    let mut lock: serde_json::Value = serde_json::from_str(&text).ok()?;
    let packages = lock.get_mut("packages")?.as_object_mut()?;
    packages.remove("");
    Some(serde_json::Value::Object(std::mem::take(packages)))
}

/// `tests/web` with its npm packages: `npm ci` runs once per test process unless
/// `node_modules` holds exactly the packages of `package-lock.json` (as after `.ci/run`'s
/// own `npm ci`).
pub fn web_dir() -> PathBuf {
    let dir = repo_root().join("tests/web");
    static INSTALLED: OnceLock<()> = OnceLock::new();
    INSTALLED.get_or_init(|| {
        let node = Command::new("node").arg("--version").output();
        assert!(
            node.as_ref().is_ok_and(|o| o.status.success()),
            "node is missing ({node:?}): install nodejs and npm (Debian: apt-get install \
             nodejs npm), then run `npm ci` in tests/web"
        );
        let want = locked_packages(&dir.join("package-lock.json"));
        assert!(
            want.is_some(),
            "tests/web/package-lock.json lists no packages"
        );
        if locked_packages(&dir.join("node_modules/.package-lock.json")) == want {
            return;
        }
        let npm = Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&dir)
            .output();
        assert!(
            npm.as_ref().is_ok_and(|o| o.status.success()),
            "`npm ci` in {} failed: {}",
            dir.display(),
            npm.as_ref().map(text).unwrap_or_else(|e| e.to_string())
        );
    });
    dir
}

/// Headless Chromium (`EXPLODER_CHROMIUM`, else `/usr/bin/chromium`), or None with a
/// skip notice outside CI. Panics in CI without it.
pub fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("EXPLODER_CHROMIUM")
        .filter(|v| !v.is_empty())
        .map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        !in_ci(),
        "CI=true and Chromium is missing at {} (apt-get install chromium, or set \
         EXPLODER_CHROMIUM)",
        path.display()
    );
    eprintln!(
        "SKIPPED: no Chromium at {}: install it or set EXPLODER_CHROMIUM to run the web tests",
        path.display()
    );
    None
}

/// One browser at a time: SwiftShader renders on the CPU cores the tests share.
fn browser_turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

/// What `drive.mjs` printed for one plan (see tests/web/README.md for both formats).
pub struct Drive {
    /// The result object: `ok`, `steps`, `console_errors`, `timings_ms`…
    pub result: serde_json::Value,
    /// The driver's exit code, stdout and stderr, for assertion messages.
    pub output: String,
}

impl Drive {
    /// The value step `i` returned (`steps[i].value`).
    pub fn value(&self, i: usize) -> &serde_json::Value {
        &self.result["steps"][i]["value"]
    }

    /// Every step passed, with no console error, uncaught exception or failed request.
    pub fn assert_clean(&self) {
        let r = &self.result;
        assert_eq!(r["ok"], true, "the plan failed: {}", self.output);
        for list in ["console_errors", "page_errors", "failed_requests"] {
            assert_eq!(r[list], serde_json::json!([]), "{list}: {}", self.output);
        }
    }
}

/// Runs `plan` (the JSON that drive.mjs reads) in Chromium `browser`; panics only
/// when the driver printed no result.
pub fn drive(browser: &Path, plan: &serde_json::Value) -> Drive {
    let dir = web_dir();
    let file = tempfile::NamedTempFile::new().expect("a temporary plan file");
    std::fs::write(file.path(), plan.to_string()).expect("the plan is written");
    let o = {
        let _turn = browser_turn();
        Command::new("node")
            .arg(dir.join("drive.mjs"))
            .arg(file.path())
            .env("EXPLODER_CHROMIUM", browser)
            .current_dir(&dir)
            .output()
            .expect("node runs")
    };
    let output = text(&o);
    let last = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .unwrap_or_default()
        .to_owned();
    let result = serde_json::from_str(&last)
        .unwrap_or_else(|e| panic!("drive.mjs printed no JSON result ({e}): {output}"));
    Drive { result, output }
}
