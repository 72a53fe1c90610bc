//! The timeline on the GPU engine keeps its keyframes on the device (`Held::Device`):
//! seeking, and re-simulating after a bomb edit, give bitwise the states of a straight
//! GPU run, with the ball's spawned bombs restored from device copies too.
#![allow(clippy::unwrap_used)]

mod support;

use std::sync::Arc;

use exploder_engine::{Engine, EngineKind, open_context};
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_sim::{Ball, Bomb, Fragments, Simulation};
use exploder_viewer::keyframes::Held;
use exploder_viewer::timeline::Timeline;
use glam::Vec3;

fn bomb(start: f32, a: f32) -> Bomb {
    Bomb {
        origin: [0.5, -0.3, 0.0],
        start,
        duration: 0.3,
        a,
        b: 0.0,
        c: 0.05,
        expansion: 4.0,
    }
}

/// 20 × 20 small triangles in the plane z = 0 over [0, 1]², and a ball flying through
/// them from t = 0.05 s: it hits and spawns bombs from the first frames on.
fn scene(bombs: Vec<Bomb>) -> Simulation {
    let tris: Vec<[Vec3; 3]> = (0..400)
        .map(|i| {
            let (x, y) = ((i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05);
            [
                Vec3::new(x, y, 0.0),
                Vec3::new(x + 0.04, y, 0.0),
                Vec3::new(x, y + 0.04, 0.0),
            ]
        })
        .collect();
    let ball = Ball {
        position: Vec3::new(0.5, 0.5, -0.3),
        velocity: Vec3::new(0.0, 0.0, 2.0),
        radius: 0.2,
        start: 0.05,
        k: 2.0,
        duration: 0.3,
        abc: [1.0, 0.0, 0.05],
        expansion: 4.0,
    };
    Simulation::new(
        Fragments::from_triangles(&tris),
        bombs,
        Some(ball),
        1.0 / 120.0,
    )
}

fn context() -> Option<Arc<GpuContext>> {
    if !support::have_adapter() {
        return None;
    }
    open_context(EngineKind::Gpu, BackendChoice::Auto).unwrap()
}

/// The fragments and spawned bombs of a straight GPU run of `steps` steps.
fn straight(ctx: &Arc<GpuContext>, bombs: Vec<Bomb>, steps: u64) -> (Fragments, Vec<Bomb>) {
    let mut e = Engine::with_context(Some(ctx.clone()), &scene(bombs)).unwrap();
    e.run_steps(steps).unwrap();
    (
        e.fragments().unwrap().into_owned(),
        e.spawned_bombs().unwrap(),
    )
}

fn state_of(tl: &Timeline) -> (Fragments, Vec<Bomb>) {
    (
        tl.current_fragments().unwrap().into_owned(),
        tl.engine().spawned_bombs().unwrap(),
    )
}

fn assert_same(got: &(Fragments, Vec<Bomb>), want: &(Fragments, Vec<Bomb>), what: &str) {
    assert_eq!(got.0.state, want.0.state, "{what}: state");
    assert_eq!(got.0.hit, want.0.hit, "{what}: hit flags");
    assert_eq!(got.1, want.1, "{what}: spawned bombs");
}

#[test]
fn device_keyframes_seek_and_resimulate_bitwise() {
    let Some(ctx) = context() else {
        return;
    };
    let bombs = vec![bomb(0.02, 1.0), bomb(0.5, 1.0)];
    // A budget for about 15 keyframes of frame 0's size over 60 frames.
    let budget = 12 * 400 * 32;
    let mut tl = Timeline::on(Some(ctx.clone()), scene(bombs.clone()), 2, 60, budget).unwrap();
    assert_eq!(tl.kind(), EngineKind::Gpu);
    let first = tl.keyframes().interval();
    assert!((3..=6).contains(&first), "keyframes every {first} frames");
    tl.seek(59).unwrap();
    let want = straight(&ctx, bombs.clone(), 118);
    assert!(want.1.len() > 10, "the ball spawned {} bombs", want.1.len());
    assert_same(&state_of(&tl), &want, "frame 59");
    // Keyframes with the device's spawn buffer are larger than frame 0's: they were
    // spaced out to stay within the budget, on a multiple of the first spacing.
    let every = tl.keyframes().interval();
    assert!(
        every > first && every.is_multiple_of(first),
        "{first} -> {every}"
    );
    let k = tl.keyframes();
    assert!(k.memory() <= budget, "{} bytes held", k.memory());
    assert_eq!(k.len() as u64, 59 / every + 1, "one keyframe per slot");
    for f in (every..60).step_by(every as usize) {
        let (at, kf) = k.at_or_before(f).unwrap();
        assert_eq!(at, f);
        assert!(
            matches!(kf, Held::Device(s) if s.steps() == 2 * f),
            "frame {f} on the device"
        );
    }

    // Back to frame 23: restored from the device keyframe at or before it, then stepped.
    tl.seek(23).unwrap();
    assert_same(
        &state_of(&tl),
        &straight(&ctx, bombs.clone(), 46),
        "frame 23",
    );

    // The second bomb stronger: the same number of bombs, so the keyframes before 0.5 s
    // stay (their spawned bombs on the device follow the new given bombs).
    let edited = vec![bomb(0.02, 1.0), bomb(0.5, 3.0)];
    let back = tl
        .set_dynamics(edited.clone(), tl.start().ball().copied())
        .unwrap();
    assert!(back >= every, "went back to frame {back}, not to the start");
    tl.seek(50).unwrap();
    assert_same(
        &state_of(&tl),
        &straight(&ctx, edited.clone(), 100),
        "edited, frame 50",
    );

    // A third bomb: keyframes holding device-spawned bombs no longer fit and go.
    let added = vec![bomb(0.02, 1.0), bomb(0.5, 3.0), bomb(0.6, 1.0)];
    let back = tl
        .set_dynamics(added.clone(), tl.start().ball().copied())
        .unwrap();
    assert_eq!(back, 0, "only frame 0 fits three given bombs");
    tl.seek(40).unwrap();
    assert_same(
        &state_of(&tl),
        &straight(&ctx, added, 80),
        "added, frame 40",
    );
    assert!(tl.keyframes().memory() <= budget);
}

#[test]
fn reads_for_the_ui_arrive_as_futures() {
    let Some(ctx) = context() else {
        return;
    };
    let bombs = vec![bomb(0.02, 1.0)];
    let mut tl = Timeline::on(Some(ctx.clone()), scene(bombs.clone()), 2, 40, 1 << 20).unwrap();
    tl.seek(30).unwrap();
    let want = straight(&ctx, bombs, 60);
    let fragments = pollster::block_on(tl.fragments_later().unwrap()).unwrap();
    let spawned = pollster::block_on(tl.spawned_bombs_later().unwrap()).unwrap();
    assert_same(&(fragments, spawned), &want, "futures");
    // Made now, read later: stepping on does not change what they return.
    let later = tl.fragments_later().unwrap();
    tl.seek(39).unwrap();
    assert_eq!(pollster::block_on(later).unwrap().state, want.0.state);
}

#[test]
fn a_long_seek_past_many_keyframe_slots_runs_through() {
    let Some(ctx) = context() else {
        return;
    };
    // A keyframe at every frame: the seek passes 199 slots, each cutting a batch, while
    // the batch size keeps doubling toward its cap.
    let bombs = vec![bomb(0.02, 1.0)];
    let mut tl = Timeline::on(Some(ctx.clone()), scene(bombs.clone()), 1, 200, 1 << 30).unwrap();
    assert_eq!(tl.keyframes().interval(), 1);
    tl.seek(199).unwrap();
    assert_eq!(tl.frame(), 199);
    assert_eq!(tl.keyframes().len(), 200);
    assert_same(&state_of(&tl), &straight(&ctx, bombs, 199), "frame 199");
}
