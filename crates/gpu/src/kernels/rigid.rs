//! The pipelines of the rigid extensions (docs/model.md §5): `rigid_step`, `rigid_window`,
//! `ground_contact`, with rotation the contact kernels on the rotated triangle, and
//! `rigid_step_culled` for culled ball steps (issue 12). One set per rotation switch,
//! compiled the first time a simulation needs it.

use std::sync::OnceLock;

use super::{WindowKernel, alone, pipeline};
use crate::bindings::Layout;
use crate::variant::KernelVariant;
use exploder_shaders::sim;

/// The rigid kernels with rotation on or off.
#[derive(Debug)]
pub struct RigidKernels {
    /// Whether these kernels rotate fragments (WESL feature `rotation`).
    pub rotation: bool,
    /// Layout of `rigid_step`.
    pub step_layout: Layout,
    /// `rigid_step`.
    pub step: wgpu::ComputePipeline,
    /// `rigid_step_culled` and its layout, compiled on first use.
    culled: OnceLock<(Layout, wgpu::ComputePipeline)>,
    /// `rigid_window`.
    pub window: WindowKernel,
    /// Layout of `ground_contact`.
    pub ground_layout: Layout,
    /// `ground_contact`.
    pub ground: wgpu::ComputePipeline,
    /// The contact kernels on the rotated triangle, with rotation.
    pub contact: Option<RotatedContact>,
}

/// The contact kernels' layout on the rotated triangle (the spin blocks where the
/// paper's bind the host's spawn strengths), `ball_contact_count` and
/// `ball_contact_scatter`.
pub type RotatedContact = (Layout, wgpu::ComputePipeline, wgpu::ComputePipeline);

impl RigidKernels {
    /// Compiles the rigid kernels (`rigid_window` per window size on first use, as
    /// `variant` links it: [`crate::variant`]). Errors surface through the caller's
    /// error scope.
    pub fn new(device: &wgpu::Device, rotation: bool, variant: KernelVariant) -> Self {
        let (step_layout, step) = alone(device, sim::rigid_step(rotation));
        let (ground_layout, ground) = alone(device, sim::ground_contact(rotation));
        let contact = rotation.then(|| {
            let count = sim::BALL_CONTACT_COUNT_ROTATION;
            let scatter = sim::BALL_CONTACT_SCATTER_ROTATION;
            let l = Layout::new(device, "ball_contact rotated", &[count, scatter]);
            let count = pipeline(device, &l, count);
            let scatter = pipeline(device, &l, scatter);
            (l, count, scatter)
        });
        Self {
            rotation,
            step,
            ground,
            window: WindowKernel::new(device, variant.rigid_window(rotation)),
            culled: OnceLock::new(),
            step_layout,
            ground_layout,
            contact,
        }
    }

    /// `rigid_step_culled`'s layout and pipeline, compiled the first time they are asked
    /// for. Errors surface through the caller's error scope.
    pub fn culled(&self, device: &wgpu::Device) -> &(Layout, wgpu::ComputePipeline) {
        self.culled
            .get_or_init(|| alone(device, sim::rigid_step_culled(self.rotation)))
    }
}
