//! A chunk's buffers and bind groups for the rigid extensions (docs/model.md §5): the spin
//! blocks (with rotation), the body blocks (with rotation or mass ∝ area) and the bind
//! groups of `rigid_step`, `rigid_window`, `ground_contact` and the rotated contact
//! kernels (`rigid_step_culled`'s is made with the reach grid: `super::culled_bind`).

use wgpu::util::DeviceExt;

use exploder_sim::fragments::{BodyBlock, SpinBlock};

use super::{ChunkBuffers, Named, Shared};
use crate::bindings::Layout;
use crate::kernels::RigidKernels;

/// What every chunk's rigid bind groups share.
pub(crate) struct RigidShared<'a> {
    pub kernels: &'a RigidKernels,
    /// `PhysicsParams` with `window_ground = 1`: `rigid_window` over host plans.
    pub physics_window: &'a wgpu::Buffer,
    /// `PhysicsParams` with `window_ground = 0`: every other rigid kernel.
    pub physics_step: &'a wgpu::Buffer,
    /// One `BodyBlock` with `s = 1`, bound where no body blocks are stored (rotation
    /// off, mass uniform): the kernels clamp their block index to it.
    pub unit_body: &'a wgpu::Buffer,
}

/// The rigid bind groups of one chunk.
#[derive(Debug)]
pub(crate) struct RigidBinds {
    pub step: wgpu::BindGroup,
    /// `rigid_window` over the host's plans and over the GPU's plan.
    pub windows: Option<(wgpu::BindGroup, wgpu::BindGroup)>,
    pub ground: wgpu::BindGroup,
    /// The contact kernels on the rotated triangle (rotation only).
    pub contact: Option<wgpu::BindGroup>,
}

/// The device copies of a chunk's spin and body blocks (`None` where not stored).
pub(crate) fn upload(
    device: &wgpu::Device,
    label: &str,
    spin: Option<&[SpinBlock]>,
    body: Option<&[BodyBlock]>,
) -> (Option<wgpu::Buffer>, Option<wgpu::Buffer>) {
    let usage = wgpu::BufferUsages::STORAGE
        | wgpu::BufferUsages::COPY_SRC
        | wgpu::BufferUsages::COPY_DST
        | wgpu::BufferUsages::VERTEX;
    let make = |name: &str, bytes: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("{name} {label}")),
            contents: bytes,
            usage,
        })
    };
    (
        spin.map(|s| make("spin", bytemuck::cast_slice(s))),
        body.map(|b| make("body", bytemuck::cast_slice(b))),
    )
}

/// The rigid buffers every rigid bind group ends with: the spin blocks (with rotation),
/// the body blocks (or the unit block) and `physics`.
pub(super) fn tail<'a>(
    spin: Option<&'a wgpu::Buffer>,
    body: Option<&'a wgpu::Buffer>,
    r: &RigidShared<'a>,
    physics: &'a wgpu::Buffer,
) -> Vec<Named<'a>> {
    let mut e = Vec::new();
    if r.kernels.rotation
        && let Some(spin) = spin
    {
        e.push(("spin", spin));
    }
    e.push(("body", body.unwrap_or(r.unit_body)));
    e.push(("physics", physics));
    e
}

impl ChunkBuffers {
    /// Binds the chunk to the rigid kernels of `r` (with its spin and body blocks).
    pub(super) fn bind_rigid<'a>(
        &'a self,
        device: &wgpu::Device,
        shared: &Shared<'a>,
        r: &RigidShared<'a>,
        spin: Option<&'a wgpu::Buffer>,
        body: Option<&'a wgpu::Buffer>,
    ) -> RigidBinds {
        let k = r.kernels;
        let bind = |layout: &Layout, mut named: Vec<Named<'a>>, physics| {
            named.extend(tail(spin, body, r, physics));
            layout.bind(device, &named)
        };
        let (rest, state, chunk) = self.own();
        let step = bind(&k.step_layout, self.step(shared).to_vec(), r.physics_step);
        let window_on = |plans, physics| {
            let named = vec![rest, state, chunk, ("plan", plans)];
            bind(&k.window.layout, named, physics)
        };
        let windows = shared.fused.then(|| {
            (
                window_on(shared.plans, r.physics_window),
                window_on(shared.gpu_plan, r.physics_step),
            )
        });
        let ground = bind(&k.ground_layout, vec![rest, state, chunk], r.physics_step);
        let contact = match (&k.contact, spin) {
            (Some((layout, _, _)), Some(spin)) => {
                let named = self.contact(shared, ("spin", spin));
                Some(layout.bind(device, &named))
            }
            _ => None,
        };
        RigidBinds {
            step,
            windows,
            ground,
            contact,
        }
    }
}
