//! The ground grid's geometry: lines under the mesh, split into short segments so that
//! each vertex can carry the fade toward the edge.

use glam::Vec3;

use crate::camera::bounds_radius;

/// Segments per grid line (the fade is interpolated along them).
const SEGMENTS: usize = 24;

/// Where the grid lies for rest-mesh `bounds`: centre (y is the ground height just under
/// the mesh), half the side of the grid square and the line spacing.
pub fn grid_placement(bounds: (Vec3, Vec3)) -> (Vec3, f32, f32) {
    let radius = bounds_radius(bounds);
    let centre = (bounds.0 + bounds.1) * 0.5;
    let ground = bounds.0.y - radius * 0.02;
    (
        Vec3::new(centre.x, ground, centre.z),
        radius * 2.5,
        grid_spacing(radius),
    )
}

/// Where the ground plane (docs/model.md §5.5, at `height`) is drawn for rest-mesh `bounds`:
/// the centre of its square, the half side (wide enough for debris flung far) and the
/// spacing of its grid lines. The square lies a hair under `height` so that fragments
/// resting exactly on the plane are not lost to depth fighting.
pub fn ground_placement(bounds: (Vec3, Vec3), height: f32) -> (Vec3, f32, f32) {
    let radius = bounds_radius(bounds);
    let centre = (bounds.0 + bounds.1) * 0.5;
    (
        Vec3::new(centre.x, height - radius * 2e-3, centre.z),
        radius * 30.0,
        grid_spacing(radius) * 2.5,
    )
}

/// A round grid spacing (1, 2 or 5 times a power of ten) giving about 12 lines across
/// the mesh's diameter.
pub fn grid_spacing(radius: f32) -> f32 {
    let raw = (radius * 2.0 / 12.0).max(1e-6);
    let p = 10f32.powf(raw.log10().floor());
    let m = raw / p;
    let step = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    step * p
}

/// How visible the grid is at `d` = distance from the centre / half side.
fn fade(d: f32) -> f32 {
    let t = ((d - 0.3) / 0.7).clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

/// Line-list vertices `[x, y, z, fade]` of the grid under `bounds`: lines at multiples
/// of the spacing in x and z, within the grid square.
pub fn grid_lines(bounds: (Vec3, Vec3)) -> Vec<[f32; 4]> {
    let (centre, half, spacing) = grid_placement(bounds);
    let first = ((centre.x - half) / spacing).ceil() as i64;
    let last = ((centre.x + half) / spacing).floor() as i64;
    let first_z = ((centre.z - half) / spacing).ceil() as i64;
    let last_z = ((centre.z + half) / spacing).floor() as i64;
    let mut out = Vec::new();
    let mut line = |a: Vec3, b: Vec3| {
        for s in 0..SEGMENTS {
            for k in [s, s + 1] {
                let p = a.lerp(b, k as f32 / SEGMENTS as f32);
                let d = Vec3::new(p.x - centre.x, 0.0, p.z - centre.z).length() / half;
                out.push([p.x, p.y, p.z, fade(d)]);
            }
        }
    };
    for i in first..=last {
        let x = i as f32 * spacing;
        line(
            Vec3::new(x, centre.y, centre.z - half),
            Vec3::new(x, centre.y, centre.z + half),
        );
    }
    for i in first_z..=last_z {
        let z = i as f32 * spacing;
        line(
            Vec3::new(centre.x - half, centre.y, z),
            Vec3::new(centre.x + half, centre.y, z),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_spacing_is_round() {
        assert!((grid_spacing(1.0) - 0.2).abs() < 1e-6);
        assert!((grid_spacing(10.0) - 2.0).abs() < 1e-5);
    }

    #[test]
    fn grid_lies_under_the_mesh_and_fades_out() {
        let bounds = (Vec3::new(-1.0, -0.5, -1.0), Vec3::new(1.0, 0.5, 1.0));
        let v = grid_lines(bounds);
        assert!(!v.is_empty() && v.len().is_multiple_of(2));
        assert!(v.iter().all(|p| p[1] < -0.5));
        assert!(v.iter().any(|p| p[3] > 0.99) && v.iter().any(|p| p[3] < 0.01));
    }
}
