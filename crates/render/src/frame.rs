//! What a frame shows besides the fragments: bomb markers and the ball, as spheres.

use exploder_sim::{Ball, Bomb};
use glam::Vec3;

use crate::style::Style;

/// One sphere to draw (a marker or the ball).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub centre: Vec3,
    /// Radius.
    pub radius: f32,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Opacity, 0–1.
    pub alpha: f32,
    /// How much of the colour is emitted rather than lit (0 = fully lit).
    pub emissive: f32,
    /// Strength of the specular highlight.
    pub specular: f32,
    /// Opacity (relative to `alpha`) of the parts hidden behind fragments: markers
    /// inside the mesh show through it faintly; 0 for the ball.
    pub hidden_alpha: f32,
    /// Casts and receives the key light's shadow (the ball; markers are signs, not
    /// objects, and do neither).
    pub casts_shadow: bool,
}

/// How a bomb's marker looks at time `t`: `None` when it is no longer visible, else
/// (radius scale, opacity). Pending bombs are shown plainly, active ones swell and
/// shrink back as they weaken, spent ones fade out over `fade_seconds`.
pub fn marker_phase(bomb: &Bomb, t: f32, fade_seconds: f32) -> Option<(f32, f32)> {
    let delta = t - bomb.start;
    if delta < 0.0 {
        return Some((1.0, 1.0));
    }
    if delta < bomb.duration {
        let strength = 1.0 - delta / bomb.duration;
        return Some((1.0 + 0.6 * strength, 1.0));
    }
    let since = delta - bomb.duration;
    if fade_seconds <= 0.0 || since >= fade_seconds {
        return None;
    }
    let a = 1.0 - since / fade_seconds;
    Some((0.6 + 0.4 * a, a))
}

/// The spheres of a frame at time `t`: a marker for each given bomb (coloured by
/// `given_color(i)`, e.g. [`exploder_sim::Scene::bomb_color`]), one for each spawned bomb
/// that is active or fading when [`Style::show_spawned`] is set, and the ball once it
/// has appeared. `scale` is the mesh's bounding radius (marker sizes are relative to it).
pub fn frame_spheres(
    style: &Style,
    scale: f32,
    t: f32,
    given: &[Bomb],
    given_color: impl Fn(usize) -> [f32; 3],
    spawned: &[Bomb],
    ball: Option<&Ball>,
) -> Vec<Sphere> {
    let mut out = Vec::with_capacity(given.len() + 1);
    let marker = |b: &Bomb, radius: f32, color: [f32; 3], hidden_alpha: f32| {
        marker_phase(b, t, style.fade_seconds).map(|(s, alpha)| Sphere {
            centre: b.origin(),
            radius: radius * s,
            color,
            alpha,
            emissive: 0.55,
            specular: 0.25,
            hidden_alpha,
            casts_shadow: false,
        })
    };
    for (i, b) in given.iter().enumerate() {
        out.extend(marker(
            b,
            style.marker_radius * scale,
            given_color(i),
            style.hidden_marker_alpha,
        ));
    }
    if style.show_spawned {
        // Many small contact markers: no ghost through the mesh, so they do not clutter.
        for b in spawned {
            out.extend(marker(
                b,
                style.spawned_marker_radius * scale,
                style.spawned_color,
                0.0,
            ));
        }
    }
    if let Some(ball) = ball
        && let Some(c) = ball.centre(t)
    {
        out.push(Sphere {
            centre: c,
            radius: ball.radius,
            color: style.ball_color,
            alpha: 1.0,
            emissive: 0.0,
            specular: 0.5,
            hidden_alpha: 0.0,
            casts_shadow: true,
        });
    }
    out
}
