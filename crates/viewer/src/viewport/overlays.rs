//! What the view draws besides the fragments, and the key that says whether a frame
//! must be drawn again.

use exploder_render::{ColliderDraw, Sphere, View};
use glam::Vec3;

/// What is drawn besides the fragments: spheres (markers, ball) and colliders.
#[derive(Clone, Copy, Debug)]
pub struct Overlays<'a> {
    /// Markers and ball.
    pub spheres: &'a [Sphere],
    /// Colliders at the frame's time.
    pub colliders: &'a [ColliderDraw],
}

/// A collider as far as redrawing goes: its shape by address (comparing triangles
/// every frame would cost more than drawing; the renderer holds the shapes it drew, so
/// no new shape takes a drawn one's address), centre and colour.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ColliderKey {
    shape: usize,
    centre: Vec3,
    color: [f32; 3],
}

impl ColliderKey {
    pub(super) fn of(c: &ColliderDraw) -> ColliderKey {
        ColliderKey {
            shape: std::sync::Arc::as_ptr(&c.shape) as usize,
            centre: c.centre,
            color: c.color,
        }
    }
}

/// Everything a drawn frame depends on: the same key, the same picture.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct DrawKey {
    pub view: View,
    pub spheres: Vec<Sphere>,
    pub colliders: Vec<ColliderKey>,
    pub px: [u32; 2],
    pub version: u64,
    /// Drawn as a motion-blurred frame (`version` is then the blurred frame's).
    pub blurred: bool,
}
