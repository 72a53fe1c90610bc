//! The state the view draws: the draw buffers kept in step with the engine's state, and
//! the chunks to draw for a version of it.

use exploder_render::corners::fragment_corners;
use exploder_render::look::LookRef;
use exploder_render::{ChunkBinding, CpuFragments, DrawPath, View, gpu_bindings};

use super::{DrawSource, Gpu, Overlays};

impl Gpu {
    /// Draws the state last synced (of `version`) into the target and its display copy.
    pub(super) fn draw_sharp(&mut self, view: &View, scene: Overlays<'_>, version: u64) {
        let device = self.state.device.clone();
        let queue = self.state.queue.clone();
        let Some((target, display)) = self.target.as_ref() else {
            return;
        };
        self.renderer
            .set_colliders(&device, &queue, scene.colliders);
        self.renderer
            .prepare(&device, &queue, view, scene.spheres, target.aspect());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("exploder viewer frame"),
        });
        match self.renderer.path() {
            DrawPath::StorageBuffers => {
                let chunks = drawn_chunks(&self.cpu, &self.gpu, version);
                self.renderer.encode(&mut encoder, target, chunks);
            }
            DrawPath::VertexBuffers => {
                self.renderer
                    .encode_corners(&mut encoder, target, &self.corners)
            }
        }
        display.copy_from(&mut encoder, target);
        queue.submit([encoder.finish()]);
    }

    /// Makes the draw buffers match `source`; returns a version that changes whenever
    /// what is drawn changes (its top bit says "GPU buffers").
    pub(super) fn sync_source(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: Option<DrawSource<'_>>,
        look: Option<&LookRef>,
    ) -> u64 {
        if self.renderer.path() == DrawPath::VertexBuffers {
            return self.sync_corners(device, queue, source);
        }
        let new_look = self.look.as_ref() != look;
        self.look = look.cloned();
        match source {
            None => {
                self.cpu = None;
                self.gpu = None;
                0
            }
            Some(DrawSource::Cpu {
                fragments,
                key,
                version,
            }) => {
                self.gpu = None;
                // Turning rotation on or off changes the buffers, not only the key.
                let stale = |c: &CpuFragments| c.rotates() != fragments.rotates();
                if new_look || self.cpu.as_ref().is_none_or(|(k, c)| *k != key || stale(c)) {
                    let mut c = CpuFragments::new(device, &self.renderer, fragments);
                    if let Some(look) = look {
                        c.attach_look(device, queue, &self.renderer, &look.0);
                    }
                    self.cpu = Some((key, c));
                    self.uploaded = Some((key, version));
                } else if self.uploaded != Some((key, version))
                    && let Some((_, c)) = &self.cpu
                {
                    c.upload_state(queue, fragments);
                    self.uploaded = Some((key, version));
                }
                (key << 32 ^ version) & !GPU_BIT
            }
            Some(DrawSource::Gpu {
                sim,
                generation,
                version,
            }) => {
                self.cpu = None;
                if new_look || self.gpu.as_ref().is_none_or(|(g, _)| *g != generation) {
                    let mut bindings = gpu_bindings(device, &self.renderer, sim);
                    if let Some(look) = look {
                        self.renderer
                            .attach_look(device, queue, &mut bindings, &look.0);
                    }
                    self.gpu = Some((generation, bindings));
                }
                (generation << 32 ^ version) | GPU_BIT
            }
        }
    }
}

impl Gpu {
    /// [`Gpu::sync_source`] on the vertex-buffer path: the CPU state's corners (what the
    /// CPU engine's `Engine::corners` gives) uploaded when its version changes. A GPU
    /// source draws nothing: no device of this path runs the GPU engine's compute.
    fn sync_corners(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: Option<DrawSource<'_>>,
    ) -> u64 {
        match source {
            Some(DrawSource::Cpu {
                fragments,
                key,
                version,
            }) => {
                if self.uploaded != Some((key, version)) {
                    self.corners
                        .upload(device, queue, &fragment_corners(fragments));
                    self.uploaded = Some((key, version));
                }
                (key << 32 ^ version) & !GPU_BIT
            }
            _ => {
                self.corners.upload(device, queue, &[]);
                self.uploaded = None;
                0
            }
        }
    }
}

/// Marks versions of GPU sources.
const GPU_BIT: u64 = 1 << 63;

/// The chunks to draw for a state of `version` ([`Gpu::sync_source`]'s).
pub(super) fn drawn_chunks<'a>(
    cpu: &'a Option<(u64, CpuFragments)>,
    gpu: &'a Option<(u64, Vec<ChunkBinding>)>,
    version: u64,
) -> &'a [ChunkBinding] {
    match (cpu, gpu) {
        (_, Some((_, b))) if version & GPU_BIT != 0 => b.as_slice(),
        (Some((_, c)), _) => c.bindings(),
        _ => &[],
    }
}
