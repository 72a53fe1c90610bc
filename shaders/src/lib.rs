//! Exploder's shaders: the WESL modules under `shaders/` (`shared/` modules, `sim/`
//! compute kernels, `software/` driver variant, `render/` pipelines, `probe/` test
//! kernel), linked by build.rs into one plain WGSL string per kernel and variant.
//!
//! Each kernel file holds one entry point named after the file.

/// The linked WGSL of build.rs's artifact `$name`.
macro_rules! linked {
    ($name:literal) => {
        include_str!(concat!(env!("OUT_DIR"), "/", $name, ".wgsl"))
    };
}

/// The simulation kernels (`shaders/sim/`).
pub mod sim {
    /// `rk4_step`: one RK4 step per fragment over the bomb buffer.
    pub const RK4_STEP: &str = linked!("rk4_step");
    /// `window_plan`: the GPU's plan of one step for `rk4_window`.
    pub const WINDOW_PLAN: &str = linked!("window_plan");
    /// `cull_clear`, `cull_count`, `cull_scan`, `cull_scatter`: fill the reach grid
    /// that `window_plan` laid out, in that order (issue 12).
    pub const CULL_CLEAR: &str = linked!("cull_clear");
    /// See [`CULL_CLEAR`].
    pub const CULL_COUNT: &str = linked!("cull_count");
    /// See [`CULL_CLEAR`].
    pub const CULL_SCAN: &str = linked!("cull_scan");
    /// See [`CULL_CLEAR`].
    pub const CULL_SCATTER: &str = linked!("cull_scatter");
    /// `cull_sort`: puts each cell of the filled reach grid in bomb order.
    pub const CULL_SORT: &str = linked!("cull_sort");
    /// `rk4_step_culled`: `rk4_step` (WESL feature `culled`) over the bombs the reach
    /// grid says can push.
    pub const RK4_STEP_CULLED: &str = linked!("rk4_step_culled");
    /// `ball_contact_count`: step 1 of a contact pass.
    pub const BALL_CONTACT_COUNT: &str = linked!("ball_contact_count");
    /// `ball_contact_scatter`: step 3 of a contact pass.
    pub const BALL_CONTACT_SCATTER: &str = linked!("ball_contact_scatter");
    /// `spawn_scan`: step 2 of a contact pass.
    pub const SPAWN_SCAN: &str = linked!("spawn_scan");

    /// `rigid_step`: one rigid RK4 step per fragment (docs/model.md §5), with rotation or without.
    pub fn rigid_step(rotation: bool) -> &'static str {
        if rotation {
            linked!("rigid_step_rotation")
        } else {
            linked!("rigid_step")
        }
    }

    /// `rigid_step` over the bombs the reach grid says can push (issue 12), with
    /// rotation or without.
    pub fn rigid_step_culled(rotation: bool) -> &'static str {
        if rotation {
            linked!("rigid_step_culled_rotation")
        } else {
            linked!("rigid_step_culled")
        }
    }

    /// `rigid_window`: up to 64 rigid steps per dispatch with the ground contact after
    /// each, with rotation or without, plain or in the software variant (`subgroup_sums`).
    pub fn rigid_window(rotation: bool, subgroup_sums: bool) -> &'static str {
        match (rotation, subgroup_sums) {
            (false, false) => linked!("rigid_window"),
            (true, false) => linked!("rigid_window_rotation"),
            (false, true) => linked!("rigid_window_subgroup_sums"),
            (true, true) => linked!("rigid_window_rotation_subgroup_sums"),
        }
    }

    /// `ground_contact`: docs/model.md §5.5's contact pass, with rotation or without.
    pub fn ground_contact(rotation: bool) -> &'static str {
        if rotation {
            linked!("ground_contact_rotation")
        } else {
            linked!("ground_contact")
        }
    }

    /// `ball_contact_count` on the rotated triangle (docs/model.md §5.3 with §4).
    pub const BALL_CONTACT_COUNT_ROTATION: &str = linked!("ball_contact_count_rotation");
    /// `ball_contact_scatter` on the rotated triangle.
    pub const BALL_CONTACT_SCATTER_ROTATION: &str = linked!("ball_contact_scatter_rotation");

    /// `rk4_window` (up to 64 steps per dispatch over a planned window of bombs) with
    /// the software variant's WESL features `subgroup_sums` and `four_lanes`
    /// (`shaders/software/`) on or off.
    pub fn rk4_window(subgroup_sums: bool, four_lanes: bool) -> &'static str {
        match (subgroup_sums, four_lanes) {
            (false, false) => linked!("rk4_window"),
            (false, true) => linked!("rk4_window_four_lanes"),
            (true, false) => linked!("rk4_window_subgroup_sums"),
            (true, true) => linked!("rk4_window_subgroup_sums_four_lanes"),
        }
    }
}

