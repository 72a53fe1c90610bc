//! The vertex-buffer draw path ([`DrawPath::VertexBuffers`]): for adapters whose vertex
//! stage cannot read storage buffers (WebGL2, GL before 4.3), fragments are drawn from a
//! vertex buffer of their current corners computed on the CPU ([`CornerBuffer`]), with
//! its own small pipeline (shaders/render/corners.wesl) and the same frame uniforms.
//! Dropped on this path: shadows, the source's look (textures), prisms and motion blur
//! (each reads storage buffers or runs compute).

use exploder_shaders::render;
use exploder_sim::Fragments;
use glam::Vec3;

use crate::pipelines::{PipelineDesc, Raster, module, render_pipeline};

/// Storage buffers the vertex stage reads at most: a rigid chunk's three and the look's
/// two corner attribute buffers.
pub const VERTEX_STORAGE_BUFFERS: u32 = 5;

/// Why `device` (on `adapter`) cannot run the storage-buffer draw path, if it cannot:
/// fragments are pulled from storage buffers in the vertex stage, which WebGL 2 (and GL
/// before 4.3) lack; such a device draws on [`DrawPath::VertexBuffers`] instead
/// ([`DrawPath::for_device`]). Checked before the pipelines are built, since a failed
/// build is only reported asynchronously in a browser.
pub fn unsupported(adapter: &wgpu::Adapter, device: &wgpu::Device) -> Option<String> {
    let vertex_storage = adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::VERTEX_STORAGE);
    let buffers = device.limits().max_storage_buffers_per_shader_stage;
    if !vertex_storage || buffers < VERTEX_STORAGE_BUFFERS {
        let info = adapter.get_info();
        Some(format!(
            "{} ({:?}) cannot read storage buffers in vertex shaders ({buffers} per stage, {VERTEX_STORAGE_BUFFERS} needed): the storage-buffer draw path needs WebGPU, Vulkan, Metal, DX12 or GL 4.3",
            info.name, info.backend
        ))
    } else {
        None
    }
}

/// How fragments reach the vertex stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrawPath {
    /// Pulled from the simulation's storage buffers (the main path: every feature).
    StorageBuffers,
    /// From a vertex buffer of corners computed on the CPU ([`CornerBuffer`]).
    VertexBuffers,
}

impl DrawPath {
    /// The storage-buffer path where the device can run it ([`unsupported`] says
    /// nothing), else the vertex-buffer path.
    pub fn for_device(adapter: &wgpu::Adapter, device: &wgpu::Device) -> DrawPath {
        match unsupported(adapter, device) {
            None => DrawPath::StorageBuffers,
            Some(_) => DrawPath::VertexBuffers,
        }
    }

    /// What the path leaves out, for a status line; `None` on the main path.
    pub fn limitations(self) -> Option<&'static str> {
        match self {
            DrawPath::StorageBuffers => None,
            DrawPath::VertexBuffers => Some(
                "vertex-buffer draw path (no storage buffers in the vertex stage): no shadows, textures, prisms or motion blur",
            ),
        }
    }
}

/// Floats per vertex: position (3), face normal and area (4), centroid (3).
const VERTEX_FLOATS: usize = 10;

/// Bytes per vertex of a [`CornerBuffer`].
pub const CORNER_VERTEX_BYTES: u64 = (VERTEX_FLOATS * 4) as u64;

/// Position, face normal + area, centroid per vertex; every attribute is plain `f32`
/// (`Float32x3` / `Float32x4`), which WebGL2 takes, and the stride is under its 255.
pub(crate) const CORNER_BUFFERS: [wgpu::VertexBufferLayout<'static>; 1] =
    [wgpu::VertexBufferLayout {
        array_stride: CORNER_VERTEX_BYTES,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &CORNER_ATTRIBUTES,
    }];
const CORNER_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Float32x3];

/// The vertices of fragments whose corners are `corners` (9 floats per fragment, as
/// `exploder_engine::Engine::corners` gives them): each corner with its fragment's unit
/// face normal (`(0, 1, 0)` when degenerate, as the main path's), area and centroid.
/// A trailing partial fragment is left out.
pub fn corner_vertices(corners: &[f32]) -> Vec<f32> {
    let mut out = Vec::with_capacity(corners.len() / 9 * 3 * VERTEX_FLOATS);
    for f in corners.chunks_exact(9) {
        let p = [0, 3, 6].map(|j| Vec3::new(f[j], f[j + 1], f[j + 2]));
        let c = (p[1] - p[0]).cross(p[2] - p[0]);
        let len = c.length();
        let normal = if len > 0.0 { c / len } else { Vec3::Y };
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        for q in p {
            out.extend_from_slice(&q.to_array());
            out.extend_from_slice(&normal.to_array());
            out.push(0.5 * len);
            out.extend_from_slice(&centroid.to_array());
        }
    }
    out
}

