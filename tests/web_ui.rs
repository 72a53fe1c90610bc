//! The page's viewer in real headless Chromium: on WebGPU its GPU engine explodes two
//! bombs as the native CPU engine does (within the parity tolerance) and seeks back
//! bitwise, and a textured OBJ dropped onto the page replaces the mesh with its texture;
//! without WebGPU it runs the CPU engine and draws the mesh through WebGL2; worked as a
//! user works it, a mesh picked with the page's file input replaces the scene's, a mouse
//! click on the mesh in the 3D view places a bomb there, and stepping the timeline shows
//! the fragments moving. Without Chromium or the web toolchain the tests print a skip
//! notice; under CI they fail.
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use exploder_render::output::read_png;
use exploder_tests::gpu::repo_root;
use exploder_tests::point_cache::obj_vertices;
use exploder_tests::web::{StaticServer, chromium, drive};
use exploder_tests::web_site::site;
use serde_json::{Value, json};

/// The page's size, and a point in the middle of its 3D view (right of the side panel,
/// above the timeline), where the scene's camera frames the mesh.
const PAGE: (u32, u32) = (1280, 800);
const VIEW_CENTRE: (u32, u32) = (820, 400);

/// The bombs of a scene's TOML text and the position of the last one.
fn bombs(toml_text: &str) -> (usize, [f64; 3]) {
    let doc: toml::Table = toml_text.parse().unwrap();
    let list = doc["bomb"].as_array().unwrap();
    let p = list.last().unwrap()["position"].as_array().unwrap();
    let p = [0, 1, 2].map(|i| p[i].as_float().unwrap());
    (list.len(), p)
}

/// Waits until the viewer has drawn a frame after the last step: asks for one and polls
/// `framesDrawn`.
const DRAWN: &str = "(async () => { const v = window.exploder.viewer; const n = v.framesDrawn(); \
    v.draw(); while (v.framesDrawn() < n + 2) await new Promise(r => setTimeout(r, 50)); \
    return performance.now(); })()";

