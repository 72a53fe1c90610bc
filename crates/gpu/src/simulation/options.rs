//! The knobs of [`super::GpuSimulation::with_options`].

use crate::plan::{PLAN_MAX_BOMBS, PLAN_MAX_STEPS};

/// Knobs of [`super::GpuSimulation::with_options`]; the defaults suit every scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuOptions {
    /// Caps the bytes of one fragment binding below the device's limit, to force
    /// chunking (tests). `None`: the device's `max_storage_buffer_binding_size`.
    pub max_binding_bytes: Option<u64>,
    /// Caps how many spawned bombs the bomb buffer holds (tests of
    /// [`crate::GpuError::SpawnCapacity`]). `None`: one per fragment that can still be
    /// hit, which can never overflow, as long as it fits one binding.
    pub max_spawned_bombs: Option<u64>,
    /// Caps workgroups per dispatch dimension below the device's
    /// `max_compute_workgroups_per_dimension`, to force 2D dispatches (tests).
    pub max_workgroups_per_dimension: Option<u32>,
    /// Steps recorded per submission at most (each needs one 256-byte uniform slot).
    pub steps_per_submit: u32,
    /// Fragment-steps per submission at most, so one submission stays short (well under
    /// a second on software drivers): large scenes get fewer steps per submission.
    /// Steps of `rk4_window` count [`FUSED_STEP_COST`] each.
    pub fragment_steps_per_submit: u64,
    /// Steps one `rk4_window` dispatch may take while the host knows every bomb (at most
    /// [`PLAN_MAX_STEPS`]); 0 runs every step with the one-step kernel `rk4_step`.
    pub max_fused_steps: u32,
    /// Sums dynamic windows with subgroup broadcasts (and skips `rigid_window`'s ground
    /// contact per subgroup) where [`crate::GpuContext::subgroup_window`] says so
    /// ([`crate::variant::RK4Variant::Subgroup`]); `false` always uses
    /// [`crate::variant::RK4Variant::Plain`] (tests compare the two).
    pub subgroup_window: bool,
    /// Whether `rk4_window` takes four fragment lanes per thread (one vec4 load per
    /// block row for four fragments) or one. `None`: four on software adapters, where
    /// every load is a loop over the SIMD lanes, one on GPUs, where it keeps fewer
    /// registers live.
    pub four_lanes: Option<bool>,
    /// Whether ball steps sum only the bombs whose reach can touch a fragment (issue
    /// 12: the same bits); also off when the uploaded [`exploder_sim::Simulation`]
    /// has culling off ([`exploder_sim::Simulation::set_cull`]). Paper and rigid mode.
    /// On by default, from [`CULL_MIN_BOMBS`] pushing bombs.
    pub cull: bool,
    /// Ball steps with fewer pushing bombs than this take `rk4_window` (or `rk4_step`)
    /// rather than the culled kernel; tests set 1 to cull every step.
    pub cull_min_bombs: u32,
    /// Spheres whose box reaches this many times the mean `R + M` from their centre
    /// are summed by every fragment of the step rather than gridded (default
    /// [`CULL_WIDE`]).
    pub cull_wide: u32,
    /// The margin `M` of the reach grid (fragments wider than it sum every pushing
    /// bomb); `None`: [`crate::layout::cull_margin`] of the fragments. Tests set it.
    pub cull_margin: Option<f32>,
    /// Cell entries the reach grid holds per bomb slot (default
    /// [`CULL_ENTRIES_PER_BOMB`]); a step needing more sums every pushing bomb instead
    /// and counts in [`super::GpuSimulation::grid_fallback_steps`]. Tests set it small.
    pub cull_entries_per_bomb: u32,
}

impl Default for GpuOptions {
    fn default() -> Self {
        Self {
            max_binding_bytes: None,
            max_spawned_bombs: None,
            max_workgroups_per_dimension: None,
            steps_per_submit: 256,
            fragment_steps_per_submit: 1 << 25,
            max_fused_steps: PLAN_MAX_STEPS,
            subgroup_window: true,
            four_lanes: None,
            cull: true,
            cull_min_bombs: CULL_MIN_BOMBS,
            cull_wide: CULL_WIDE,
            cull_margin: None,
            cull_entries_per_bomb: CULL_ENTRIES_PER_BOMB,
        }
    }
}

/// Pushing bombs from which a ball step takes the culled kernel by default: those
/// that no window holds. On lavapipe a window of up to 1024 bombs beat the culled
/// kernel (ball scene, `n = 1`), and `rk4_step`, which reads every bomb, lost to it by
/// far (docs/performance-culling.md).
pub const CULL_MIN_BOMBS: u32 = PLAN_MAX_BOMBS as u32 + 1;

/// The default [`GpuOptions::cull_wide`]: a sphere summed by every fragment costs a
/// term per fragment, one gridded costs an entry per cell it meets; gridding all but
/// the widest measured faster on the ball scenes (docs/performance-culling.md).
pub const CULL_WIDE: u32 = 16;

/// The default [`GpuOptions::cull_entries_per_bomb`]: the need grows with the
/// subdivision, so this leaves room well past the shipped ball scene at `n = 5`
/// (measured in docs/performance-culling.md).
pub const CULL_ENTRIES_PER_BOMB: u32 = 128;

/// What one step of `rk4_window` costs against one of `rk4_step`, as a fraction
/// (numerator, denominator): state traffic dominates the one-step kernel on software
/// drivers, so a submission may hold 8 times as many fused steps.
pub const FUSED_STEP_COST: (u64, u64) = (1, 8);
