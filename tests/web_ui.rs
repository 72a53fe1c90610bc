//! The page's UI in real headless Chromium, worked as a user works it (issue 30's "drop a
//! mesh, place bombs and watch it explode"): a mesh picked with the page's file input
//! replaces the scene's, a mouse click on the mesh in the 3D view places a bomb there, and
//! stepping the timeline shows the fragments moving. Without Chromium or the web toolchain
//! the test prints a skip notice; under CI it fails.
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)]

use std::path::Path;

use exploder_render::output::read_png;
use exploder_tests::gpu::repo_root;
use exploder_tests::web::{StaticServer, chromium, drive};
use exploder_tests::web_site::site;
use serde_json::json;

/// Asks the viewer for a frame and waits until it is on the canvas.
const DRAWN: &str = "(async () => { const v = window.exploder.viewer; const n = v.framesDrawn(); \
    v.draw(); while (v.framesDrawn() < n + 2) await new Promise(r => setTimeout(r, 50)); \
    return v.framesDrawn(); })()";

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

/// Pixels that differ between two screenshots inside the 3D view's middle.
fn changed_pixels(a: &Path, b: &Path) -> usize {
    let (a, b) = (read_png(a).unwrap(), read_png(b).unwrap());
    let mut changed = 0;
    for y in 100..a.height - 100 {
        for x in 500..a.width - 40 {
            let i = ((y * a.width + x) * 4) as usize;
            changed += usize::from(a.rgba[i..i + 3] != b.rgba[i..i + 3]);
        }
    }
    changed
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
    let plan = json!({
        "url": server.url("index.html?scene=two_bombs.toml"),
        "webgpu": true,
        "viewport": {"width": PAGE.0, "height": PAGE.1},
        "timeout_ms": 300_000,
        "steps": [
            {"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 120_000},
            {"eval": DRAWN},
            {"eval": toml},
            // 3: the user picks rock.obj with "Open files…".
            {"upload": "#open", "files": [rock]},
            {"wait": format!("{toml}.includes('rock.obj')"), "timeout_ms": 120_000},
            {"eval": DRAWN},
            {"screenshot": shot("picked.png"), "selector": "#viewer"},
            // 7: a click on the rock in the 3D view.
            {"click": [VIEW_CENTRE.0, VIEW_CENTRE.1]},
            {"eval": DRAWN},
            {"eval": toml},
            {"eval": "window.exploder.viewer.stepTo(0.5)"},
            {"eval": DRAWN},
            {"screenshot": shot("exploded.png"), "selector": "#viewer"},
            {"eval": "window.exploder.viewer.error()"},
        ],
    });
    let run = drive(&browser, &plan);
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
    let changed = changed_pixels(&shot("picked.png"), &shot("exploded.png"));
    assert!(
        changed > 2_000,
        "only {changed} view pixels changed by t = 0.5 s"
    );
}
