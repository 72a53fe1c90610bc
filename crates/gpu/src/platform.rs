//! What differs between native targets and the web (wasm32 with wgpu's WebGPU backend),
//! in this one module: the rest of the crate has one code path. Every operation that
//! waits for the device is an `async fn`; its blocking form runs it through [`wait`].
//!
//! On the web nothing may block: adapter, device, mapping and error-scope futures
//! resolve only once the browser's event loop has run, `Device::poll` is a no-op,
//! and `Condvar` waits (pollster) and `std::time::Instant` panic.

use std::future::Future;
use std::sync::Arc;

use crate::context::{AdapterSummary, ErrorSink, best_adapter, wanted_adapter_name};
use crate::error::GpuError;

/// A monotonic clock that works on every target (`std::time::Instant` panics on the web).
#[cfg(not(target_arch = "wasm32"))]
pub use std::time::Instant;
/// A monotonic clock that works on every target (`std::time::Instant` panics on the web).
#[cfg(target_arch = "wasm32")]
pub use web_time::Instant;

/// True where a thread may wait for the GPU (native targets); false on the web, where
/// only the `async` forms of readbacks can finish.
pub const CAN_BLOCK: bool = !cfg!(target_arch = "wasm32");

/// Runs `fut` to its end: on native targets by blocking (pollster). On the web, where
/// blocking would hang the page, it is polled once: a future that is not ready yet
/// (anything waiting for the device) gives [`GpuError::WouldBlock`] naming `what`.
pub fn wait<T>(what: &str, fut: impl Future<Output = Result<T, GpuError>>) -> Result<T, GpuError> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = what;
        pollster::block_on(fut)
    }
    #[cfg(target_arch = "wasm32")]
    {
        use std::task::{Context, Poll, Waker};
        let mut fut = std::pin::pin!(fut);
        match fut.as_mut().poll(&mut Context::from_waker(Waker::noop())) {
            Poll::Ready(out) => out,
            Poll::Pending => Err(GpuError::WouldBlock(what.to_string())),
        }
    }
}

/// The instance for `backends`; the web has the browser's WebGPU only.
pub(crate) fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = if cfg!(target_arch = "wasm32") {
        wgpu::Backends::BROWSER_WEBGPU
    } else {
        backends
    };
    wgpu::Instance::new(desc)
}

/// The adapter to run on. Native targets list every adapter of `backends` and take the
/// best by [`crate::context::rank`] (honouring `WGPU_ADAPTER_NAME`); the web cannot
/// list adapters and asks the browser for its high-performance one.
pub(crate) async fn adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
) -> Result<wgpu::Adapter, GpuError> {
    if cfg!(target_arch = "wasm32") {
        let opts = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        };
        return instance
            .request_adapter(&opts)
            .await
            .map_err(|e| GpuError::NoAdapter {
                backends: "BROWSER_WEBGPU".into(),
                hint: format!(
                    "{e}; use a browser with WebGPU enabled (Chrome or Edge 113+, \
                     Firefox 141+ on Windows, Safari 26)"
                ),
            });
    }
    let adapters = instance.enumerate_adapters(backends).await;
    let name = wanted_adapter_name();
    let seen: Vec<String> = adapters
        .iter()
        .map(|a| AdapterSummary::of(&a.get_info()).to_string())
        .collect();
    best_adapter(&adapters, name.as_deref(), |a| {
        backends.contains(a.get_info().backend.into())
    })
    .cloned()
    .ok_or_else(|| crate::context::no_adapter_hint(backends, name.as_deref(), &seen))
}

/// Ends the two scopes [`crate::context::scoped`] pushed (validation inside
/// out-of-memory) and returns the first error either caught. On the web their result
/// comes only after the event loop has run: they are popped now, awaited in the
/// background, and an error is recorded in `errors` for the next
/// [`ErrorSink::check`] (every step, readback and scope checks it).
pub(crate) fn settle_scopes(
    errors: &Arc<ErrorSink>,
    validation: wgpu::ErrorScopeGuard,
    oom: wgpu::ErrorScopeGuard,
) -> Option<wgpu::Error> {
    // Popping (innermost first) happens at `pop()`; only the result is awaited.
    let v = validation.pop();
    let o = oom.pop();
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = errors;
        let v = pollster::block_on(v);
        let o = pollster::block_on(o);
        v.or(o)
    }
    #[cfg(target_arch = "wasm32")]
    {
        let sink = errors.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let v = v.await;
            let o = o.await;
            if let Some(e) = v.or(o) {
                sink.record(crate::context::convert_error(e));
            }
        });
        None
    }
}
