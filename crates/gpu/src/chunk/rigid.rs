//! A chunk's buffers and bind groups for the rigid extensions (docs/model.md §5): the spin
//! blocks (with rotation), the body blocks (with rotation or mass ∝ area) and the bind
//! groups of `rigid_step`, `rigid_window`, `ground_contact` and the rotated contact
//! kernels, and of `rigid_step_culled` (made with the reach grid, `culled_bind`).

use wgpu::util::DeviceExt;

use exploder_sim::fragments::{BodyBlock, SpinBlock};

use super::{FragmentChunk, entire, first_bytes};
use crate::kernels::{BODY_BINDING, PHYSICS_BINDING, RigidKernels, SPIN_BINDING};
use crate::layout::StepParams;
use crate::plan::PLAN_BYTES;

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

/// The chunk buffers the rigid bind groups take.
pub(crate) struct RigidChunk<'a> {
    pub rest: &'a wgpu::Buffer,
    pub state: &'a wgpu::Buffer,
    pub spin: Option<&'a wgpu::Buffer>,
    pub body: Option<&'a wgpu::Buffer>,
    pub info: &'a wgpu::Buffer,
    /// The contact kernels' buffers: hit, masks, groups (bound as in the paper's).
    pub hit: &'a wgpu::Buffer,
    pub masks: &'a wgpu::Buffer,
    pub groups: &'a wgpu::Buffer,
}

/// What the shared buffers of the paper's bind groups hold (bombs, control, step
/// parameters, plans, ball).
pub(crate) struct Common<'a> {
    pub bombs: &'a wgpu::Buffer,
    pub control: &'a wgpu::Buffer,
    pub params: &'a wgpu::Buffer,
    pub plans: &'a wgpu::Buffer,
    pub gpu_plan: &'a wgpu::Buffer,
    pub ball: &'a wgpu::Buffer,
    pub fused: bool,
}

/// A bind group of `entries` followed by the rigid `tail`.
fn make_group<'b>(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    mut entries: Vec<wgpu::BindGroupEntry<'b>>,
    tail: Vec<wgpu::BindGroupEntry<'b>>,
) -> wgpu::BindGroup {
    entries.extend(tail);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// The spin, body and physics entries of a rigid bind group.
fn tail<'a>(
    spin: Option<&'a wgpu::Buffer>,
    body: Option<&'a wgpu::Buffer>,
    r: &RigidShared<'a>,
    physics: &'a wgpu::Buffer,
) -> Vec<wgpu::BindGroupEntry<'a>> {
    let mut e = Vec::new();
    if r.kernels.rotation
        && let Some(spin) = spin
    {
        e.push(entire(SPIN_BINDING, spin));
    }
    e.push(entire(BODY_BINDING, body.unwrap_or(r.unit_body)));
    e.push(entire(PHYSICS_BINDING, physics));
    e
}

/// `rigid_step_culled`'s bind group of `chunk` (issue 12): `rigid_step`'s entries less
/// the bomb count, then the reach grid's `lists`, `starts` and `entries` (6–8).
pub(crate) fn culled_bind(
    device: &wgpu::Device,
    chunk: &FragmentChunk,
    r: &RigidShared<'_>,
    bombs: &wgpu::Buffer,
    params: &wgpu::Buffer,
    grid: [&wgpu::Buffer; 3],
) -> wgpu::BindGroup {
    let [lists, starts, entries] = grid;
    make_group(
        device,
        "rigid_step_culled",
        &r.kernels.culled(device).0,
        vec![
            entire(0, &chunk.rest),
            entire(1, &chunk.state),
            entire(2, bombs),
            first_bytes(4, params, size_of::<StepParams>() as u64),
            entire(5, &chunk.info),
            entire(6, lists),
            entire(7, starts),
            entire(8, entries),
        ],
        tail(chunk.spin.as_ref(), chunk.body.as_ref(), r, r.physics_step),
    )
}

impl<'a> RigidChunk<'a> {
    /// The spin, body and physics entries of a rigid bind group.
    fn tail(
        &self,
        r: &RigidShared<'a>,
        physics: &'a wgpu::Buffer,
    ) -> Vec<wgpu::BindGroupEntry<'a>> {
        tail(self.spin, self.body, r, physics)
    }

    /// Binds the chunk to the rigid kernels.
    pub fn bind(&self, device: &wgpu::Device, r: &RigidShared<'a>, c: &Common<'a>) -> RigidBinds {
        let k = r.kernels;
        let step_slot = |binding| first_bytes(binding, c.params, size_of::<StepParams>() as u64);
        let group = |label: &str, layout, entries, physics| {
            make_group(device, label, layout, entries, self.tail(r, physics))
        };
        let step = group(
            "rigid_step",
            &k.step_layout,
            vec![
                entire(0, self.rest),
                entire(1, self.state),
                entire(2, c.bombs),
                entire(3, c.control),
                step_slot(4),
                entire(5, self.info),
            ],
            r.physics_step,
        );
        let window_on = |plans, physics| {
            group(
                "rigid_window",
                &k.window_layout,
                vec![
                    entire(0, self.rest),
                    entire(1, self.state),
                    entire(5, self.info),
                    first_bytes(6, plans, PLAN_BYTES),
                ],
                physics,
            )
        };
        let windows = c.fused.then(|| {
            (
                window_on(c.plans, r.physics_window),
                window_on(c.gpu_plan, r.physics_step),
            )
        });
        let ground = group(
            "ground_contact",
            &k.ground_layout,
            vec![
                entire(0, self.rest),
                entire(1, self.state),
                entire(5, self.info),
            ],
            r.physics_step,
        );
        let contact = match (&k.contact, self.spin) {
            (Some((layout, _, _)), Some(spin)) => {
                Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("ball_contact rotated"),
                    layout,
                    entries: &[
                        entire(0, self.rest),
                        entire(1, self.state),
                        entire(2, self.hit),
                        entire(3, c.bombs),
                        entire(4, self.masks),
                        entire(5, self.groups),
                        step_slot(6),
                        entire(7, self.info),
                        entire(8, c.ball),
                        entire(SPIN_BINDING, spin),
                    ],
                }))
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
