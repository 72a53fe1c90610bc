//! The Physics panel (docs/model.md §5) driven through its widgets with `egui_kittest`: its
//! edits land in the scene's `[physics]` and `[ground]` tables (and in a saved file),
//! and the timeline re-simulates from time 0 with them, bit for bit a fresh run. Also
//! the Mesh panel's "colour by size", a look that changes the picture and nothing else.
//!
//! Without any GPU adapter these tests are skipped, except under `CI=true`, where a
//! missing adapter is a failure.
#![allow(clippy::unwrap_used, missing_docs)]

mod support;

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use exploder_sim::scene::{ColorBy, PhysicsSpec};
use exploder_sim::{Ground, LoadedScene, Mass};
use support::*;

/// The two-bombs scene unsubdivided (3674 fragments: quick in a debug build) with a
/// little drag, so it opens with the Physics section in view (first and open).
fn small_two_bombs() -> LoadedScene {
    let mut loaded = two_bombs();
    loaded.scene.mesh.subdivision = 1.into();
    loaded.scene.physics = Some(PhysicsSpec {
        drag: 0.2,
        ..PhysicsSpec::default()
    });
    loaded
}

#[test]
fn physics_edits_change_the_scene_and_resimulate() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(small_two_bombs());
    h.state_mut().set_target_frame(40);
    settle(&mut h);
    assert_eq!(h.state().engine().start().physics().drag, 0.2);
    h.get_by_label("rotation").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "max angular speed ω_max")
        .set_value_accesskit(20.0);
    h.run_steps(2);
    h.get_by_label("area").click();
    h.run_steps(2);
    h.get_by_label("Earth").click();
    h.run_steps(2);
    h.get_by_label("ground").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "restitution e")
        .set_value_accesskit(0.6);
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    assert!(app.error().is_none(), "{:?}", app.error());
    let p = app.scene().physics();
    assert!(p.rotation);
    assert_eq!(p.mass, Mass::Area);
    assert_eq!(p.gravity, [0.0, -9.81, 0.0]);
    assert_eq!(p.max_angular_speed, 20.0);
    assert_eq!(
        p.ground,
        Some(Ground {
            height: -1.0,
            restitution: 0.6,
            friction: 0.5
        })
    );
    let tl = app.engine();
    assert_eq!(
        *tl.start().physics(),
        p,
        "the simulation runs the panel's physics"
    );
    assert_eq!(tl.frame(), 40, "re-simulated back to the frame shown");
    // Bit for bit a fresh run of the edited scene from time 0.
    let mut fresh = app.loaded_scene().build().unwrap().simulation;
    fresh.run_steps(40 * u64::from(app.scene().simulation.substeps));
    let now = &tl.simulation().fragments;
    assert!(now.rotates() && !now.body.is_empty());
    assert_eq!(now.state, fresh.fragments.state);
    assert_eq!(now.spin, fresh.fragments.spin);
    assert_eq!(tl.simulation().steps(), fresh.steps());
}

#[test]
fn saving_writes_the_physics_and_ground_tables() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(small_two_bombs());
    h.get_by_label("rotation").click();
    h.run_steps(2);
    h.get_by_label("ground").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "friction μ")
        .set_value_accesskit(1.25);
    h.run_steps(2);
    settle(&mut h);
    let path = dir.path().join("rigid.toml");
    // Saved through the app (the Files section lies below the window's edge with the
    // Physics section open; viewer.rs saves through its field).
    assert!(h.state_mut().save(&path), "{:?}", h.state().error());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("[physics]") && text.contains("[ground]"),
        "{text}"
    );
    let saved = LoadedScene::load(&path).unwrap();
    assert_eq!(saved.scene, *h.state().scene());
    assert!(saved.scene.physics().rotation);
    assert_eq!(saved.scene.ground.as_ref().map(|g| g.friction), Some(1.25));
    // Turning everything off again goes back to paper mode: no tables, no spin. (Set
    // on the scene: the save message pushed the section's last rows off the window.)
    h.state_mut()
        .scene_mut()
        .set_physics(&exploder_sim::Physics::default());
    settle(&mut h);
    assert!(h.state().scene().physics().is_paper());
    assert!(h.state().scene().physics.is_none() && h.state().scene().ground.is_none());
    assert!(!h.state().engine().simulation().fragments.rotates());
}

