//! What the user asks for and the one rule that resolves `auto`.
//!
//! `auto` runs the GPU engine on a hardware adapter and the CPU engine otherwise. A
//! software adapter (a CPU rasteriser) runs the GPU kernels on the same cores as the
//! CPU engine and, when rendering, competes with the rasteriser for them: the CPU
//! engine is the quicker or equal choice there, and it is the reference.

use std::fmt;
use std::str::FromStr;

use exploder_gpu::{AdapterSummary, GpuError};

/// Which engine runs a simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum EngineKind {
    /// The GPU engine on a hardware GPU, else the CPU engine (with a notice).
    #[default]
    Auto,
    /// The CPU reference (rayon, SIMD).
    Cpu,
    /// WGSL compute shaders through wgpu, on any adapter (software ones too).
    Gpu,
}

impl EngineKind {
    /// `"auto"`, `"cpu"` or `"gpu"`.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Auto => "auto",
            EngineKind::Cpu => "cpu",
            EngineKind::Gpu => "gpu",
        }
    }
}

impl fmt::Display for EngineKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An engine name that is not `auto`, `cpu` or `gpu`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown engine {0:?}: expected auto, cpu or gpu")]
pub struct UnknownEngine(pub String);

impl FromStr for EngineKind {
    type Err = UnknownEngine;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(EngineKind::Auto),
            "cpu" => Ok(EngineKind::Cpu),
            "gpu" => Ok(EngineKind::Gpu),
            other => Err(UnknownEngine(other.to_string())),
        }
    }
}

/// What [`decide`] chose.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decision {
    /// Run the GPU engine (on the adapter given to [`decide`]).
    pub gpu: bool,
    /// Why `auto` fell back to the CPU engine, to show the user.
    pub notice: Option<String>,
}

impl Decision {
    /// Prints the notice, if any, to stderr as `note: …`.
    pub fn announce(&self) {
        if let Some(n) = &self.notice {
            eprintln!("note: {n}");
        }
    }
}

/// The one engine rule: `cpu` is the CPU engine; `gpu` needs an adapter (its error
/// otherwise); `auto` is the GPU engine on a hardware adapter and the CPU engine, with
/// a notice, on a software adapter or none. `adapter` is the best adapter by
/// [`exploder_gpu::context::rank`], or why there is none.
pub fn decide(
    kind: EngineKind,
    adapter: Result<&AdapterSummary, &GpuError>,
) -> Result<Decision, GpuError> {
    let cpu = |notice: String| Decision {
        gpu: false,
        notice: Some(notice),
    };
    match (kind, adapter) {
        (EngineKind::Cpu, _) => Ok(Decision {
            gpu: false,
            notice: None,
        }),
        (EngineKind::Gpu, Err(e)) => Err(e.clone()),
        (EngineKind::Gpu, Ok(_)) => Ok(Decision {
            gpu: true,
            notice: None,
        }),
        (EngineKind::Auto, Err(e)) => Ok(cpu(format!("using the CPU engine: {e}"))),
        (EngineKind::Auto, Ok(a)) if a.is_software() => Ok(cpu(format!(
            "using the CPU engine: the best adapter, {} ({}), is a software rasteriser on \
             the same cores (ask for the GPU engine to run on it anyway)",
            a.name, a.backend
        ))),
        (EngineKind::Auto, Ok(_)) => Ok(Decision {
            gpu: true,
            notice: None,
        }),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn adapter(device_type: &str) -> AdapterSummary {
        AdapterSummary {
            name: "test adapter".into(),
            backend: "Vulkan".into(),
            device_type: device_type.into(),
            driver: String::new(),
        }
    }

    fn no_adapter() -> GpuError {
        GpuError::NoAdapter {
            backends: "VULKAN".into(),
            hint: "install a driver".into(),
        }
    }

    #[test]
    fn auto_takes_a_hardware_gpu_silently() {
        for ty in ["DiscreteGpu", "IntegratedGpu", "VirtualGpu"] {
            let d = decide(EngineKind::Auto, Ok(&adapter(ty))).unwrap();
            assert_eq!(
                d,
                Decision {
                    gpu: true,
                    notice: None
                },
                "{ty}"
            );
        }
    }

    #[test]
    fn auto_falls_back_to_the_cpu_on_software_or_no_adapter_with_a_notice() {
        let d = decide(EngineKind::Auto, Ok(&adapter("Cpu"))).unwrap();
        assert!(!d.gpu);
        let n = d.notice.unwrap();
        assert!(
            n.contains("CPU engine") && n.contains("test adapter"),
            "{n}"
        );
        let e = no_adapter();
        let d = decide(EngineKind::Auto, Err(&e)).unwrap();
        assert!(!d.gpu);
        let n = d.notice.unwrap();
        assert!(n.contains("install a driver"), "the reason is shown: {n}");
    }

    #[test]
    fn explicit_kinds_are_obeyed() {
        let soft = adapter("Cpu");
        let d = decide(EngineKind::Gpu, Ok(&soft)).unwrap();
        assert!(
            d.gpu && d.notice.is_none(),
            "gpu runs on a software adapter"
        );
        let e = no_adapter();
        assert_eq!(decide(EngineKind::Gpu, Err(&e)), Err(no_adapter()));
        for a in [Ok(&soft), Err(&e)] {
            let d = decide(EngineKind::Cpu, a).unwrap();
            assert!(!d.gpu && d.notice.is_none());
        }
        let hw = adapter("DiscreteGpu");
        assert!(!decide(EngineKind::Cpu, Ok(&hw)).unwrap().gpu);
    }

    #[test]
    fn names_round_trip() {
        for k in [EngineKind::Auto, EngineKind::Cpu, EngineKind::Gpu] {
            assert_eq!(k.to_string().parse::<EngineKind>(), Ok(k));
        }
        assert_eq!(" GPU ".parse::<EngineKind>(), Ok(EngineKind::Gpu));
        assert!("vulkan".parse::<EngineKind>().is_err());
    }
}