/// `accel_probe` (`shaders/probe/`): the force seam's acceleration for a list of
/// fragments, for tests and tools.
pub const ACCEL_PROBE: &str = linked!("accel_probe");

/// The render pipelines (`shaders/render/`), one module each.
pub mod render {
    /// `vs_fragments`, `fs_fragments`.
    pub const FRAGMENTS: &str = linked!("render_fragments");
    /// `vs_fragments`, `fs_fragments` for rigid fragments (WESL feature `spin`): the
    /// chunk's spin blocks bound too, fragments drawn rotated (docs/model.md §5.3).
    pub const FRAGMENTS_SPIN: &str = linked!("render_fragments_spin");
    /// `vs_textured`, `fs_textured`: fragments with the source's look (texture
    /// coordinates, normals, materials of `exploder_sim::subdivide::Look`).
    pub const TEXTURED: &str = linked!("render_textured");
    /// `vs_textured`, `fs_textured` for rigid fragments (spin blocks bound, rotated).
    pub const TEXTURED_SPIN: &str = linked!("render_textured_spin");
    /// `vs_ground`, `fs_ground`: the ground plane of docs/model.md §5.5.
    pub const GROUND: &str = linked!("render_ground");
    /// `vs_spheres`, `fs_spheres`, `fs_spheres_hidden`.
    pub const SPHERES: &str = linked!("render_spheres");
    /// `vs_grid`, `fs_grid`.
    pub const GRID: &str = linked!("render_grid");
}

/// One linked module, for validation.
#[derive(Clone, Copy, Debug)]
pub struct Linked {
    /// The artifact's name.
    pub name: &'static str,
    /// Its WGSL.
    pub source: &'static str,
    /// Whether it uses subgroup operations (validate with subgroup capabilities).
    pub subgroups: bool,
}

/// Every linked module and variant.
pub fn all() -> Vec<Linked> {
    let plain = |name, source| Linked {
        name,
        source,
        subgroups: false,
    };
    let mut out = vec![
        plain("rk4_step", sim::RK4_STEP),
        plain("window_plan", sim::WINDOW_PLAN),
        plain("cull_clear", sim::CULL_CLEAR),
        plain("cull_count", sim::CULL_COUNT),
        plain("cull_scan", sim::CULL_SCAN),
        plain("cull_scatter", sim::CULL_SCATTER),
        plain("cull_sort", sim::CULL_SORT),
        plain("rk4_step", sim::RK4_STEP_CULLED),
        plain("ball_contact_count", sim::BALL_CONTACT_COUNT),
        plain("ball_contact_scatter", sim::BALL_CONTACT_SCATTER),
        plain("spawn_scan", sim::SPAWN_SCAN),
        plain("accel_probe", ACCEL_PROBE),
        plain("render_fragments", render::FRAGMENTS),
        plain("render_fragments_spin", render::FRAGMENTS_SPIN),
        plain("render_textured", render::TEXTURED),
        plain("render_textured_spin", render::TEXTURED_SPIN),
        plain("render_ground", render::GROUND),
        plain("render_spheres", render::SPHERES),
        plain("render_grid", render::GRID),
    ];
    for rotation in [false, true] {
        out.push(plain("rigid_step", sim::rigid_step(rotation)));
        out.push(plain("rigid_step", sim::rigid_step_culled(rotation)));
        for subgroup_sums in [false, true] {
            out.push(Linked {
                name: "rigid_window",
                source: sim::rigid_window(rotation, subgroup_sums),
                subgroups: subgroup_sums,
            });
        }
        out.push(plain("ground_contact", sim::ground_contact(rotation)));
    }
    out.push(plain(
        "ball_contact_count",
        sim::BALL_CONTACT_COUNT_ROTATION,
    ));
    out.push(plain(
        "ball_contact_scatter",
        sim::BALL_CONTACT_SCATTER_ROTATION,
    ));
    for subgroup_sums in [false, true] {
        for four_lanes in [false, true] {
            out.push(Linked {
                name: "rk4_window",
                source: sim::rk4_window(subgroup_sums, four_lanes),
                subgroups: subgroup_sums,
            });
        }
    }
    out
}
