//! Fragment chunks: runs of whole blocks small enough for one storage binding.

use wgpu::util::DeviceExt;

use exploder_sim::fragments::{BodyBlock, Fragments, RestBlock, SpinBlock, StateBlock};

use crate::bindings::Layout;
use crate::kernels::Kernels;
use crate::layout::{ChunkInfo, LANES, REST_BLOCK_BYTES, STATE_BLOCK_BYTES, WORKGROUP};

mod rigid;

pub(crate) use rigid::RigidShared;
use rigid::{RigidBinds, tail};

/// One run of whole fragment blocks with its own buffers, in the CPU's AoSoA layout:
/// fragment `first_fragment + i` is block `i / 8`, lane `i % 8` of `rest` and `state`.
/// The renderer draws straight from these buffers.
#[derive(Debug)]
pub struct FragmentChunk {
    /// `RestBlock`s (9 rows × 8 lanes of f32); never written after upload.
    pub rest: wgpu::Buffer,
    /// `StateBlock`s (x rows, then u rows; 3 × 8 f32 each).
    pub state: wgpu::Buffer,
    /// `SpinBlock`s (q rows x, y, z, w, then ℓ rows; 7 × 8 f32 each) with rotation
    /// on (docs/model.md §5.3), `None` otherwise. The renderer rotates the fragments by it.
    pub spin: Option<wgpu::Buffer>,
    /// `BodyBlock`s (`s`, then the six `J⁻¹` rows; 7 × 8 f32 each) with rotation or
    /// mass ∝ area (docs/model.md §5.2–5.3), `None` otherwise; never written after upload.
    pub body: Option<wgpu::Buffer>,
    /// One u32 per block: bit `lane` is set once that fragment has been hit by the ball
    /// (padding lanes are set).
    pub hit: wgpu::Buffer,
    /// Global index of the chunk's first fragment (a multiple of 8).
    pub first_fragment: u32,
    /// Real fragments in the chunk (padding lanes of the last block not counted).
    pub fragments: u32,
    /// Blocks in the chunk (padding included).
    pub blocks: u32,
    /// [`ChunkInfo`] (uniform), also bound by kernels made later (`rk4_step_culled`,
    /// `rigid_step_culled`).
    pub(crate) info: wgpu::Buffer,
    // The bind groups keep the chunk's other buffers (masks, groups, strength) alive.
    pub(crate) rk4_bind: wgpu::BindGroup,
    /// `rk4_window` over the host's plans, and over the plan that `window_plan` writes
    /// on the GPU; `None` when the device's uniform bindings cannot hold a plan.
    pub(crate) steps_bind: Option<(wgpu::BindGroup, wgpu::BindGroup)>,
    pub(crate) contact_bind: wgpu::BindGroup,
    pub(crate) scan_bind: wgpu::BindGroup,
    /// The rigid kernels' bind groups, with any §5 extension on.
    pub(crate) rigid: Option<RigidBinds>,
}

/// Splits `total_blocks` into runs of at most `max_blocks` blocks: `(first_block, blocks)`.
pub fn plan_chunks(total_blocks: u64, max_blocks: u64) -> Vec<(u64, u64)> {
    let max_blocks = max_blocks.max(1);
    (0..total_blocks.div_ceil(max_blocks))
        .map(|c| {
            let first = c * max_blocks;
            (first, max_blocks.min(total_blocks - first))
        })
        .collect()
}

/// The most blocks one chunk may hold on a device whose storage bindings and buffers
/// are at most `max_binding` bytes (the rest buffer is the largest).
pub fn max_blocks_per_chunk(max_binding: u64) -> u64 {
    max_binding / REST_BLOCK_BYTES
}

/// Workgroup counts `(x, y)` covering `groups` workgroups with at most `max_dim` per
/// dimension; the kernels linearise `wid.y * nwg.x + wid.x` and drop the surplus.
pub fn dispatch_dims(groups: u32, max_dim: u32) -> (u32, u32) {
    let max_dim = max_dim.max(1);
    if groups <= max_dim {
        (groups, 1)
    } else {
        (max_dim, groups.div_ceil(max_dim))
    }
}

/// What a chunk's bind groups share with the other chunks.
pub(crate) struct Shared<'a> {
    pub kernels: &'a Kernels,
    pub bombs: &'a wgpu::Buffer,
    pub control: &'a wgpu::Buffer,
    pub params: &'a wgpu::Buffer,
    /// `StepPlan` slots of `rk4_window` (bound at dynamic offsets).
    pub plans: &'a wgpu::Buffer,
    /// The one `StepPlan` that `window_plan` writes (storage there, uniform here).
    pub gpu_plan: &'a wgpu::Buffer,
    /// Whether `rk4_window` may run (bind groups for the plans are made).
    pub fused: bool,
    pub ball: &'a wgpu::Buffer,
    /// `spawn_strengths` of all fragments; empty without a ball.
    pub strengths: &'a [f32],
    /// The rigid kernels and their shared buffers, with any §5 extension on.
    pub rigid: Option<RigidShared<'a>>,
}

