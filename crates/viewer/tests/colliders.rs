//! Colliders in the viewer (docs/model.md §8): the rock scene's snapshot (the rock drawn,
//! its row in the Colliders section), an edit re-simulating with the new collider, save
//! and open giving the same `[[collider]]` tables, and "Add collider…" (a mesh that
//! loads is added and simulated; one that does not is refused with a message), and
//! dragging a collider's marker moving its start position.
//!
//! Without any GPU adapter these tests are skipped, except under `CI=true`, where a
//! missing adapter is a failure.
#![allow(missing_docs)]

mod support;

use std::path::Path;

use egui::accesskit::Role;
use egui::{Event, Modifiers, PointerButton};
use egui_kittest::kittest::Queryable;
use exploder_sim::LoadedScene;
use exploder_viewer::document::absolute_lexical;
use glam::Vec3;
use support::*;

fn rock_scene() -> LoadedScene {
    LoadedScene::load(Path::new("../../assets/scenes/collider.toml")).expect("the rock scene")
}

#[test]
fn snapshot_of_the_rock_scene_with_its_collider_row() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(rock_scene());
    // 0.25 s: the rock is inside the bunny, tearing it open.
    h.state_mut().set_target_frame(15);
    settle(&mut h);
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    h.get_by_label_contains("collider 0: rock.obj");
    assert_eq!(h.state().engine().start().colliders().len(), 1);
    snapshot(&mut h, "rock_collider");
}

#[test]
fn a_collider_edit_re_simulates_and_save_then_open_keeps_it() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut h = harness(rock_scene());
    h.state_mut().set_target_frame(15);
    settle(&mut h);
    let before = h
        .state()
        .current_fragments()
        .expect("fragments")
        .into_owned();
    h.get_by_role_and_label(Role::Slider, "radius")
        .set_value_accesskit(0.6);
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert!(app.error().is_none(), "{:?}", app.error());
    assert_eq!(app.scene().colliders[0].radius, 0.6);
    let shape = &app.engine().start().colliders()[0].collider.shape;
    let far = shape.triangles.iter().flatten().map(|p| p.length());
    let radius = far.fold(0.0, f32::max);
    assert!(
        (radius - 0.6).abs() < 1e-3,
        "the rock is scaled anew: {radius}"
    );
    assert_eq!(
        app.engine().frame(),
        15,
        "re-simulated back to the same frame"
    );
    let after = app.current_fragments().expect("fragments");
    let changed = (0..before.len()).any(|i| before.displacement(i) != after.displacement(i));
    assert!(changed, "a bigger rock hits other fragments");

    let path = dir.path().join("rock.toml");
    assert!(h.state_mut().save(&path), "{:?}", h.state().error());
    let saved = LoadedScene::load(&path).expect("the saved scene loads");
    assert_eq!(
        saved.scene,
        *h.state().scene(),
        "the file holds the scene as edited"
    );
    assert_eq!(
        absolute_lexical(&saved.collider_path(0)),
        absolute_lexical(&workspace().join("assets/meshes/rock.obj")),
        "the relative collider path still finds the rock"
    );
    let mut reopened = harness(saved.clone());
    settle(&mut reopened);
    assert_eq!(reopened.state().scene().colliders, saved.scene.colliders);
}

#[test]
fn add_collider_adds_a_mesh_that_loads_and_refuses_one_that_does_not() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(two_bombs());
    // The section sits last: a taller window shows it whole.
    h.set_size(egui::vec2(1280.0, 1600.0));
    h.run_steps(2);
    h.get_by_label("Colliders").click();
    h.run_steps(2);
    let rock = Path::new("../../assets/meshes/rock.obj");
    enter_path(&mut h, "mesh", rock, "Add collider…");
    let app = h.state();
    assert!(app.error().is_none(), "{:?}", app.error());
    assert_eq!(app.scene().colliders.len(), 1);
    assert_eq!(
        app.engine().start().colliders().len(),
        1,
        "and it is simulated"
    );
    h.get_by_label_contains("collider 0: rock.obj");

    enter_path(
        &mut h,
        "mesh",
        Path::new("no/such/rock.obj"),
        "Add collider…",
    );
    let app = h.state();
    let error = app.error().expect("a missing mesh is reported");
    assert!(error.contains("no/such/rock.obj"), "{error}");
    assert_eq!(app.scene().colliders.len(), 1, "and not added");
    assert_eq!(app.engine().start().colliders().len(), 1);
}

#[test]
fn dragging_a_colliders_marker_moves_its_start_position() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(rock_scene());
    let bounds = h.state().mesh_bounds();
    let old = Vec3::from_array(h.state().scene().colliders[0].position);
    let from = h
        .state()
        .viewport()
        .screen_pos(bounds, old)
        .expect("in view");
    let to = from + egui::vec2(0.0, -40.0);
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
    let new = Vec3::from_array(app.scene().colliders[0].position);
    assert!(
        new.y > old.y + 0.05,
        "the rock starts higher: {old} -> {new}"
    );
    let simulated = app.engine().start().colliders()[0].collider.position;
    assert_eq!(simulated, new, "and it is simulated from there");
}
