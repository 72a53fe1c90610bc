//! The pipelines of the rigid extensions (docs/model.md §5): `rigid_step`, `rigid_window`,
//! `ground_contact`, with rotation the contact kernels on the rotated triangle, and
//! `rigid_step_culled` for culled ball steps (issue 12). One set per rotation switch,
//! compiled the first time a simulation needs it.

use std::sync::OnceLock;

use wgpu::BindGroupLayoutEntry;

use super::cull::culled_step_entries;
use super::{
    STEP_SLOT, WindowPipelines, contact_entries, labelled_pipeline, module, pipeline, storage,
    uniform,
};
use crate::plan::{PLAN_BYTES, UNROLLED_MAX};
use crate::variant::KernelVariant;
use exploder_shaders::sim;

/// Bindings of the rigid blocks (shaders/shared/fragments.wesl) and constants
/// (shaders/shared/physics.wesl).
pub const SPIN_BINDING: u32 = 9;
/// The body blocks (or one block of `s = 1`).
pub const BODY_BINDING: u32 = 10;
/// `PhysicsParams`.
pub const PHYSICS_BINDING: u32 = 11;

/// The rigid kernels with rotation on or off.
#[derive(Debug)]
pub struct RigidKernels {
    /// Whether these kernels rotate fragments (WESL feature `rotation`).
    pub rotation: bool,
    /// `rigid_step`: rest, state, bombs, control, step, chunk, (spin), body, physics.
    pub step_layout: wgpu::BindGroupLayout,
    /// `rigid_step`.
    pub step: wgpu::ComputePipeline,
    /// `rigid_step_culled` and its layout (rest, state, bombs, step, chunk, the reach
    /// grid's lists, starts and entries, (spin), body, physics), compiled on first use.
    culled: OnceLock<(wgpu::BindGroupLayout, wgpu::ComputePipeline)>,
    /// `rigid_window`: rest, state, chunk, plan, (spin), body, physics.
    pub window_layout: wgpu::BindGroupLayout,
    windows: [OnceLock<wgpu::ComputePipeline>; UNROLLED_MAX + 2],
    window_module: wgpu::ShaderModule,
    /// `ground_contact`: rest, state, chunk, (spin), body, physics.
    pub ground_layout: wgpu::BindGroupLayout,
    /// `ground_contact`.
    pub ground: wgpu::ComputePipeline,
    /// With rotation: the contact kernels' layout with the spin buffer at binding 9
    /// (instead of the host's spawn strengths), `ball_contact_count` and
    /// `ball_contact_scatter` on the rotated triangle.
    pub contact: Option<(
        wgpu::BindGroupLayout,
        wgpu::ComputePipeline,
        wgpu::ComputePipeline,
    )>,
}

/// The spin (with rotation), body and physics entries every rigid layout ends with.
fn rigid_entries(rotation: bool) -> Vec<BindGroupLayoutEntry> {
    let mut e = Vec::new();
    if rotation {
        e.push(storage(SPIN_BINDING, false));
    }
    e.push(storage(BODY_BINDING, true));
    e.push(uniform(PHYSICS_BINDING, None));
    e
}

fn layout(
    device: &wgpu::Device,
    label: &str,
    mut entries: Vec<BindGroupLayoutEntry>,
    rotation: bool,
) -> wgpu::BindGroupLayout {
    entries.extend(rigid_entries(rotation));
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

impl RigidKernels {
    /// Compiles the rigid kernels (`rigid_window` per window size on first use, as
    /// `variant` links it: [`crate::variant`]). Errors surface through the caller's
    /// error scope.
    pub fn new(device: &wgpu::Device, rotation: bool, variant: KernelVariant) -> Self {
        let step_layout = layout(
            device,
            "rigid_step",
            vec![
                storage(0, true),
                storage(1, false),
                storage(2, true),
                storage(3, true),
                uniform(4, STEP_SLOT),
                uniform(5, None),
            ],
            rotation,
        );
        let window_layout = layout(
            device,
            "rigid_window",
            vec![
                storage(0, true),
                storage(1, false),
                uniform(5, None),
                uniform(6, Some(PLAN_BYTES)),
            ],
            rotation,
        );
        let ground_layout = layout(
            device,
            "ground_contact",
            vec![storage(0, true), storage(1, false), uniform(5, None)],
            rotation,
        );
        let kernel = |layout: &wgpu::BindGroupLayout, entry: &str, source: &'static str| {
            pipeline(device, layout, &module(device, entry, source), entry)
        };
        let contact = rotation.then(|| {
            let l = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("ball_contact rotated"),
                entries: &contact_entries(storage(SPIN_BINDING, false)),
            });
            let count = kernel(&l, "ball_contact_count", sim::BALL_CONTACT_COUNT_ROTATION);
            let scatter = kernel(
                &l,
                "ball_contact_scatter",
                sim::BALL_CONTACT_SCATTER_ROTATION,
            );
            (l, count, scatter)
        });
        Self {
            rotation,
            step: kernel(&step_layout, "rigid_step", sim::rigid_step(rotation)),
            ground: kernel(
                &ground_layout,
                "ground_contact",
                sim::ground_contact(rotation),
            ),
            window_module: module(
                device,
                "rigid_window",
                variant.rigid_window_source(rotation),
            ),
            windows: Default::default(),
            culled: OnceLock::new(),
            step_layout,
            window_layout,
            ground_layout,
            contact,
        }
    }

    /// `rigid_step_culled`'s layout and pipeline, compiled the first time they are asked
    /// for. Errors surface through the caller's error scope.
    pub fn culled(&self, device: &wgpu::Device) -> &(wgpu::BindGroupLayout, wgpu::ComputePipeline) {
        self.culled.get_or_init(|| {
            let l = layout(
                device,
                "rigid_step_culled",
                culled_step_entries(),
                self.rotation,
            );
            let source = sim::rigid_step_culled(self.rotation);
            let m = module(device, "rigid_step_culled", source);
            let p = labelled_pipeline(device, &l, &m, "rigid_step", "rigid_step_culled", &[]);
            (l, p)
        })
    }

    /// The `rigid_window` pipeline for a window of `unrolled` bombs (`None`: any
    /// count), compiled the first time it is asked for, as `Kernels::rk4_window`.
    pub fn window(&self, device: &wgpu::Device, unrolled: Option<usize>) -> &wgpu::ComputePipeline {
        let w = WindowPipelines {
            cache: &self.windows,
            layout: &self.window_layout,
            module: &self.window_module,
            entry: "rigid_window",
        };
        w.get(device, unrolled)
    }
}
