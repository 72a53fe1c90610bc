//! Adapter selection and device creation.
//!
//! Real GPUs are preferred over software rasterisers; `WGPU_BACKEND` and
//! `WGPU_ADAPTER_NAME` are honoured, and an explicit [`BackendChoice`] wins over the
//! environment. Device errors are collected instead of panicking (see [`ErrorSink`]).

use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, Mutex};

use crate::error::GpuError;
use crate::kernels::Kernels;
use crate::platform;
use crate::variant::KernelVariant;

/// Which graphics API to run on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// Any backend; `WGPU_BACKEND` narrows it when set.
    #[default]
    Auto,
    /// Vulkan (lavapipe when no GPU).
    Vulkan,
    /// OpenGL / GLES (llvmpipe when no GPU).
    Gl,
    /// Metal (macOS).
    Metal,
    /// Direct3D 12 (Windows).
    Dx12,
}

impl BackendChoice {
    /// The wgpu backends this choice allows; `Auto` defers to `WGPU_BACKEND`.
    pub fn backends(self) -> wgpu::Backends {
        match self {
            BackendChoice::Auto => wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()),
            BackendChoice::Vulkan => wgpu::Backends::VULKAN,
            BackendChoice::Gl => wgpu::Backends::GL,
            BackendChoice::Metal => wgpu::Backends::METAL,
            BackendChoice::Dx12 => wgpu::Backends::DX12,
        }
    }
}

impl FromStr for BackendChoice {
    type Err = GpuError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Self::Auto),
            "vulkan" | "vk" => Ok(Self::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Self::Gl),
            "metal" | "mtl" => Ok(Self::Metal),
            "dx12" | "d3d12" => Ok(Self::Dx12),
            other => Err(GpuError::UnknownBackend(other.to_string())),
        }
    }
}

impl fmt::Display for BackendChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BackendChoice::Auto => "auto",
            BackendChoice::Vulkan => "vulkan",
            BackendChoice::Gl => "gl",
            BackendChoice::Metal => "metal",
            BackendChoice::Dx12 => "dx12",
        })
    }
}

/// What the chosen adapter is, for logs and bench reports.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterSummary {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.7, 256 bits)".
    pub name: String,
    /// Backend, e.g. "Vulkan".
    pub backend: String,
    /// Device type, e.g. "Cpu" or "DiscreteGpu".
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
}

impl AdapterSummary {
    /// Describes `info`.
    pub fn of(info: &wgpu::AdapterInfo) -> Self {
        let driver = match (info.driver.is_empty(), info.driver_info.is_empty()) {
            (false, false) => format!("{} {}", info.driver, info.driver_info),
            (false, true) => info.driver.clone(),
            (true, _) => info.driver_info.clone(),
        };
        Self {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver,
        }
    }

    /// True for a software implementation (lavapipe, llvmpipe, WARP, …).
    pub fn is_software(&self) -> bool {
        self.device_type == "Cpu"
    }
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {}, {})",
            self.name, self.backend, self.device_type, self.driver
        )
    }
}

/// First device error seen outside an error scope, and device loss; checked by the
/// simulation after each submission so errors become [`GpuError`]s, not panics.
#[derive(Debug, Default)]
pub struct ErrorSink {
    error: Mutex<Option<GpuError>>,
}

impl ErrorSink {
    /// Records `e` unless an earlier error is already recorded (the first one is the cause).
    pub fn record(&self, e: GpuError) {
        if let Ok(mut slot) = self.error.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }

    /// The recorded error, if any; it stays recorded (a lost device stays lost).
    pub fn check(&self) -> Result<(), GpuError> {
        match self.error.lock() {
            Ok(slot) => match &*slot {
                Some(e) => Err(e.clone()),
                None => Ok(()),
            },
            Err(_) => Err(GpuError::DeviceLost("error sink poisoned".into())),
        }
    }
}

