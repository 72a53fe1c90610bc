//! `exploder export` end to end, checked by real glTF clients: the Khronos validator
//! (0 errors, 0 warnings) and three.js (GLTFLoader + AnimationMixer under node), whose
//! world-space vertices must equal `exploder simulate --until t --dump-obj` within
//! 1e-5 × the mesh's radius at frame times and, between frames, the LINEAR
//! interpolation of the two frames' dumps. Both engines; node and its packages missing
//! is a failure (see `exploder_tests::js`). The textured scene's look (normals, UVs,
//! material, embedded texture) is checked by the validator and in the JSON; three.js
//! is not run on it (under node GLTFLoader has no DOM image decoder for the texture).
//! Also the refusals: too large, unwritable, existing, wrong extension, bad frame range.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Output;

use exploder_tests::cli::{run_in_root, text};
use exploder_tests::files::listing;
use exploder_tests::glb::{accessor_f32s, glb_chunks};
use exploder_tests::gpu::{gpu, repo_root};
use exploder_tests::js::{node, validates_cleanly};

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// Rigid debris (rotation, mass ∝ area, gravity, ground): 3674 fragments.
fn debris() -> String {
    repo_root()
        .join("assets/scenes/debris.toml")
        .display()
        .to_string()
}

/// A paper-mode scene (translation only): the bunny's 3674 triangles, two bombs
/// that go off within the first frames.
fn paper_scene(dir: &Path) -> String {
    let bunny = repo_root().join("assets/bunny.obj");
    let path = dir.join("paper.toml");
    std::fs::write(
        &path,
        format!(
            "[mesh]\npath = {:?}\nsubdivision = 1\n\n[simulation]\nfps = 60.0\nsubsteps = 4\n\
             duration = 1.0\n\n[[bomb]]\nposition = [0.55, 0.1, -0.1]\nstart = 0.05\n\
             duration = 0.3\na = 0.12\nb = 0.0\nc = 0.04\nexpansion = 3.0\n\n[[bomb]]\n\
             position = [-0.45, -0.1, 0.2]\nstart = 0.1\nduration = 0.3\na = 0.12\nb = 0.0\n\
             c = 0.04\nexpansion = 3.0\n",
            bunny.display().to_string()
        ),
    )
    .unwrap();
    path.display().to_string()
}

/// [`paper_scene`] cut adaptively (docs/model.md §7): finer near the bombs, at most 6000
/// fragments, so triangles have different fragment counts.
fn adaptive_scene(dir: &Path) -> String {
    let uniform = std::fs::read_to_string(paper_scene(dir)).unwrap();
    let path = dir.join("adaptive.toml");
    let adaptive = uniform.replace(
        "subdivision = 1\n",
        "subdivision = \"adaptive\"\nmax_fragments = 6000\n",
    );
    assert_ne!(adaptive, uniform);
    std::fs::write(&path, adaptive).unwrap();
    path.display().to_string()
}

