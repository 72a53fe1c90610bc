//! Where fragments are drawn from: storage buffers in the simulation's AoSoA layout,
//! either the GPU simulation's own (bound as they are, [`gpu_bindings`]) or
//! uploads of the CPU state ([`CpuFragments`]).

use exploder_gpu::GpuSimulation;
use exploder_sim::Fragments;
use exploder_sim::fragments::{LANES, RestBlock, SpinBlock, StateBlock};
use wgpu::util::DeviceExt;

use crate::renderer::{ChunkBinding, Renderer};

/// The largest number of blocks one chunk may hold on `device` (storage binding and
/// buffer size limits; the rest buffer is the larger of the two).
pub fn max_blocks_per_chunk(device: &wgpu::Device) -> usize {
    let l = device.limits();
    let bytes = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
    (bytes / std::mem::size_of::<RestBlock>() as u64).max(1) as usize
}

/// CPU fragments uploaded into buffers of the simulation's layout: rest once, state
/// (and, with rotation, spin) on every [`CpuFragments::upload_state`].
#[derive(Debug)]
pub struct CpuFragments {
    chunks: Vec<CpuChunk>,
    bindings: Vec<ChunkBinding>,
}

#[derive(Debug)]
struct CpuChunk {
    first_block: usize,
    blocks: usize,
    state: wgpu::Buffer,
    /// Spin blocks, with rotation on.
    spin: Option<wgpu::Buffer>,
}

impl CpuFragments {
    /// Uploads the rest geometry and the current state of `fragments`, split into
    /// chunks that fit the device's binding limits.
    pub fn new(device: &wgpu::Device, renderer: &Renderer, fragments: &Fragments) -> CpuFragments {
        let per_chunk = max_blocks_per_chunk(device);
        let total_blocks = fragments.rest.len();
        let mut chunks = Vec::new();
        let mut bindings = Vec::new();
        let mut first_block = 0;
        while first_block < total_blocks {
            let blocks = per_chunk.min(total_blocks - first_block);
            let range = first_block..first_block + blocks;
            let rest = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("exploder rest (cpu upload)"),
                contents: bytemuck::cast_slice(&fragments.rest[range.clone()]),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let state = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("exploder state (cpu upload)"),
                contents: bytemuck::cast_slice(&fragments.state[range.clone()]),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            });
            let spin = fragments.rotates().then(|| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("exploder spin (cpu upload)"),
                    contents: bytemuck::cast_slice(&fragments.spin[range]),
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                })
            });
            let count = (fragments.len() - first_block * LANES).min(blocks * LANES) as u32;
            bindings.push(ChunkBinding::with_spin(
                device,
                renderer,
                &rest,
                &state,
                spin.as_ref(),
                count,
            ));
            chunks.push(CpuChunk {
                first_block,
                blocks,
                state,
                spin,
            });
            first_block += blocks;
        }
        CpuFragments { chunks, bindings }
    }

    /// Copies the current state of `fragments` (the same fragments as at creation,
    /// with the same physics: whether they rotate decides the buffers).
    pub fn upload_state(&self, queue: &wgpu::Queue, fragments: &Fragments) {
        for c in &self.chunks {
            let range = c.first_block..c.first_block + c.blocks;
            let blocks: &[StateBlock] = &fragments.state[range.clone()];
            queue.write_buffer(&c.state, 0, bytemuck::cast_slice(blocks));
            if let (Some(buffer), Some(spin)) = (&c.spin, fragments.spin.get(range)) {
                let spin: &[SpinBlock] = spin;
                queue.write_buffer(buffer, 0, bytemuck::cast_slice(spin));
            }
        }
    }

    /// Gives the chunks the source's look (see [`Renderer::attach_look`]).
    pub fn attach_look(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &Renderer,
        look: &exploder_sim::subdivide::Look,
    ) {
        renderer.attach_look(device, queue, &mut self.bindings, look);
    }

    /// Whether the chunks were given a look.
    pub fn has_look(&self) -> bool {
        self.bindings.iter().any(ChunkBinding::has_look)
    }

    /// Whether the upload has spin buffers (the fragments rotate).
    pub fn rotates(&self) -> bool {
        self.chunks.iter().any(|c| c.spin.is_some())
    }

    /// The chunks to pass to [`Renderer::encode`].
    pub fn bindings(&self) -> &[ChunkBinding] {
        &self.bindings
    }
}

/// Bindings of the GPU simulation's own chunk buffers: drawn with no copy.
pub fn gpu_bindings(
    device: &wgpu::Device,
    renderer: &Renderer,
    sim: &GpuSimulation,
) -> Vec<ChunkBinding> {
    sim.chunks()
        .iter()
        .map(|c| {
            let spin = c.spin.as_ref();
            ChunkBinding::with_spin(device, renderer, &c.rest, &c.state, spin, c.fragments)
        })
        .collect()
}