/// Converts a wgpu error into ours.
pub fn convert_error(e: wgpu::Error) -> GpuError {
    match e {
        wgpu::Error::OutOfMemory { source } => GpuError::OutOfMemory(source.to_string()),
        wgpu::Error::Validation { description, .. } => GpuError::Validation(description),
        wgpu::Error::Internal { description, .. } => GpuError::Validation(description),
    }
}

/// A wgpu device ready for the simulation kernels.
#[derive(Debug)]
pub struct GpuContext {
    /// The instance the adapter came from.
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is.
    pub summary: AdapterSummary,
    /// Errors reported by the device outside error scopes, and device loss.
    pub errors: Arc<ErrorSink>,
    /// Compiled kernels, one set per [`KernelVariant`], shared by the simulations on this
    /// device: the driver compiles each pipeline once, not once per simulation.
    kernels: Mutex<Vec<Arc<Kernels>>>,
}

/// Adapter preference, lowest first: real GPUs, then virtual ones, then software; among
/// equals native APIs before GL (a software Vulkan driver over a software GL one: it
/// supports more and is faster). A GL driver on a real GPU still beats any software device. The one ranking
/// used by [`GpuContext::new`] and by the viewer's window.
pub fn rank(device_type: wgpu::DeviceType, backend: wgpu::Backend) -> u32 {
    use wgpu::{Backend, DeviceType};
    let native = matches!(backend, Backend::Vulkan | Backend::Metal | Backend::Dx12);
    let ty = match device_type {
        DeviceType::DiscreteGpu => 0,
        DeviceType::IntegratedGpu => 1,
        DeviceType::VirtualGpu => 2,
        DeviceType::Other => 3,
        DeviceType::Cpu => 4,
    };
    ty * 2 + u32::from(!native)
}

/// `WGPU_ADAPTER_NAME` when set and not empty: only adapters whose name contains it
/// (ignoring case) are considered.
pub fn wanted_adapter_name() -> Option<String> {
    std::env::var("WGPU_ADAPTER_NAME")
        .ok()
        .filter(|s| !s.is_empty())
}

/// The best of `adapters` by [`rank`] among those that `usable` accepts and whose name
/// contains `name` (ignoring case) when given.
pub fn best_adapter<'a>(
    adapters: impl IntoIterator<Item = &'a wgpu::Adapter>,
    name: Option<&str>,
    usable: impl Fn(&wgpu::Adapter) -> bool,
) -> Option<&'a wgpu::Adapter> {
    let name = name.map(str::to_lowercase);
    adapters
        .into_iter()
        .filter(|a| {
            let info = a.get_info();
            name.as_deref()
                .is_none_or(|n| info.name.to_lowercase().contains(n))
                && usable(a)
        })
        .min_by_key(|a| {
            let info = a.get_info();
            rank(info.device_type, info.backend)
        })
}

/// The message for "no adapter": what was looked for and what to install.
pub(crate) fn no_adapter_hint(
    backends: wgpu::Backends,
    name: Option<&str>,
    seen: &[String],
) -> GpuError {
    let mut hint = String::from(
        "install a GPU driver or a software one: on Debian/Ubuntu `apt-get install mesa-vulkan-drivers` \
         (lavapipe, Vulkan) or `libegl1 libgl1-mesa-dri` (llvmpipe, GL); on Fedora `dnf install mesa-vulkan-drivers`",
    );
    if let Some(n) = name {
        hint.push_str(&format!("; WGPU_ADAPTER_NAME={n:?} matched none"));
    }
    if !seen.is_empty() {
        hint.push_str(&format!("; adapters present: {}", seen.join(", ")));
    }
    GpuError::NoAdapter {
        backends: format!("{backends:?}"),
        hint,
    }
}

