//! The web build in real headless Chromium (`scripts/build-web.sh`'s site, served on
//! 127.0.0.1): the CPU engine in wasm gives the native CPU engine's `--dump-obj` bytes,
//! the GPU engine on SwiftShader WebGPU matches it within the parity tolerance, bad input
//! rejects with the command line's message while the page stays usable, and `exportGltf`
//! (and the page's *Export glTF* button) gives `exploder export`'s `.glb` byte for byte.
//! The viewer's own tests are in `tests/web_ui.rs`. Without Chromium or the web
//! toolchain the tests print a skip notice; under CI they fail.
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use exploder_tests::cli::text;
use exploder_tests::gpu::repo_root;
use exploder_tests::point_cache::obj_vertices;
use exploder_tests::web::{StaticServer, chromium, drive};
use exploder_tests::web_site::site;
use serde_json::{Value, json};

const TIMES: [f32; 3] = [0.2, 0.6, 1.1];

fn exploder_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// A copy of shipped scene `name` in `dir/scenes/` (with `edit` applied to its text) and
/// its mesh at `dir/bunny.obj`, keyed `../bunny.obj` as the page keys it.
fn scene_copy(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo_root().join("assets/scenes").join(name)).unwrap();
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::copy(repo_root().join("assets/bunny.obj"), dir.join("bunny.obj")).unwrap();
    let path = dir.join("scenes").join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// Two bombs at subdivision 2 (14 696 fragments): the paper's point-mass model.
fn two_bombs(dir: &Path) -> PathBuf {
    scene_copy(dir, "two_bombs.toml", |t| {
        t.replace("subdivision = 4", "subdivision = 2")
    })
}

/// Rigid debris with a ground (3 674 fragments).
fn debris(dir: &Path) -> PathBuf {
    scene_copy(dir, "debris.toml", |t| t)
}

/// The ball smashing the bunny (3 674 fragments, contacts spawn bombs).
fn ball(dir: &Path) -> PathBuf {
    scene_copy(dir, "ball_collision.toml", |t| t)
}

/// The GPU parity tolerance: 1e-4 × the bounding radius (1: the scenes normalise).
const GPU_TOLERANCE: f32 = 1e-4;

