//! The viewer driven through its widgets with `egui_kittest`, drawn with wgpu on a
//! software adapter (lavapipe, or llvmpipe with `WGPU_BACKEND=gl`): snapshots of the
//! two-bombs scene (CPU and GPU engine), and the edits a user makes (tune ε, click the
//! mesh, drag a marker, remove, save / open, drop a file, a broken mesh, export).
//!
//! Without any GPU adapter these tests are skipped, except under `CI=true`, where a
//! missing adapter is a failure.
#![allow(clippy::unwrap_used, missing_docs)]

mod support;

use std::path::Path;

use egui::accesskit::Role;
use egui::{Event, Modifiers, PointerButton};
use egui_kittest::kittest::Queryable;
use exploder_engine::EngineKind;
use exploder_sim::LoadedScene;
use exploder_viewer::document::absolute_lexical;
use exploder_viewer::export::Progress;
use exploder_viewer::pick::pick_fragment;
use glam::Vec3;
use support::*;

#[test]
fn snapshot_of_the_two_bombs_scene() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    // 1.2 s: the red bomb has blown the back open, the green one is going off.
    h.state_mut().set_target_frame(72);
    settle(&mut h);
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    snapshot(&mut h, "two_bombs");
}

#[test]
fn changing_epsilon_changes_the_selected_bomb() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    assert_eq!(h.state().selected_bomb(), Some(0));
    let before = h.state().scene().bombs[1].clone();
    h.get_by_role_and_label(Role::Slider, "duration ε")
        .set_value_accesskit(0.8);
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.scene().bombs[0].duration, 0.8);
    assert_eq!(
        app.scene().bombs[1],
        before,
        "only the selected bomb changes"
    );
    assert_eq!(
        app.engine().start().given_bombs()[0].duration,
        0.8,
        "the simulation uses the new ε"
    );
}

#[test]
fn clicking_the_mesh_adds_a_bomb_on_its_surface() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    let (rect, bounds) = (h.state().viewport().rect(), h.state().mesh_bounds());
    // A point of the view over the mesh (frame 0: the fragments are at rest).
    let (pos, expected) = {
        let app = h.state();
        let frags = app.current_fragments().unwrap();
        let mut found = None;
        'search: for dy in [0.0, 20.0, -20.0, 40.0, -40.0] {
            for dx in [0.0, 20.0, -20.0, 40.0, -40.0] {
                let pos = rect.center() + egui::vec2(dx, dy);
                let ray = app.viewport().ray_at(bounds, pos);
                if let Some((_, s)) = pick_fragment(&ray, &frags) {
                    found = Some((pos, ray.at(s)));
                    break 'search;
                }
            }
        }
        found.expect("the mesh is in the middle of the view")
    };
    click_at(&mut h, pos);
    settle(&mut h);
    let app = h.state();
    assert_eq!(
        app.scene().bombs.len(),
        3,
        "{:?} {:?}",
        app.error(),
        app.info()
    );
    assert_eq!(app.selected_bomb(), Some(2), "the new bomb is selected");
    let p = Vec3::from_array(app.scene().bombs[2].position);
    assert!(
        p.distance(expected) < 1e-3,
        "bomb at {p}, ray hit at {expected}"
    );
    let rest = &app.engine().start().fragments;
    let d = (0..rest.len())
        .map(|i| point_triangle_distance(p, rest.rest_vertices(i)))
        .fold(f32::INFINITY, f32::min);
    assert!(d < 1e-4, "the bomb is {d} away from the mesh surface");
    assert_eq!(
        app.engine().start().given_bombs().len(),
        3,
        "and it is simulated"
    );
}

#[test]
fn remove_deletes_the_selected_bomb() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    let second = h.state().scene().bombs[1].clone();
    h.get_by_label("🗑 Remove").click();
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.scene().bombs, vec![second]);
    assert_eq!(app.engine().start().given_bombs().len(), 1);
    assert_eq!(app.selected_bomb(), Some(0));
}

#[test]
fn save_then_open_gives_an_equal_scene() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(two_bombs());
    // Make it differ from the file it came from: one bomb more, another ε.
    h.get_by_label("➕ Add").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "duration ε")
        .set_value_accesskit(0.25);
    h.run_steps(2);
    settle(&mut h);
    let path = dir.path().join("nested.toml");
    enter_path(&mut h, "save to", &path, "Save");
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    let saved = LoadedScene::load(&path).unwrap();
    assert_eq!(
        saved.scene,
        *h.state().scene(),
        "the file holds the scene as edited"
    );
    assert_eq!(saved.scene.bombs.len(), 3);
    assert_eq!(
        absolute_lexical(&saved.mesh_path()),
        absolute_lexical(&workspace().join("assets/bunny.obj")),
        "the relative mesh path still finds the bunny"
    );
    // Open it again, after another change, through the Open field.
    let edited = h.state().scene().clone();
    h.get_by_label("🗑 Remove").click();
    h.run_steps(2);
    enter_path(&mut h, "open", &path, "Open");
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(*h.state().scene(), edited);
    assert_eq!(h.state().scene_path(), path.as_path());
}

