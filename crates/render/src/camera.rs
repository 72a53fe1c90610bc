//! The camera: from the scene's `[camera]`, or framed on the mesh's bounds.

use exploder_sim::scene::CameraSpec;
use glam::{Mat4, Vec3};

/// The direction from the target toward the eye when a camera is framed automatically:
/// in front, a little to the right and above.
const FRAMING_DIRECTION: Vec3 = Vec3::new(0.25, 0.3, 1.0);

/// Vertical field of view of an automatically framed camera (the scene format's default).
pub const DEFAULT_FOV_Y_DEGREES: f32 = 40.0;

/// A perspective camera looking at a point, with +Y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f32,
    /// Distance to the near clipping plane.
    pub near: f32,
    /// Distance to the far clipping plane.
    pub far: f32,
}

impl Camera {
    /// The scene's camera when it has one, else one framed on `bounds` (min, max) for an
    /// image of `aspect` = width / height. Clipping planes follow the size of the bounds,
    /// with room for flying fragments.
    pub fn for_scene(spec: Option<&CameraSpec>, bounds: (Vec3, Vec3), aspect: f32) -> Camera {
        match spec {
            Some(c) => Self::looking_at(
                Vec3::from_array(c.eye),
                Vec3::from_array(c.target),
                c.fov_y_degrees,
                bounds,
            ),
            None => Self::framing(bounds, DEFAULT_FOV_Y_DEGREES, aspect),
        }
    }

    /// A camera from `eye` to `target` with clipping planes suited to `bounds`.
    pub fn looking_at(eye: Vec3, target: Vec3, fov_y_degrees: f32, bounds: (Vec3, Vec3)) -> Camera {
        let radius = bounds_radius(bounds);
        let centre = (bounds.0 + bounds.1) * 0.5;
        let dist = eye.distance(centre).max(eye.distance(target));
        Camera {
            eye,
            target,
            fov_y_degrees,
            near: (radius * 0.01).max(1e-4).min(dist * 0.1),
            far: dist + radius * 30.0,
        }
    }

    /// A camera that shows the whole bounding sphere of `bounds` with a margin, for an
    /// image of the given aspect ratio (width / height).
    pub fn framing(bounds: (Vec3, Vec3), fov_y_degrees: f32, aspect: f32) -> Camera {
        let centre = (bounds.0 + bounds.1) * 0.5;
        let radius = bounds_radius(bounds).max(1e-6);
        let half_y = (fov_y_degrees.to_radians() * 0.5).max(1e-3);
        // The narrower of the two fields of view decides the distance.
        let half_x = (half_y.tan() * aspect.max(1e-3)).atan();
        let half = half_y.min(half_x);
        let dist = radius * 1.1 / half.sin();
        let eye = centre + FRAMING_DIRECTION.normalize() * dist;
        Self::looking_at(eye, centre, fov_y_degrees, bounds)
    }

    /// The up vector: +Y, or +Z when looking straight up or down.
    pub fn up(&self) -> Vec3 {
        let forward = (self.target - self.eye).normalize_or_zero();
        if forward.cross(Vec3::Y).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            Vec3::Y
        }
    }

    /// World to view.
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up())
    }

    /// View to clip space (depth 0..1) for an image of `aspect` = width / height.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        // wgpu's clip space is DirectX's: depth 0..1, y up.
        let fov = self.fov_y_degrees.clamp(1e-3, 179.0).to_radians();
        glam::camera::rh::proj::directx::perspective(fov, aspect.max(1e-6), self.near, self.far)
    }

    /// World to clip space.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }
}

/// Half the diagonal of `bounds`; 1 for empty or non-finite bounds.
pub fn bounds_radius(bounds: (Vec3, Vec3)) -> f32 {
    let r = (bounds.1 - bounds.0).length() * 0.5;
    if r.is_finite() && r > 0.0 { r } else { 1.0 }
}
