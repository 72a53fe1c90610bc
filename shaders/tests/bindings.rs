//! The reflected binding tables (build.rs): what each kernel binds, and that every
//! kernel stays within WebGPU's default of 8 storage buffers per shader stage.
#![allow(missing_docs)]

use exploder_shaders::{BindingKind, KERNELS, MOST_STORAGE_BUFFERS, sim};

/// WebGPU's default `maxStorageBuffersPerShaderStage`: a kernel over it would need a
/// device limit some adapters (and browsers) do not raise.
const MAX_STORAGE_BUFFERS: usize = 8;

/// The storage buffers of every kernel, pinned: a new binding shows here first. The
/// culled rigid step with rotation is at the limit, so a mesh collider (or anything
/// else) must find its buffers elsewhere than in the step kernels.
const STORAGE_BUFFERS: [(&str, usize); 33] = [
    ("rk4_step", 4),
    ("rk4_window", 2),
    ("rk4_window_four_lanes", 2),
    ("rk4_window_subgroup_sums", 2),
    ("rk4_window_subgroup_sums_four_lanes", 2),
    ("window_plan", 6),
    ("cull_clear", 2),
    ("cull_count", 3),
    ("cull_scan", 4),
    ("cull_scatter", 3),
    ("cull_sort", 3),
    ("rk4_step_culled", 6),
    ("ball_contact_count", 6),
    ("ball_contact_scatter", 7),
    ("spawn_scan", 2),
    ("collider_contact_count", 8),
    ("collider_contact_scatter", 7),
    ("rigid_step", 5),
    ("rigid_step_culled", 7),
    ("rigid_window", 3),
    ("rigid_window_subgroup_sums", 3),
    ("ground_contact", 3),
    ("rigid_step_rotation", 6),
    ("rigid_step_culled_rotation", 8),
    ("rigid_window_rotation", 4),
    ("rigid_window_rotation_subgroup_sums", 4),
    ("ground_contact_rotation", 4),
    ("ball_contact_count_rotation", 6),
    ("ball_contact_scatter_rotation", 7),
    ("collider_contact_count_rotation", 8),
    ("collider_contact_scatter_rotation", 7),
    ("accel_probe", 3),
    ("collider_probe", 4),
];

#[test]
fn every_kernel_binds_at_most_eight_storage_buffers() {
    let counts: Vec<(&str, usize)> = KERNELS
        .iter()
        .map(|k| (k.artifact, k.storage_buffers()))
        .collect();
    assert_eq!(counts, STORAGE_BUFFERS);
    for (artifact, n) in counts {
        assert!(n <= MAX_STORAGE_BUFFERS, "{artifact}: {n} storage buffers");
    }
    assert_eq!(sim::rigid_step_culled(true).storage_buffers(), 8);
    // The collider count binds the BVH and the scatter the bombs: each has its own
    // layout, as together they would bind 9.
    for rotation in [false, true] {
        assert_eq!(sim::collider_contact_count(rotation).storage_buffers(), 8);
        assert_eq!(sim::collider_contact_scatter(rotation).storage_buffers(), 7);
    }
    assert_eq!(MOST_STORAGE_BUFFERS, MAX_STORAGE_BUFFERS);
}

#[test]
fn tables_follow_the_wgsl() {
    let k = sim::rigid_step_culled(true);
    assert_eq!(
        (k.artifact, k.entry),
        ("rigid_step_culled_rotation", "rigid_step")
    );
    let names: Vec<(u32, &str)> = k.bindings.iter().map(|b| (b.binding, b.name)).collect();
    assert_eq!(
        names,
        [
            (0, "rest"),
            (1, "state"),
            (2, "bombs"),
            (4, "step"),
            (5, "chunk"),
            (6, "lists"),
            (7, "starts"),
            (8, "entries"),
            (9, "spin"),
            (10, "body"),
            (11, "physics"),
        ]
    );
    let kind = |name| k.bindings.iter().find(|b| b.name == name).map(|b| b.kind);
    assert_eq!(kind("rest"), Some(BindingKind::Storage { read_only: true }));
    assert_eq!(
        kind("spin"),
        Some(BindingKind::Storage { read_only: false })
    );
    assert_eq!(kind("physics"), Some(BindingKind::Uniform));
    // The culled variant of `rk4_step` reads the grid instead of the bomb count.
    let culled = sim::RK4_STEP_CULLED;
    assert_eq!(culled.entry, "rk4_step");
    assert!(culled.bindings.iter().all(|b| b.name != "control"));
    assert!(sim::RK4_STEP.bindings.iter().all(|b| b.name != "lists"));
    for k in KERNELS {
        assert!(
            k.bindings.windows(2).all(|w| w[0].binding < w[1].binding),
            "{}",
            k.artifact
        );
        assert!(
            k.bindings.iter().all(|b| b.group == 0 && b.min_size > 0),
            "{}",
            k.artifact
        );
    }
}
