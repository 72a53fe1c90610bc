//! Thick fragments in the export (`[render] thickness`, `--thickness`): each fragment's
//! triangle becomes the prism the renderer draws (shaders/render/prism.wesl), in the
//! same order: the cap at +thickness/2 along the face normal (corners 0, 1, 2), the
//! cap at −thickness/2 (0, 2, 1), then per edge e (corner e to e + 1) the side quad
//! (e+, (e+1)+, (e+1)−) and (e+, (e+1)−, e−). Normals are flat per face (caps ±n,
//! sides outward), so a DCC tool shades the faces as the renderer does; texture
//! coordinates are the corners' (a side takes those of its edge's corners).

use glam::{Vec2, Vec3};

use super::document::{CornerAttributes, Geometry};

/// Triangles of one prism.
pub const TRIANGLES: usize = 8;

/// The (corner, cap) of each of the prism's 24 vertices; cap +1 along the normal.
const VERTICES: [(usize, f32); 24] = {
    let mut v = [(0, 0.0); 24];
    let caps = [
        (0, 1.0),
        (1, 1.0),
        (2, 1.0),
        (0, -1.0),
        (2, -1.0),
        (1, -1.0),
    ];
    let mut k = 0;
    while k < 6 {
        v[k] = caps[k];
        k += 1;
    }
    let mut e = 0;
    while e < 3 {
        let (a, b) = (e, (e + 1) % 3);
        let side = [
            (a, 1.0),
            (b, 1.0),
            (b, -1.0),
            (a, 1.0),
            (b, -1.0),
            (a, -1.0),
        ];
        let mut j = 0;
        while j < 6 {
            v[6 + 6 * e + j] = side[j];
            j += 1;
        }
        e += 1;
    }
    v
};

/// The renderer's face normal of a triangle: unit `(r1 − r0) × (r2 − r0)`, `(0, 1, 0)`
/// for a degenerate one.
fn face_normal(c: &[Vec3; 3]) -> Vec3 {
    let n = (c[1] - c[0]).cross(c[2] - c[0]);
    let len = n.length();
    if len > 0.0 { n / len } else { Vec3::Y }
}

/// The flat normal of the prism's triangle `t` (0 and 1 the caps, then two per side).
fn triangle_normal(c: &[Vec3; 3], n: Vec3, t: usize) -> Vec3 {
    match t {
        0 => n,
        1 => -n,
        _ => {
            let e = (t - 2) / 2;
            let s = (c[(e + 1) % 3] - c[e]).cross(n);
            let len = s.length();
            if len > 0.0 { s / len } else { n }
        }
    }
}

/// `geometry` (one triangle per fragment) with each fragment drawn as a prism
/// `thickness` thick, centred on its plane; flat normals replace the source's.
pub fn thicken(geometry: Geometry, thickness: f32) -> Geometry {
    let half = 0.5 * thickness;
    let n = geometry.corners.len();
    let mut corners = Vec::with_capacity(n * TRIANGLES);
    let mut normals = Vec::with_capacity(n * TRIANGLES);
    for c in &geometry.corners {
        let normal = face_normal(c);
        for t in 0..TRIANGLES {
            let at = |j: usize| {
                let (corner, cap) = VERTICES[3 * t + j];
                c[corner] + normal * (half * cap)
            };
            corners.push([at(0), at(1), at(2)]);
            normals.push([triangle_normal(c, normal, t); 3]);
        }
    }
    let texcoords = geometry.attributes.texcoords.map(|uvs| {
        uvs.iter()
            .flat_map(|uv| {
                (0..TRIANGLES).map(move |t| {
                    let at = |j: usize| uv[VERTICES[3 * t + j].0];
                    [at(0), at(1), at(2)]
                })
            })
            .collect::<Vec<[Vec2; 3]>>()
    });
    Geometry {
        corners,
        triangles: TRIANGLES,
        attributes: CornerAttributes {
            normals: Some(normals),
            texcoords,
        },
        ..geometry
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prism_has_its_caps_a_thickness_apart_and_outward_sides() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let g = Geometry {
            centroids: vec![Vec3::ZERO],
            corners: vec![tri],
            triangles: 1,
            ..Default::default()
        };
        let p = thicken(g, 0.2);
        assert_eq!((p.corners.len(), p.triangles), (8, 8));
        let normals = p.attributes.normals.expect("flat normals");
        assert!(p.corners[0].iter().all(|v| (v.z - 0.1).abs() < 1e-7));
        assert!(p.corners[1].iter().all(|v| (v.z + 0.1).abs() < 1e-7));
        assert_eq!((normals[0][0], normals[1][0]), (Vec3::Z, -Vec3::Z));
        let centre = (tri[0] + tri[1] + tri[2]) / 3.0;
        for (t, (c, n)) in p.corners.iter().zip(&normals).enumerate().skip(2) {
            let mid = (c[0] + c[1] + c[2]) / 3.0;
            let n = n[0];
            assert!(n.z.abs() < 1e-7 && (n.length() - 1.0).abs() < 1e-6);
            assert!(n.dot(mid - centre) > 0.0, "side {t} points inward");
            // Every side triangle spans both caps.
            let zs: Vec<f32> = c.iter().map(|v| v.z).collect();
            assert!(zs.iter().any(|&z| z > 0.0) && zs.iter().any(|&z| z < 0.0));
        }
    }
}
