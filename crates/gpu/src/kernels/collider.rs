//! The collider contact kernels (docs/model.md §8), each with its own layout: the count
//! binds the BVH, the scatter the bombs, and together they would pass 8 storage buffers.

use super::alone;
use crate::bindings::Layout;
use exploder_shaders::sim;

/// `collider_contact_count` and `collider_contact_scatter`, with rotation or without.
#[derive(Debug)]
pub struct ColliderKernels {
    /// Layout of `collider_contact_count`.
    pub count_layout: Layout,
    /// `collider_contact_count`.
    pub count: wgpu::ComputePipeline,
    /// Layout of `collider_contact_scatter`.
    pub scatter_layout: Layout,
    /// `collider_contact_scatter`.
    pub scatter: wgpu::ComputePipeline,
}

impl ColliderKernels {
    /// Compiles both kernels. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device, rotation: bool) -> Self {
        let (count_layout, count) = alone(device, sim::collider_contact_count(rotation));
        let (scatter_layout, scatter) = alone(device, sim::collider_contact_scatter(rotation));
        Self {
            count_layout,
            count,
            scatter_layout,
            scatter,
        }
    }
}