/// The fragments `simulate` reports for `scene`.
fn fragment_count(scene: &str) -> u64 {
    let o = exploder(&[
        "simulate", scene, "--until", "0", "--engine", "cpu", "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["fragments"].as_u64().unwrap()
}

/// `exploder export` of `scene` with flat fragments: these tests hold the triangles
/// against the simulation's, so the debris scene's drawn thickness is turned off
/// (prisms have their own tests, tests/export_thickness.rs).
fn export(scene: &str, out: &Path, engine: &str, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "export",
        scene,
        "-o",
        &out,
        "--engine",
        engine,
        "--thickness",
        "0",
    ];
    args.extend_from_slice(extra);
    exploder(&args)
}

fn exported(scene: &str, out: &Path, engine: &str, extra: &[&str]) {
    let o = export(scene, out, engine, extra);
    assert!(o.status.success(), "{}", text(&o));
}

/// Frame `k`'s time, as the exporter and `simulate --until` compute it (60 fps).
fn frame_time(k: u32) -> f32 {
    k as f32 / 60.0
}

/// `simulate --until t --dump-obj` into `dir`; the dump's path.
fn dump(scene: &str, engine: &str, t: f32, dir: &Path) -> PathBuf {
    let path = dir.join(format!("{engine}-{t}.obj"));
    let p = path.display().to_string();
    let o = exploder(&[
        "simulate",
        scene,
        "--engine",
        engine,
        "--until",
        &t.to_string(),
        "--dump-obj",
        &p,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    path
}

/// Runs three_check.mjs on `glb` with `checks` (JSON values); its output and status.
fn three_check(glb: &Path, rest: &Path, checks: Vec<serde_json::Value>, dir: &Path) -> Output {
    let spec = dir.join("checks.json");
    let json = serde_json::json!({
        "rest": rest.display().to_string(),
        "tolerance": 1e-5,
        "checks": checks,
    });
    std::fs::write(&spec, json.to_string()).unwrap();
    node("three_check.mjs", &[glb, &spec])
}

fn at_frame(t: f32, obj: &Path) -> serde_json::Value {
    serde_json::json!({"t": t as f64, "obj": obj.display().to_string()})
}

fn between(k: u32, alpha: f64, a: &Path, b: &Path) -> serde_json::Value {
    let (t0, t1) = (frame_time(k) as f64, frame_time(k + 1) as f64);
    serde_json::json!({
        "t": t0 + alpha * (t1 - t0),
        "alpha": alpha,
        "between": [a.display().to_string(), b.display().to_string()],
    })
}

/// Exports 40 frames of `scene` on `engine` and has three.js play them: at frames 0,
/// 20, 21 and 39, between 20 and 21, and past the end (clamped at the last frame).
fn three_js_matches_the_simulation(scene: &str, engine: &str) {
    three_js_plays(scene, engine, 3674);
}

/// [`three_js_matches_the_simulation`] for a scene of `fragments` fragments.
fn three_js_plays(scene: &str, engine: &str, fragments: u64) {
    let tmp = tempfile::tempdir().unwrap();
    let glb = tmp.path().join("x.glb");
    exported(scene, &glb, engine, &["--frames", "40"]);
    let obj = |k| dump(scene, engine, frame_time(k), tmp.path());
    let (f0, f20, f21, f39) = (obj(0), obj(20), obj(21), obj(39));
    let checks = vec![
        at_frame(0.0, &f0),
        at_frame(frame_time(20), &f20),
        between(20, 0.25, &f20, &f21),
        between(20, 0.7, &f20, &f21),
        at_frame(frame_time(21), &f21),
        at_frame(frame_time(39), &f39),
        at_frame(10.0, &f39),
    ];
    let o = three_check(&glb, &f0, checks, tmp.path());
    assert!(o.status.success(), "{engine}: {}", text(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["fragments"], fragments, "{report}");
    // The check can fail: between frames the state is not frame 20's.
    let o = three_check(
        &glb,
        &f0,
        vec![serde_json::json!({
            "t": (frame_time(20) as f64 + frame_time(21) as f64) / 2.0,
            "obj": f20.display().to_string()
        })],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}

#[test]
fn three_js_plays_the_rigid_debris_as_the_cpu_engine_simulates_it() {
    three_js_matches_the_simulation(&debris(), "cpu");
}

#[test]
fn three_js_plays_a_paper_mode_scene_as_the_cpu_engine_simulates_it() {
    let tmp = tempfile::tempdir().unwrap();
    three_js_matches_the_simulation(&paper_scene(tmp.path()), "cpu");
}

#[test]
fn three_js_plays_an_adaptively_cut_scene_as_the_cpu_engine_simulates_it() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = adaptive_scene(tmp.path());
    let fragments = fragment_count(&scene);
    // Adaptive: more than one fragment per triangle somewhere, within the budget.
    assert!(fragments > 3674 && fragments <= 6000, "{fragments}");
    three_js_plays(&scene, "cpu", fragments);
}

#[test]
fn three_js_plays_the_rigid_debris_as_the_gpu_engine_simulates_it() {
    let Some(_gpu) = gpu() else { return };
    three_js_matches_the_simulation(&debris(), "gpu");
}

#[test]
fn exports_of_both_engines_pass_the_khronos_validator() {
    let tmp = tempfile::tempdir().unwrap();
    let paper = paper_scene(tmp.path());
    let mut files = vec![
        tmp.path().join("debris-cpu.glb"),
        tmp.path().join("paper-cpu.gltf"),
    ];
    exported(&debris(), &files[0], "cpu", &["--frames", "12"]);
    exported(&paper, &files[1], "cpu", &["--frames", "12", "--gltf"]);
    let gpu = gpu();
    if gpu.is_some() {
        files.push(tmp.path().join("debris-gpu.glb"));
        files.push(tmp.path().join("paper-gpu.gltf"));
        exported(&debris(), &files[2], "gpu", &["--frames", "12"]);
        exported(&paper, &files[3], "gpu", &["--frames", "12", "--gltf"]);
    }
    drop(gpu);
    validates_cleanly(&files);
    // The .gltf names its buffer beside it; nothing else is left in the folder.
    let names = listing(tmp.path());
    assert!(names.contains(&"paper-cpu.bin".to_string()), "{names:?}");
    assert!(!names.iter().any(|n| n.contains(".tmp-")), "{names:?}");
}

#[test]
fn a_chunk_of_frames_keeps_its_times_and_the_whole_runs_states() {
    let tmp = tempfile::tempdir().unwrap();
    let glb = tmp.path().join("chunk.glb");
    let o = export(
        &debris(),
        &glb,
        "cpu",
        &["--frames", "30", "--start-frame", "20", "--end-frame", "29"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("× 10 frames (frames 20..=29"),
        "{}",
        text(&o)
    );
    let rest = dump(&debris(), "cpu", 0.0, tmp.path());
    let f20 = dump(&debris(), "cpu", frame_time(20), tmp.path());
    let f25 = dump(&debris(), "cpu", frame_time(25), tmp.path());
    let checks = vec![
        at_frame(frame_time(20), &f20),
        at_frame(frame_time(25), &f25),
    ];
    let o = three_check(&glb, &rest, checks, tmp.path());
    assert!(o.status.success(), "{}", text(&o));
    let o = node("validate.mjs", &[&glb]);
    assert!(o.status.success(), "{}", text(&o));
}

/// The textured scene: a checker sphere, 19 872 rigid fragments.
fn textured() -> String {
    repo_root()
        .join("assets/scenes/textured.toml")
        .display()
        .to_string()
}

/// Checks `doc` (with its buffer `bin`) carries the textured scene's look: every
/// fragment's primitive has NORMAL and TEXCOORD_0 and the checker material, whose
/// base colour texture is the source's PNG, byte for byte, in a buffer view.
fn assert_textured_look(doc: &serde_json::Value, bin: &[u8]) {
    let checker = std::fs::read(repo_root().join("assets/textured/checker.png")).unwrap();
    let meshes = doc["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 19872);
    for m in meshes {
        let p = &m["primitives"][0];
        assert_eq!(p["material"], 0, "{p}");
        let attr = &p["attributes"];
        for (semantic, type_) in [("NORMAL", "VEC3"), ("TEXCOORD_0", "VEC2")] {
            let a = &doc["accessors"][attr[semantic].as_u64().unwrap() as usize];
            assert_eq!(a["type"], type_, "{semantic}: {a}");
        }
    }
    let pbr = &doc["materials"][0]["pbrMetallicRoughness"];
    assert_eq!(pbr["metallicFactor"], 0.0, "{pbr}");
    let texture = &doc["textures"][pbr["baseColorTexture"]["index"].as_u64().unwrap() as usize];
    let sampler = &doc["samplers"][texture["sampler"].as_u64().unwrap() as usize];
    assert_eq!(
        (&sampler["wrapS"], &sampler["wrapT"]),
        (&10497.into(), &10497.into())
    );
    let image = &doc["images"][texture["source"].as_u64().unwrap() as usize];
    assert_eq!(image["mimeType"], "image/png", "{image}");
    let view = &doc["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    assert!(bin[start..start + len] == checker[..], "{view}");
}

#[test]
fn the_textured_scenes_look_is_exported_and_passes_the_khronos_validator() {
    let tmp = tempfile::tempdir().unwrap();
    let mut engines = vec!["cpu"];
    let gpu = gpu();
    if gpu.is_some() {
        engines.push("gpu");
    }
    let mut files = Vec::new();
    for engine in engines {
        let glb = tmp.path().join(format!("textured-{engine}.glb"));
        let gltf = tmp.path().join(format!("textured-{engine}.gltf"));
        exported(&textured(), &glb, engine, &["--frames", "3"]);
        exported(&textured(), &gltf, engine, &["--frames", "3", "--gltf"]);
        let (doc, bin) = glb_chunks(&std::fs::read(&glb).unwrap());
        assert_textured_look(&doc, &bin);
        let doc = serde_json::from_slice(&std::fs::read(&gltf).unwrap()).unwrap();
        assert_textured_look(&doc, &std::fs::read(gltf.with_extension("bin")).unwrap());
        files.extend([glb, gltf]);
    }
    drop(gpu);
    validates_cleanly(&files);
}

fn assert_user_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", text(o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("error: ") && err.contains(needle),
        "{}",
        text(o)
    );
}

#[test]
fn exports_that_cannot_or_must_not_be_written_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let glb = tmp.path().join("x.glb");
    // 3674 fragments × 60 frames × 28 bytes ≈ 5.9 MiB of keys, plus the document.
    let o = export(
        &debris(),
        &glb,
        "cpu",
        &["--frames", "60", "--max-size", "1"],
    );
    assert_user_error(&o, "more than --max-size 1 MiB; pass --max-size");
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
    // An output whose folder is a file cannot be written: a write error (exit 1),
    // reported before anything is simulated, naming the file.
    std::fs::write(tmp.path().join("file"), b"not a folder").unwrap();
    let bad = tmp.path().join("file/x.glb");
    let o = export(&debris(), &bad, "cpu", &["--frames", "2"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with(&format!("error: {}: cannot write", bad.display())),
        "{}",
        text(&o)
    );
    assert_eq!(listing(tmp.path()), ["file"]);
    // An existing output is kept unless --overwrite.
    std::fs::write(&glb, b"mine").unwrap();
    let o = export(&debris(), &glb, "cpu", &["--frames", "2"]);
    assert_user_error(&o, "x.glb: already exists; pass --overwrite to replace it");
    assert_eq!(std::fs::read(&glb).unwrap(), b"mine");
    exported(&debris(), &glb, "cpu", &["--frames", "2", "--overwrite"]);
    assert_eq!(&std::fs::read(&glb).unwrap()[..4], b"glTF");
    assert_eq!(listing(tmp.path()), ["file", "x.glb"]);
    let gltf = tmp.path().join("x.gltf").display().to_string();
    let cases: [(&[&str], &str); 4] = [
        (&["-o", &gltf], "must end in .glb (pass --gltf"),
        (
            &["--frames", "10", "--end-frame", "10"],
            "--end-frame: the run has frames 0 to 9",
        ),
        (
            &["--start-frame", "5", "--end-frame", "4"],
            "--start-frame: must be at most",
        ),
        (&["--fps", "0"], "--fps: must be a positive number"),
    ];
    let never = tmp.path().join("never.glb").display().to_string();
    for (args, needle) in cases {
        let mut a = vec!["export", debris_str(), "--engine", "cpu"];
        a.extend_from_slice(args);
        if !args.contains(&"-o") {
            a.extend_from_slice(&["-o", &never]);
        }
        assert_user_error(&exploder(&a), needle);
    }
}

fn debris_str() -> &'static str {
    static S: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    S.get_or_init(debris)
}

/// Each collider of `tests/scenes/two_colliders.toml` is a node of its own beside
/// `explosion`: its mesh holds its triangles in its colour, and its translation keys
/// are its centre at every frame (where it will appear before its start).
#[test]
fn colliders_are_mesh_nodes_moved_by_translation_keys() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let glb = tmp.path().join("colliders.glb");
    let scene = repo_root().join("tests/scenes/two_colliders.toml");
    exported(scene.to_str().expect("UTF-8"), &glb, "cpu", &[]);
    let (doc, bin) = glb_chunks(&std::fs::read(&glb).expect("the GLB"));
    let f32s = |accessor: &serde_json::Value| accessor_f32s(&doc, &bin, accessor);
    let scene_nodes = doc["scenes"][0]["nodes"].as_array().expect("scene nodes");
    assert_eq!(scene_nodes.len(), 3, "explosion and two colliders");
    let rock = exploder_sim::scene::load_collider_shape(
        &repo_root().join("assets/meshes/rock.obj"),
        0.35,
        &Default::default(),
    )
    .expect("the rock loads");
    let animation = &doc["animations"][0];
    let colours = [exploder_sim::scene::DEFAULT_COLLIDER_COLOR, [0.9, 0.1, 0.1]];
    let paths = [
        |t: f32| [-1.5 + 6.0 * t, 0.0, 0.05],
        |t: f32| [0.0, 2.0 - 4.0 * (t - 1.0).max(0.0), 0.0],
    ];
    for (i, n) in scene_nodes[1..].iter().enumerate() {
        let k = n.as_u64().expect("a node index");
        let node = &doc["nodes"][k as usize];
        assert_eq!(node["name"], format!("collider_{i}"));
        let mesh = &doc["meshes"][node["mesh"].as_u64().expect("a mesh") as usize];
        let primitive = &mesh["primitives"][0];
        let positions = &doc["accessors"][primitive["attributes"]["POSITION"]
            .as_u64()
            .expect("POSITION") as usize];
        if i == 0 {
            let first: Vec<f32> = rock.triangles[0]
                .iter()
                .flat_map(|p| p.to_array())
                .collect();
            assert_eq!(f32s(positions)[..9], first[..]);
            assert_eq!(positions["count"], 3 * rock.triangles.len());
        }
        let material =
            &doc["materials"][primitive["material"].as_u64().expect("a material") as usize];
        let [r, g, b] = colours[i];
        let factor: Vec<f32> = material["pbrMetallicRoughness"]["baseColorFactor"]
            .as_array()
            .expect("a colour")
            .iter()
            .map(|v| v.as_f64().expect("a number") as f32)
            .collect();
        assert_eq!(factor, [r, g, b, 1.0]);
        let channel = animation["channels"]
            .as_array()
            .expect("channels")
            .iter()
            .find(|c| c["target"]["node"] == k)
            .expect("the collider's channel");
        assert_eq!(channel["target"]["path"], "translation");
        let sampler =
            &animation["samplers"][channel["sampler"].as_u64().expect("a sampler") as usize];
        let times = f32s(&doc["accessors"][sampler["input"].as_u64().expect("input") as usize]);
        let keys = f32s(&doc["accessors"][sampler["output"].as_u64().expect("output") as usize]);
        assert_eq!(times.len(), 46, "1.5 s at 30 fps, both ends");
        for (j, &t) in times.iter().enumerate() {
            let want = paths[i](t);
            for c in 0..3 {
                assert!(
                    (keys[3 * j + c] - want[c]).abs() < 1e-4,
                    "collider {i} at {t}: {:?}",
                    &keys[3 * j..3 * j + 3]
                );
            }
        }
    }
    validates_cleanly(&[glb]);
}
