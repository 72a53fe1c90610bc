//! The kernels parse and validate with naga (no GPU needed), and the host mirrors of
//! the WGSL structs have the sizes the shaders expect.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_shaders::{Linked, sim};

fn validate_with(name: &str, src: &str, caps: naga::valid::Capabilities) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    module
}

/// The type named `name` in `module`.
fn named_type<'m>(
    module: &'m naga::Module,
    name: &str,
) -> (naga::Handle<naga::Type>, &'m naga::Type) {
    module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"))
}

fn struct_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    layouter[named_type(module, name).0].size
}

fn validate_linked(l: &Linked) -> naga::Module {
    let caps = if l.subgroups {
        naga::valid::Capabilities::SUBGROUP
    } else {
        naga::valid::Capabilities::empty()
    };
    validate_with(l.name, l.source, caps)
}

#[test]
fn every_linked_module_and_variant_validates() {
    let all = exploder_shaders::all();
    // 12 kernels (with the reach grid's six), the probe, 9 render modules (fragments
    // and textured fragments, each also rigid, spheres, grid, the vertex-buffer path's
    // corners, ground, colliders), rk4_window in 4
    // variants; the 3 rigid kernels with and without rotation, rigid_step culled and
    // rigid_window's software variant with and without rotation, the 2 contact kernels
    // with rotation; the 2 collider contact kernels with and without rotation and
    // their probe.
    assert_eq!(all.len(), 42);
    for l in &all {
        let module = validate_linked(l);
        if l.name.starts_with("render_") {
            continue;
        }
        // One kernel per module, named like its file.
        let entries: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entries, [l.name], "{}", l.name);
    }
}

#[test]
fn kernels_structs_match_the_host() {
    let linked = |kernel: exploder_shaders::Kernel| {
        let l = exploder_shaders::all()
            .into_iter()
            .find(|l| l.source == kernel.wgsl)
            .unwrap();
        validate_linked(&l)
    };
    let rk4 = linked(sim::RK4_STEP);
    let window = linked(sim::rk4_window(false, false));
    let contact = linked(sim::BALL_CONTACT_SCATTER);
    let scan = linked(sim::SPAWN_SCAN);
    let plan = linked(sim::WINDOW_PLAN);
    use exploder_gpu::layout::{BallParams, ChunkInfo, Control, StepParams};
    for m in [&rk4, &contact, &plan] {
        assert_eq!(
            struct_size(m, "Bomb") as usize,
            size_of::<exploder_sim::Bomb>()
        );
        assert_eq!(
            struct_size(m, "StepParams") as usize,
            size_of::<StepParams>()
        );
    }
    for m in [&rk4, &window, &contact, &scan] {
        assert_eq!(struct_size(m, "ChunkInfo") as usize, size_of::<ChunkInfo>());
    }
    for m in [&rk4, &scan, &plan] {
        assert_eq!(struct_size(m, "Control") as usize, size_of::<Control>());
    }
    assert_eq!(
        struct_size(&contact, "BallParams") as usize,
        size_of::<BallParams>()
    );
    use exploder_gpu::plan::{PLAN_BYTES, UNROLLED_MAX, WindowBomb};
    for m in [&window, &plan] {
        assert_eq!(struct_size(m, "StepPlan") as u64, PLAN_BYTES);
        assert_eq!(
            struct_size(m, "WindowBomb") as usize,
            size_of::<WindowBomb>()
        );
    }
    assert_eq!(
        struct_size(&window, "StageFade") as usize,
        2 * 4 * UNROLLED_MAX
    );
    assert_eq!(
        struct_size(&window, "Window") as usize,
        size_of::<WindowBomb>() * UNROLLED_MAX
    );
}

/// The byte offset of member `member` of struct `name` in `module`.
fn member_offset(module: &naga::Module, name: &str, member: &str) -> u32 {
    match &named_type(module, name).1.inner {
        naga::TypeInner::Struct { members, .. } => {
            members
                .iter()
                .find(|m| m.name.as_deref() == Some(member))
                .unwrap_or_else(|| panic!("no member {name}.{member}"))
                .offset
        }
        other => panic!("{name} is {other:?}"),
    }
}

