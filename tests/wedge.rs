//! `exploder wedge` end to end: each variant's frames are byte for byte what `exploder
//! render` of the scene file it wrote gives, the contact sheet holds one labelled tile
//! per variant, `--dry-run` lists the variants, and bad `--vary` input is refused
//! before anything is written.
//!
//! Rendering needs a GPU adapter: without one those tests print a notice and pass,
//! except in CI (`CI=true`).
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;
use std::process::Output;

use exploder_render::output::read_png;
use exploder_tests::cli::{run_in_root, stderr, stdout, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::{gpu, repo_root};

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

fn scene() -> String {
    repo_root()
        .join("assets/scenes/two_bombs.toml")
        .display()
        .to_string()
}

/// The render options of every run here: 4 frames at 5 frames/s, so that the last
/// two show the first bomb at work (it starts at 0.2 s).
const OPTIONS: [&str; 10] = [
    "--frames",
    "4",
    "--fps",
    "5",
    "--size",
    "64x48",
    "--engine",
    "cpu",
    "--samples",
    "1",
];

const VARIANTS: [&str; 3] = ["bomb0.c=0.02", "bomb0.c=0.05", "bomb0.c=0.1"];

fn wedge(dir: &Path, extra: &[&str]) -> Output {
    let (scene, dir) = (scene(), dir.display().to_string());
    let mut args = vec![
        "wedge",
        &scene,
        "--vary",
        "bomb[0].c=0.02,0.05,0.1",
        "-o",
        &dir,
    ];
    args.extend_from_slice(&OPTIONS);
    args.extend_from_slice(extra);
    exploder(&args)
}

fn frame_names() -> Vec<String> {
    (0..4).map(|k| format!("frame_{k:05}.png")).collect()
}

#[test]
fn a_wedge_renders_what_render_of_its_scene_files_renders() {
    // Holding the device lock runs the rendering tests one at a time.
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("w");
    let o = wedge(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let mut top: Vec<String> = VARIANTS.iter().map(|s| s.to_string()).collect();
    top.extend((0..4).map(|k| format!("sheet_{k:05}.png")));
    assert_eq!(listing(&dir), top);
    let mut own = frame_names();
    own.push("scene.toml".to_string());
    for (v, c) in VARIANTS.iter().zip(["0.02", "0.05", "0.1"]) {
        let folder = dir.join(v);
        assert_eq!(listing(&folder), own, "{v}");
        let text_of = std::fs::read_to_string(folder.join("scene.toml")).unwrap();
        assert!(
            text_of.contains(&format!("# bomb[0].c = {c}\n")),
            "{text_of}"
        );
        // The same file rendered on its own gives the same bytes.
        let alone = tmp.path().join("alone").join(v);
        let (s, a) = (
            folder.join("scene.toml").display().to_string(),
            alone.display().to_string(),
        );
        let mut args = vec!["render", &s, "-o", &a];
        args.extend_from_slice(&OPTIONS);
        let r = exploder(&args);
        assert!(r.status.success(), "{}", text(&r));
        for name in frame_names() {
            assert_eq!(
                std::fs::read(folder.join(&name)).unwrap(),
                std::fs::read(alone.join(&name)).unwrap(),
                "{v}/{name} differs from `render` of its scene.toml"
            );
        }
    }
    // The first bomb has pushed by frame 3: the variants differ there.
    let last: Vec<Vec<u8>> = VARIANTS
        .iter()
        .map(|v| std::fs::read(dir.join(v).join("frame_00003.png")).unwrap())
        .collect();
    assert!(last[0] != last[1] && last[1] != last[2] && last[0] != last[2]);
    check_sheet(&dir);
    assert!(stdout(&o).contains("3 variants"), "{}", text(&o));
}

/// Sheet 3: three cells in a row, each the variant's frame (64×48, not shrunk) centred
/// over a 13-pixel band with its label; the cell is as wide as the longest label
/// ("bomb[0].c = 0.02": 16 glyphs of 6 pixels less one, plus 2 each side).
fn check_sheet(dir: &Path) {
    const GAP: u32 = 2;
    let cell = (16 * 6 - 1 + 4, 48 + 13);
    let sheet = read_png(&dir.join("sheet_00003.png")).unwrap();
    assert_eq!(
        (sheet.width, sheet.height),
        (3 * cell.0 + 4 * GAP, cell.1 + 2 * GAP)
    );
    let px = |x: u32, y: u32| {
        let i = ((y * sheet.width + x) * 4) as usize;
        [sheet.rgba[i], sheet.rgba[i + 1], sheet.rgba[i + 2]]
    };
    let mut bands = Vec::new();
    for (i, v) in VARIANTS.iter().enumerate() {
        let x0 = GAP + i as u32 * (cell.0 + GAP);
        let frame = read_png(&dir.join(v).join("frame_00003.png")).unwrap();
        let fx = x0 + (cell.0 - 64) / 2;
        for y in 0..48 {
            for x in 0..64 {
                let j = ((y * 64 + x) * 4) as usize;
                assert_eq!(
                    px(fx + x, GAP + y),
                    [frame.rgba[j], frame.rgba[j + 1], frame.rgba[j + 2]],
                    "tile {i} at ({x}, {y}) is not its frame"
                );
            }
        }
        let band: Vec<[u8; 3]> = (GAP + 48..GAP + cell.1)
            .flat_map(|y| (x0..x0 + cell.0).map(move |x| (x, y)))
            .map(|(x, y)| px(x, y))
            .collect();
        let ink = band.iter().filter(|p| **p == [236, 236, 236]).count();
        assert!(ink > 100, "tile {i}: {ink} label pixels");
        bands.push(band);
    }
    assert!(bands[0] != bands[1] && bands[1] != bands[2], "labels alike");
}

#[test]
fn resuming_a_finished_wedge_keeps_it_and_a_plain_rerun_is_refused() {
    let Some(_gpu) = gpu() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("w");
    assert!(wedge(&dir, &["--end-frame", "2"]).status.success());
    let before = std::fs::read(dir.join(VARIANTS[1]).join("frame_00001.png")).unwrap();
    let o = wedge(&dir, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(stderr(&o).contains("--overwrite"), "{}", text(&o));
    // Frames 0 to 2 and scene.toml: nothing more rendered.
    assert_eq!(listing(&dir.join(VARIANTS[1])).len(), 4);
    let o = wedge(&dir, &["--resume"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(listing(&dir.join(VARIANTS[1])).len(), 5);
    assert_eq!(
        std::fs::read(dir.join(VARIANTS[1]).join("frame_00001.png")).unwrap(),
        before
    );
    assert_eq!(listing(&dir).len(), 3 + 4, "{:?}", listing(&dir));
}

#[test]
fn dry_run_lists_the_variants_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("w");
    let (scene, d) = (scene(), dir.display().to_string());
    let o = exploder(&[
        "wedge",
        &scene,
        "--vary",
        "bomb[1].duration=0.25,0.5",
        "--vary",
        "ground.friction=0.2,0.8",
        "-o",
        &d,
        "--dry-run",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        stdout(&o),
        format!(
            "wedge       4 variants (2 × 2) into {d}\n\
             \x20 bomb1.duration=0.25_ground.friction=0.2  bomb[1].duration = 0.25, ground.friction = 0.2\n\
             \x20 bomb1.duration=0.25_ground.friction=0.8  bomb[1].duration = 0.25, ground.friction = 0.8\n\
             \x20 bomb1.duration=0.5_ground.friction=0.2   bomb[1].duration = 0.5, ground.friction = 0.2\n\
             \x20 bomb1.duration=0.5_ground.friction=0.8   bomb[1].duration = 0.5, ground.friction = 0.8\n"
        )
    );
    let o = exploder(&[
        "wedge",
        &scene,
        "--vary",
        "bomb[1].duration=0.25,0.5",
        "--vary",
        "physics.angular_drag=0.1,0.2",
        "--zip",
        "-o",
        &d,
        "--dry-run",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        stdout(&o).starts_with(&format!(
            "wedge       2 variants (2 zipped with 2) into {d}\n"
        )),
        "{}",
        text(&o)
    );
    // Without -o there is nothing to write into, and the list says so.
    let o = exploder(&[
        "wedge",
        &scene,
        "--vary",
        "ground.friction=0.2",
        "--dry-run",
    ]);
    assert_eq!(
        stdout(&o),
        "wedge       1 variant (1)\n  ground.friction=0.2  ground.friction = 0.2\n",
        "{}",
        text(&o)
    );
    assert!(!dir.exists());
}

#[test]
fn bad_variations_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("w");
    let (scene, d) = (scene(), dir.display().to_string());
    let cases: [(&[&str], &str); 8] = [
        (
            &["--vary", "bomb[0].colour=1,2"],
            "--vary bomb[0].colour=1: ",
        ),
        (&["--vary", "bomb[0].colour=1,2"], "colour"),
        (
            &["--vary", "bomb[0].duration=0.5,-1"],
            "--vary bomb[0].duration=-1: bomb[0].duration",
        ),
        (
            &["--vary", "bomb[2].c=0.1"],
            "the scene has 2 [[bomb]] tables",
        ),
        (&["--vary", "bomb[0].c="], "an empty list of values"),
        (
            &[
                "--vary",
                "bomb[0].c=0.1,0.2",
                "--vary",
                "ground.friction=0.5",
                "--zip",
            ],
            "bomb[0].c has 2 values, ground.friction has 1",
        ),
        (
            &["--vary", "mesh.subdivision=2,0"],
            "--vary mesh.subdivision=0: ",
        ),
        // Refused by the build, still before the first variant renders.
        (
            &["--vary", "mesh.path=../bunny.obj,no_such.obj"],
            "--vary mesh.path=no_such.obj: ",
        ),
    ];
    for (vary, what) in cases {
        let mut args = vec!["wedge", &scene, "-o", &d, "--frames", "2"];
        args.extend_from_slice(vary);
        let o = exploder(&args);
        assert_eq!(o.status.code(), Some(2), "{vary:?}: {}", text(&o));
        let err = stderr(&o);
        assert!(
            err.starts_with(&format!("error: {scene}: ")),
            "{vary:?}: {err}"
        );
        assert!(err.contains(what), "{vary:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.exists(), "{vary:?} wrote {:?}", listing(&dir));
    }
}
