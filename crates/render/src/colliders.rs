//! Colliders (docs/model.md §8) as the renderer draws them: each shape's triangles
//! uploaded once into a vertex buffer (corner and face normal, in the collider's frame)
//! and drawn with one instance that places it at the collider's centre in its colour.

use std::sync::Arc;

use exploder_sim::Collider;
use exploder_sim::collider::ColliderShape;
use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::pipelines::{PipelineDesc, Raster, module, render_pipeline};

/// Specular strength of colliders: a little shine, less than the ball's.
const COLLIDER_SPECULAR: f32 = 0.3;

/// Bytes per collider vertex: corner, face normal.
const VERTEX_BYTES: u64 = 24;

/// Bytes per collider instance: centre (vec4), colour + specular (vec4).
const INSTANCE_BYTES: u64 = 32;

/// One collider to draw: its shape, where its centre is and its colour.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderDraw {
    /// The triangles (uploaded once per shape: the GPU copy is kept while the same
    /// `Arc` is drawn).
    pub shape: Arc<ColliderShape>,
    /// Its centre.
    pub centre: Vec3,
    /// Linear RGB colour.
    pub color: [f32; 3],
}

/// The colliders of a frame at time `t`, coloured by `color(i)` (e.g.
/// [`exploder_sim::scene::ColliderSpec::draw_color`]). Before its start a collider is
/// drawn where it will appear, so that a scene shows what will be thrown from where.
pub fn frame_colliders<'a>(
    t: f32,
    colliders: impl IntoIterator<Item = &'a Collider>,
    color: impl Fn(usize) -> [f32; 3],
) -> Vec<ColliderDraw> {
    colliders
        .into_iter()
        .enumerate()
        .map(|(i, c)| ColliderDraw {
            centre: c.centre(t).unwrap_or(c.position),
            shape: c.shape.clone(),
            color: color(i),
        })
        .collect()
}

/// The colliders' pipeline, the GPU copies of the shapes drawn last and this frame's
/// instances.
/// Corner and face normal per vertex; centre and colour per instance.
pub(crate) const COLLIDER_BUFFERS: [wgpu::VertexBufferLayout<'static>; 2] = [
    wgpu::VertexBufferLayout {
        array_stride: VERTEX_BYTES,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &VERTEX_ATTRIBUTES,
    },
    wgpu::VertexBufferLayout {
        array_stride: INSTANCE_BYTES,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &INSTANCE_ATTRIBUTES,
    },
];
const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4];

#[derive(Debug)]
pub(crate) struct ColliderMeshes {
    pipeline: wgpu::RenderPipeline,
    /// One per collider of the frame, in order: the shape, its vertices and their count.
    meshes: Vec<(Arc<ColliderShape>, wgpu::Buffer, u32)>,
    /// Instance `i` places mesh `i`; `None` when no collider is drawn.
    instances: Option<wgpu::Buffer>,
}

impl ColliderMeshes {
    /// The pipeline for `samples` samples per pixel, with the frame-uniforms-only
    /// `layout`.
    pub(crate) fn new(
        device: &wgpu::Device,
        samples: u32,
        layout: &wgpu::PipelineLayout,
    ) -> ColliderMeshes {
        let module = module(
            device,
            "render_colliders",
            exploder_shaders::render::COLLIDERS,
        );
        // Opaque and two-sided: a camera inside a collider still sees its walls.
        let desc = PipelineDesc {
            label: "exploder colliders",
            layout,
            module: &module,
            vs: "vs_colliders",
            fs: "fs_colliders",
            buffers: &COLLIDER_BUFFERS,
            blend: None,
            raster: Raster::OPAQUE,
        };
        ColliderMeshes {
            pipeline: render_pipeline(device, samples, &desc),
            meshes: Vec::new(),
            instances: None,
        }
    }

    /// Makes `colliders` what the next frames draw: shapes already on the GPU are kept
    /// (matched by `Arc`), others uploaded, those no longer drawn dropped.
    pub(crate) fn set(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        colliders: &[ColliderDraw],
    ) {
        let mut old = std::mem::take(&mut self.meshes);
        for c in colliders {
            let kept = old.iter().position(|m| Arc::ptr_eq(&m.0, &c.shape));
            let mesh = match kept {
                Some(k) => old.swap_remove(k),
                None => upload_shape(device, &c.shape),
            };
            self.meshes.push(mesh);
        }
        let data: Vec<[f32; 8]> = colliders
            .iter()
            .map(|c| {
                let [r, g, b] = c.color;
                let p = c.centre;
                [p.x, p.y, p.z, 0.0, r, g, b, COLLIDER_SPECULAR]
            })
            .collect();
        let bytes = (data.len() as u64) * INSTANCE_BYTES;
        if data.is_empty() {
            self.instances = None;
            return;
        }
        let fits = self.instances.as_ref().is_some_and(|b| b.size() >= bytes);
        if !fits {
            self.instances = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("exploder collider instances"),
                size: bytes,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(buffer) = &self.instances {
            queue.write_buffer(buffer, 0, bytemuck::cast_slice(&data));
        }
    }

    /// Draws every collider set by [`ColliderMeshes::set`] (the frame uniforms bound).
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_with(pass, &self.pipeline);
    }

    /// Draws them with `pipeline` (the shadow pass's, or this one's).
    pub(crate) fn draw_with(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
    ) {
        let Some(instances) = &self.instances else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_vertex_buffer(1, instances.slice(..));
        for (i, (_, vertices, count)) in self.meshes.iter().enumerate() {
            if *count > 0 {
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.draw(0..*count, i as u32..i as u32 + 1);
            }
        }
    }
}

/// The vertex buffer of `shape`: three corners per triangle, each with the face normal.
fn upload_shape(
    device: &wgpu::Device,
    shape: &Arc<ColliderShape>,
) -> (Arc<ColliderShape>, wgpu::Buffer, u32) {
    let data: Vec<[f32; 6]> = shape
        .triangles
        .iter()
        .flat_map(|&[a, b, c]| {
            let n = (b - a).cross(c - a).normalize_or(Vec3::Y);
            [a, b, c].map(|p| [p.x, p.y, p.z, n.x, n.y, n.z])
        })
        .collect();
    // wgpu refuses an empty buffer: a shape without triangles keeps one unused corner.
    let contents: &[u8] = if data.is_empty() {
        &[0; VERTEX_BYTES as usize]
    } else {
        bytemuck::cast_slice(&data)
    };
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("exploder collider vertices"),
        contents,
        usage: wgpu::BufferUsages::VERTEX,
    });
    (shape.clone(), buffer, data.len() as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn collider(start: f32) -> Collider {
        let tri = [[Vec3::ZERO, Vec3::X, Vec3::Y]].to_vec();
        let shape = ColliderShape::from_triangles(tri).expect("one triangle makes a BVH");
        Collider {
            shape: Arc::new(shape),
            position: Vec3::new(1.0, 2.0, 3.0),
            velocity: Vec3::X,
            start,
            k: 2.0,
            duration: 0.1,
            abc: [1.0, 0.0, 0.0],
            expansion: 1.0,
        }
    }

    #[test]
    fn colliders_move_from_their_start_and_wait_where_they_will_appear() {
        let draws = frame_colliders(1.5, &[collider(0.5), collider(2.0)], |i| {
            [i as f32, 0.0, 0.0]
        });
        assert_eq!(draws[0].centre, Vec3::new(2.0, 2.0, 3.0));
        assert_eq!(draws[1].centre, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(draws[1].color, [1.0, 0.0, 0.0]);
    }
}