/// One chunk's blocks, as the CPU holds them.
pub(crate) struct ChunkData<'a> {
    pub rest: &'a [RestBlock],
    pub state: &'a [StateBlock],
    pub hit: &'a [u8],
    /// With rotation.
    pub spin: Option<&'a [SpinBlock]>,
    /// With rotation or mass ∝ area.
    pub body: Option<&'a [BodyBlock]>,
}

/// Uploads `frags` as the chunks `spans` (`(first_block, blocks)`, as [`plan_chunks`]
/// makes them), in order.
pub(crate) fn upload_chunks(
    device: &wgpu::Device,
    shared: &Shared<'_>,
    frags: &Fragments,
    spans: &[(u64, u64)],
) -> Vec<FragmentChunk> {
    let lanes = LANES as usize;
    spans
        .iter()
        .map(|&(first, blocks)| {
            let (first, blocks) = (first as usize, blocks as usize);
            let range = first..first + blocks;
            let first_fragment = first * lanes;
            let real = frags
                .len()
                .saturating_sub(first_fragment)
                .min(blocks * lanes);
            let data = ChunkData {
                rest: &frags.rest[range.clone()],
                state: &frags.state[range.clone()],
                hit: &frags.hit[range.clone()],
                spin: frags.spin.get(range.clone()),
                body: frags.body.get(range),
            };
            FragmentChunk::new(device, shared, &data, first_fragment as u32, real as u32)
        })
        .collect()
}

/// A chunk's own buffers besides those the renderer reads, before they are bound.
struct ChunkBuffers {
    rest: wgpu::Buffer,
    state: wgpu::Buffer,
    hit: wgpu::Buffer,
    /// Per block: which lanes touch the ball (contact count pass).
    masks: wgpu::Buffer,
    /// Per contact workgroup: its spawn count, then its offset (spawn scan).
    groups: wgpu::Buffer,
    /// [`ChunkInfo`].
    info: wgpu::Buffer,
    /// The chunk's slice of [`Shared::strengths`].
    strength: wgpu::Buffer,
}

impl ChunkBuffers {
    fn new(
        device: &wgpu::Device,
        shared: &Shared<'_>,
        rest: &[RestBlock],
        state: &[StateBlock],
        hit: &[u8],
        first_fragment: u32,
    ) -> Self {
        let blocks = rest.len() as u32;
        let groups = blocks.div_ceil(WORKGROUP);
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        // VERTEX too: the renderer may read fragments as vertex data.
        let drawable = storage | wgpu::BufferUsages::VERTEX;
        let label = format!("fragments {first_fragment}..");
        let rest_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("rest {label}")),
            contents: bytemuck::cast_slice(rest),
            usage: drawable,
        });
        let state_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("state {label}")),
            contents: bytemuck::cast_slice(state),
            usage: drawable,
        });
        let hit_words: Vec<u32> = hit.iter().map(|&h| u32::from(h)).collect();
        let hit_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("hit {label}")),
            contents: bytemuck::cast_slice(&hit_words),
            usage: drawable,
        });
        let masks = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&format!("contact masks {label}")),
            size: u64::from(blocks) * 4,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let groups_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&format!("contact groups {label}")),
            size: u64::from(groups) * 4,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let info = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("chunk info {label}")),
            contents: bytemuck::bytes_of(&ChunkInfo {
                blocks,
                groups,
                pad: [0; 2],
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let lanes = LANES as usize;
        let first = first_fragment as usize;
        let strengths: Vec<f32> = match shared.strengths.get(first..first + blocks as usize * lanes)
        {
            Some(s) => s.to_vec(),
            // No ball: the contact kernels never run, but the binding must exist.
            None => vec![0.0; 4],
        };
        let strength = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("spawn strength {label}")),
            contents: bytemuck::cast_slice(&strengths),
            usage: wgpu::BufferUsages::STORAGE,
        });
        ChunkBuffers {
            rest: rest_buf,
            state: state_buf,
            hit: hit_buf,
            masks,
            groups: groups_buf,
            info,
            strength,
        }
    }
}

/// The paper kernels' bind groups of one chunk.
struct PaperBinds {
    rk4: wgpu::BindGroup,
    steps: Option<(wgpu::BindGroup, wgpu::BindGroup)>,
    contact: wgpu::BindGroup,
    scan: wgpu::BindGroup,
}

impl ChunkBuffers {
    /// Binds the chunk to the paper kernels.
    fn bind_paper(&self, device: &wgpu::Device, shared: &Shared<'_>) -> PaperBinds {
        let k = shared.kernels;
        let (_, _, chunk) = self.own();
        let rk4 = k.rk4_layout.bind(device, &self.step(shared));
        // `rk4_window` reads the blocks a vec4 at a time.
        let steps_on = |plans| {
            let quads = ("rest_quads", &self.rest);
            let named = [quads, ("state_quads", &self.state), chunk, ("plan", plans)];
            k.window.layout.bind(device, &named)
        };
        let steps = shared
            .fused
            .then(|| (steps_on(shared.plans), steps_on(shared.gpu_plan)));
        let strength = ("strength", &self.strength);
        let contact = k
            .contact_layout
            .bind(device, &self.contact(shared, strength));
        let groups = ("groups", &self.groups);
        let scan = k
            .scan_layout
            .bind(device, &[groups, ("control", shared.control), chunk]);
        PaperBinds {
            rk4,
            steps,
            contact,
            scan,
        }
    }

