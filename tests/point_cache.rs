//! `exploder export --format pc2|mdd` end to end, read back by a small reader written
//! from the layouts Blender's Mesh Cache modifier reads (`exploder_tests::point_cache`),
//! not by the writer's code: exact header fields, one block per frame, every frame's
//! points equal to `simulate --until t --dump-obj` (the same engine readback, so bit for
//! bit), the base OBJ beside it in the cache's order at frame 0 with the source's look,
//! chunks that concatenate into the whole export, the refusals, and a stopped export
//! that leaves nothing behind.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Output;

use exploder_tests::cli::{assert_usage_error, interrupted_debris_export, run_in_root, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};
use exploder_tests::point_cache::{FRAGMENTS, grid_scene, obj_vertices, read_mdd, read_pc2};

const FPS: f32 = 60.0;
const FRAMES: u64 = 12;

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// `exploder export scene -o out --engine engine --frames FRAMES extra…`.
fn export(scene: &str, out: &Path, engine: &str, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let frames = FRAMES.to_string();
    let mut args = vec![
        "export", scene, "-o", &out, "--engine", engine, "--frames", &frames,
    ];
    args.extend_from_slice(extra);
    exploder(&args)
}

fn exported(scene: &str, out: &Path, engine: &str, extra: &[&str]) -> Output {
    let o = export(scene, out, engine, extra);
    assert!(o.status.success(), "{}", text(&o));
    o
}

/// `simulate --until k/fps --dump-obj`'s vertices.
fn dump(scene: &str, engine: &str, k: u64, dir: &Path) -> Vec<[f32; 3]> {
    let path = dir.join(format!("dump-{engine}-{k}.obj"));
    let t = (k as f32 / FPS).to_string();
    let p = path.display().to_string();
    let o = exploder(&[
        "simulate",
        scene,
        "--engine",
        engine,
        "--until",
        &t,
        "--dump-obj",
        &p,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    obj_vertices(&path)
}

fn pc2_matches_the_simulation(engine: &str) {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let out = tmp.path().join("out");
    let pc2 = out.join("grid.pc2");
    let o = exported(&scene, &pc2, engine, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("note: [render] thickness = 0.02 is not exported"),
        "{}",
        text(&o)
    );
    let c = read_pc2(&pc2);
    assert_eq!(c.points, 3 * FRAGMENTS);
    assert_eq!((c.start, c.rate, c.samples), (0.0, 1.0, FRAMES as usize));
    for k in [0, FRAMES / 2, FRAMES - 1] {
        let want = dump(&scene, engine, k, tmp.path());
        assert_eq!(want.len(), 3 * FRAGMENTS);
        assert!(c.sample(k as usize) == want, "{engine}: frame {k}");
    }
    // The frames differ: the bomb moved the fragments.
    assert!(c.sample(0) != c.sample(FRAMES as usize - 1));
    assert_base_mesh(&out, "grid", &c.sample(0));
    assert_eq!(
        listing(&out),
        ["grid.mtl", "grid.obj", "grid.pc2", "grid_0.png"]
    );
}

/// The base mesh `stem.obj` in `dir`: the cache's points at frame 0 as `v` lines, a
/// `vt` and `vn` per corner, faces `3i+1 3i+2 3i+3`, the three material runs, and the
/// MTL naming the copied checker texture.
fn assert_base_mesh(dir: &Path, stem: &str, frame0: &[[f32; 3]]) {
    let obj_path = dir.join(format!("{stem}.obj"));
    assert!(
        obj_vertices(&obj_path) == frame0,
        "the OBJ's v lines are frame 0"
    );
    let obj = std::fs::read_to_string(&obj_path).expect("the OBJ reads");
    let count = |p: &str| obj.lines().filter(|l| l.starts_with(p)).count();
    assert_eq!(count("vt "), 3 * FRAGMENTS);
    assert_eq!(count("vn "), 3 * FRAGMENTS);
    let faces: Vec<&str> = obj.lines().filter(|l| l.starts_with("f ")).collect();
    assert_eq!(faces.len(), FRAGMENTS);
    assert_eq!(faces[0], "f 1/1/1 2/2/2 3/3/3");
    assert_eq!(
        faces[FRAGMENTS - 1],
        "f 598/598/598 599/599/599 600/600/600"
    );
    let mtls: Vec<&str> = obj.lines().filter(|l| l.starts_with("usemtl ")).collect();
    assert_eq!(
        mtls,
        ["usemtl exploder_default", "usemtl checker", "usemtl plain"]
    );
    assert!(obj.contains(&format!("mtllib {stem}.mtl\n")), "{obj:.300}");
    // Every corner's texture coordinate is the source's at that corner (the grid's vt is
    // its rest x, y in 0..1; the scene centres and scales it), in OBJ's convention.
    let vt: Vec<[f32; 2]> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("vt "))
        .map(|l| {
            let uv: Vec<f32> = l.split(' ').map(|x| x.parse().expect("a float")).collect();
            [uv[0], uv[1]]
        })
        .collect();
    let half = frame0.iter().map(|p| p[0]).fold(0.0f32, f32::max);
    for (p, uv) in frame0.iter().zip(&vt) {
        let want = [0.5 + 0.5 * p[0] / half, 0.5 + 0.5 * p[1] / half];
        let near = (uv[0] - want[0]).abs() < 1e-5 && (uv[1] - want[1]).abs() < 1e-5;
        assert!(near, "vt {uv:?} at v {p:?}: want {want:?}");
    }
    let mtl = std::fs::read_to_string(dir.join(format!("{stem}.mtl"))).expect("the MTL");
    assert!(
        mtl.contains(&format!(
            "newmtl checker\nKd 1 1 1\nd 1\nmap_Kd {stem}_0.png\n"
        )),
        "{mtl}"
    );
    assert!(mtl.contains("newmtl plain\nKd 0.8 0.1 0.1\nd 1\n"), "{mtl}");
    assert!(mtl.contains("newmtl exploder_default\n"), "{mtl}");
    let png = std::fs::read(dir.join(format!("{stem}_0.png"))).expect("the texture");
    let checker = std::fs::read(repo_root().join("assets/textured/checker.png")).expect("png");
    assert!(png == checker, "the texture's bytes as read");
}

#[test]
fn pc2_holds_every_frame_as_the_cpu_engine_simulates_it() {
    pc2_matches_the_simulation("cpu");
}

#[test]
fn pc2_holds_every_frame_as_the_gpu_engine_simulates_it() {
    let Some(_gpu) = gpu() else { return };
    pc2_matches_the_simulation("gpu");
}

#[test]
fn mdd_holds_one_block_per_frame_at_its_time() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let mdd_path = tmp.path().join("out/grid.mdd");
    exported(&scene, &mdd_path, "cpu", &["--thickness", "0"]);
    let m = read_mdd(&mdd_path);
    assert_eq!(m.points, 3 * FRAGMENTS);
    let want: Vec<f32> = (0..FRAMES).map(|k| k as f32 / FPS).collect();
    assert_eq!(m.times, want);
    for k in [0, FRAMES / 2, FRAMES - 1] {
        assert!(
            m.frame(k as usize) == dump(&scene, "cpu", k, tmp.path()),
            "frame {k}"
        );
    }
    // --format mdd writes the same bytes as the extension alone.
    let again = tmp.path().join("again.mdd");
    exported(&scene, &again, "cpu", &["--format", "mdd"]);
    assert!(std::fs::read(&again).expect("mdd") == std::fs::read(&mdd_path).expect("mdd"));
}

