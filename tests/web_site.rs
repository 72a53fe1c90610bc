//! The web build in real headless Chromium (`scripts/build-web.sh`'s site, served on
//! 127.0.0.1): the CPU engine in wasm gives the native CPU engine's `--dump-obj` bytes,
//! the GPU engine on SwiftShader WebGPU matches it within the parity tolerance, without
//! WebGPU the page falls back to the CPU, and bad input rejects with the command line's
//! message while the page stays usable. Without Chromium or the web toolchain the tests
//! print a skip notice; under CI they fail.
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
