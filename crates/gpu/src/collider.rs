//! Colliders of any shape on the device (docs/model.md §8): each collider's BVH uploaded
//! once, its hit flags, contacts record, spawn groups and spawn strengths per chunk, and
//! the per-step sweep uniform ([`ColliderParams`]). The kernels are
//! `shaders/sim/collider_contact_{count,scatter}.wesl`; the walk is
//! `shaders/shared/collider.wesl`.

mod probe;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use exploder_sim::Fragments;
use exploder_sim::collider::Collider;
use exploder_sim::collider_contact::ColliderState;
use exploder_sim::geometry::Shear;

use crate::chunk::FragmentChunk;
use crate::kernels::ColliderKernels;
use crate::layout::{LANES, WORKGROUP};

pub use probe::{ProbeWalk, probe_collider_walk};

/// Bytes of a contacts record's header (the 64-bit count of BVH nodes visited).
pub const CONTACTS_HEADER_BYTES: u64 = 8;
/// Bytes of one `BlockContacts` (σ of 8 lanes, the mask).
pub const BLOCK_CONTACTS_BYTES: u64 = 36;

/// One collider's sweep of one step and its spawn law. Keep in sync with `struct
/// ColliderParams` in shaders/shared/collider_contact.wesl (one slot per step and
/// collider, bound at a dynamic offset).
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct ColliderParams {
    /// `X(t)` (xyz).
    pub origin: [f32; 4],
    /// `Shear::inv` (xyz).
    pub inv: [f32; 4],
    /// `Shear::s` (xyz).
    pub shear: [f32; 4],
    /// `Shear::axes` (xyz).
    pub axes: [u32; 4],
    /// `v` (xyz).
    pub velocity: [f32; 4],
    /// `v / |v|` (xyz).
    pub vhat: [f32; 4],
    /// `h`.
    pub h: f32,
    /// `t + h`: the spawned bombs' start.
    pub t1: f32,
    /// `|v|`.
    pub speed: f32,
    /// `k`.
    pub k: f32,
    /// `ε_c`.
    pub duration: f32,
    /// `a_0`.
    pub a0: f32,
    /// `b_0`.
    pub b0: f32,
    /// `c_0`.
    pub c0: f32,
    /// `p_0`.
    pub p0: f32,
    /// Padding to 16 bytes.
    pub pad: [f32; 3],
}

const _: () = assert!(size_of::<ColliderParams>() == 144);

impl ColliderParams {
    /// The parameters of `collider` over the step from `t0` to `t1` (step `h`), or `None`
    /// when it sweeps nothing then ([`Collider::sweep`]); `|v|` and `v̂` as
    /// `SpawnLaw::strength` computes them.
    pub fn of_step(collider: &Collider, t0: f32, t1: f32, h: f32) -> Option<ColliderParams> {
        let sweep = collider.sweep(t0, t1)?;
        let Shear { axes, s, inv } = sweep.shear;
        let v = collider.velocity;
        let speed = v.length();
        let vhat = if speed == 0.0 { v } else { v / speed };
        let four = |a: glam::Vec3| [a.x, a.y, a.z, 0.0];
        let [a0, b0, c0] = collider.abc;
        Some(ColliderParams {
            origin: four(sweep.from),
            inv: [inv[0], inv[1], inv[2], 0.0],
            shear: [s[0], s[1], s[2], 0.0],
            axes: [axes[0] as u32, axes[1] as u32, axes[2] as u32, 0],
            velocity: four(v),
            vhat: four(vhat),
            h,
            t1,
            speed,
            k: collider.k,
            duration: collider.duration,
            a0,
            b0,
            c0,
            p0: collider.expansion,
            pad: [0.0; 3],
        })
    }
}

/// `SpawnLaw::strength` of `collider` for every fragment lane from its rest normal
/// (padding lanes 0), for the paper kernels: GPU `pow` is not correctly rounded.
pub fn collider_strengths(frags: &Fragments, collider: &Collider) -> Vec<f32> {
    let law = collider.spawn_law();
    let mut out = vec![0.0f32; frags.rest.len() * LANES as usize];
    for (i, slot) in out.iter_mut().enumerate().take(frags.len()) {
        *slot = law.strength(frags.rest_normal(i)).unwrap_or(0.0);
    }
    out
}

/// One collider's buffers of one chunk and the bind groups of its three dispatches.
#[derive(Debug)]
pub(crate) struct ColliderChunk {
    /// One u32 per block: bit `lane` once the collider has hit that fragment.
    pub hit: wgpu::Buffer,
    /// The contacts record: nodes visited (two u32), then one `BlockContacts` per block.
    pub contacts: wgpu::Buffer,
    pub count: wgpu::BindGroup,
    pub scan: wgpu::BindGroup,
    pub scatter: wgpu::BindGroup,
}

