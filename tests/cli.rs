//! `exploder` end to end: summaries, JSON, OBJ dumps, `info`, and clear errors with
//! exit code 2 for bad input.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use exploder_tests::cli::{assert_user_error, stderr, stdout, success_json};

fn exploder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `exploder args` (which must succeed) and parses its one-line JSON output.
fn json(args: &[&str]) -> serde_json::Value {
    success_json(&exploder(args))
}

#[test]
fn simulate_json_has_the_documented_keys_and_values() {
    let v = json(&[
        "simulate",
        "assets/scenes/two_bombs.toml",
        "--until",
        "0.5",
        "--engine",
        "cpu",
        "--json",
    ]);
    assert_eq!(v["fragments"], 3674 * 16);
    assert_eq!(v["bombs"], 2);
    assert_eq!(v["spawned_bombs"], 0);
    assert_eq!(v["steps"], 120);
    assert!((v["sim_time"].as_f64().unwrap() - 0.5).abs() < 1e-6);
    assert!(v["wall_seconds"].as_f64().unwrap() > 0.0);
    assert!(v["fragment_steps_per_second"].as_f64().unwrap() > 0.0);
    assert_eq!(v["engine"], "cpu");
    assert_eq!(v["capped_spin_steps"], 0, "paper mode has no spin to cap");
}

#[test]
fn simulate_prints_a_summary() {
    let o = exploder(&[
        "simulate",
        "assets/scenes/ball_collision.toml",
        "--until",
        "0.6",
        "--engine",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("fragments   3674"), "{out}");
    assert!(out.contains("steps       144"), "{out}");
    let spawned: usize = out
        .lines()
        .find(|l| l.starts_with("bombs"))
        .and_then(|l| l.split(", ").nth(1))
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(spawned > 50, "the ball has hit the bunny by t = 0.6: {out}");
}

#[test]
fn dump_obj_writes_three_vertices_and_one_face_per_fragment() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("final.obj");
    let o = exploder(&[
        "simulate",
        "assets/scenes/two_bombs.toml",
        "--until",
        "0.25",
        "--engine",
        "cpu",
        "--dump-obj",
        obj.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&obj).unwrap();
    let verts: Vec<[f32; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let p: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [p[0], p[1], p[2]]
        })
        .collect();
    let faces: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
    let n = 3674 * 16;
    assert_eq!(verts.len(), 3 * n);
    assert_eq!(faces.len(), n);
    assert_eq!(faces[0], "f 1 2 3");
    assert_eq!(
        faces[n - 1],
        format!("f {} {} {}", 3 * n - 2, 3 * n - 1, 3 * n)
    );
    // The same positions as the library at the same time.
    let loaded =
        exploder_sim::LoadedScene::load(&root().join("assets/scenes/two_bombs.toml")).unwrap();
    let mut sim = loaded.build().unwrap().simulation;
    sim.run_steps(loaded.scene.steps_until(0.25));
    for i in [0, 1234, n - 1] {
        for (j, v) in sim.fragments.vertices(i).iter().enumerate() {
            let got = verts[3 * i + j];
            assert_eq!(got, v.to_array(), "fragment {i} vertex {j}");
        }
    }
}

