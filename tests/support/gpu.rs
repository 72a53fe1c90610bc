//! Helpers for the GPU tests: getting a device, comparing GPU with CPU, and writing
//! both states as OBJ when they differ.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};

use exploder_gpu::{BackendChoice, GpuContext, GpuOptions, GpuSimulation};
use exploder_sim::fragments::{Fragments, SpinBlock, StateBlock};
use exploder_sim::{Bomb, Simulation};
use glam::Vec3;

/// True when running in CI (`CI` set to anything but `false`/`0`): a missing adapter
/// is then a failure, not a skip.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// Whether `ctx` is lavapipe on Vulkan with subgroups of at least 8 lanes: where CI
/// expects the software kernel variant with subgroups (GL has none, and lavapipe on a
/// CPU without 256-bit vectors has subgroups of 4).
pub fn wide_lavapipe(ctx: &GpuContext) -> bool {
    ctx.summary.is_software()
        && ctx.summary.backend == "Vulkan"
        && ctx.adapter.get_info().subgroup_min_size >= 8
}

/// The device of this test binary, held by one test at a time: software drivers share
/// the 2 CPU cores with the CPU reference, and wgpu's GL backend panics a thread kept
/// waiting for its context lock over 6 s.
pub struct GpuLock {
    ctx: &'static GpuContext,
    _turn: MutexGuard<'static, ()>,
}

impl std::ops::Deref for GpuLock {
    type Target = GpuContext;

    fn deref(&self) -> &GpuContext {
        self.ctx
    }
}

/// The device for this test binary (shared by its tests, one at a time), or `None`
/// with a printed notice when there is no adapter outside CI. Panics in CI without one.
pub fn gpu() -> Option<GpuLock> {
    static TURN: Mutex<()> = Mutex::new(());
    let turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    context().map(|ctx| GpuLock { ctx, _turn: turn })
}

fn context() -> Option<&'static GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| match GpuContext::new(BackendChoice::Auto) {
        Ok(ctx) => {
            eprintln!("GPU tests on {}", ctx.summary);
            Some(ctx)
        }
        Err(e) if in_ci() => panic!("CI=true and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    })
    .as_ref()
}

/// Half the diagonal of the rest vertices' bounding box.
pub fn bounding_radius(frags: &Fragments) -> f32 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for i in 0..frags.len() {
        for v in frags.rest_vertices(i) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if frags.is_empty() {
        0.0
    } else {
        (hi - lo).length() * 0.5
    }
}

/// The repository root (the folder with `assets/`), found from this crate's manifest
/// or, when the support files are compiled from elsewhere, from this file's path.
pub fn repo_root() -> PathBuf {
    let candidates = [
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".."),
        // tests/support/gpu.rs → the repository root.
        PathBuf::from(file!())
            .ancestors()
            .nth(3)
            .map(PathBuf::from)
            .unwrap_or_default(),
    ];
    candidates
        .iter()
        .find(|p| p.join("assets/scenes").is_dir())
        .cloned()
        .unwrap_or_else(|| candidates[0].clone())
}

/// Where failing cases write their OBJ files: `<workspace>/target/parity-failures`.
pub fn failure_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("target"));
    target.join("parity-failures")
}

/// `frags` with the state `state` and rotational state `spin` (empty without rotation).
pub fn with_state(frags: &Fragments, state: &[StateBlock], spin: &[SpinBlock]) -> Fragments {
    let mut view = frags.clone();
    view.state = state.to_vec();
    view.spin = spin.to_vec();
    view
}

/// The fragments of `frags` with state `state` and spin `spin` as an OBJ file of their
/// current (rotated) vertices.
pub fn to_obj(frags: &Fragments, state: &[StateBlock], spin: &[SpinBlock]) -> String {
    let view = with_state(frags, state, spin);
    let mut s = String::new();
    for i in 0..view.len() {
        for v in view.vertices(i) {
            let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
        }
    }
    for i in 0..view.len() {
        let _ = writeln!(s, "f {} {} {}", 3 * i + 1, 3 * i + 2, 3 * i + 3);
    }
    s
}

/// `x ≤ tol`, false for NaN (a NaN error is a difference).
fn within(x: f32, tol: f32) -> bool {
    x <= tol
}

/// The first differences between a CPU and a GPU run, or `None` when they agree.
pub struct Mismatch {
    /// What differs, for the panic message.
    pub report: String,
}