/// One collider on the device.
#[derive(Debug)]
pub(crate) struct DeviceCollider {
    pub collider: Collider,
    /// Per fragment chunk, in order.
    pub chunks: Vec<ColliderChunk>,
}

/// What every collider's bind groups share.
pub(crate) struct ColliderShared<'a> {
    pub kernels: &'a ColliderKernels,
    pub scan_layout: &'a crate::bindings::Layout,
    pub bombs: &'a wgpu::Buffer,
    pub control: &'a wgpu::Buffer,
    /// The [`ColliderParams`] slots.
    pub params: &'a wgpu::Buffer,
}

/// A collider's BVH on the device and the strengths of its spawns (paper mode).
struct Uploaded<'a> {
    nodes: wgpu::Buffer,
    triangles: wgpu::Buffer,
    strengths: &'a [f32],
    rotates: bool,
}

fn init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage,
    })
}

impl DeviceCollider {
    /// Uploads `state`'s BVH and hit flags over `chunks` of `frags` and binds them.
    pub fn new(
        device: &wgpu::Device,
        shared: &ColliderShared<'_>,
        frags: &Fragments,
        chunks: &[FragmentChunk],
        state: &ColliderState,
    ) -> DeviceCollider {
        let bvh = &state.collider.shape.bvh;
        let storage = wgpu::BufferUsages::STORAGE;
        let rotates = frags.rotates();
        let strengths = if rotates {
            Vec::new()
        } else {
            collider_strengths(frags, &state.collider)
        };
        let up = Uploaded {
            nodes: init(
                device,
                "bvh nodes",
                bytemuck::cast_slice(&bvh.nodes),
                storage,
            ),
            triangles: init(
                device,
                "bvh triangles",
                bytemuck::cast_slice(&bvh.triangles),
                storage,
            ),
            strengths: &strengths,
            rotates,
        };
        DeviceCollider {
            collider: state.collider.clone(),
            chunks: chunks
                .iter()
                .map(|c| ColliderChunk::new(device, shared, &up, c, &state.hit))
                .collect(),
        }
    }
}

impl ColliderChunk {
    /// The buffers and bind groups of collider `up` over chunk `c`, its hit flags from
    /// the collider's `hit` (all chunks).
    fn new(
        device: &wgpu::Device,
        shared: &ColliderShared<'_>,
        up: &Uploaded<'_>,
        c: &FragmentChunk,
        hit: &[u8],
    ) -> ColliderChunk {
        let storage = wgpu::BufferUsages::STORAGE;
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let lanes = LANES as usize;
        let (first, blocks) = (c.first_fragment as usize / lanes, c.blocks as usize);
        let words: Vec<u32> = hit[first..first + blocks]
            .iter()
            .map(|&h| u32::from(h))
            .collect();
        let hit = init(
            device,
            "collider hit",
            bytemuck::cast_slice(&words),
            storage | copy,
        );
        let contacts = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("collider contacts"),
            size: CONTACTS_HEADER_BYTES + BLOCK_CONTACTS_BYTES * blocks as u64,
            usage: storage | copy,
            mapped_at_creation: false,
        });
        let groups = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("collider groups"),
            size: u64::from(c.blocks.div_ceil(WORKGROUP).max(1)) * 4,
            usage: storage,
            mapped_at_creation: false,
        });
        // Without a strength per lane (rotation) the binding must still exist.
        let lane0 = c.first_fragment as usize;
        let slice = up
            .strengths
            .get(lane0..lane0 + blocks * lanes)
            .map_or_else(|| vec![0.0; 4], <[f32]>::to_vec);
        let strength = init(
            device,
            "collider strength",
            bytemuck::cast_slice(&slice),
            storage,
        );
        let last = match (&c.spin, up.rotates) {
            (Some(spin), true) => ("spin", spin),
            _ => ("collider_strength", &strength),
        };
        let common = [
            ("rest", &c.rest),
            ("state", &c.state),
            ("collider_hit", &hit),
            ("contacts", &contacts),
            ("collider_groups", &groups),
            ("collider", shared.params),
            ("collider_chunk", &c.info),
            last,
        ];
        let k = shared.kernels;
        let mut count = common.to_vec();
        count.extend([("bvh_nodes", &up.nodes), ("bvh_triangles", &up.triangles)]);
        let mut scatter = common.to_vec();
        scatter.push(("collider_bombs", shared.bombs));
        let scan = [
            ("groups", &groups),
            ("control", shared.control),
            ("chunk", &c.info),
        ];
        ColliderChunk {
            count: k.count_layout.bind(device, &count),
            scatter: k.scatter_layout.bind(device, &scatter),
            scan: shared.scan_layout.bind(device, &scan),
            hit,
            contacts,
        }
    }
}