#[test]
fn info_reports_the_mesh_and_the_scene() {
    let o = exploder(&["info", "assets/bunny.obj"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("triangles    3674"));
    assert!(stdout(&o).contains("degenerate   0 dropped"));
    let o = exploder(&["info", "assets/scenes/two_bombs.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("fragments    58784 at n = 4"), "{out}");
    assert!(out.contains("bombs        2"), "{out}");
}

#[test]
fn info_lists_each_collider_with_its_bvh() {
    let o = exploder(&["info", "tests/scenes/two_colliders.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("colliders    2"), "{out}");
    let shape = exploder_sim::scene::load_collider_shape(
        &root().join("assets/meshes/rock.obj"),
        0.35,
        &Default::default(),
    )
    .expect("the shipped rock loads");
    let line = format!(
        "rock.obj: {} triangles, BVH {} nodes, depth {}",
        shape.triangles.len(),
        shape.bvh.nodes.len(),
        shape.bvh.depth
    );
    let first = out.lines().find(|l| l.contains("collider[0] "));
    assert!(first.is_some_and(|l| l.ends_with(&line)), "{out}");
    assert!(out.contains("collider[1] "), "{out}");
    assert!(out.contains("t₀ = 1"), "{out}");
    assert!(!out.contains("inside out"), "{out}");

    // A tetrahedron wound inward is turned, and info says so.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    std::fs::write(dir.path().join("inward.obj"), tet).expect("write the mesh");
    let bunny = root().join("assets/bunny.obj");
    let scene = dir.path().join("inward.toml");
    let text = format!(
        "[mesh]\npath = {:?}\n[[collider]]\npath = \"inward.obj\"\nposition = [0, 0, 0]\nvelocity = [1, 0, 0]\n",
        bunny.to_str().expect("a UTF-8 path")
    );
    std::fs::write(&scene, text).expect("write the scene");
    let o = exploder(&["info", scene.to_str().expect("a UTF-8 path")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("inward.obj: 4 triangles, BVH ") && out.contains(", turned inside out"),
        "{out}"
    );

    // A collider mesh that is not there is the user's error, naming the file.
    std::fs::remove_file(dir.path().join("inward.obj")).expect("remove the mesh");
    let o = exploder(&["info", scene.to_str().expect("a UTF-8 path")]);
    let missing = dir.path().join("inward.obj");
    assert_user_error(&o, missing.to_str().expect("a UTF-8 path"), "No such file");
}

#[test]
fn dump_obj_notes_each_colliders_centre() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let obj = dir.path().join("colliders.obj");
    let dump = |until: &str| {
        let o = exploder(&[
            "simulate",
            "tests/scenes/two_colliders.toml",
            "--until",
            until,
            "--engine",
            "cpu",
            "--dump-obj",
            obj.to_str().expect("a UTF-8 path"),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(&obj).expect("the OBJ is written")
    };
    let centre = |text: &str, i: usize| -> [f32; 3] {
        let prefix = format!("# collider {i} centre ");
        let line = text
            .lines()
            .find_map(|l| l.strip_prefix(&prefix))
            .unwrap_or_else(|| panic!("no centre of collider {i}:\n{}", &text[..400]));
        let p: Vec<f32> = line
            .split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect();
        [p[0], p[1], p[2]]
    };
    let text = dump("0.5");
    let [x, y, z] = centre(&text, 0);
    assert!(
        (x - 1.5).abs() < 1e-4 && y == 0.0 && z == 0.05,
        "{x} {y} {z}"
    );
    assert!(
        text.contains("# collider 1 not yet (starts at 1 s)"),
        "{}",
        &text[..400]
    );
    let text = dump("1.25");
    let [x, y, z] = centre(&text, 1);
    assert!(
        x == 0.0 && (y - 1.0).abs() < 1e-4 && z == 0.0,
        "{x} {y} {z}"
    );
}

/// `exploder info scene | head -1`: the reader is gone before the first line. The
/// program must end as `cat` would (killed by SIGPIPE), not panic.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = info_into(writer, "assets/scenes/debris.toml");
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.signal(), Some(13), "{:?}\n{err}", o.status);
}

/// `exploder info FILE` with its stdout sent to `out`.
#[cfg(unix)]
fn info_into(out: impl Into<std::process::Stdio>, file: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args(["info", file])
        .current_dir(root())
        .stdout(out)
        .output()
        .unwrap()
}

/// A full disk is reported as an error on stdout with exit code 1.
#[cfg(target_os = "linux")]
#[test]
fn a_failing_stdout_is_an_error() {
    let full = std::fs::File::options()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = info_into(full, "assets/bunny.obj");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: stdout: "), "{}", stderr(&o));
}

#[test]
fn bad_input_gives_a_clear_error_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = exploder(&["simulate", "no/such/scene.toml"]);
    assert_user_error(&o, "no/such/scene.toml", "No such file");

    let bad_value = d.join("bad_value.toml");
    std::fs::write(
        &bad_value,
        "[mesh]\npath = \"x.obj\"\n[[bomb]]\nposition = [0, 0, 0]\nduration = -1.0\n",
    )
    .unwrap();
    let o = exploder(&["simulate", bad_value.to_str().unwrap()]);
    assert_user_error(&o, bad_value.to_str().unwrap(), "bomb[0].duration");

    let unknown = d.join("unknown.toml");
    std::fs::write(&unknown, "[mesh]\npath = \"x.obj\"\nsubdivisions = 3\n").unwrap();
    let o = exploder(&["simulate", unknown.to_str().unwrap()]);
    assert_user_error(&o, unknown.to_str().unwrap(), "subdivisions");
    assert!(stderr(&o).contains("line 3"), "{}", stderr(&o));

    let broken_mesh = d.join("broken.obj");
    std::fs::write(&broken_mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    let scene = d.join("broken_mesh.toml");
    std::fs::write(&scene, "[mesh]\npath = \"broken.obj\"\n").unwrap();
    let o = exploder(&["simulate", scene.to_str().unwrap(), "--engine", "cpu"]);
    assert_user_error(&o, broken_mesh.to_str().unwrap(), "vertex 9");

    let missing_mesh = d.join("missing_mesh.toml");
    std::fs::write(&missing_mesh, "[mesh]\npath = \"nowhere.obj\"\n").unwrap();
    let o = exploder(&[
        "simulate",
        missing_mesh.to_str().unwrap(),
        "--engine",
        "cpu",
    ]);
    assert_user_error(&o, d.join("nowhere.obj").to_str().unwrap(), "No such file");

    let o = exploder(&["info", broken_mesh.to_str().unwrap()]);
    assert_user_error(&o, broken_mesh.to_str().unwrap(), "vertex 9");
}

#[test]
fn a_bad_collider_mesh_is_a_clear_error_naming_it_and_nothing_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(root().join("assets/bunny.obj"), d.join("bunny.obj")).unwrap();
    let scene = |name: &str, collider: &str| {
        let path = d.join(name);
        std::fs::write(
            &path,
            format!(
                "[mesh]\npath = \"bunny.obj\"\n[[collider]]\npath = \"{collider}\"\n\
                 position = [-2, 0, 0]\nvelocity = [3, 0, 0]\n"
            ),
        )
        .unwrap();
        path
    };
    let missing = scene("missing.toml", "nowhere.obj");
    let flat = d.join("flat.obj");
    // Only a degenerate triangle: no collider triangles at all.
    std::fs::write(&flat, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let empty = scene("empty.toml", "flat.obj");
    let out = d.join("out.glb");
    for (scene, mesh, what) in [
        (&missing, d.join("nowhere.obj"), "No such file"),
        (&empty, flat.clone(), "no non-degenerate triangles"),
    ] {
        for engine in ["cpu", "auto"] {
            let o = exploder(&["simulate", scene.to_str().unwrap(), "--engine", engine]);
            assert_user_error(&o, mesh.to_str().unwrap(), what);
        }
        let o = exploder(&[
            "export",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_user_error(&o, mesh.to_str().unwrap(), what);
        assert!(!out.exists(), "nothing is written");
    }
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["simulate", "render", "view", "bench", "info"] {
        let o = exploder(&[sub, "--help"]);
        assert!(o.status.success(), "{sub} --help: {}", stderr(&o));
        assert!(stdout(&o).contains("Usage: "), "{sub}");
    }
}

/// Whether GPU tests may run here (in CI a missing adapter fails, as everywhere).
fn have_gpu() -> bool {
    exploder_tests::gpu::gpu().is_some()
}

#[test]
fn simulate_on_the_gpu_reports_its_adapter_and_the_same_counts() {
    if !have_gpu() {
        return;
    }
    let run = |engine: &str| {
        json(&[
            "simulate",
            "assets/scenes/ball_collision.toml",
            "--until",
            "0.6",
            "--engine",
            engine,
            "--json",
        ])
    };
    let (v, cpu) = (run("gpu"), run("cpu"));
    assert_eq!(v["engine"], "gpu");
    for key in ["fragments", "bombs", "spawned_bombs", "steps"] {
        assert_eq!(v[key], cpu[key], "{key}");
    }
    assert_eq!(v["steps"], 144);
    assert!(
        v["spawned_bombs"].as_u64().unwrap() > 0,
        "the ball hits by 0.6 s"
    );
    assert!(cpu.get("adapter").is_none());
    assert!(!v["adapter"].as_str().unwrap().is_empty());
    if let Ok(b) = std::env::var("WGPU_BACKEND") {
        assert!(
            v["backend"]
                .as_str()
                .unwrap()
                .eq_ignore_ascii_case(b.trim()),
            "{v}"
        );
    }
}

#[test]
fn bench_refuses_more_steps_than_its_bombs_last() {
    // The synthetic bombs last 100 s at h = 1/240 s: steps 0 … 23 998 have every stage
    // before the end. With the warm-up step 23 998 timed steps fit; 5 × 4800 do not.
    let o = exploder(&["bench", "--fragments", "8", "--steps", "4800", "--gpu-only"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at most 23998 steps in all"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bench_json_has_the_documented_keys_and_consistent_figures() {
    if !have_gpu() {
        return;
    }
    let v = json(&[
        "bench",
        "--fragments",
        "20000",
        "--bombs",
        "3",
        "--steps",
        "4",
        "--repeat",
        "3",
        "--json",
    ]);
    assert_eq!(v["fragments"], 20000);
    assert_eq!(v["bombs"], 3);
    assert_eq!(v["steps"], 4);
    let cpu = v["cpu_fragment_steps_per_second"].as_f64().unwrap();
    let gpu = v["gpu_fragment_steps_per_second"].as_f64().unwrap();
    assert!(cpu > 0.0 && gpu > 0.0, "{v}");
    assert!((v["ratio"].as_f64().unwrap() - gpu / cpu).abs() < 1e-9 * (gpu / cpu));
    // The figures are the medians of the runs.
    let runs = |k: &str| -> Vec<f64> {
        let mut r: Vec<f64> = v[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        r.sort_by(f64::total_cmp);
        r
    };
    assert_eq!(runs("cpu_runs").len(), 3);
    assert_eq!(runs("cpu_runs")[1], cpu);
    assert_eq!(runs("gpu_runs")[1], gpu);
    assert!(!v["adapter"].as_str().unwrap().is_empty());
    assert!(!v["backend"].as_str().unwrap().is_empty());
}

#[test]
fn bench_scene_json_has_the_documented_keys() {
    if !have_gpu() {
        return;
    }
    // 0.67 s: the ball has reached the bunny and spawned bombs.
    let v = json(&[
        "bench",
        "--scene",
        "assets/scenes/ball_collision.toml",
        "--steps",
        "160",
        "--json",
    ]);
    assert_eq!(v["fragments"], 3674, "{v}");
    assert_eq!(v["steps"], 160);
    assert_eq!(v["physics"], "paper");
    assert_eq!(v["cull"], true);
    assert!(v["spawned_bombs"].as_u64().unwrap() > 100, "{v}");
    for key in ["cpu_wall_seconds", "gpu_wall_seconds"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    let summed = v["bombs_summed_per_fragment_step"].as_f64().unwrap();
    let nonzero = v["bombs_nonzero_per_fragment_step"].as_f64().unwrap();
    assert!(summed >= nonzero && nonzero > 0.0, "{v}");
    assert_eq!(v["gpu_grid_fallback_steps"], 0, "{v}");
    assert_eq!(v["capped_spin_steps"], 0, "{v}");
    assert_eq!(v["gpu_capped_spin_steps"], 0, "{v}");
}

#[test]
fn bench_scene_json_compares_the_collider_walks() {
    if !have_gpu() {
        return;
    }
    // 0.5 s: the rock has gone through the bunny.
    let v = json(&[
        "bench",
        "--scene",
        "assets/scenes/collider.toml",
        "--steps",
        "120",
        "--json",
    ]);
    assert!(v["collider_tests"].as_u64().unwrap() > 0, "{v}");
    let cpu = v["cpu_collider_nodes_per_test"].as_f64().unwrap();
    let gpu = v["gpu_collider_nodes_per_test"].as_f64().unwrap();
    assert!(cpu >= 1.0 && (cpu - gpu).abs() <= 0.01 * cpu, "{v}");
    assert!(
        v["gpu_collider_tests_per_second"].as_f64().unwrap() > 0.0,
        "{v}"
    );
}