/// Frames `a..=b` of the run as a cache of `ext` in `dir`.
fn chunk(scene: &str, dir: &Path, ext: &str, a: u64, b: u64) -> PathBuf {
    let path = dir.join(format!("c{a}-{b}.{ext}"));
    let (a, b) = (a.to_string(), b.to_string());
    exported(
        scene,
        &path,
        "cpu",
        &["--start-frame", &a, "--end-frame", &b],
    );
    path
}

#[test]
fn chunks_concatenated_are_the_whole_export() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let dir = tmp.path().join("out");
    let whole = read_pc2(&chunk(&scene, &dir, "pc2", 0, FRAMES - 1));
    let parts = [(0, 4), (5, 5), (6, FRAMES - 1)];
    let mut samples = 0;
    let mut data = Vec::new();
    for (a, b) in parts {
        let c = read_pc2(&chunk(&scene, &dir, "pc2", a, b));
        assert_eq!((c.start, c.samples), (a as f32, (b - a + 1) as usize));
        assert_eq!(c.points, whole.points);
        samples += c.samples;
        data.extend_from_slice(&c.data);
    }
    assert_eq!(samples, whole.samples);
    assert!(
        data == whole.data,
        "the chunks' samples are the whole run's"
    );
    // Every chunk's base mesh is frame 0 of the run: the same file but for the names.
    let obj = |a: u64| {
        let path = dir.join(format!("c{a}-{}.obj", FRAMES - 1));
        std::fs::read_to_string(path).expect("the OBJ reads")
    };
    let (first, later) = (obj(0), obj(6));
    assert!(later.contains("mtllib c6-11.mtl\n"));
    assert!(
        later.replace("c6-11", "c0-11") == first,
        "the same base mesh"
    );
    // MDD (in a folder of its own: a cache and its base mesh share the stem): the times
    // follow the frames, the blocks concatenate likewise.
    let mdd = dir.join("mdd");
    let whole = read_mdd(&chunk(&scene, &mdd, "mdd", 0, FRAMES - 1));
    let (a, b) = (
        read_mdd(&chunk(&scene, &mdd, "mdd", 0, 6)),
        read_mdd(&chunk(&scene, &mdd, "mdd", 7, FRAMES - 1)),
    );
    assert_eq!([a.times.clone(), b.times.clone()].concat(), whole.times);
    assert_eq!(b.times[0], 7.0 / FPS);
    assert!([a.data, b.data].concat() == whole.data);
}

