//! The viewport's motion blur (`[render] motion_blur_samples`): paused, the view shows
//! the frame as `exploder render` draws it, the mean of its sub-frames; a frame before
//! any bomb acts is byte for byte the sharp one, a moving frame is not, and the
//! timeline comes back to the frame bit for bit.
//!
//! Without any GPU adapter these tests are skipped, except under `CI=true`, where a
//! missing adapter is a failure.
#![allow(clippy::unwrap_used, missing_docs)]

mod support;

use egui_kittest::Harness;
use exploder_sim::LoadedScene;
use exploder_viewer::ExploderApp;
use support::*;

/// The two-bombs scene unsubdivided (3674 fragments: quick in a debug build); its
/// first bomb starts at 0.2 s (frame 12).
fn small_two_bombs() -> LoadedScene {
    let mut loaded = two_bombs();
    loaded.scene.mesh.subdivision = 1.into();
    loaded
}

fn set_blur(h: &mut Harness<'static, ExploderApp>, samples: u32) {
    let mut render = h.state().scene().render.clone().unwrap_or_default();
    render.motion_blur_samples = samples;
    h.state_mut().scene_mut().render = Some(render);
    settle(h);
}

/// The view's pixels in the harness's image.
fn view_pixels(h: &mut Harness<'static, ExploderApp>) -> Vec<[u8; 4]> {
    let image = h.render().unwrap();
    let rect = h.state().viewport().rect();
    let ppp = image.width() as f32 / h.ctx.content_rect().width();
    let xs = (rect.min.x * ppp) as u32..((rect.max.x * ppp) as u32).min(image.width());
    let ys = (rect.min.y * ppp) as u32..((rect.max.y * ppp) as u32).min(image.height());
    ys.flat_map(|y| xs.clone().map(move |x| (x, y)))
        .map(|(x, y)| image.get_pixel(x, y).0)
        .collect()
}

#[test]
fn the_paused_view_shows_the_blurred_frame() {
    if !have_adapter() {
        return;
    }
    let mut h = harness(small_two_bombs());
    assert!(
        h.state()
            .scene()
            .render
            .as_ref()
            .is_none_or(|r| r.motion_blur_samples <= 1),
        "the shipped scene is sharp"
    );
    // Frame 6 (0.1 s): nothing has moved yet, so every sub-frame is the same state.
    h.state_mut().set_target_frame(6);
    settle(&mut h);
    let sharp_still = view_pixels(&mut h);
    let drawn = h.state().viewport().renders();
    set_blur(&mut h, 4);
    assert!(
        h.state().viewport().renders() > drawn,
        "turning blur on draws the frame again"
    );
    let blurred_still = view_pixels(&mut h);
    assert_eq!(
        blurred_still, sharp_still,
        "a static frame is byte for byte the sharp one"
    );

    // Frame 30 (0.5 s): the first bomb is pushing; the pieces smear.
    h.state_mut().set_target_frame(30);
    settle(&mut h);
    let state = h.state().engine().simulation().fragments.state.clone();
    let blurred = view_pixels(&mut h);
    assert_eq!(h.state().engine().frame(), 30);
    assert_eq!(
        h.state().engine().simulation().fragments.state,
        state,
        "drawing the sub-frames leaves the timeline at its frame, bit for bit"
    );
    set_blur(&mut h, 0);
    let sharp = view_pixels(&mut h);
    assert_eq!(sharp.len(), blurred.len());
    let differ = sharp.iter().zip(&blurred).filter(|(a, b)| a != b).count();
    assert!(
        differ > 200,
        "{differ} of {} view pixels differ between the blurred and the sharp frame",
        sharp.len()
    );
    // On again: the same blurred frame, drawn anew from the timeline's keyframes.
    set_blur(&mut h, 4);
    assert_eq!(view_pixels(&mut h), blurred, "the blurred frame again");
}
