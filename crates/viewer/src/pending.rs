//! A readback the UI waits for across frames: its future is polled once when made and
//! then once per UI frame, never blocked on. Where the host may wait for the device
//! (native targets) it is done at the first poll; on the web it finishes once the
//! page's event loop has run the device's callbacks.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll, Waker};

/// A value on its way from the device.
pub(crate) struct Pending<T>(Pin<Box<dyn Future<Output = T>>>);

impl<T> std::fmt::Debug for Pending<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Pending")
    }
}

impl<T> Pending<T> {
    /// Starts `fut` (its first poll submits what it reads).
    pub(crate) fn new(fut: impl Future<Output = T> + 'static) -> Pending<T> {
        Pending(Box::pin(fut))
    }

    /// The value once it has arrived. After `Some`, the future is spent: drop it.
    pub(crate) fn poll(&mut self) -> Option<T> {
        match self
            .0
            .as_mut()
            .poll(&mut Context::from_waker(Waker::noop()))
        {
            Poll::Ready(v) => Some(v),
            Poll::Pending => None,
        }
    }
}

/// Polls the value in `slot`, emptying it when it has arrived.
pub(crate) fn take_ready<T>(slot: &mut Option<Pending<T>>) -> Option<T> {
    let v = slot.as_mut()?.poll();
    if v.is_some() {
        *slot = None;
    }
    v
}
