//! Copying GPU buffers back to the host: one `async` definition for every target
//! ([`read_buffer_async`]); [`read_buffer`] waits for it ([`crate::platform::wait`]).

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex, MutexGuard};
use std::task::{Context, Poll, Waker};

use crate::context::{ErrorSink, scoped};
use crate::error::GpuError;
use crate::platform;

/// Reads `size` bytes at `offset` of `src` (which needs `COPY_SRC`). `offset` and `size`
/// must be multiples of 4 (`COPY_BUFFER_ALIGNMENT`); the staging buffer is mapped
/// whole, so `MAP_ALIGNMENT` never bites. On native targets the device poll inside
/// blocks until the copy is done; on the web the mapping resolves once the browser's
/// event loop has run.
pub async fn read_buffer_async(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &Arc<ErrorSink>,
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
    let (tx, rx) = oneshot();
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, move |r| tx.send(r));
    // Native: waits for the copy, so the callback has run. The web: a no-op.
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
    errors.check()?;
    rx.await
        .ok_or_else(|| GpuError::Readback("the mapping callback never ran".into()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    // On the web the copy's error scopes have settled by now.
    errors.check()?;
    let bytes = staging
        .slice(..)
        .get_mapped_range()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// [`read_buffer_async`], waited for (native targets; [`GpuError::WouldBlock`] on the web).
pub fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &Arc<ErrorSink>,
    src: &wgpu::Buffer,
    offset: u64,
    size: u64,
) -> Result<Vec<u8>, GpuError> {
    platform::wait(
        "read_buffer",
        read_buffer_async(device, queue, errors, src, offset, size),
    )
}

/// Reads `count` Pod values at `offset` of `src`.
pub async fn read_pod_async<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &Arc<ErrorSink>,
    src: &wgpu::Buffer,
    offset: u64,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    let size = (count * size_of::<T>()) as u64;
    let bytes = read_buffer_async(device, queue, errors, src, offset, size).await?;
    // `pod_collect_to_vec` copies, so the staging bytes need not be aligned for T.
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

/// [`read_pod_async`], waited for (native targets; [`GpuError::WouldBlock`] on the web).
pub fn read_pod<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &Arc<ErrorSink>,
    src: &wgpu::Buffer,
    offset: u64,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    platform::wait(
        "read_pod",
        read_pod_async(device, queue, errors, src, offset, count),
    )
}

/// One value from a wgpu callback to the future awaiting it (futures-channel is not
/// a dependency; this is all a readback needs).
struct Slot<T> {
    value: Option<T>,
    waker: Option<Waker>,
    closed: bool,
}

fn oneshot<T>() -> (Sender<T>, Receiver<T>) {
    let slot = Arc::new(Mutex::new(Slot {
        value: None,
        waker: None,
        closed: false,
    }));
    (Sender(slot.clone()), Receiver(slot))
}

fn lock<T>(slot: &Mutex<Slot<T>>) -> MutexGuard<'_, Slot<T>> {
    slot.lock().unwrap_or_else(|e| e.into_inner())
}

struct Sender<T>(Arc<Mutex<Slot<T>>>);

impl<T> Sender<T> {
    fn send(self, value: T) {
        lock(&self.0).value = Some(value);
    }
}

impl<T> Drop for Sender<T> {
    /// Sent or dropped unsent (a callback wgpu discards): either way the receiver wakes.
    fn drop(&mut self) {
        let waker = {
            let mut slot = lock(&self.0);
            slot.closed = true;
            slot.waker.take()
        };
        if let Some(w) = waker {
            w.wake();
        }
    }
}

/// Resolves to the value sent, or `None` when the sender was dropped without one.
struct Receiver<T>(Arc<Mutex<Slot<T>>>);

impl<T> Future for Receiver<T> {
    type Output = Option<T>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<T>> {
        let mut slot = lock(&self.0);
        if let Some(v) = slot.value.take() {
            return Poll::Ready(Some(v));
        }
        if slot.closed {
            return Poll::Ready(None);
        }
        slot.waker = Some(cx.waker().clone());
        Poll::Pending
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn oneshot_delivers_once_and_reports_a_dropped_sender() {
        let (tx, rx) = oneshot();
        tx.send(7u32);
        assert_eq!(pollster::block_on(rx), Some(7));
        let (tx, rx) = oneshot::<u32>();
        drop(tx);
        assert_eq!(pollster::block_on(rx), None);
    }

    #[test]
    fn a_value_sent_from_another_thread_wakes_the_receiver() {
        let (tx, rx) = oneshot();
        let t = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(20));
            tx.send(vec![1u8, 2, 3]);
        });
        assert_eq!(pollster::block_on(rx), Some(vec![1, 2, 3]));
        t.join().unwrap();
    }
}