#[test]
fn collider_structs_match_the_host() {
    use exploder_gpu::collider::{BLOCK_CONTACTS_BYTES, CONTACTS_HEADER_BYTES, ColliderParams};
    use exploder_sim::collider::bvh::{BvhNode, BvhTriangle};
    for rotation in [false, true] {
        let count =
            naga::front::wgsl::parse_str(sim::collider_contact_count(rotation).wgsl).unwrap();
        let scatter =
            naga::front::wgsl::parse_str(sim::collider_contact_scatter(rotation).wgsl).unwrap();
        assert_eq!(
            struct_size(&count, "BvhNode") as usize,
            size_of::<BvhNode>()
        );
        assert_eq!(
            struct_size(&count, "BvhTriangle") as usize,
            size_of::<BvhTriangle>()
        );
        for (name, member, offset) in [
            ("BvhNode", "first", std::mem::offset_of!(BvhNode, first)),
            ("BvhNode", "hi", std::mem::offset_of!(BvhNode, hi)),
            ("BvhNode", "count", std::mem::offset_of!(BvhNode, count)),
            (
                "BvhTriangle",
                "index",
                std::mem::offset_of!(BvhTriangle, index),
            ),
            ("BvhTriangle", "b", std::mem::offset_of!(BvhTriangle, b)),
            ("BvhTriangle", "c", std::mem::offset_of!(BvhTriangle, c)),
        ] {
            assert_eq!(
                member_offset(&count, name, member) as usize,
                offset,
                "{name}.{member}"
            );
        }
        for m in [&count, &scatter] {
            assert_eq!(
                struct_size(m, "ColliderParams") as usize,
                size_of::<ColliderParams>()
            );
            assert_eq!(struct_size(m, "BlockContacts") as u64, BLOCK_CONTACTS_BYTES);
            assert_eq!(
                member_offset(m, "ColliderContacts", "blocks") as u64,
                CONTACTS_HEADER_BYTES
            );
            for (member, offset) in [
                ("axes", std::mem::offset_of!(ColliderParams, axes)),
                ("h", std::mem::offset_of!(ColliderParams, h)),
                ("p0", std::mem::offset_of!(ColliderParams, p0)),
            ] {
                assert_eq!(
                    member_offset(m, "ColliderParams", member) as usize,
                    offset,
                    "{member}"
                );
            }
        }
    }
}

#[test]
fn cull_structs_match_the_host() {
    use exploder_gpu::layout::{CULL_ALL, CULL_GRID, CULL_OFF, CullHeader, CullParams};
    let plan = naga::front::wgsl::parse_str(sim::WINDOW_PLAN.wgsl).unwrap();
    let step = naga::front::wgsl::parse_str(sim::RK4_STEP_CULLED.wgsl).unwrap();
    let scan = naga::front::wgsl::parse_str(sim::CULL_SCAN.wgsl).unwrap();
    let count = naga::front::wgsl::parse_str(sim::CULL_COUNT.wgsl).unwrap();
    for m in [&plan, &step, &scan, &count] {
        assert_eq!(
            member_offset(m, "CullLists", "items") as usize,
            size_of::<CullHeader>()
        );
        assert_eq!(member_offset(m, "CullLists", "mode"), 28);
        assert_eq!(member_offset(m, "CullLists", "capacity"), 52);
    }
    assert_eq!(
        struct_size(&plan, "CullParams") as usize,
        size_of::<CullParams>()
    );
    assert_eq!(
        member_offset(&plan, "CullParams", "wide") as usize,
        std::mem::offset_of!(CullParams, wide)
    );
    assert_eq!(const_u32(&plan, "CULL_OFF"), CULL_OFF);
    assert_eq!(const_u32(&plan, "CULL_ALL"), CULL_ALL);
    assert_eq!(const_u32(&plan, "CULL_GRID"), CULL_GRID);
    assert_eq!(const_u32(&step, "CULL_GRID"), CULL_GRID);
}

