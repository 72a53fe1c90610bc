//! [`ChunkBinding`]: one chunk of fragments' buffers bound for drawing.

use crate::look::ChunkLook;
use crate::renderer::Renderer;

/// One chunk of fragments bound for drawing: its rest and state (and, for rigid
/// fragments, spin) buffers hold blocks of [`LANES`](exploder_sim::fragments::LANES)
/// fragments, starting with the chunk's first fragment.
#[derive(Debug)]
pub struct ChunkBinding {
    bind_group: wgpu::BindGroup,
    fragments: u32,
    /// Drawn rotated by its spin blocks.
    pub(crate) spin: bool,
    /// The source's look, given by [`Renderer::attach_look`].
    pub(crate) look: Option<ChunkLook>,
}

impl ChunkBinding {
    /// Binds `rest` (whole [`RestBlock`](exploder_sim::fragments::RestBlock)s) and `state`
    /// (whole [`StateBlock`](exploder_sim::fragments::StateBlock)s) holding
    /// `fragments` fragments. Both buffers need `STORAGE` usage; they are read only.
    pub fn new(
        device: &wgpu::Device,
        renderer: &Renderer,
        rest: &wgpu::Buffer,
        state: &wgpu::Buffer,
        fragments: u32,
    ) -> ChunkBinding {
        ChunkBinding::with_spin(device, renderer, rest, state, None, fragments)
    }

    /// Like [`ChunkBinding::new`], and with `spin` (whole
    /// [`SpinBlock`](exploder_sim::fragments::SpinBlock)s, rotation on) the fragments
    /// are drawn rotated about their centroids and lit by their rotated normals.
    pub fn with_spin(
        device: &wgpu::Device,
        renderer: &Renderer,
        rest: &wgpu::Buffer,
        state: &wgpu::Buffer,
        spin: Option<&wgpu::Buffer>,
        fragments: u32,
    ) -> ChunkBinding {
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: rest.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: state.as_entire_binding(),
            },
        ];
        if let Some(spin) = spin {
            entries.push(wgpu::BindGroupEntry {
                binding: 2,
                resource: spin.as_entire_binding(),
            });
        }
        // A renderer of the vertex-buffer path has no chunk layout: one made here fails
        // wgpu's validation on such a device, which reports it like any other.
        let own;
        let layout = match renderer.chunk_layout(spin.is_some()) {
            Some(layout) => layout,
            None => {
                own = crate::pipelines::chunk_layout(device, spin.is_some());
                &own
            }
        };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("exploder fragment chunk"),
            layout,
            entries: &entries,
        });
        ChunkBinding {
            bind_group,
            fragments,
            spin: spin.is_some(),
            look: None,
        }
    }

    pub(crate) fn set_look(&mut self, look: ChunkLook) {
        self.look = Some(look);
    }

    /// Whether the chunk is drawn with the source's look.
    pub fn has_look(&self) -> bool {
        self.look.is_some()
    }

    /// Whether the chunk is drawn rotated by spin blocks.
    pub fn rotates(&self) -> bool {
        self.spin
    }

    /// Fragments in the chunk.
    pub fn fragments(&self) -> u32 {
        self.fragments
    }

    pub(crate) fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }
}
