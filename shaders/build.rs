//! Links each kernel's WESL module (with its imports) into one WGSL string per variant,
//! written to OUT_DIR as `<artifact>.wgsl` and included by src/lib.rs. Each compute
//! kernel is then reflected with naga (build/reflect.rs): its bindings go to
//! OUT_DIR/kernels.rs as one `Kernel` constant per artifact.

#[path = "build/reflect.rs"]
mod reflect;

use std::path::PathBuf;

use reflect::Kernel;
use wesl::{ManglerKind, Wesl};

/// Every WESL feature the modules test: each artifact sets all of them.
const FEATURES: [&str; 6] = [
    "window",
    "culled",
    "subgroup_sums",
    "four_lanes",
    "render",
    "rotation",
];

/// Links `root` (a module path such as `package::sim::rk4_step`) into `artifact` with
/// the features in `on` enabled and the others disabled; returns the WGSL.
fn link(root: &str, artifact: &str, on: &[&str]) -> String {
    let mut compiler = Wesl::new(".");
    // Names stay as written (no module prefixes): the host sets pipeline constants and
    // the tests look up structs by name. Modules must not declare the same name twice.
    compiler.set_mangler(ManglerKind::None);
    for feature in FEATURES {
        compiler.set_feature(feature, on.contains(&feature));
    }
    let root = root
        .parse()
        .unwrap_or_else(|e| panic!("module path {root}: {e}"));
    compiler.build_artifact(&root, artifact);
    let path = out_dir().join(format!("{artifact}.wgsl"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn out_dir() -> PathBuf {
    PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"))
}

/// The compute kernels linked so far, reflected.
#[derive(Default)]
struct Kernels(Vec<Kernel>);

impl Kernels {
    /// Links `root` into `artifact` as [`link`] does and reflects its bindings.
    fn link(&mut self, root: &str, artifact: &str, on: &[&str]) {
        let wgsl = link(root, artifact, on);
        self.0.push(reflect::reflect(artifact, &wgsl));
    }
}

fn main() {
    let mut kernels = Kernels::default();
    link_paper(&mut kernels);
    link_rigid(&mut kernels);
    kernels.link("package::probe::accel_probe", "accel_probe", &[]);
    kernels.link("package::probe::collider_probe", "collider_probe", &[]);
    link_render();
    let path = out_dir().join("kernels.rs");
    std::fs::write(&path, reflect::source(&kernels.0))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// The paper's kernels: RK4 (per step, per window in four variants, culled), the
/// planner, the reach grid's passes, the ball's contact pass and the collider's.
fn link_paper(k: &mut Kernels) {
    k.link("package::sim::rk4_step", "rk4_step", &[]);
    for (subgroup_sums, four_lanes) in [(false, false), (false, true), (true, false), (true, true)]
    {
        let mut on = vec!["window"];
        let mut name = String::from("rk4_window");
        if subgroup_sums {
            on.push("subgroup_sums");
            name.push_str("_subgroup_sums");
        }
        if four_lanes {
            on.push("four_lanes");
            name.push_str("_four_lanes");
        }
        k.link("package::sim::rk4_window", &name, &on);
    }
    k.link("package::sim::window_plan", "window_plan", &[]);
    for pass in ["cull_clear", "cull_count", "cull_scan", "cull_scatter"] {
        k.link(&format!("package::sim::{pass}"), pass, &[]);
    }
    k.link("package::sim::cull_sort", "cull_sort", &[]);
    k.link("package::sim::rk4_step", "rk4_step_culled", &["culled"]);
    k.link(
        "package::sim::ball_contact_count",
        "ball_contact_count",
        &[],
    );
    k.link(
        "package::sim::ball_contact_scatter",
        "ball_contact_scatter",
        &[],
    );
    k.link("package::sim::spawn_scan", "spawn_scan", &[]);
    k.link(
        "package::sim::collider_contact_count",
        "collider_contact_count",
        &[],
    );
    k.link(
        "package::sim::collider_contact_scatter",
        "collider_contact_scatter",
        &[],
    );
}

/// The rigid kernels (docs/model.md §5), rotation off and on; the contact kernels (ball
/// and collider) with rotation.
fn link_rigid(k: &mut Kernels) {
    for (rotation, suffix) in [(false, ""), (true, "_rotation")] {
        let on: &[&str] = if rotation { &["rotation"] } else { &[] };
        let window: &[&str] = if rotation {
            &["window", "rotation"]
        } else {
            &["window"]
        };
        k.link(
            "package::sim::rigid_step",
            &format!("rigid_step{suffix}"),
            on,
        );
        let mut culled = on.to_vec();
        culled.push("culled");
        k.link(
            "package::sim::rigid_step",
            &format!("rigid_step_culled{suffix}"),
            &culled,
        );
        k.link(
            "package::sim::rigid_window",
            &format!("rigid_window{suffix}"),
            window,
        );
        // The software variant: subgroup window sums and the ground contact skipped
        // where no fragment of a subgroup is near the plane.
        let mut subgroups = window.to_vec();
        subgroups.push("subgroup_sums");
        k.link(
            "package::sim::rigid_window",
            &format!("rigid_window{suffix}_subgroup_sums"),
            &subgroups,
        );
        k.link(
            "package::sim::ground_contact",
            &format!("ground_contact{suffix}"),
            on,
        );
    }
    k.link(
        "package::sim::ball_contact_count",
        "ball_contact_count_rotation",
        &["rotation"],
    );
    k.link(
        "package::sim::ball_contact_scatter",
        "ball_contact_scatter_rotation",
        &["rotation"],
    );
    k.link(
        "package::sim::collider_contact_count",
        "collider_contact_count_rotation",
        &["rotation"],
    );
    k.link(
        "package::sim::collider_contact_scatter",
        "collider_contact_scatter_rotation",
        &["rotation"],
    );
}

/// The renderer's modules.
fn link_render() {
    link(
        "package::render::fragments",
        "render_fragments",
        &["render"],
    );
    link(
        "package::render::fragments",
        "render_fragments_spin",
        &["render", "rotation"],
    );
    link("package::render::textured", "render_textured", &["render"]);
    link(
        "package::render::textured",
        "render_textured_spin",
        &["render", "rotation"],
    );
    link("package::render::ground", "render_ground", &["render"]);
    link("package::render::spheres", "render_spheres", &["render"]);
    link("package::render::grid", "render_grid", &["render"]);
    link("package::render::corners", "render_corners", &["render"]);
    link(
        "package::render::colliders",
        "render_colliders",
        &["render"],
    );
    link(
        "package::render::accumulate",
        "render_accumulate",
        &["render"],
    );
}
