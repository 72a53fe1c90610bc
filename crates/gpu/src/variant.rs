//! The driver-specific variant of the simulation kernels, decided here and nowhere else.
//!
//! Software adapters (CPU drivers such as lavapipe) run `rk4_window` faster with two
//! changes that would cost registers or nothing on a real GPU (docs/performance.md):
//! - **subgroup window sums** (WESL feature `subgroup_sums`,
//!   `shaders/software/subgroup_sums.wesl`): each lane of 8 reads one bomb of a dynamic
//!   window and the others take it by `subgroupBroadcast`, since such drivers read a
//!   uniform inside a loop lane by lane. Needs `Features::SUBGROUP` and subgroups of at
//!   least 8 lanes;
//! - **four lanes per thread** (WESL feature `four_lanes`,
//!   `shaders/software/four_lanes.wesl`): a block row is one vec4 load for four
//!   fragments, since every load is a loop over the SIMD lanes whatever its width.
//!
//! The subgroup variant also links `rigid_window` with `subgroup_sums`
//! (shaders/sim/rigid_window.wesl): subgroup sums, and the ground contact run only after
//! steps where some fragment of a subgroup may be near the ground, since such drivers
//! execute both sides of every branch and jump only at the end of a loop.
//!
//! - **dynamic windows** (SwiftShader only, [`unrolled_windows_fit`]): every window runs
//!   on the `DYNAMIC_COUNT` pipeline, never on one specialised to its bomb count, since
//!   SwiftShader's compiler (in Chromium's GPU process) grows without bound on the
//!   `rigid_window` specialised to two bombs and the GPU process dies
//!   (docs/decisions.md).
//!
//! The variants give the same bits as the plain kernels (tests/fused_steps.rs,
//! tests/rigid_parity.rs).

/// How `rk4_window` sums a dynamic window (a plan whose bomb count is read at run time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RK4Variant {
    /// One uniform read per bomb field: one load for all lanes on a GPU.
    Plain,
    /// Subgroup broadcasts from the lane that read each bomb (software adapters); in
    /// `rigid_window` also the ground contact skipped per subgroup.
    Subgroup,
}

/// The kernel variant one simulation compiles: the software adapter's choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KernelVariant {
    /// How dynamic windows are summed.
    pub sums: RK4Variant,
    /// Whether `rk4_window` takes four fragment lanes per thread (one vec4 load per
    /// block row for four fragments) rather than one (see
    /// `FragmentChunk::window_groups`, which sizes the dispatch).
    pub four_lanes: bool,
    /// Whether windows of up to `UNROLLED_MAX` bombs run on a pipeline specialised to
    /// their count (`BOMBS`); otherwise on the one that reads the count from the plan.
    pub unrolled_windows: bool,
}

impl KernelVariant {
    /// The plain kernels of a real GPU.
    pub const PLAIN: KernelVariant = KernelVariant {
        sums: RK4Variant::Plain,
        four_lanes: false,
        unrolled_windows: true,
    };

    /// The variant for a device: subgroup sums where `subgroup_sums_fit` and the caller
    /// allows them (`allow_subgroups`), four lanes on software adapters unless
    /// `four_lanes` says otherwise.
    pub fn choose(
        software: bool,
        subgroup_sums_fit: bool,
        allow_subgroups: bool,
        four_lanes: Option<bool>,
    ) -> KernelVariant {
        KernelVariant {
            sums: if allow_subgroups && subgroup_sums_fit {
                RK4Variant::Subgroup
            } else {
                RK4Variant::Plain
            },
            four_lanes: four_lanes.unwrap_or(software),
            unrolled_windows: true,
        }
    }

    /// This variant with windows specialised to their bomb count or not (see
    /// [`unrolled_windows_fit`]).
    pub fn with_unrolled_windows(self, unrolled_windows: bool) -> KernelVariant {
        KernelVariant {
            unrolled_windows,
            ..self
        }
    }

    /// The pipeline a window of `unrolled` bombs runs on (`WindowKernel::pipeline`):
    /// the count itself, or `None` (any count) where windows are not unrolled.
    pub fn window_count(self, unrolled: Option<usize>) -> Option<usize> {
        unrolled.filter(|_| self.unrolled_windows)
    }

    /// `rk4_window` as linked in this variant.
    pub fn rk4_window(self) -> exploder_shaders::Kernel {
        exploder_shaders::sim::rk4_window(self.sums == RK4Variant::Subgroup, self.four_lanes)
    }

