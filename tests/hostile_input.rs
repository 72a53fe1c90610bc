//! `exploder` end to end on hostile models: file references that leave the model's folder,
//! special files, accessors larger than their buffers. Each refusal is checked word for
//! word, with exit code 2.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// How long a refusal may take before the test calls it a hang (far above the
/// milliseconds it takes; only a blocked read of a FIFO would get there).
const HANG: Duration = Duration::from_secs(60);

/// Runs `exploder args`, killing it if it runs into [`HANG`].
fn exploder(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > HANG {
            child.kill().unwrap();
            panic!("exploder {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The run failed with exactly `error: <message>` and exit code 2.
fn assert_refused(o: &Output, message: &str) {
    assert_eq!(
        (o.status.code(), stderr(o)),
        (Some(2), format!("error: {message}\n"))
    );
}

fn assert_loads(o: &Output, triangles: usize) {
    assert!(o.status.success(), "{}", stderr(o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!("triangles    {triangles}\n")),
        "{out}"
    );
}

/// One triangle: 3 float positions and 3 u16 indices.
fn triangle_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u16, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// A glTF of one triangle whose buffer is `uri`, with `count` positions.
fn gltf(uri: &str, count: u64) -> String {
    format!(
        r#"{{
  "asset": {{ "version": "2.0" }},
  "scenes": [ {{ "nodes": [0] }} ],
  "nodes": [ {{ "mesh": 0 }} ],
  "meshes": [ {{ "primitives": [ {{ "attributes": {{ "POSITION": 0 }}, "indices": 1 }} ] }} ],
  "buffers": [ {{ "byteLength": 42, "uri": "{uri}" }} ],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 36 }},
    {{ "buffer": 0, "byteOffset": 36, "byteLength": 6 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": {count}, "type": "VEC3",
      "min": [0, 0, 0], "max": [1, 1, 0] }},
    {{ "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }}
  ]
}}"#
    )
}

/// `root/secret.bin` outside the model's folder `root/model/`, and `model/m.gltf` naming
/// its buffer `uri`. Returns the model's path.
fn model_naming(root: &Path, uri: &str) -> PathBuf {
    std::fs::create_dir_all(root.join("model/sub")).unwrap();
    std::fs::write(root.join("secret.bin"), triangle_bin()).unwrap();
    std::fs::write(root.join("model/tri.bin"), triangle_bin()).unwrap();
    let model = root.join("model/m.gltf");
    std::fs::write(&model, gltf(uri, 3)).unwrap();
    model
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_buffer_uri_that_climbs_out_of_the_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let uri = "../../../../../../etc/passwd";
    let model = model_naming(dir.path(), uri);
    let o = exploder(&["info", s(&model)]);
    assert_refused(
        &o,
        &format!(
            "{}: buffer 0 refers to \"{uri}\" outside the model's folder",
            s(&model)
        ),
    );
}

#[test]
fn an_absolute_buffer_uri_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let secret = dir.path().join("secret.bin");
    let model = model_naming(dir.path(), s(&secret));
    let o = exploder(&["info", s(&model)]);
    assert_refused(
        &o,
        &format!(
            "{}: buffer 0 refers to \"{}\" outside the model's folder",
            s(&model),
            s(&secret)
        ),
    );
}

#[test]
fn a_dotdot_that_stays_inside_the_folder_is_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let model = model_naming(dir.path(), "sub/../tri.bin");
    assert_loads(&exploder(&["info", s(&model)]), 1);
}

#[test]
fn allow_outside_paths_accepts_the_escape() {
    let dir = tempfile::tempdir().unwrap();
    let model = model_naming(dir.path(), "../secret.bin");
    assert_loads(&exploder(&["info", s(&model), "--allow-outside-paths"]), 1);

    // Through a scene, for `simulate`: refused, then accepted with the flag.
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, "[mesh]\npath = \"model/m.gltf\"\n").unwrap();
    let o = exploder(&["simulate", s(&scene), "--engine", "cpu", "--until", "0"]);
    assert_refused(
        &o,
        &format!(
            "{}: buffer 0 refers to \"../secret.bin\" outside the model's folder",
            s(&dir.path().join("model/m.gltf"))
        ),
    );
    let o = exploder(&[
        "simulate",
        s(&scene),
        "--engine",
        "cpu",
        "--until",
        "0",
        "--allow-outside-paths",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_obj_mtllib_outside_the_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.obj");
    std::fs::write(
        &model,
        "# a material library out of reach\nmtllib ../../etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let o = exploder(&["info", s(&model)]);
    assert_refused(
        &o,
        &format!(
            "{}: line 2: mtllib refers to \"../../etc/passwd\" outside the model's folder",
            s(&model)
        ),
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_named_obj_is_refused_without_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("x.obj");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success(), "mkfifo failed");
    // Opening a FIFO with no writer blocks, so a refusal at all shows nothing opened it.
    let o = exploder(&["info", s(&fifo)]);
    assert_refused(
        &o,
        &format!("{}: it is a FIFO, not a regular file", s(&fifo)),
    );
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, "[mesh]\npath = \"x.obj\"\n").unwrap();
    let o = exploder(&["simulate", s(&scene), "--engine", "cpu"]);
    assert_refused(
        &o,
        &format!("{}: it is a FIFO, not a regular file", s(&fifo)),
    );
}

#[test]
fn an_accessor_larger_than_its_buffer_is_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("big.gltf");
    std::fs::write(dir.path().join("tri.bin"), triangle_bin()).unwrap();
    std::fs::write(&model, gltf("tri.bin", 4_000_000_000)).unwrap();
    let o = exploder(&["info", s(&model)]);
    assert_refused(
        &o,
        &format!(
            "{}: mesh 0 primitive 0: POSITION accessor 0: 4000000000 elements at offset 0 \
             with stride 12 do not fit in buffer view 0 of 36 bytes",
            s(&model)
        ),
    );
}