/// "colour by size" sets `[render] color_by` at once (no Apply, no re-simulation) and
/// recolours the view; a second click gives back the scene as it was.
#[test]
fn colour_by_size_recolours_the_view_and_toggles_back() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(small_two_bombs());
    let before = h.state().scene().clone();
    let plain = h.render().unwrap();
    h.get_by_label("colour by size").click();
    settle(&mut h);
    let render = h.state().scene().render.clone().unwrap();
    assert_eq!(render.color_by, ColorBy::Size);
    let sized = h.render().unwrap();
    let rect = h.state().viewport().rect();
    let ppp = plain.width() as f32 / h.ctx.content_rect().width();
    let (xs, ys) = (
        (rect.min.x * ppp) as u32..((rect.max.x * ppp) as u32).min(plain.width()),
        (rect.min.y * ppp) as u32..((rect.max.y * ppp) as u32).min(plain.height()),
    );
    let changed = ys
        .flat_map(|y| xs.clone().map(move |x| (x, y)))
        .filter(|&(x, y)| plain.get_pixel(x, y) != sized.get_pixel(x, y))
        .count();
    assert!(changed > 5000, "{changed} viewport pixels changed");
    h.get_by_label("colour by size").click();
    settle(&mut h);
    assert_eq!(*h.state().scene(), before);
}

#[test]
fn the_look_sections_shadow_box_changes_the_view_at_once_and_toggles_back() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(small_two_bombs());
    let before = h.state().scene().clone();
    assert!(before.render.as_ref().is_none_or(|r| r.shadows));
    let shadowed = h.render().unwrap();
    // The section is at the end of the side panel: scrolled into view to be clicked.
    h.get_by_label("Look").scroll_to_me();
    settle(&mut h);
    h.get_by_label("Look").click();
    settle(&mut h);
    h.get_by_label("shadows").scroll_to_me();
    settle(&mut h);
    h.get_by_label("shadows").click();
    settle(&mut h);
    let render = h.state().scene().render.clone().unwrap();
    assert!(!render.shadows, "the box sets [render] shadows = false");
    let plain = h.render().unwrap();
    let rect = h.state().viewport().rect();
    let ppp = plain.width() as f32 / h.ctx.content_rect().width();
    let (xs, ys) = (
        (rect.min.x * ppp) as u32..((rect.max.x * ppp) as u32).min(plain.width()),
        (rect.min.y * ppp) as u32..((rect.max.y * ppp) as u32).min(plain.height()),
    );
    // Without shadows nothing in the view is darker than with them, and some of it is
    // lighter: the bunny's self-shadowed side.
    let (mut lighter, mut darker) = (0, 0);
    for (x, y) in ys.flat_map(|y| xs.clone().map(move |x| (x, y))) {
        let (a, b) = (shadowed.get_pixel(x, y).0, plain.get_pixel(x, y).0);
        let (la, lb) = (
            a[0] as i32 + a[1] as i32 + a[2] as i32,
            b[0] as i32 + b[1] as i32 + b[2] as i32,
        );
        lighter += i32::from(lb > la + 6);
        darker += i32::from(lb + 6 < la);
    }
    assert!(
        lighter > 200,
        "{lighter} viewport pixels lighter without shadows"
    );
    assert_eq!(darker, 0, "viewport pixels darker without shadows");
    h.get_by_label("shadows").click();
    settle(&mut h);
    assert_eq!(*h.state().scene(), before, "back to the scene as it was");
}
