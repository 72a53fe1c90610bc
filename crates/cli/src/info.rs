//! `exploder info FILE`: what loading a mesh or a scene finds.

use std::path::PathBuf;

use exploder_gpu::simulation::{GRID_BYTES_PER_SLOT, device_bytes_per_fragment};
use exploder_sim::mesh::LoadOptions;
use exploder_sim::scene::load_collider_shape;
use exploder_sim::subdivide::SubdivisionPlan;
use exploder_sim::{LoadedScene, Mass, Mesh, Physics};

/// Arguments of `exploder info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// A mesh (.obj, .gltf, .glb) or a scene (.toml).
    pub file: PathBuf,
    /// Subdivision level to count fragments for (meshes only; scenes use theirs).
    #[arg(short = 'n', long, default_value_t = 1)]
    pub subdivision: u32,
    /// How meshes are read (`--allow-outside-paths`).
    #[command(flatten)]
    pub load: crate::load_args::LoadArgs,
}

/// Prints the load report.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let is_scene = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_scene {
        let loaded = LoadedScene::load(&args.file)?;
        let s = &loaded.scene;
        let mesh_path = loaded.mesh_path();
        let (mesh, report) = Mesh::load_with(&mesh_path, &args.load.options())?;
        outln!("scene        {}", args.file.display());
        let mut placed = mesh.clone();
        if s.mesh.normalize {
            placed.normalize();
        }
        let (plan, warning) = s.plan(&placed);
        print_mesh(&mesh_path, &mesh, &report, &plan);
        if let Some(w) = warning {
            eprintln!("warning: {w}");
        }
        outln!("normalize    {}", s.mesh.normalize);
        outln!(
            "simulation   {} fps × {} substeps, {} s ({} steps, {} frames)",
            s.simulation.fps,
            s.simulation.substeps,
            s.simulation.duration,
            s.steps_until(s.simulation.duration),
            s.frame_count()
        );
        outln!("bombs        {}", s.bombs.len());
        for (i, b) in s.bombs.iter().enumerate() {
            outln!(
                "  bomb[{i}]    at {:?}, t = {}, ε = {}, a = {}, b = {}, c = {}, p = {}",
                b.position,
                b.start,
                b.duration,
                b.falloff.a,
                b.falloff.b,
                b.falloff.c,
                b.falloff.expansion
            );
        }
        match &s.ball {
            Some(b) => outln!(
                "ball         R = {} from {:?} at {:?}/s, t₀ = {}, k = {}, ε_c = {}",
                b.radius,
                b.position,
                b.velocity,
                b.start,
                b.k,
                b.duration
            ),
            None => outln!("ball         none"),
        }
        print_colliders(&loaded, &args.load.options())?;
        let fragments = plan.fragment_count() as u64;
        print_physics(&s.physics(), s.step_size());
        print_memory(s.bytes_per_fragment(), fragments);
        print_gpu_memory(&s.physics(), s.ball.is_some(), fragments);
    } else {
        let (mesh, report) = Mesh::load_with(&args.file, &args.load.options())?;
        let plan = SubdivisionPlan::uniform(report.triangles, args.subdivision.max(1));
        print_mesh(&args.file, &mesh, &report, &plan);
    }
    Ok(())
}

/// Each collider (docs/model.md §8): its file, its triangles and BVH, where it starts
/// and how it moves. Loading it is what the simulation does, so its errors are the same.
fn print_colliders(loaded: &LoadedScene, options: &LoadOptions) -> anyhow::Result<()> {
    let colliders = &loaded.scene.colliders;
    outln!("colliders    {}", colliders.len());
    for (i, c) in colliders.iter().enumerate() {
        let path = loaded.collider_path(i);
        let shape = load_collider_shape(&path, c.radius, options)?;
        let flipped = if shape.flipped {
            ", turned inside out"
        } else {
            ""
        };
        outln!(
            "  collider[{i}] {}: {} triangles, BVH {} nodes, depth {}{flipped}",
            path.display(),
            shape.triangles.len(),
            shape.bvh.nodes.len(),
            shape.bvh.depth
        );
        outln!(
            "               R = {} from {:?} at {:?}/s, t₀ = {}, k = {}, ε_c = {}",
            c.radius,
            c.position,
            c.velocity,
            c.start,
            c.k,
            c.duration
        );
    }
    Ok(())
}

