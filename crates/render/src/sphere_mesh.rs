//! Unit UV spheres, indexed, for instanced markers and the ball: a detailed one for the
//! ball and the scene's bombs, a coarse one for the many small contact markers.

use wgpu::util::DeviceExt;

/// A unit sphere on the device.
#[derive(Debug)]
pub struct SphereMesh {
    /// Unit positions (also the normals), `Float32x3`.
    pub vertices: wgpu::Buffer,
    /// Triangle indices, `Uint16`.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
}

impl SphereMesh {
    /// Uploads a sphere of `slices` × `stacks` segments.
    pub fn new(device: &wgpu::Device, slices: u32, stacks: u32) -> SphereMesh {
        let (verts, idx) = unit_sphere(slices, stacks);
        SphereMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("exploder unit sphere"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("exploder unit sphere indices"),
                contents: bytemuck::cast_slice(&idx),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: idx.len() as u32,
        }
    }
}

/// Vertices (unit positions, which are also the normals) and triangle indices of a
/// sphere of `slices` longitude and `stacks` latitude segments (clamped to 3–200 and 2–200, so indices fit 16 bits).
pub fn unit_sphere(slices: u32, stacks: u32) -> (Vec<[f32; 3]>, Vec<u16>) {
    let (slices, stacks) = (slices.clamp(3, 200), stacks.clamp(2, 200));
    let mut vertices = Vec::with_capacity(((slices + 1) * (stacks + 1)) as usize);
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        let (st, ct) = theta.sin_cos();
        for j in 0..=slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            let (sp, cp) = phi.sin_cos();
            vertices.push([st * cp, ct, st * sp]);
        }
    }
    let mut indices = Vec::with_capacity((slices * stacks * 6) as usize);
    let row = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let a = (i * row + j) as u16;
            let b = (i * row + j + 1) as u16;
            let c = ((i + 1) * row + j) as u16;
            let d = ((i + 1) * row + j + 1) as u16;
            // Counter-clockwise seen from outside.
            indices.extend_from_slice(&[a, b, c, b, d, c]);
        }
    }
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    #[test]
    fn sphere_is_unit_and_closed() {
        let (v, i) = super::unit_sphere(24, 14);
        assert!(
            v.iter()
                .all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-5)
        );
        assert!(i.iter().all(|&k| (k as usize) < v.len()));
        assert_eq!(i.len() % 3, 0);
        // Every non-degenerate triangle winds counter-clockwise seen from outside.
        for t in i.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| glam::Vec3::from_array(v[t[k] as usize]));
            let n = (b - a).cross(c - a);
            if n.length() > 1e-6 {
                assert!(n.dot(a + b + c) > 0.0);
            }
        }
    }
}