#[test]
fn a_missing_texture_opens_the_mesh_with_a_warning() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("quad.mtl"),
        "newmtl skin\nKd 0.8 0.2 0.2\nmap_Kd skin.png\n",
    )
    .unwrap();
    let obj = dir.path().join("quad.obj");
    std::fs::write(
        &obj,
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         usemtl skin\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let mut h = harness(two_bombs());
    assert_eq!(h.state().warning(), None);
    enter_path(&mut h, "open", &obj, "Open");
    assert_eq!(h.state().error(), None);
    // Opening a mesh keeps the scene's subdivision: 2 triangles at n = 4.
    assert_eq!(
        h.state().engine().fragment_count(),
        2 * 16,
        "the mesh is open"
    );
    let warning = h.state().warning().map(str::to_owned);
    assert!(
        warning.as_deref().is_some_and(|w| w.contains("skin.png")),
        "the warning names the texture: {warning:?}"
    );
    h.get_by_label_contains("loaded without");
}

#[test]
fn a_broken_mesh_shows_an_error_and_keeps_the_scene() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let mut h = harness(two_bombs());
    let before = h.state().scene().clone();
    let fragments = h.state().engine().fragment_count();
    enter_path(&mut h, "open", &broken, "Open");
    let error = h
        .state()
        .error()
        .map(str::to_owned)
        .expect("an error is shown");
    assert!(
        error.contains("broken.obj"),
        "the error names the file: {error}"
    );
    h.get_by_label_contains("could not open");
    assert_eq!(*h.state().scene(), before, "the previous scene stays");
    assert_eq!(h.state().engine().fragment_count(), fragments);
    // A file that does not exist, and a scene whose mesh is missing, likewise. Each in
    // a fresh harness, so the path field starts empty (no select-all needed).
    let mut h = harness(two_bombs());
    enter_path(&mut h, "open", &dir.path().join("missing.obj"), "Open");
    let error = h.state().error().map(str::to_owned);
    assert!(
        error.as_deref().is_some_and(|e| e.contains("missing.obj")),
        "{error:?}"
    );
    assert_eq!(*h.state().scene(), before, "the previous scene stays");
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, "[mesh]\npath = \"nowhere.obj\"\n").unwrap();
    let mut h = harness(two_bombs());
    enter_path(&mut h, "open", &scene, "Open");
    let error = h.state().error().map(str::to_owned);
    assert!(
        error.as_deref().is_some_and(|e| e.contains("nowhere.obj")),
        "{error:?}"
    );
    assert_eq!(*h.state().scene(), before, "the previous scene stays");
    assert_eq!(*h.state().scene(), before);
}

/// The two-bombs scene cut to 4 frames of `width × height` (quick to export).
fn four_frames_of(width: u32, height: u32) -> LoadedScene {
    let mut loaded = two_bombs();
    loaded.scene.simulation.duration = 0.05;
    if let Some(r) = loaded.scene.render.as_mut() {
        (r.width, r.height) = (width, height);
    }
    loaded
}

/// Waits for the running export to finish and returns its final progress.
fn wait_for_export(
    h: &mut egui_kittest::Harness<'static, exploder_viewer::ExploderApp>,
) -> Progress {
    let job = h.state_mut().export_job().expect("an export started");
    let mut progress = job.progress();
    for _ in 0..600 {
        if progress.finished {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        progress = job.progress();
    }
    progress
}

#[test]
fn export_writes_png_frames_in_the_background() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(four_frames_of(160, 90));
    let out = dir.path().join("frames");
    enter_path(&mut h, "export to", &out, "Export");
    let progress = wait_for_export(&mut h);
    assert!(
        progress.finished && progress.error.is_none(),
        "{progress:?}"
    );
    assert_eq!(progress.done, 4);
    // The command line's names: `exploder render` and the export write the same files.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "frame_00000.png",
            "frame_00001.png",
            "frame_00002.png",
            "frame_00003.png"
        ],
        "no other file, no temporary file left"
    );
    for f in 0..4 {
        let png = out.join(format!("frame_{f:05}.png"));
        let img = exploder_render::output::read_png(&png).unwrap();
        assert_eq!((img.width, img.height), (160, 90));
        let first = &img.rgba[..4];
        let differ = img.rgba.chunks(4).filter(|p| *p != first).count();
        assert!(
            differ > 1000,
            "frame {f} shows something ({differ} pixels differ from the corner)"
        );
    }
}

