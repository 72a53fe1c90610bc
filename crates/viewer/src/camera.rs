//! The viewer's orbit camera: yaw and pitch around a target point, a distance and a
//! field of view; turned into the renderer's [`Camera`] for drawing and into rays
//! for picking (the same matrices, so clicks land where things are drawn).

use exploder_render::Camera;
use exploder_sim::scene::CameraSpec;
use glam::{Vec2, Vec3};

use crate::pick::Ray;

/// Radians of orbit per pixel dragged.
const ORBIT_PER_PIXEL: f32 = 0.008;
/// Largest pitch, just short of straight up or down.
const MAX_PITCH: f32 = 1.55;

/// An orbit camera around [`OrbitCamera::target`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at and orbited around.
    pub target: Vec3,
    /// Angle around +Y, radians (0 looks from +Z toward −Z).
    pub yaw: f32,
    /// Angle above the horizontal plane, radians.
    pub pitch: f32,
    /// Distance from the target to the eye.
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov_y_degrees: f32,
}

impl OrbitCamera {
    /// The orbit camera with the same eye, target and field of view as `camera`.
    pub fn from_camera(camera: &Camera) -> OrbitCamera {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(1e-4);
        let d = offset / distance;
        OrbitCamera {
            target: camera.target,
            yaw: d.x.atan2(d.z),
            pitch: d.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH),
            distance,
            fov_y_degrees: camera.fov_y_degrees,
        }
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(cp * sy, sp, cp * cy) * self.distance
    }

    /// Unit vector from the eye toward the target.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize_or_zero()
    }

    /// The renderer's camera, with clipping planes suited to `bounds`.
    pub fn to_camera(&self, bounds: (Vec3, Vec3)) -> Camera {
        Camera::looking_at(self.eye(), self.target, self.fov_y_degrees, bounds)
    }

    /// The scene-file form (`[camera]`).
    pub fn spec(&self) -> CameraSpec {
        CameraSpec {
            eye: self.eye().to_array(),
            target: self.target.to_array(),
            fov_y_degrees: self.fov_y_degrees,
        }
    }

    /// Turns by a mouse drag of `delta` pixels.
    pub fn orbit(&mut self, delta: Vec2) {
        self.yaw -= delta.x * ORBIT_PER_PIXEL;
        self.pitch = (self.pitch + delta.y * ORBIT_PER_PIXEL).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target with a drag of `delta` pixels in a view `height` pixels high,
    /// so the point under the mouse follows it (at the target's depth).
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let forward = self.forward();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let world_per_px =
            2.0 * self.distance * (self.fov_y_degrees.to_radians() * 0.5).tan() / height.max(1.0);
        self.target += (-right * delta.x + up * delta.y) * world_per_px;
    }

    /// Moves closer (positive `scroll`, in points) or farther.
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.003).exp()).clamp(1e-3, 1e5);
    }

    /// Shows the whole of `bounds` in a view of `aspect` = width / height, keeping the
    /// direction of view.
    pub fn frame(&mut self, bounds: (Vec3, Vec3), aspect: f32) {
        let framed = OrbitCamera::from_camera(&Camera::framing(bounds, self.fov_y_degrees, aspect));
        self.target = framed.target;
        self.distance = framed.distance;
    }

    /// The ray through the point `ndc` of the view (x right, y up, both −1..1).
    pub fn ray(&self, bounds: (Vec3, Vec3), aspect: f32, ndc: Vec2) -> Ray {
        let inv = self.to_camera(bounds).view_projection(aspect).inverse();
        let near = inv.project_point3(ndc.extend(0.0));
        let far = inv.project_point3(ndc.extend(1.0));
        Ray {
            origin: near,
            dir: (far - near).normalize_or(self.forward()),
        }
    }

    /// Where `p` appears in the view, as `ndc` (x right, y up, −1..1), or `None`
    /// when it is behind the eye.
    pub fn project(&self, bounds: (Vec3, Vec3), aspect: f32, p: Vec3) -> Option<Vec2> {
        let clip = self.to_camera(bounds).view_projection(aspect) * p.extend(1.0);
        (clip.w > 0.0).then(|| Vec2::new(clip.x, clip.y) / clip.w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_rays() {
        let bounds = (Vec3::splat(-1.0), Vec3::splat(1.0));
        let cam = Camera::looking_at(Vec3::new(0.4, 0.9, 4.2), Vec3::ZERO, 45.0, bounds);
        let orbit = OrbitCamera::from_camera(&cam);
        assert!(orbit.eye().distance(cam.eye) < 1e-5);
        // The ray through the centre of the view hits the target.
        let ray = orbit.ray(bounds, 1.5, Vec2::ZERO);
        let to_target = orbit.target - ray.origin;
        assert!(to_target.cross(ray.dir).length() < 1e-4);
        // A point projects to the ndc its ray came through.
        let p = Vec3::new(0.3, -0.2, 0.1);
        let ndc = orbit.project(bounds, 1.5, p).expect("in front");
        let r = orbit.ray(bounds, 1.5, ndc);
        assert!((p - r.origin).cross(r.dir).length() < 1e-4);
    }
}