/// The viewer page on `scene`: waits for it, steps to each of `times` and screenshots the
/// canvas into `dir`, then runs the steps of `after`; the drive's values and the shots.
fn viewer_shots(
    webgpu: bool,
    scene: &str,
    engine: &str,
    times: &[f32],
    after: &[Value],
    dir: &Path,
) -> Option<(Value, Vec<PathBuf>)> {
    let browser = chromium()?;
    let server = StaticServer::serve(&site()?);
    let mut steps = vec![
        json!({"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 120_000}),
        json!({"eval": DRAWN}),
        json!({"eval": "window.exploderStatus"}),
    ];
    let mut shots = Vec::new();
    for t in times {
        let shot = dir.join(format!("viewer-{t}.png"));
        steps.push(json!({"eval": format!("window.exploder.viewer.stepTo({t})")}));
        steps.push(json!({"eval": DRAWN}));
        steps.push(json!({"screenshot": shot, "selector": "#viewer"}));
        shots.push(shot);
    }
    steps.extend_from_slice(after);
    let plan = json!({
        "url": server.url(&format!("index.html?scene={scene}&engine={engine}")),
        "webgpu": webgpu,
        "viewport": {"width": 1280, "height": 800},
        "timeout_ms": 300_000,
        "steps": steps,
    });
    let run = drive(&browser, &plan);
    run.assert_clean();
    Some((run.result["steps"].clone(), shots))
}

/// Where the 3D view's picture starts in a 1280 × 800 screenshot of the page: right of
/// the 400-point side panel, below the view's help and notice lines.
const VIEW_CORNER: (u32, u32) = (410, 100);

/// Pixels of the 3D view (from [`VIEW_CORNER`], above the timeline) that differ between
/// two screenshots, and the distinct colours of the first.
fn view_changes(a: &Path, b: &Path) -> (usize, usize) {
    let (a, b) = (read_png(a).unwrap(), read_png(b).unwrap());
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut changed = 0;
    let mut colours = std::collections::HashSet::new();
    for y in VIEW_CORNER.1..a.height - 40 {
        for x in VIEW_CORNER.0..a.width {
            let i = ((y * a.width + x) * 4) as usize;
            colours.insert(&a.rgba[i..i + 3]);
            if a.rgba[i..i + 3] != b.rgba[i..i + 3] {
                changed += 1;
            }
        }
    }
    (changed, colours.len())
}

/// The native CPU engine's corners of shipped scene `name` at `t` (`--dump-obj`).
fn native_corners(name: &str, t: f32, dir: &Path) -> Vec<f32> {
    let dump = dir.join(format!("{name}-{t}.obj"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_exploder-e2e"))
        .args([
            "simulate",
            &format!("assets/scenes/{name}"),
            "--engine",
            "cpu",
        ])
        .args([
            "--until",
            &t.to_string(),
            "--dump-obj",
            &dump.display().to_string(),
        ])
        .current_dir(repo_root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    obj_vertices(&dump).into_iter().flatten().collect()
}

fn floats(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    let f = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()));
    f.collect()
}

#[test]
fn the_viewer_explodes_two_bombs_on_the_gpu_engine_in_webgpu() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name);
    // After the shots: the viewer's state at 0.5 s, then at 0.5 s again after 0.9 s (a
    // seek back, from a keyframe held on the device).
    let after = [
        json!({"call": "viewer.positions", "out": at("first.bin")}),
        json!({"eval": "window.exploder.viewer.stepTo(0.9)"}),
        json!({"eval": DRAWN}),
        json!({"eval": "window.exploder.viewer.stepTo(0.5)"}),
        json!({"call": "viewer.positions", "out": at("again.bin")}),
        json!({"eval": "window.exploder.viewer.error()"}),
        // 15: played from 0 by the viewer's own clock (batches paced by the device),
        // paused past frame 45, then the same frame sought from frame 0.
        json!({"eval": "window.exploder.viewer.stepTo(0)"}),
        json!({"eval": "window.exploder.viewer.setPlaying(true)"}),
        json!({"wait": "window.exploder.viewer.frame() >= 45", "timeout_ms": 120_000}),
        json!({"eval": "window.exploder.viewer.setPlaying(false)"}),
        json!({"call": "viewer.positions", "out": at("played.bin")}),
        json!({"eval": "(() => { const v = window.exploder.viewer; const f = v.frame(); \
            v.stepTo(0); return v.stepTo(f / 60); })()"}),
        json!({"call": "viewer.positions", "out": at("sought.bin")}),
        json!({"eval": "window.exploder.viewer.error()"}),
    ];
    let Some((steps, shots)) = viewer_shots(
        true,
        "two_bombs.toml",
        "gpu",
        &[0.0, 0.5],
        &after,
        dir.path(),
    ) else {
        return;
    };
    let status = steps[2]["value"].as_str().unwrap();
    assert!(
        status.starts_with("gpu engine; adapter "),
        "status {status:?}"
    );
    assert!(status.contains("SwiftShader"), "status {status:?}");
    assert_eq!(steps[3]["value"], 0, "t = 0 is frame 0");
    assert_eq!(steps[6]["value"], 30, "t = 0.5 s is frame 30 at 60 fps");
    assert_eq!(steps[12]["value"], 30, "back at frame 30");
    assert_eq!(steps[14]["value"], json!(null), "the viewer shows no error");
    let (changed, colours) = view_changes(&shots[0], &shots[1]);
    // The bunny is shaded (many colours), and by 0.5 s the first bomb has moved fragments.
    assert!(colours > 200, "{colours} colours in the 3D view at t = 0");
    assert!(
        changed > 2_000,
        "only {changed} view pixels changed from t = 0 to 0.5 s"
    );
    // The viewer's GPU engine agrees with the native CPU engine within the parity
    // tolerance (1e-4 × the bounding radius, 1), and seeking back is bitwise.
    let (first, again) = (floats(&at("first.bin")), floats(&at("again.bin")));
    let native = native_corners("two_bombs.toml", 0.5, dir.path());
    assert_eq!(first.len(), native.len(), "9 floats per fragment");
    let worst = first
        .iter()
        .zip(&native)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    eprintln!("viewer GPU engine vs native CPU at 0.5 s: worst corner difference {worst}");
    assert!(worst <= 1e-4, "worst corner difference {worst}");
    let rest = native_corners("two_bombs.toml", 0.0, dir.path());
    let moved = first
        .iter()
        .zip(&rest)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(moved > 0.01, "fragments moved by {moved} by 0.5 s");
    assert_eq!(
        first, again,
        "0.5 s after a seek back equals 0.5 s bit for bit"
    );
    let played = steps[18]["value"].as_u64().unwrap();
    assert!((45..181).contains(&played), "paused at frame {played}");
    assert_eq!(steps[20]["value"], played, "sought the frame played to");
    assert_eq!(steps[22]["value"], json!(null), "no error after playing");
    assert_eq!(
        floats(&at("played.bin")),
        floats(&at("sought.bin")),
        "frame {played} played equals frame {played} sought, bit for bit"
    );
}

/// The `adapter` that `exploder.load` reports for shipped scene `name`.
fn adapter_step(name: &str) -> Value {
    json!({"eval": format!(
        "(async () => {{ const {{ files }} = await window.exploder.shipped(); \
         const s = await window.exploder.load(await window.exploder.sceneText({name:?}), files, {name:?}); \
         window.exploder.drop(s); return s.adapter; }})()"
    )})
}

/// Pixels of the 3D view in screenshot `a` brighter than the ground, grid and background
/// are drawn (luma over 150 of 255): the lit mesh's.
fn bright_view_pixels(a: &Path) -> usize {
    let a = read_png(a).unwrap();
    let mut n = 0;
    for y in VIEW_CORNER.1..a.height - 40 {
        for x in VIEW_CORNER.0..a.width {
            let i = ((y * a.width + x) * 4) as usize;
            let p = &a.rgba[i..i + 3];
            let luma = 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
            n += usize::from(luma > 150.0);
        }
    }
    n
}

#[test]
fn without_webgpu_the_page_runs_the_cpu_engine_and_draws_the_mesh_through_webgl2() {
    let dir = tempfile::tempdir().unwrap();
    let after = [adapter_step("debris.toml")];
    let Some((steps, shots)) = viewer_shots(
        false,
        "debris.toml",
        "auto",
        &[0.0, 0.5],
        &after,
        dir.path(),
    ) else {
        return;
    };
    let status = steps[2]["value"].as_str().unwrap();
    assert!(
        status.starts_with("cpu engine; adapter "),
        "status {status:?}"
    );
    // The vertex-buffer draw path, and what it leaves out, on WebGL2's GL backend.
    assert!(
        status.contains("(Gl); vertex-buffer draw path"),
        "{status:?}"
    );
    assert!(
        status.contains("no shadows, textures, prisms or motion blur"),
        "{status:?}"
    );
    assert_eq!(steps[3]["value"], 0, "t = 0 is frame 0");
    assert_eq!(
        steps[6]["value"], 30,
        "the timeline steps on the CPU engine"
    );
    assert_eq!(
        steps[9]["value"], "none",
        "the page's API has no WebGPU adapter"
    );
    // The bunny is drawn: lit (bright, many shades) at t = 0, and by 0.5 s both bombs
    // have thrown its fragments about.
    let (changed, colours) = view_changes(&shots[0], &shots[1]);
    let bright = bright_view_pixels(&shots[0]);
    eprintln!("3D view: {colours} colours, {bright} bright pixels, {changed} changed");
    assert!(colours > 200, "{colours} colours in the 3D view at t = 0");
    assert!(
        bright > 5_000,
        "{bright} bright pixels in the 3D view at t = 0"
    );
    assert!(
        changed > 2_000,
        "only {changed} view pixels changed from t = 0 to 0.5 s"
    );
}

/// A plan on the page with two_bombs and the GPU engine on WebGPU: waits for the viewer
/// and a drawn frame, then runs `steps` (so they start at index 2).
fn gpu_viewer_plan(server: &StaticServer, steps: Value) -> Value {
    let mut all = vec![
        json!({"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 120_000}),
        json!({"eval": DRAWN}),
    ];
    all.extend(steps.as_array().cloned().unwrap_or_default());
    json!({
        "url": server.url("index.html?scene=two_bombs.toml&engine=gpu"),
        "webgpu": true,
        "viewport": {"width": PAGE.0, "height": PAGE.1},
        "timeout_ms": 300_000,
        "steps": all,
    })
}

#[test]
fn a_picked_mesh_takes_a_clicked_bomb_and_explodes() {
    let Some(browser) = chromium() else { return };
    let Some(site) = site() else { return };
    let server = StaticServer::serve(&site);
    let dir = tempfile::tempdir().unwrap();
    let rock = repo_root().join("assets/meshes/rock.obj");
    let shot = |name: &str| dir.path().join(name);
    let toml = "window.exploder.viewer.sceneToml()";
    let steps = json!([
            {"eval": toml},
            // 3: the user picks rock.obj with "Open files…".
            {"upload": "#open", "files": [rock]},
            {"wait": format!("{toml}.includes('rock.obj')"), "timeout_ms": 120_000},
            {"eval": DRAWN},
            {"screenshot": shot("picked.png"), "selector": "#viewer"},
            // 7: a click on the rock in the 3D view.
            {"click": [VIEW_CENTRE.0, VIEW_CENTRE.1]},
            // The bomb appears once the fragments the click was made on are read back.
            {"wait": format!("({toml}.match(/\\[\\[bomb\\]\\]/g) ?? []).length === 3"), "timeout_ms": 60_000},
            {"eval": toml},
            {"eval": "window.exploder.viewer.stepTo(0.5)"},
            {"eval": DRAWN},
            {"screenshot": shot("exploded.png"), "selector": "#viewer"},
            {"eval": "window.exploder.viewer.error()"},
            {"eval": "window.exploder.viewer.describe()"},
    ]);
    let run = drive(&browser, &gpu_viewer_plan(&server, steps));
    run.assert_clean();
    let (before, _) = bombs(run.value(2).as_str().unwrap());
    assert_eq!(before, 2, "two_bombs has two bombs");
    let after = run.value(9).as_str().unwrap();
    assert!(after.contains("rock.obj"), "{after}");
    let (count, p) = bombs(after);
    assert_eq!(count, 3, "the click placed a third bomb:\n{after}");
    // On the rock's surface: the mesh is normalised to a bounding radius of 1.
    let r = p.iter().map(|c| c * c).sum::<f64>().sqrt();
    assert!(r > 0.1 && r <= 1.0 + 1e-3, "bomb at {p:?}, |p| = {r}");
    assert_eq!(run.value(10), &json!(30), "t = 0.5 s is frame 30");
    assert_eq!(run.value(13), &json!(null), "the viewer shows no error");
    let status = run.value(14).as_str().unwrap();
    assert!(status.starts_with("gpu engine"), "{status}");
    let (changed, _) = view_changes(&shot("picked.png"), &shot("exploded.png"));
    assert!(
        changed > 2_000,
        "only {changed} view pixels changed by t = 0.5 s"
    );
}

/// Pixels of the 3D view in screenshot `a` with the hue of the textured sphere's checker
/// (orange 230, 110, 30 and blue 30, 90, 210, at any brightness the lighting gives).
fn checker_view_pixels(a: &Path) -> (usize, usize) {
    let a = read_png(a).unwrap();
    let (mut orange, mut blue) = (0, 0);
    for y in VIEW_CORNER.1..a.height - 40 {
        for x in VIEW_CORNER.0..a.width {
            let i = ((y * a.width + x) * 4) as usize;
            let [r, g, b] = [0, 1, 2].map(|c| i32::from(a.rgba[i + c]));
            orange += usize::from(r > 60 && r > 2 * b && g < r);
            blue += usize::from(b > 60 && b > 2 * r && g < b);
        }
    }
    (orange, blue)
}

#[test]
fn a_textured_mesh_dropped_on_the_page_replaces_the_scenes_with_its_texture() {
    let Some(browser) = chromium() else { return };
    let Some(site) = site() else { return };
    let server = StaticServer::serve(&site);
    let dir = tempfile::tempdir().unwrap();
    let textured = repo_root().join("assets/textured");
    let files = ["sphere.obj", "sphere.mtl", "checker.png"].map(|f| textured.join(f));
    let shot = |name: &str| dir.path().join(name);
    let toml = "window.exploder.viewer.sceneToml()";
    let steps = json!([
            {"screenshot": shot("bunny.png"), "selector": "#viewer"},
            // 3: the OBJ, its material library and texture, dragged in from a file manager.
            {"drop": [VIEW_CENTRE.0, VIEW_CENTRE.1], "files": files},
            {"wait": format!("{toml}.includes('sphere.obj')"), "timeout_ms": 120_000},
            {"eval": DRAWN},
            {"screenshot": shot("sphere.png"), "selector": "#viewer"},
            {"eval": "window.exploder.viewer.error()"},
            {"eval": "window.exploderStatus"},
    ]);
    let run = drive(&browser, &gpu_viewer_plan(&server, steps));
    run.assert_clean();
    assert_eq!(run.value(7), &json!(null), "the viewer shows no error");
    let status = run.value(8).as_str().unwrap();
    assert!(status.starts_with("gpu engine"), "{status}");
    let (orange0, blue0) = checker_view_pixels(&shot("bunny.png"));
    let (orange, blue) = checker_view_pixels(&shot("sphere.png"));
    eprintln!("checker pixels: bunny {orange0} / {blue0}, sphere {orange} / {blue}");
    // The sphere shows both checker colours, which the bunny's plain colour has not.
    assert!(
        orange > 5_000 && blue > 5_000,
        "orange {orange}, blue {blue}"
    );
    assert!(orange > 10 * orange0.max(1) || blue > 10 * blue0.max(1));
}