#[test]
fn export_keeps_existing_frames_until_asked_to_replace_them() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("frame_00002.png"), b"precious").unwrap();
    let mut h = harness(four_frames_of(64, 48));
    enter_path(&mut h, "export to", &out, "Export");
    let progress = wait_for_export(&mut h);
    let error = progress.error.clone().unwrap_or_default();
    assert!(
        progress.refused && error.contains("frame_00002.png") && error.contains("already exists"),
        "{progress:?}"
    );
    assert_eq!(progress.done, 0);
    // Refused before rendering anything.
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
    assert_eq!(
        std::fs::read(out.join("frame_00002.png")).unwrap(),
        b"precious"
    );
    // The folder's button now offers to replace them.
    h.run_steps(2);
    assert!(h.query_by_label("Export").is_none());
    h.get_by_label("Replace").scroll_to_me();
    h.run_steps(1);
    h.get_by_label("Replace").click();
    h.run_steps(2);
    let progress = wait_for_export(&mut h);
    assert!(
        progress.finished && progress.error.is_none() && !progress.refused,
        "{progress:?}"
    );
    assert_eq!(progress.done, 4);
    let img = exploder_render::output::read_png(&out.join("frame_00002.png")).unwrap();
    assert_eq!((img.width, img.height), (64, 48), "replaced by a frame");
}

#[test]
fn dragging_a_marker_moves_its_bomb_in_the_view_plane() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    let bounds = h.state().mesh_bounds();
    let old = Vec3::from_array(h.state().scene().bombs[1].position);
    let camera = h.state().viewport().camera;
    let from = h.state().viewport().screen_pos(bounds, old).unwrap();
    let to = from + egui::vec2(60.0, -30.0);
    h.event(Event::PointerMoved(from));
    h.run_steps(1);
    let press = |pressed, pos| Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::default(),
    };
    h.event(press(true, from));
    h.run_steps(1);
    for i in 1..=6 {
        h.event(Event::PointerMoved(from + (to - from) * (i as f32 / 6.0)));
        h.run_steps(1);
    }
    h.event(press(false, to));
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert_eq!(
        app.selected_bomb(),
        Some(1),
        "grabbing a marker selects its bomb"
    );
    assert_eq!(
        app.viewport().camera,
        camera,
        "dragging a marker does not orbit"
    );
    let new = Vec3::from_array(app.scene().bombs[1].position);
    assert!(new.distance(old) > 0.05, "the bomb moved: {old} -> {new}");
    assert!(
        (new - old).dot(camera.forward()).abs() < 1e-4,
        "in the view plane"
    );
    let seen = app.viewport().screen_pos(bounds, new).unwrap();
    assert!(
        (seen - to).length() < 1.0,
        "it follows the mouse: {seen:?} vs {to:?}"
    );
    assert_eq!(
        app.engine().start().given_bombs()[1].origin,
        new.to_array(),
        "and it is simulated there"
    );
}

#[test]
fn the_gpu_engine_agrees_with_the_cpu_engine() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    h.state_mut().set_target_frame(30);
    settle(&mut h);
    let cpu = h.state().current_fragments().unwrap().into_owned();
    h.get_by_label("GPU").click();
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.engine().kind(), EngineKind::Gpu, "{:?}", app.error());
    assert_eq!(app.engine().frame(), 30);
    let gpu = app.current_fragments().unwrap();
    let moved = (0..cpu.len())
        .map(|i| cpu.displacement(i).length())
        .fold(0.0, f32::max);
    assert!(
        moved > 0.01,
        "the red bomb has pushed fragments by frame 30"
    );
    let worst = (0..cpu.len())
        .map(|i| cpu.displacement(i).distance(gpu.displacement(i)))
        .fold(0.0, f32::max);
    assert!(worst < 1e-4, "CPU and GPU differ by {worst}");
    // Drawn straight from the GPU simulation's buffers.
    snapshot(&mut h, "two_bombs_gpu_frame30");
}

#[test]
fn dropping_a_scene_on_the_window_opens_it() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    let ball = Path::new("../../assets/scenes/ball_collision.toml");
    let expected = LoadedScene::load(ball).unwrap();
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(ball.to_owned())));
    h.run_steps(2);
    settle(&mut h);
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(*h.state().scene(), expected.scene);
    assert!(
        h.state().engine().start().ball().is_some(),
        "the ball scene is simulated"
    );
    // No bombs of its own, but the panel says the ball brings them instead of "No bombs yet".
    h.get_by_label_contains("The ball sets off its own bombs where it hits (0 so far)");
    assert!(h.query_by_label_contains("No bombs yet").is_none());
}

#[test]
fn the_viewport_shows_the_colours_that_exploder_render_writes() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    settle(&mut h);
    let image = h.render().unwrap();
    // A background pixel near the viewport's top-right corner, below the hint line.
    let rect = h.state().viewport().rect();
    let ppp = image.width() as f32 / h.ctx.content_rect().width();
    let (x, y) = ((rect.max.x - 12.0) * ppp, (rect.min.y + 60.0) * ppp);
    let got = image.get_pixel(x as u32, y as u32).0;
    // two_bombs.toml's linear background [0.08, 0.08, 0.1], sRGB-encoded as the PNGs
    // are: 80, 80, 89 (the sampled linear bytes would be 20, 20, 26).
    let srgb = |l: f32| (255.0 * (1.055 * l.powf(1.0 / 2.4) - 0.055)).round() as i32;
    let want = [0.08, 0.08, 0.1].map(srgb);
    for c in 0..3 {
        assert!(
            (i32::from(got[c]) - want[c]).abs() <= 2,
            "pixel ({x}, {y}) is {got:?}, the scene's background is {want:?}"
        );
    }
}
