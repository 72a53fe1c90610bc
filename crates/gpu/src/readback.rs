//! Copying GPU buffers back to the host.

use crate::context::{ErrorSink, scoped};
use crate::error::GpuError;

/// Reads `size` bytes at `offset` of `src` (which needs `COPY_SRC`). `offset` and `size`
/// must be multiples of 4 (`COPY_BUFFER_ALIGNMENT`); the staging buffer is mapped
/// whole, so `MAP_ALIGNMENT` never bites. Blocks until the copy is done.
pub fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &ErrorSink,
    src: &wgpu::Buffer,
    offset: u64,
    size: u64,
) -> Result<Vec<u8>, GpuError> {
    if size == 0 {
        return Ok(Vec::new());
    }
    let align = wgpu::COPY_BUFFER_ALIGNMENT;
    if !offset.is_multiple_of(align) || !size.is_multiple_of(align) {
        return Err(GpuError::Readback(format!(
            "unaligned read of {size} bytes at {offset}"
        )));
    }
    let staging = scoped(device, errors, || {
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
        enc.copy_buffer_to_buffer(src, offset, &staging, 0, size);
        queue.submit(std::iter::once(enc.finish()));
        staging
    })?;
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        // The receiver outlives the poll below; a failed send only means it is gone.
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
    errors.check()?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let bytes = staging
        .slice(..)
        .get_mapped_range()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Reads `src` as a vector of Pod values.
pub fn read_pod<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &ErrorSink,
    src: &wgpu::Buffer,
    offset: u64,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    let size = (count * size_of::<T>()) as u64;
    let bytes = read_buffer(device, queue, errors, src, offset, size)?;
    // `pod_collect_to_vec` copies, so the staging bytes need not be aligned for T.
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}
