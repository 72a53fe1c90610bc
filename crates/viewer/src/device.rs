//! The wgpu device the viewer asks for, the same in a window and in a page.

/// The device the viewer asks for on `adapter`: limits high enough for the GPU engine
/// and for the renderer's storage buffers (egui's own default asks a GL adapter for
/// WebGL 2 limits, which have none), textures up to 8192 pixels.
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    let mut limits = exploder_gpu::context::workload_limits(&adapter.limits());
    limits.max_texture_dimension_2d = adapter.limits().max_texture_dimension_2d.min(8192);
    wgpu::DeviceDescriptor {
        label: Some("exploder viewer"),
        required_features: exploder_gpu::context::workload_features(adapter),
        required_limits: limits,
        ..Default::default()
    }
}