/// The value of the `u32` constant `name` of `module`.
fn const_u32(module: &naga::Module, name: &str) -> u32 {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name}"));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref e => panic!("{name} = {e:?}"),
    }
}

#[test]
fn rigid_kernels_structs_and_blocks_match_the_host() {
    use exploder_gpu::layout::{PhysicsParams, StepParams};
    use exploder_sim::fragments::{BodyBlock, RestBlock, SpinBlock, StateBlock};
    let floats = |bytes: usize| (bytes / 4) as u32;
    for rotation in [false, true] {
        let (none, subgroup) = (
            naga::valid::Capabilities::empty(),
            naga::valid::Capabilities::SUBGROUP,
        );
        for (name, source, caps) in [
            ("rigid_step", sim::rigid_step(rotation), none),
            ("rigid_window", sim::rigid_window(rotation, false), none),
            ("rigid_window", sim::rigid_window(rotation, true), subgroup),
            ("ground_contact", sim::ground_contact(rotation), none),
        ] {
            let m = validate_with(name, source.wgsl, caps);
            assert_eq!(
                struct_size(&m, "PhysicsParams") as usize,
                size_of::<PhysicsParams>(),
                "{name}"
            );
            // Keep in sync with exploder_sim::fragments: the block layouts.
            assert_eq!(
                const_u32(&m, "LANES"),
                exploder_sim::fragments::LANES as u32
            );
            assert_eq!(const_u32(&m, "REST_FLOATS"), floats(size_of::<RestBlock>()));
            assert_eq!(
                const_u32(&m, "STATE_FLOATS"),
                floats(size_of::<StateBlock>())
            );
            assert_eq!(const_u32(&m, "BODY_FLOATS"), floats(size_of::<BodyBlock>()));
            if rotation {
                assert_eq!(const_u32(&m, "SPIN_FLOATS"), floats(size_of::<SpinBlock>()));
            }
            if name == "rigid_step" {
                assert_eq!(
                    struct_size(&m, "StepParams") as usize,
                    size_of::<StepParams>()
                );
            }
        }
    }
    // The rotated contact kernels read the spin blocks.
    let m = validate_with(
        "ball_contact_count",
        sim::BALL_CONTACT_COUNT_ROTATION.wgsl,
        naga::valid::Capabilities::empty(),
    );
    assert_eq!(const_u32(&m, "SPIN_FLOATS"), floats(size_of::<SpinBlock>()));
    // Paper mode's kernels know nothing of the rigid blocks.
    for src in [
        sim::RK4_STEP,
        sim::BALL_CONTACT_COUNT,
        sim::BALL_CONTACT_SCATTER,
    ] {
        assert!(!src.wgsl.contains("spin") && !src.wgsl.contains("PhysicsParams"));
    }
}

/// Every `include_str!`/`include_bytes!` path under `dir` that climbs out of its
/// crate (more `..` than the file is deep below the crate root).
fn climbing_includes(dir: &std::path::Path, depth: usize, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            if !path.ends_with("target") {
                climbing_includes(&path, depth + 1, out);
            }
            continue;
        }
        if path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for mac in ["include_str!(\"", "include_bytes!(\""] {
            for (at, _) in text.match_indices(mac) {
                let arg = &text[at + mac.len()..];
                let ups = arg.split('/').take_while(|p| *p == "..").count();
                if ups > depth {
                    let end = arg.find('"').unwrap_or(0);
                    out.push(format!("{}: {}", path.display(), &arg[..end]));
                }
            }
        }
    }
}

#[test]
fn no_source_file_includes_a_path_outside_its_crate() {
    let workspace = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut found = Vec::new();
    let crates = workspace.join("crates");
    for entry in std::fs::read_dir(&crates).unwrap() {
        let krate = entry.unwrap().path();
        if krate.is_dir() {
            // Files in `src/` are one level below the crate root, and so on.
            climbing_includes(&krate, 0, &mut found);
        }
    }
    climbing_includes(&workspace.join("tests"), 0, &mut found);
    climbing_includes(&workspace.join("shaders"), 0, &mut found);
    assert!(
        found.is_empty(),
        "paths climbing out of a crate: {found:#?}"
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
