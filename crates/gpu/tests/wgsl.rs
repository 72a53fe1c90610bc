//! The kernels parse and validate with naga (no GPU needed), and the host mirrors of
//! the WGSL structs have the sizes the shaders expect.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::kernels::{
    ACCEL_WGSL, BOMB_WGSL, RK4Variant, contact_source, rk4_source, spawn_scan_source,
    window_plan_source,
};
use exploder_gpu::probe::ACCEL_PROBE_WGSL;

fn validate(name: &str, src: &str) -> naga::Module {
    validate_with(name, src, naga::valid::Capabilities::empty())
}

fn validate_with(name: &str, src: &str, caps: naga::valid::Capabilities) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    module
}

fn struct_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size
}

#[test]
fn kernels_validate_and_structs_match_the_host() {
    let rk4 = validate("rk4_step", &rk4_source(RK4Variant::Plain));
    validate_with(
        "rk4_step (subgroup)",
        &rk4_source(RK4Variant::Subgroup),
        naga::valid::Capabilities::SUBGROUP,
    );
    let contact = validate("ball_contact", &contact_source());
    let scan = validate("spawn_scan", &spawn_scan_source());
    let window = validate("window_plan", &window_plan_source());
    validate(
        "accel_probe",
        &format!("{BOMB_WGSL}\n{ACCEL_WGSL}\n{ACCEL_PROBE_WGSL}"),
    );
    use exploder_gpu::layout::{BallParams, ChunkInfo, Control, StepParams};
    for m in [&rk4, &contact] {
        assert_eq!(
            struct_size(m, "Bomb") as usize,
            size_of::<exploder_sim::Bomb>()
        );
        assert_eq!(
            struct_size(m, "StepParams") as usize,
            size_of::<StepParams>()
        );
        assert_eq!(struct_size(m, "ChunkInfo") as usize, size_of::<ChunkInfo>());
    }
    assert_eq!(struct_size(&rk4, "Control") as usize, size_of::<Control>());
    assert_eq!(struct_size(&scan, "Control") as usize, size_of::<Control>());
    assert_eq!(
        struct_size(&contact, "BallParams") as usize,
        size_of::<BallParams>()
    );
    use exploder_gpu::plan::{PLAN_BYTES, UNROLLED_MAX, WindowBomb};
    for m in [&rk4, &window] {
        assert_eq!(struct_size(m, "StepPlan") as u64, PLAN_BYTES);
    }
    assert_eq!(
        struct_size(&window, "StepParams") as usize,
        size_of::<StepParams>()
    );
    assert_eq!(
        struct_size(&window, "Control") as usize,
        size_of::<Control>()
    );
    assert_eq!(
        struct_size(&rk4, "WindowBomb") as usize,
        size_of::<WindowBomb>()
    );
    assert_eq!(
        struct_size(&rk4, "StageFade") as usize,
        2 * 4 * UNROLLED_MAX
    );
}

#[test]
fn chunk_plan_covers_every_block_once() {
    use exploder_gpu::chunk::{dispatch_dims, plan_chunks};
    assert_eq!(plan_chunks(0, 10), vec![]);
    assert_eq!(plan_chunks(25, 10), vec![(0, 10), (10, 10), (20, 5)]);
    assert_eq!(plan_chunks(20, 10), vec![(0, 10), (10, 10)]);
    assert_eq!(dispatch_dims(5, 65535), (5, 1));
    assert_eq!(dispatch_dims(70000, 65535), (65535, 2));
    assert_eq!(dispatch_dims(13, 3), (3, 5));
}