/// Compares the GPU's fragments and spawned bombs with the CPU's: every vertex within
/// `tol`, the same number of spawned bombs, their origins within `tol`, and the same
/// hit flags.
pub fn compare(
    cpu: &Simulation,
    gpu_state: &[StateBlock],
    gpu_hit: &[u8],
    gpu_spawned: &[Bomb],
    tol: f32,
) -> Option<Mismatch> {
    compare_rigid(cpu, gpu_state, &[], gpu_hit, gpu_spawned, tol)
}

/// The largest distance between the current vertices of fragment `i` in `a` and `b`.
pub fn vertex_error(a: &Fragments, b: &Fragments, i: usize) -> f32 {
    let (va, vb) = (a.vertices(i), b.vertices(i));
    (0..3)
        .map(|j| (va[j] - vb[j]).length())
        .fold(0.0f32, f32::max)
}

/// [`compare`] with the GPU's rotational state `gpu_spin` (empty without rotation):
/// the current, rotated vertices are compared.
pub fn compare_rigid(
    cpu: &Simulation,
    gpu_state: &[StateBlock],
    gpu_spin: &[SpinBlock],
    gpu_hit: &[u8],
    gpu_spawned: &[Bomb],
    tol: f32,
) -> Option<Mismatch> {
    let frags = &cpu.fragments;
    let view = with_state(frags, gpu_state, gpu_spin);
    let mut report = String::new();
    let mut bad = 0usize;
    let mut worst = (0.0f32, 0usize);
    for i in 0..frags.len() {
        let (b, l) = (i / 8, i % 8);
        let err = vertex_error(frags, &view, i);
        if !within(err, tol) {
            if bad < 5 {
                let _ = writeln!(
                    report,
                    "fragment {i}: CPU x = {}, GPU x = {}, q {} / {}, |Δ| = {err:e}",
                    frags.displacement(i),
                    view.displacement(i),
                    frags.orientation(i),
                    view.orientation(i)
                );
            }
            bad += 1;
        }
        if !within(err, worst.0) {
            worst = (err, i);
        }
        let hit_c = frags.hit[b] & (1 << l) != 0;
        let hit_g = gpu_hit[b] & (1 << l) != 0;
        if hit_c != hit_g {
            if bad < 5 {
                let _ = writeln!(report, "fragment {i}: hit on CPU {hit_c}, on GPU {hit_g}");
            }
            bad += 1;
        }
    }
    let cs = cpu.spawned_bombs();
    if cs.len() != gpu_spawned.len() {
        let _ = writeln!(
            report,
            "spawned bombs: CPU {}, GPU {}",
            cs.len(),
            gpu_spawned.len()
        );
        bad += 1;
    }
    for (k, (c, g)) in cs.iter().zip(gpu_spawned).enumerate() {
        let d = (c.origin() - g.origin()).length();
        if !within(d, tol) || c.start != g.start {
            if bad < 10 {
                let _ = writeln!(report, "spawned bomb {k}: CPU {c:?}, GPU {g:?}");
            }
            bad += 1;
        }
    }
    if bad == 0 {
        return None;
    }
    let _ = writeln!(
        report,
        "{bad} differences (tolerance {tol:e}); worst vertex error {:e} at fragment {}",
        worst.0, worst.1
    );
    Some(Mismatch { report })
}

/// Runs `sim` for `steps` steps on the CPU and on `ctx` and compares them with a
/// tolerance of `rel_tol` × the mesh's bounding radius. On a difference, writes the
/// two states as `target/parity-failures/<case>-{cpu,gpu}.obj` and returns a report
/// saying so.
pub fn check_parity(
    ctx: &GpuContext,
    case: &str,
    sim: &Simulation,
    steps: u64,
    rel_tol: f32,
) -> Result<Parity, String> {
    check_parity_with(ctx, case, sim, steps, rel_tol, GpuOptions::default())
}