/// The limits to request: wgpu's defaults where the adapter can do them, and the
/// adapter's maximum for what large scenes need (storage binding size, buffer size,
/// workgroup counts, storage buffers per stage).
pub fn workload_limits(adapter: &wgpu::Limits) -> wgpu::Limits {
    let mut l = wgpu::Limits::default().or_worse_values_from(adapter);
    l.max_storage_buffer_binding_size = adapter.max_storage_buffer_binding_size;
    l.max_buffer_size = adapter.max_buffer_size;
    l.max_compute_workgroups_per_dimension = adapter.max_compute_workgroups_per_dimension;
    l.max_storage_buffers_per_shader_stage = adapter.max_storage_buffers_per_shader_stage;
    l.max_bind_groups = adapter.max_bind_groups;
    l
}

/// The features to request: those of the kernel variant ([`crate::variant`]).
pub use crate::variant::workload_features;

impl GpuContext {
    /// Picks an adapter for `choice` and creates a device with the limits the
    /// simulation needs ([`GpuContext::new_async`], waited for). Native targets only:
    /// on the web it gives [`GpuError::WouldBlock`].
    pub fn new(choice: BackendChoice) -> Result<GpuContext, GpuError> {
        platform::wait("GpuContext::new", Self::new_async(choice))
    }

    /// Picks an adapter for `choice` and creates a device with the limits the
    /// simulation needs. Native targets rank every adapter ([`rank`]); the web asks
    /// the browser for its WebGPU adapter (`choice` does not apply there).
    pub async fn new_async(choice: BackendChoice) -> Result<GpuContext, GpuError> {
        let backends = choice.backends();
        let instance = platform::instance(backends);
        let adapter = platform::adapter(&instance, backends).await?;
        Self::with_adapter_async(instance, adapter).await
    }

    /// Creates the device on an adapter already chosen ([`GpuContext::with_adapter_async`],
    /// waited for; native targets only).
    pub fn with_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<GpuContext, GpuError> {
        platform::wait(
            "GpuContext::with_adapter",
            Self::with_adapter_async(instance, adapter),
        )
    }

    /// Creates the device on an adapter already chosen.
    pub async fn with_adapter_async(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<GpuContext, GpuError> {
        let desc = wgpu::DeviceDescriptor {
            label: Some("exploder"),
            required_features: workload_features(&adapter),
            required_limits: workload_limits(&adapter.limits()),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        };
        let (device, queue) = adapter
            .request_device(&desc)
            .await
            .map_err(|e| GpuError::RequestDevice(e.to_string()))?;
        let ctx = Self::from_existing(instance, adapter, device, queue);
        let errors = ctx.errors.clone();
        ctx.device
            .on_uncaptured_error(Arc::new(move |e| errors.record(convert_error(e))));
        Ok(ctx)
    }

    /// Wraps a device created elsewhere (the viewer's egui device). Its uncaptured
    /// error handler is left alone; the simulation uses error scopes and a device-lost
    /// callback instead. Its limits may be lower than [`workload_limits`]: large scenes
    /// are then split into more chunks.
    pub fn from_existing(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> GpuContext {
        let summary = AdapterSummary::of(&adapter.get_info());
        let errors = Arc::new(ErrorSink::default());
        let sink = errors.clone();
        device.set_device_lost_callback(move |reason, msg| {
            if reason != wgpu::DeviceLostReason::Destroyed {
                sink.record(GpuError::DeviceLost(format!("{reason:?}: {msg}")));
            }
        });
        GpuContext {
            instance,
            adapter,
            device,
            queue,
            summary,
            errors,
            kernels: Mutex::new(Vec::new()),
        }
    }

    /// The kernels of `variant` on this device, compiled on first use.
    pub(crate) fn kernels(&self, variant: KernelVariant) -> Result<Arc<Kernels>, GpuError> {
        let mut cache = self.kernels.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = cache.iter().find(|k| k.variant == variant) {
            return Ok(k.clone());
        }
        let k = Arc::new(self.scoped(|| Kernels::new(&self.device, variant))?);
        cache.push(k.clone());
        Ok(k)
    }

    /// Whether dynamic windows should be summed with subgroup broadcasts on this
    /// device ([`crate::variant::subgroup_sums_fit`]).
    pub fn subgroup_window(&self) -> bool {
        crate::variant::subgroup_sums_fit(&self.adapter.get_info(), self.device.features())
    }

    /// The device's limits.
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }

    /// Blocks until all submitted work is done (native; on the web it only reports
    /// errors recorded so far, the browser runs the queue by itself).
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
        self.errors.check()
    }