fn print_mesh(
    path: &std::path::Path,
    mesh: &Mesh,
    report: &exploder_sim::LoadReport,
    plan: &SubdivisionPlan,
) {
    let (lo, hi) = report.bounds;
    outln!("mesh         {}", path.display());
    outln!("objects      {}", report.objects);
    outln!("vertices     {}", mesh.positions.len());
    outln!("triangles    {}", report.triangles);
    outln!("degenerate   {} dropped", report.degenerate_dropped);
    outln!("bounds       min {lo} max {hi}");
    outln!("radius       {}", mesh.bounding_radius());
    print_fragments(plan);
    let s = &mesh.surface;
    if !s.is_empty() {
        let textured = s
            .materials
            .iter()
            .filter(|m| m.base_color_texture.is_some())
            .count();
        outln!(
            "look         uv {}, normals {}, {} material(s), {textured} textured",
            if s.uv.is_some() { "yes" } else { "no" },
            if s.normal.is_some() { "yes" } else { "no" },
            s.materials.len()
        );
    }
    crate::load_args::print_warnings(report);
}

/// The fragment count, and for an adaptive plan (docs/model.md §7) how many triangles
/// have each level `n_T`.
fn print_fragments(plan: &SubdivisionPlan) {
    if let Some(n) = plan.uniform_level() {
        outln!("fragments    {} at n = {n}", plan.fragment_count());
        return;
    }
    outln!("fragments    {} adaptive", plan.fragment_count());
    let mut histogram = std::collections::BTreeMap::<u32, usize>::new();
    for t in 0..plan.triangles() {
        *histogram.entry(plan.level(t)).or_default() += 1;
    }
    for (n, triangles) in histogram {
        outln!(
            "  n_T = {n:<4} {triangles} triangles, {} fragments",
            triangles * (n as usize).pow(2)
        );
    }
}

/// The §5 extensions of a scene and its ground; `h` is the step (the spin cap).
fn print_physics(p: &Physics, h: f32) {
    if p.is_paper() {
        outln!("physics      paper mode");
    } else {
        outln!(
            "physics      {}, {}, gravity {:?}, drag {} /s, angular drag {} /s",
            if p.rotation {
                "rotation"
            } else {
                "no rotation"
            },
            match p.mass {
                Mass::Area => "mass ∝ area",
                Mass::Uniform => "uniform mass",
            },
            p.gravity,
            p.drag,
            p.angular_drag
        );
        if p.rotation {
            outln!(
                "spin cap     {:.1} rad/s (max_angular_speed {} rad/s; a quarter turn per step {:.1} rad/s)",
                p.spin_cap(h),
                p.max_angular_speed,
                std::f32::consts::FRAC_PI_4 / h
            );
        }
    }
    match &p.ground {
        Some(g) => outln!(
            "ground       y = {}, restitution {}, friction {}",
            g.height,
            g.restitution,
            g.friction
        ),
        None => outln!("ground       none"),
    }
}

/// What the GPU engine holds for `fragments`: with a ball, one bomb slot per fragment
/// and the reach grid of culled ball steps (culling is on by default).
fn print_gpu_memory(physics: &Physics, ball: bool, fragments: u64) {
    let state = device_bytes_per_fragment(physics, ball);
    let grid = if ball {
        GRID_BYTES_PER_SLOT as f64
    } else {
        0.0
    };
    let bytes = state + grid;
    let mib = bytes * fragments as f64 / f64::from(1u32 << 20);
    if ball {
        outln!(
            "gpu memory   {bytes:.1} bytes per fragment ({grid:.1} of them the reach grid), {mib:.1} MiB for {fragments} fragments"
        );
    } else {
        outln!(
            "gpu memory   {bytes:.1} bytes per fragment, {mib:.1} MiB for {fragments} fragments"
        );
    }
}

/// The simulation's host memory for `fragments` at `bytes` each.
fn print_memory(bytes: f64, fragments: u64) {
    outln!(
        "memory       {bytes:.1} bytes per fragment, {:.1} MiB for {fragments} fragments",
        bytes * fragments as f64 / f64::from(1u32 << 20)
    );
}