/// [`check_parity`] with the GPU simulation built with `opts`.
pub fn check_parity_with(
    ctx: &GpuContext,
    case: &str,
    sim: &Simulation,
    steps: u64,
    rel_tol: f32,
    opts: GpuOptions,
) -> Result<Parity, String> {
    let radius = bounding_radius(&sim.fragments).max(f32::MIN_POSITIVE);
    let tol = rel_tol * radius;
    let mut gpu =
        GpuSimulation::with_options(ctx, sim, opts).map_err(|e| format!("{case}: upload: {e}"))?;
    let mut cpu = sim.clone();
    gpu.run_steps(steps)
        .map_err(|e| format!("{case}: GPU run: {e}"))?;
    cpu.run_steps(steps);
    let (state, spawned) = gpu
        .download()
        .map_err(|e| format!("{case}: download: {e}"))?;
    let hit = gpu
        .download_hit()
        .map_err(|e| format!("{case}: download: {e}"))?;
    let spin = gpu
        .download_spin()
        .map_err(|e| format!("{case}: download: {e}"))?;
    if gpu.steps() != cpu.steps() || gpu.time() != cpu.time() {
        return Err(format!(
            "{case}: GPU at step {} (t={}), CPU at {} (t={})",
            gpu.steps(),
            gpu.time(),
            cpu.steps(),
            cpu.time()
        ));
    }
    if let Some(m) = compare_rigid(&cpu, &state, &spin, &hit, &spawned, tol) {
        let dir = failure_dir();
        let f = &cpu.fragments;
        let written = std::fs::create_dir_all(&dir).and_then(|()| {
            std::fs::write(
                dir.join(format!("{case}-cpu.obj")),
                to_obj(f, &f.state, &f.spin),
            )?;
            std::fs::write(
                dir.join(format!("{case}-gpu.obj")),
                to_obj(f, &state, &spin),
            )
        });
        let where_ = match written {
            Ok(()) => format!(
                "both states written to {}/{case}-{{cpu,gpu}}.obj",
                dir.display()
            ),
            Err(e) => format!("could not write the OBJ files to {}: {e}", dir.display()),
        };
        return Err(format!(
            "{case}: GPU differs from CPU after {steps} steps on {}:\n{}{where_}",
            ctx.summary, m.report
        ));
    }
    let view = with_state(&cpu.fragments, &state, &spin);
    let worst = (0..sim.fragments.len())
        .map(|i| vertex_error(&cpu.fragments, &view, i))
        .fold(0.0f32, f32::max);
    Ok(Parity {
        worst_relative_error: worst / radius,
        spawned: spawned.len(),
    })
}

/// What a passing [`check_parity`] measured.
#[derive(Clone, Copy, Debug)]
pub struct Parity {
    /// The largest vertex distance GPU–CPU over the mesh's bounding radius.
    pub worst_relative_error: f32,
    /// Bombs the ball spawned (same on both).
    pub spawned: usize,
}

/// A run of a scene with rotation and a ground on both engines, compared the way such a
/// run can be ([`ground_parity`]).
pub struct GroundRun {
    /// The CPU engine after the run.
    pub cpu: Simulation,
    /// The GPU engine after the run.
    pub gpu: GpuSimulation,
    /// The GPU's fragments, read back.
    pub view: Fragments,
    /// Fragments whose vertices are farther than 1e-4 × radius from the CPU's.
    pub off: usize,
}

/// Runs `sim` for `steps` on the CPU and on `ctx` and compares them as rotation with a
/// ground allows: a fast-spinning sliver (large `J⁻¹`) turns a rounding difference in
/// `ℓ` into one in `q`, and each bounce turns that into one in `u`, so fragments are
/// counted, not required, beyond 1e-4 × radius (at most 5 % of the scene), while the
/// hit flags and spawned bombs must be the same.
pub fn ground_parity(ctx: &GpuContext, seed: u64, sim: &Simulation, steps: u64) -> GroundRun {
    let tol = 1e-4 * bounding_radius(&sim.fragments);
    let mut gpu = GpuSimulation::new(ctx, sim).expect("upload");
    let mut cpu = sim.clone();
    gpu.run_steps(steps).expect("GPU run");
    cpu.run_steps(steps);
    let (state, bombs) = gpu.download().expect("download");
    let spin = gpu.download_spin().expect("download");
    let view = with_state(&sim.fragments, &state, &spin);
    let hit = gpu.download_hit().expect("download");
    assert!(
        compare(&cpu, &state, &hit, &bombs, f32::INFINITY).is_none(),
        "seed {seed}: hit flags or spawned bombs differ"
    );
    let n = sim.fragments.len();
    let off = (0..n)
        .filter(|&i| {
            let e = vertex_error(&cpu.fragments, &view, i);
            e.is_nan() || e > tol
        })
        .count();
    assert!(off * 20 <= n, "seed {seed}: {off} of {n} fragments off");
    GroundRun {
        cpu,
        gpu,
        view,
        off,
    }
}