    /// Runs `f` inside validation and out-of-memory error scopes and returns the first
    /// error either caught (scopes are per thread, so this works on a shared device).
    pub fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        scoped(&self.device, &self.errors, f)
    }
}

/// [`GpuContext::scoped`] for code that holds the device and error sink only. On the
/// web the scopes' errors arrive later and are reported by the next check of `errors`
/// ([`platform`]).
pub fn scoped<T>(
    device: &wgpu::Device,
    errors: &Arc<ErrorSink>,
    f: impl FnOnce() -> T,
) -> Result<T, GpuError> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let val = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let out = f();
    if let Some(e) = platform::settle_scopes(errors, val, oom) {
        return Err(convert_error(e));
    }
    errors.check()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_names_parse() {
        for (s, b) in [
            ("auto", BackendChoice::Auto),
            ("Vulkan", BackendChoice::Vulkan),
            ("gl", BackendChoice::Gl),
            ("metal", BackendChoice::Metal),
            ("dx12", BackendChoice::Dx12),
        ] {
            assert_eq!(s.parse::<BackendChoice>(), Ok(b));
            assert_eq!(b.to_string().parse::<BackendChoice>(), Ok(b));
        }
        assert!(matches!(
            "webgpu".parse::<BackendChoice>(),
            Err(GpuError::UnknownBackend(_))
        ));
    }

    #[test]
    fn real_gpus_rank_before_software_and_native_apis_before_gl() {
        use wgpu::{Backend, DeviceType};
        let order = [
            (DeviceType::DiscreteGpu, Backend::Vulkan),
            (DeviceType::DiscreteGpu, Backend::Gl),
            (DeviceType::IntegratedGpu, Backend::Metal),
            (DeviceType::IntegratedGpu, Backend::Gl),
            (DeviceType::VirtualGpu, Backend::Dx12),
            (DeviceType::Other, Backend::Vulkan),
            (DeviceType::Cpu, Backend::Vulkan),
            (DeviceType::Cpu, Backend::Gl),
        ];
        let ranks: Vec<u32> = order.iter().map(|&(t, b)| rank(t, b)).collect();
        assert!(ranks.windows(2).all(|w| w[0] < w[1]), "{ranks:?}");
        // Backends other than the native three count as GL does.
        assert_eq!(
            rank(DeviceType::Cpu, Backend::Noop),
            rank(DeviceType::Cpu, Backend::Gl)
        );
    }

    #[test]
    fn no_adapter_says_what_to_install() {
        let e = no_adapter_hint(wgpu::Backends::VULKAN, Some("nvidia"), &[]).to_string();
        assert!(e.contains("apt-get install mesa-vulkan-drivers"), "{e}");
        assert!(e.contains("WGPU_ADAPTER_NAME=\"nvidia\""), "{e}");
    }

    #[test]
    fn workload_limits_take_the_adapters_maxima() {
        let mut adapter = wgpu::Limits::downlevel_defaults();
        adapter.max_storage_buffer_binding_size = 1 << 30;
        adapter.max_buffer_size = 1 << 31;
        let l = workload_limits(&adapter);
        assert_eq!(l.max_storage_buffer_binding_size, 1 << 30);
        assert_eq!(l.max_buffer_size, 1 << 31);
        assert!(
            l.check_limits(&adapter),
            "never more than the adapter offers"
        );
    }
}