/// The corners of `fragments` as they are now, 9 floats per fragment in
/// `Fragments::vertices` order: what `exploder_engine::Engine::corners` gives for the
/// CPU engine.
pub fn fragment_corners(fragments: &Fragments) -> Vec<f32> {
    (0..fragments.len())
        .flat_map(|i| fragments.vertices(i))
        .flat_map(|v| v.to_array())
        .collect()
}

/// Fragments' current corners in vertex buffers, split so that no buffer passes the
/// device's `max_buffer_size`; rewritten in place while the fragment count stays.
#[derive(Debug, Default)]
pub struct CornerBuffer {
    /// Each buffer with the fragments it holds.
    chunks: Vec<(wgpu::Buffer, u32)>,
    fragments: usize,
}

impl CornerBuffer {
    /// An empty buffer (draws nothing).
    pub fn new() -> CornerBuffer {
        CornerBuffer::default()
    }

    /// Makes the buffers hold `corners` (9 floats per fragment); new buffers only when
    /// the fragment count changed.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, corners: &[f32]) {
        let fragments = corners.len() / 9;
        let per_fragment = 3 * CORNER_VERTEX_BYTES;
        let per_chunk = (device.limits().max_buffer_size / per_fragment).max(1) as usize;
        if fragments != self.fragments {
            self.chunks = (0..fragments)
                .step_by(per_chunk)
                .map(|first| {
                    let n = per_chunk.min(fragments - first);
                    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("exploder fragment corners"),
                        size: n as u64 * per_fragment,
                        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    });
                    (buffer, n as u32)
                })
                .collect();
            self.fragments = fragments;
        }
        for (i, (buffer, _)) in self.chunks.iter().enumerate() {
            let first = i * per_chunk * 9;
            let n = per_chunk.min(fragments - i * per_chunk);
            let vertices = corner_vertices(&corners[first..first + n * 9]);
            queue.write_buffer(buffer, 0, bytemuck::cast_slice(&vertices));
        }
    }

    /// Fragments held.
    pub fn fragments(&self) -> usize {
        self.fragments
    }

    /// Vertex buffers they are split into.
    pub fn buffers(&self) -> usize {
        self.chunks.len()
    }

    /// Draws every fragment with `pipeline` (the pass's group 0 already bound).
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
        if self.chunks.is_empty() {
            return;
        }
        pass.set_pipeline(pipeline);
        for (buffer, n) in &self.chunks {
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..n * 3, 0..1);
        }
    }
}

/// The pipeline of the vertex-buffer path: opaque, two-sided, on the frame-only layout.
pub(crate) fn corners_pipeline(
    device: &wgpu::Device,
    samples: u32,
    layout: &wgpu::PipelineLayout,
) -> wgpu::RenderPipeline {
    let module = module(device, "render_corners", render::CORNERS);
    let desc = PipelineDesc {
        label: "exploder fragment corners",
        layout,
        module: &module,
        vs: "vs_corners",
        fs: "fs_corners",
        buffers: &CORNER_BUFFERS,
        blend: None,
        raster: Raster::OPAQUE,
    };
    render_pipeline(device, samples, &desc)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn each_corner_carries_its_fragments_normal_area_and_centroid() {
        // A right triangle of legs 2 and 3 in the xz plane, wound toward −y, then a
        // degenerate one.
        let corners = [
            0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 3.0, //
            1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, //
            5.0, // a partial fragment: left out
        ];
        let v = corner_vertices(&corners);
        assert_eq!(v.len(), 2 * 3 * VERTEX_FLOATS);
        let c = 2.0 / 3.0;
        assert_eq!(
            &v[..VERTEX_FLOATS],
            &[0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 3.0, c, 0.0, 1.0]
        );
        assert_eq!(&v[VERTEX_FLOATS..VERTEX_FLOATS + 3], &[2.0, 0.0, 0.0]);
        assert_eq!(
            &v[2 * VERTEX_FLOATS + 3..3 * VERTEX_FLOATS],
            &v[3..VERTEX_FLOATS]
        );
        let degenerate = &v[3 * VERTEX_FLOATS..4 * VERTEX_FLOATS];
        assert_eq!(
            degenerate,
            &[1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0]
        );
    }
}