    /// `rigid_window` as linked in this variant, with rotation or without (one
    /// fragment lane per thread in every variant).
    pub fn rigid_window(self, rotation: bool) -> exploder_shaders::Kernel {
        exploder_shaders::sim::rigid_window(rotation, self.sums == RK4Variant::Subgroup)
    }
}

/// Whether subgroup window sums suit this adapter and device: a software adapter whose
/// subgroups have at least 8 lanes, on a device created with `Features::SUBGROUP`. Real
/// GPUs read a uniform at a loop index once for all lanes.
pub fn subgroup_sums_fit(info: &wgpu::AdapterInfo, device_features: wgpu::Features) -> bool {
    info.device_type == wgpu::DeviceType::Cpu
        && info.subgroup_min_size >= 8
        && device_features.contains(wgpu::Features::SUBGROUP)
}

/// Whether windows may run on pipelines specialised to their bomb count: everywhere but
/// SwiftShader, whose compiler runs out of memory on the `rigid_window` specialised to
/// two bombs (docs/decisions.md). The dynamic pipeline gives the same bits.
pub fn unrolled_windows_fit(info: &wgpu::AdapterInfo) -> bool {
    !(info.device_type == wgpu::DeviceType::Cpu && info.name.contains("SwiftShader"))
}

/// The device features the variant needs: subgroups on software adapters that have
/// them, nothing else.
pub fn workload_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    if adapter.get_info().device_type == wgpu::DeviceType::Cpu {
        adapter.features() & wgpu::Features::SUBGROUP
    } else {
        wgpu::Features::empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn software_adapters_get_the_software_variant_where_it_fits() {
        let sub = RK4Variant::Subgroup;
        let plain = RK4Variant::Plain;
        let v = |software, fit, allow, four| KernelVariant::choose(software, fit, allow, four);
        assert_eq!(
            v(true, true, true, None),
            KernelVariant {
                sums: sub,
                four_lanes: true,
                unrolled_windows: true,
            }
        );
        assert_eq!(v(false, false, true, None), KernelVariant::PLAIN);
        // Subgroup sums need both the device's fit and the caller's consent.
        assert_eq!(v(true, false, true, None).sums, plain);
        assert_eq!(v(true, true, false, None).sums, plain);
        // An explicit lane count wins over the adapter kind.
        assert!(!v(true, true, true, Some(false)).four_lanes);
        assert!(v(false, false, false, Some(true)).four_lanes);
    }

    #[test]
    fn swiftshader_runs_every_window_on_the_dynamic_pipeline() {
        let info = |name: &str, device_type| wgpu::AdapterInfo {
            name: name.into(),
            ..wgpu::AdapterInfo::new(device_type, wgpu::Backend::Vulkan)
        };
        let cpu = wgpu::DeviceType::Cpu;
        assert!(!unrolled_windows_fit(&info(
            "SwiftShader Device (Subzero)",
            cpu
        )));
        assert!(unrolled_windows_fit(&info(
            "llvmpipe (LLVM 15.0.7, 256 bits)",
            cpu
        )));
        let gpu = wgpu::DeviceType::DiscreteGpu;
        assert!(unrolled_windows_fit(&info("NVIDIA H100", gpu)));
        let dynamic = KernelVariant::PLAIN.with_unrolled_windows(false);
        assert_eq!(dynamic.window_count(Some(2)), None);
        assert_eq!(KernelVariant::PLAIN.window_count(Some(2)), Some(2));
        assert_eq!(KernelVariant::PLAIN.window_count(None), None);
    }

    #[test]
    fn each_variant_links_its_own_rk4_window() {
        for sums in [RK4Variant::Plain, RK4Variant::Subgroup] {
            for four_lanes in [false, true] {
                let v = KernelVariant {
                    sums,
                    four_lanes,
                    unrolled_windows: true,
                };
                let src = v.rk4_window().wgsl;
                assert_eq!(
                    src.contains("subgroupBroadcast"),
                    sums == RK4Variant::Subgroup
                );
                assert_eq!(src.contains("fn load_quad"), four_lanes);
                assert!(src.contains("fn rk4_window("));
                for rotation in [false, true] {
                    let rigid = v.rigid_window(rotation).wgsl;
                    assert_eq!(rigid.contains("subgroupAny"), sums == RK4Variant::Subgroup);
                    assert!(rigid.contains("fn rigid_window("));
                }
            }
        }
    }
}