/// The native CPU engine's `--dump-obj` at `t` as little-endian f32 bytes.
fn native_dump(scene: &Path, t: f32, engine: &str) -> Vec<u8> {
    let dump = scene.with_extension(format!("{engine}-{t}.obj"));
    let o = exploder_in(
        scene.parent().unwrap(),
        &[
            "simulate",
            &scene.display().to_string(),
            "--engine",
            engine,
            "--until",
            &t.to_string(),
            "--dump-obj",
            &dump.display().to_string(),
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    obj_vertices(&dump)
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect()
}

fn load_step(scene: &Path, mesh: &Path) -> Value {
    let name = scene.file_name().unwrap().to_string_lossy().into_owned();
    json!({
        "call": "load",
        "args": [{"$text": scene}, {"../bunny.obj": {"$bytes": mesh}}, name],
        "as": "scene",
    })
}

fn positions_step(t: f32, engine: &str, out: &Path) -> Value {
    json!({"call": "positions", "args": [{"$ref": "scene"}, t, engine], "out": out})
}

fn page(server: &StaticServer, webgpu: bool, steps: Vec<Value>) -> Value {
    json!({"url": server.url("index.html"), "webgpu": webgpu, "timeout_ms": 300_000, "steps": steps})
}

/// Loads `scene` and reads positions at [`TIMES`] on `engine`; the load result and the
/// position files.
fn browser_positions(webgpu: bool, scene: &Path, engine: &str) -> Option<(Value, Vec<Vec<u8>>)> {
    let browser = chromium()?;
    let server = StaticServer::serve(&site()?);
    let mesh = scene.parent().unwrap().join("../bunny.obj");
    let outs: Vec<PathBuf> = TIMES
        .iter()
        .map(|t| scene.with_extension(format!("web-{engine}-{t}.bin")))
        .collect();
    let mut steps = vec![load_step(scene, &mesh)];
    steps.extend(
        TIMES
            .iter()
            .zip(&outs)
            .map(|(t, o)| positions_step(*t, engine, o)),
    );
    let run = drive(&browser, &page(&server, webgpu, steps));
    run.assert_clean();
    let bytes = outs.iter().map(|o| std::fs::read(o).unwrap()).collect();
    Some((run.value(0).clone(), bytes))
}

fn assert_cpu_equals_native(scene: &Path, fragments: u64) {
    let Some((loaded, web)) = browser_positions(false, scene, "cpu") else {
        return;
    };
    assert_eq!(loaded["fragments"], fragments);
    assert_eq!(loaded["engines"], json!(["cpu"]));
    assert_eq!(loaded["adapter"], "none");
    for (t, web) in TIMES.iter().zip(&web) {
        let native = native_dump(scene, *t, "cpu");
        assert_eq!(web.len(), fragments as usize * 36, "t = {t}");
        let first = web.iter().zip(&native).position(|(a, b)| a != b);
        assert_eq!(first, None, "t = {t}: the first differing byte");
        assert_eq!(web.len(), native.len());
    }
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

fn assert_gpu_matches_native_cpu(scene: &Path, fragments: u64) {
    let Some((loaded, web)) = browser_positions(true, scene, "gpu") else {
        return;
    };
    assert_eq!(loaded["fragments"], fragments);
    assert_eq!(loaded["engines"], json!(["gpu", "cpu"]));
    let adapter = loaded["adapter"].as_str().unwrap();
    assert!(adapter.contains("SwiftShader"), "adapter {adapter:?}");
    for (t, web) in TIMES.iter().zip(&web) {
        let (web, native) = (floats(web), floats(&native_dump(scene, *t, "cpu")));
        assert_eq!(web.len(), native.len(), "t = {t}");
        let worst = web
            .iter()
            .zip(&native)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= GPU_TOLERANCE,
            "t = {t}: worst corner difference {worst}"
        );
    }
}

#[test]
fn gpu_in_the_browser_matches_native_cpu() {
    let dir = tempfile::tempdir().unwrap();
    assert_gpu_matches_native_cpu(&two_bombs(dir.path()), 14_696);
    assert_gpu_matches_native_cpu(&debris(dir.path()), 3_674);
    assert_gpu_matches_native_cpu(&ball(dir.path()), 3_674);
}

#[test]
fn cpu_in_the_browser_equals_native_two_bombs() {
    let dir = tempfile::tempdir().unwrap();
    assert_cpu_equals_native(&two_bombs(dir.path()), 14_696);
}

#[test]
fn cpu_in_the_browser_equals_native_debris() {
    let dir = tempfile::tempdir().unwrap();
    assert_cpu_equals_native(&debris(dir.path()), 3_674);
}

/// What the command line prints after `error: ` for `simulate scene.toml` in `dir`.
fn cli_message(dir: &Path) -> String {
    let o = exploder_in(dir, &["simulate", "scene.toml", "--until", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = stderr
        .lines()
        .position(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line: {stderr}"));
    let message: Vec<&str> = stderr.lines().skip(line).collect();
    message.join("\n").trim_start_matches("error: ").to_owned()
}

/// A bad scene: what is wrong, the scene text, its files as (key, bytes).
type BadInput = (&'static str, String, Vec<(&'static str, Vec<u8>)>);

fn bad_inputs() -> Vec<BadInput> {
    let bunny = std::fs::read(repo_root().join("assets/bunny.obj")).unwrap();
    vec![
        ("malformed TOML", "[mesh\npath = \"m.obj\"\n".into(), vec![]),
        (
            "a mesh with no triangles",
            "[mesh]\npath = \"flat.obj\"\n".into(),
            vec![("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n".to_vec())],
        ),
        (
            "a missing file",
            "[mesh]\npath = \"meshes/gone.obj\"\n".into(),
            vec![],
        ),
        (
            "a huge subdivision",
            "[mesh]\npath = \"bunny.obj\"\nsubdivision = 100000\n".into(),
            vec![("bunny.obj", bunny)],
        ),
    ]
}

#[test]
fn bad_input_rejects_with_the_cli_message_and_the_page_stays_usable() {
    let Some(browser) = chromium() else { return };
    let Some(site) = site() else { return };
    let server = StaticServer::serve(&site);
    let dir = tempfile::tempdir().unwrap();
    let mut steps = Vec::new();
    let mut expected = Vec::new();
    for (k, (what, scene, files)) in bad_inputs().into_iter().enumerate() {
        let case = dir.path().join(format!("case{k}"));
        std::fs::create_dir_all(&case).unwrap();
        std::fs::write(case.join("scene.toml"), &scene).unwrap();
        let mut keyed = serde_json::Map::new();
        for (key, bytes) in &files {
            let path = case.join(key);
            std::fs::write(&path, bytes).unwrap();
            keyed.insert(key.to_string(), json!({"$bytes": path}));
        }
        expected.push((what, cli_message(&case)));
        let args = json!([{"$text": case.join("scene.toml")}, keyed]);
        steps.push(json!({"call": "load", "args": args, "catch": true}));
    }
    let good = two_bombs(dir.path());
    steps.push(load_step(&good, &dir.path().join("bunny.obj")));
    let run = drive(&browser, &page(&server, false, steps));
    assert_eq!(run.result["ok"], true, "{}", run.output);
    for (i, (what, cli)) in expected.iter().enumerate() {
        assert_eq!(
            run.value(i),
            &json!({"rejected": cli, "error": true}),
            "{what}"
        );
    }
    assert_eq!(run.value(expected.len())["fragments"], 14_696);
}

/// `exploder export SCENE -o OUT.glb` with `flags` on the native CPU engine: the file's
/// bytes.
fn native_glb(scene: &Path, name: &str, flags: &[&str]) -> Vec<u8> {
    let out = scene.with_extension(format!("{name}.glb"));
    let (scene_arg, out_arg) = (scene.display().to_string(), out.display().to_string());
    let mut args = vec!["export", &scene_arg, "-o", &out_arg, "--engine", "cpu"];
    args.extend_from_slice(flags);
    let o = exploder_in(scene.parent().unwrap(), &args);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::read(&out).unwrap()
}

/// What `exploder export` prints after `error: ` for `scene` with `flags` (a usage error).
fn export_message(scene: &Path, flags: &[&str]) -> String {
    let (scene_arg, out) = (scene.display().to_string(), scene.with_extension("bad.glb"));
    let out_arg = out.display().to_string();
    let mut args = vec!["export", &scene_arg, "-o", &out_arg, "--engine", "cpu"];
    args.extend_from_slice(flags);
    let o = exploder_in(scene.parent().unwrap(), &args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!out.exists());
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line: {stderr}"));
    line.trim_start_matches("error: ").to_owned()
}

/// `exportGltf` of a loaded scene with `options`, its bytes written to `out`.
fn export_step(options: Value, out: &Path) -> Value {
    json!({"call": "exportGltf", "args": [{"$ref": "scene"}, options], "out": out})
}

fn assert_same_bytes(web: &[u8], native: &[u8], what: &str) {
    let first = web.iter().zip(native).position(|(a, b)| a != b);
    assert_eq!(first, None, "{what}: the first differing byte");
    assert_eq!(web.len(), native.len(), "{what}: the length");
    assert_eq!(&web[..4], b"glTF", "{what}");
}

#[test]
fn export_gltf_in_the_browser_is_the_cli_export_byte_for_byte() {
    let Some(browser) = chromium() else { return };
    let Some(site) = site() else { return };
    let server = StaticServer::serve(&site);
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("bunny.obj");
    // Two bombs with every default (181 frames), and the rigid debris (rotation keys,
    // prisms of its `[render] thickness`, the ground collider) over frames 30 ..= 90.
    let bombs = two_bombs(dir.path());
    let debris = debris(dir.path());
    let outs = [
        dir.path().join("bombs-web.glb"),
        dir.path().join("debris-web.glb"),
    ];
    let mut steps = vec![load_step(&bombs, &mesh)];
    steps.push(export_step(json!({"binary": true}), &outs[0]));
    steps.push(json!({
        "call": "exportGltf",
        "args": [{"$ref": "scene"}, {"endFrame": 500}],
        "catch": true,
    }));
    steps.push(json!({
        "call": "exportGltf",
        "args": [{"$ref": "scene"}, {"maxSize": 1}],
        "catch": true,
    }));
    steps.push(load_step(&debris, &mesh));
    steps.push(export_step(
        json!({"startFrame": 30, "endFrame": 90}),
        &outs[1],
    ));
    let run = drive(&browser, &page(&server, false, steps));
    run.assert_clean();
    assert_eq!(run.result["steps"][1]["typed"], "Uint8Array");
    let web = std::fs::read(&outs[0]).unwrap();
    assert_same_bytes(&web, &native_glb(&bombs, "native", &[]), "two_bombs");
    let native = native_glb(
        &debris,
        "native",
        &["--start-frame", "30", "--end-frame", "90"],
    );
    assert_same_bytes(&std::fs::read(&outs[1]).unwrap(), &native, "debris");
    for (step, flags) in [(2, ["--end-frame", "500"]), (3, ["--max-size", "1"])] {
        let cli = export_message(&bombs, &flags);
        assert_eq!(
            run.value(step),
            &json!({"rejected": cli, "error": true}),
            "{flags:?}"
        );
    }
}

/// Catches the page's downloads: the link's file name and its Blob, instead of saving.
const CATCH_DOWNLOADS: &str = "(() => { window.__downloads = []; \
    const url = URL.createObjectURL; \
    URL.createObjectURL = (blob) => { window.__blob = blob; return url(blob); }; \
    HTMLAnchorElement.prototype.click = function () { window.__downloads.push(this.download); }; \
    return true; })()";

#[test]
fn the_export_gltf_button_downloads_the_cli_glb() {
    let Some(browser) = chromium() else { return };
    let Some(site) = site() else { return };
    let server = StaticServer::serve(&site);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("page.glb");
    let done = "/^(exported|error)/.test(window.exploderStatus)";
    let plan = json!({
        "url": server.url("index.html?scene=debris.toml"),
        "webgpu": false,
        "timeout_ms": 300_000,
        "steps": [
            {"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 120_000},
            {"eval": CATCH_DOWNLOADS},
            {"eval": "(document.getElementById('export').click(), true)"},
            {"wait": done, "timeout_ms": 300_000},
            {"eval": "window.exploderStatus"},
            {"eval": "window.__downloads"},
            {"eval": "window.__blob.arrayBuffer()", "out": out},
        ],
    });
    let run = drive(&browser, &plan);
    run.assert_clean();
    let status = run.value(4).as_str().unwrap();
    assert!(status.starts_with("exported debris.glb ("), "{status}");
    assert_eq!(run.value(5), &json!(["debris.glb"]));
    // The viewer's TOML of the shipped scene (its camera aside) is the scene itself.
    let native = native_glb(&debris(dir.path()), "native", &[]);
    assert_same_bytes(
        &std::fs::read(&out).unwrap(),
        &native,
        "the page's debris.glb",
    );
}