    /// What every kernel binds of the chunk: rest, state, chunk info.
    fn own(&self) -> (Named<'_>, Named<'_>, Named<'_>) {
        (
            ("rest", &self.rest),
            ("state", &self.state),
            ("chunk", &self.info),
        )
    }

    /// What `rk4_step` and `rigid_step` bind (before the rigid tail): the chunk's
    /// buffers, the bombs, their count and the step parameters.
    fn step<'a>(&'a self, shared: &Shared<'a>) -> [Named<'a>; 6] {
        let (rest, state, chunk) = self.own();
        [
            rest,
            state,
            ("bombs", shared.bombs),
            ("control", shared.control),
            ("step", shared.params),
            chunk,
        ]
    }

    /// The contact kernels' buffers: the chunk's, the shared bombs, step parameters and
    /// ball, then `last` (the spawn strengths, or with rotation the spin blocks).
    fn contact<'a>(&'a self, shared: &Shared<'a>, last: Named<'a>) -> [Named<'a>; 10] {
        let (rest, state, chunk) = self.own();
        [
            rest,
            state,
            ("hit", &self.hit),
            ("bombs", shared.bombs),
            ("masks", &self.masks),
            ("groups", &self.groups),
            ("step", shared.params),
            chunk,
            ("ball", shared.ball),
            last,
        ]
    }
}

/// A buffer given by the WGSL name it binds to ([`crate::bindings::Layout::bind`]).
pub(crate) type Named<'a> = (&'static str, &'a wgpu::Buffer);

/// The culled step's bind group of `chunk` (issue 12) under `layout`: `rk4_step`'s
/// buffers less the bomb count, the reach grid's `lists`, `starts` and `entries`
/// (`grid`), then with §5 extensions (`rigid_step_culled`) the rigid tail.
pub(crate) fn culled_bind<'a>(
    device: &wgpu::Device,
    layout: &Layout,
    chunk: &'a FragmentChunk,
    rigid: Option<&RigidShared<'a>>,
    bombs: &'a wgpu::Buffer,
    params: &'a wgpu::Buffer,
    grid: [Named<'a>; 3],
) -> wgpu::BindGroup {
    let mut named = vec![
        ("rest", &chunk.rest),
        ("state", &chunk.state),
        ("bombs", bombs),
        ("step", params),
        ("chunk", &chunk.info),
    ];
    named.extend(grid);
    if let Some(r) = rigid {
        named.extend(tail(
            chunk.spin.as_ref(),
            chunk.body.as_ref(),
            r,
            r.physics_step,
        ));
    }
    layout.bind(device, &named)
}

impl FragmentChunk {
    /// Uploads the blocks `data` (global first fragment `first_fragment`, `fragments`
    /// of them real) and binds them to the kernels.
    pub(crate) fn new(
        device: &wgpu::Device,
        shared: &Shared<'_>,
        data: &ChunkData<'_>,
        first_fragment: u32,
        fragments: u32,
    ) -> Self {
        let blocks = data.rest.len() as u32;
        let b = ChunkBuffers::new(
            device,
            shared,
            data.rest,
            data.state,
            data.hit,
            first_fragment,
        );
        let label = format!("fragments {first_fragment}..");
        let (spin, body) = rigid::upload(device, &label, data.spin, data.body);
        let rigid = shared
            .rigid
            .as_ref()
            .map(|r| b.bind_rigid(device, shared, r, spin.as_ref(), body.as_ref()));
        let paper = b.bind_paper(device, shared);
        Self {
            rest: b.rest,
            state: b.state,
            spin,
            body,
            hit: b.hit,
            first_fragment,
            fragments,
            blocks,
            info: b.info,
            rk4_bind: paper.rk4,
            steps_bind: paper.steps,
            contact_bind: paper.contact,
            scan_bind: paper.scan,
            rigid,
        }
    }

    /// Bytes of the chunk's state buffer.
    pub fn state_bytes(&self) -> u64 {
        u64::from(self.blocks) * STATE_BLOCK_BYTES
    }

    /// Workgroups of `rk4_step` (one thread per fragment lane).
    pub(crate) fn rk4_groups(&self) -> u32 {
        (self.blocks * LANES).div_ceil(WORKGROUP)
    }

    /// Workgroups of `rk4_window`: one thread per four fragment lanes, or per lane.
    pub(crate) fn window_groups(&self, four_lanes: bool) -> u32 {
        let threads = if four_lanes {
            self.blocks * 2
        } else {
            self.blocks * LANES
        };
        threads.div_ceil(WORKGROUP)
    }

    /// Workgroups of the contact kernels (one thread per block).
    pub(crate) fn contact_groups(&self) -> u32 {
        self.blocks.div_ceil(WORKGROUP)
    }
}
