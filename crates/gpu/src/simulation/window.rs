//! The buffers and bind group of `window_plan` (shaders/sim/window_plan.wesl), which plans
//! on the GPU the steps whose bombs only the GPU knows.

use wgpu::util::DeviceExt;

use super::cull::CullBuffers;
use crate::chunk::{FragmentChunk, dispatch_dims};
use crate::kernels::Kernels;

/// What `window_plan` binds that the simulation already has.
pub(super) struct WindowPlanner<'a> {
    pub device: &'a wgpu::Device,
    pub kernels: &'a Kernels,
    pub bombs: &'a wgpu::Buffer,
    pub control: &'a wgpu::Buffer,
    pub params: &'a wgpu::Buffer,
    pub gpu_plan: &'a wgpu::Buffer,
    pub cull: &'a CullBuffers,
}

/// Bytes of indirect arguments per chunk: `rk4_window`, `rk4_step`, `rk4_step_culled`
/// (three `u32` each; the rigid twins read the same). Keep in sync with `args` in shaders/sim/window_plan.wesl.
pub(super) const ARGS_PER_CHUNK: u64 = 36;

impl WindowPlanner<'_> {
    /// The indirect-argument buffer ([`ARGS_PER_CHUNK`] bytes per chunk)
    /// and, when `enabled`, the bind group of `window_plan` that fills it.
    /// `four_lanes`: whether the fused kernel takes four fragment lanes per thread.
    pub fn build(
        &self,
        chunks: &[FragmentChunk],
        max_dim: u32,
        enabled: bool,
        four_lanes: bool,
    ) -> (Option<wgpu::BindGroup>, wgpu::Buffer) {
        let device = self.device;
        // Per chunk: the 2D workgroup counts of `rk4_window`, then of `rk4_step`.
        let dims: Vec<[u32; 4]> = chunks
            .iter()
            .map(|c| {
                let (x, y) = dispatch_dims(c.window_groups(four_lanes), max_dim);
                let (z, w) = dispatch_dims(c.rk4_groups(), max_dim);
                [x, y, z, w]
            })
            .collect();
        let dims = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("chunk dispatch sizes"),
            contents: bytemuck::cast_slice(&dims),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let window_args = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rk4 indirect arguments"),
            size: ARGS_PER_CHUNK * chunks.len().max(1) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
            mapped_at_creation: false,
        });
        let window_bind = enabled.then(|| {
            self.kernels.plan_layout.bind(
                device,
                &[
                    ("bombs", self.bombs),
                    ("control", self.control),
                    ("step", self.params),
                    ("plan", self.gpu_plan),
                    ("args", &window_args),
                    ("dims", &dims),
                    ("cull", &self.cull.params),
                    ("lists", &self.cull.lists),
                ],
            )
        });
        (window_bind, window_args)
    }
}