#[test]
fn caches_that_cannot_or_must_not_be_written_are_refused() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).expect("a folder");
    let pc2 = dir.join("x.pc2");
    // An existing cache, or only its base mesh, is kept unless --overwrite.
    std::fs::write(&pc2, b"mine").expect("a file");
    let o = export(&scene, &pc2, "cpu", &[]);
    assert_usage_error(&o, "x.pc2: already exists; pass --overwrite to replace it");
    assert_eq!(std::fs::read(&pc2).expect("kept"), b"mine");
    std::fs::remove_file(&pc2).expect("removed");
    std::fs::write(dir.join("x.mtl"), b"mine").expect("a file");
    let o = export(&scene, &pc2, "cpu", &[]);
    assert_usage_error(&o, "x.mtl: already exists");
    assert_eq!(listing(&dir), ["x.mtl"]);
    std::fs::write(dir.join("x_0.png"), b"mine").expect("a file");
    std::fs::remove_file(dir.join("x.mtl")).expect("removed");
    let o = export(&scene, &pc2, "cpu", &[]);
    assert_usage_error(&o, "x_0.png: already exists");
    assert_eq!(listing(&dir), ["x_0.png"]);
    exported(&scene, &pc2, "cpu", &["--overwrite"]);
    assert_eq!(listing(&dir), ["x.mtl", "x.obj", "x.pc2", "x_0.png"]);
    assert_eq!(read_pc2(&pc2).samples, FRAMES as usize);
    // A folder that is a file: a write error (exit 1) naming the cache, before simulating.
    std::fs::write(tmp.path().join("file"), b"not a folder").expect("a file");
    let bad = tmp.path().join("file/x.pc2");
    let o = export(&scene, &bad, "cpu", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with(&format!("error: {}: cannot write", bad.display())),
        "{}",
        text(&o)
    );
    // Too large: 200 fragments × 12 frames × 36 bytes is under 1 MiB, but not under 0.
    let small = dir.join("small.mdd");
    let o = export(&scene, &small, "cpu", &["--max-size", "0"]);
    assert_usage_error(&o, "more than --max-size 0 MiB; pass --max-size 1");
    let big = ["--frames", "4000", "--max-size", "1"];
    let o = exploder(
        &[
            &["export", &scene, "-o", &small.display().to_string()][..],
            &big[..],
        ]
        .concat(),
    );
    assert_usage_error(&o, "× 4000 frames), more than --max-size 1 MiB");
    let never = |name: &str| dir.join(name).display().to_string();
    let cases: [(Vec<String>, &str); 7] = [
        (
            vec!["--format".into(), "obj".into()],
            "invalid value 'obj' for '--format <FORMAT>'",
        ),
        (
            vec!["-o".into(), never("x.abc")],
            "x.abc: unknown extension .abc",
        ),
        (
            vec![
                "-o".into(),
                never("y.pc2"),
                "--thickness".into(),
                "0.1".into(),
            ],
            "--thickness: a point cache (pc2) holds flat triangles",
        ),
        (
            vec!["-o".into(), never("y.usdz")],
            "y.usdz: USDZ packages (.usdz) are not written; write a crate file",
        ),
        (
            vec!["--format".into(), "usd".into()],
            "never.pc2: the file name must end in .usd or .usdc (--format usd)",
        ),
        (
            vec!["-o".into(), never("y.pc2"), "--format".into(), "mdd".into()],
            "y.pc2: the file name must end in .mdd",
        ),
        (
            vec!["-o".into(), never("y.pc2"), "--gltf".into()],
            "--gltf: writes glTF, but the format is pc2",
        ),
    ];
    for (extra, needle) in cases {
        let mut a: Vec<&str> = vec!["export", &scene, "--engine", "cpu"];
        a.extend(extra.iter().map(String::as_str));
        if !extra.iter().any(|s| s == "-o") {
            a.extend(["-o", "never.pc2"]);
        }
        assert_usage_error(&exploder(&a), needle);
    }
    assert_eq!(listing(&dir), ["x.mtl", "x.obj", "x.pc2", "x_0.png"]);
}

#[test]
fn a_stopped_export_leaves_nothing_behind() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let dir = tmp.path().join("out");
    let o = interrupted_debris_export(env!("CARGO_BIN_EXE_exploder-e2e"), &dir.join("debris.pc2"));
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("stopped by SIGINT: nothing written"),
        "{}",
        text(&o)
    );
    let empty: [&str; 0] = [];
    assert_eq!(
        listing(&dir),
        empty,
        "no cache, base mesh or temporary file"
    );
}
