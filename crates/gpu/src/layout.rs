//! Host mirrors of the small GPU structs. Each is `#[repr(C)]` Pod and must match the
//! WGSL struct of the same name: keep in sync with `shaders/shared/step.wesl` (shared
//! by every simulation kernel), `shaders/shared/ball_contact.wesl` (`BallParams`) and
//! `shaders/shared/physics.wesl` (`PhysicsParams`).

use bytemuck::{Pod, Zeroable};
use exploder_sim::spin_cap::TurnLimit;
use exploder_sim::stage::StageTimes;
use exploder_sim::{Ball, Physics};

/// Per-step parameters (a uniform bound with a dynamic offset, one slot per step).
/// Keep in sync with `struct StepParams` in the shaders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct StepParams {
    /// `t`.
    pub t0: f32,
    /// `t + h/2`.
    pub t_half: f32,
    /// `(s + 1)·h`.
    pub t1: f32,
    /// `h`.
    pub h: f32,
    /// `0.5·h`, as the CPU computes it.
    pub hh: f32,
    /// `h / 6`, as the CPU computes it.
    pub h6: f32,
    /// 1 when the ball exists at `t1` (contact pass runs).
    pub ball_on: u32,
    /// The step number `s` while it is exact in f32 (below 2^24), else `u32::MAX`:
    /// `window_plan` hands it to `rk4_window`, which computes `f32(s)·h`.
    pub step_index: u32,
    /// Ball centre `C(t1)` (xyz; w unused).
    pub centre: [f32; 4],
}

impl StepParams {
    /// The parameters of step number `s` with step `h`, computed with the CPU's operations.
    pub fn of_step(s: u64, h: f32, ball: Option<&Ball>) -> Self {
        let st = StageTimes::of_step(s, h);
        let centre = ball.and_then(|b| b.centre(st.t1));
        Self {
            t0: st.t0,
            t_half: st.t_half,
            t1: st.t1,
            h: st.h,
            hh: 0.5 * h,
            h6: h / 6.0,
            ball_on: u32::from(centre.is_some()),
            step_index: if s + 1 < EXACT_STEPS {
                s as u32
            } else {
                u32::MAX
            },
            centre: centre.map_or([0.0; 4], |c| [c.x, c.y, c.z, 0.0]),
        }
    }
}

/// The GPU-side bomb count, written by `spawn_scan` and read by `rk4_step`, so the
/// next step knows it without a CPU round trip. Keep in sync with `struct Control`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
#[repr(C)]
pub struct Control {
    /// Given plus spawned bombs (may exceed the buffer's capacity: then it is an error).
    pub bomb_count: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 3],
}

/// The header of the reach grid's lists (issue 12), which `window_plan` writes and
/// the grid's fill passes and `rk4_step_culled` read. Keep in sync with `struct CullLists` in
/// shaders/shared/cull.wesl (its fields before `items`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct CullHeader {
    /// The grid's lowest corner.
    pub corner: [f32; 3],
    /// `1 / cell size`.
    pub inv_cell: f32,
    /// Cells per axis.
    pub dims: [u32; 3],
    /// `CULL_OFF`, `CULL_ALL` or `CULL_GRID` (shaders/shared/cull.wesl).
    pub mode: u32,
    /// Bombs that push at some stage of the step.
    pub pushing: u32,
    /// Of those, the ones every fragment sums.
    pub global: u32,
    /// Of those, the ones in the grid.
    pub gridded: u32,
    /// `dims` multiplied.
    pub cells: u32,
    /// [`CullParams::margin`].
    pub margin: f32,
    /// [`CullParams::capacity`].
    pub capacity: u32,
    /// Planned steps so far whose cell entries would not have fitted (`CULL_ALL`: they
    /// summed every pushing bomb, the same bits, far slower); never reset.
    pub fallbacks: u32,
    /// Padding to 64 bytes.
    pub pad: u32,
}

/// [`CullHeader::mode`]: the last planned step was not culled, summed every pushing
/// bomb (the grid would not fit), or read the grid. Keep in sync with
/// shaders/shared/cull.wesl.
pub const CULL_OFF: u32 = 0;
/// See [`CULL_OFF`].
pub const CULL_ALL: u32 = 1;
/// See [`CULL_OFF`].
pub const CULL_GRID: u32 = 2;

/// The host's choices for the reach grid. Keep in sync with `struct CullParams` in
/// shaders/shared/cull.wesl.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct CullParams {
    /// `M` ([`cull_margin`]): a fragment whose box of vertices is at most `M` wide
    /// per axis reads one grid cell.
    pub margin: f32,
    /// Ball steps with fewer pushing bombs are not culled; `u32::MAX`: none is.
    pub min_bombs: u32,
    /// Grid cells at most.
    pub max_cells: u32,
    /// Cell entries at most.
    pub max_entries: u32,
    /// Bombs the lists hold at most (the bomb buffer's capacity).
    pub capacity: u32,
    /// A sphere whose box reaches this many times the mean `R + M` from its centre,
    /// or more, is summed by every fragment instead of gridded.
    pub wide: f32,
    /// Padding to 32 bytes.
    pub pad: [u32; 2],
}

impl CullParams {
    /// Words of the lists buffer (`struct CullLists`): the header, then four regions
    /// of `capacity` words (pushing, global, gridded, and the spheres' four each).
    pub fn list_words(&self) -> u64 {
        (size_of::<CullHeader>() / 4) as u64 + 7 * u64::from(self.capacity)
    }
}

/// The margin `M` for `frags`: a fragment whose box of vertices is at most `M` wide
/// per axis reads one grid cell; the others sum every pushing bomb, with the same
/// bits. `M` is a little over the widest rest box, so every paper fragment reads one
/// cell (one lane summing every bomb holds up its whole SIMD group), unless that is
/// over 4 times the 95th percentile: then a few outliers would enter every bomb in
/// far more cells, and `M` stays at 4 times it. Paper fragments only translate; a
/// turning rigid fragment whose box outgrows `M` sums every pushing bomb.
pub fn cull_margin(frags: &exploder_sim::Fragments) -> f32 {
    let mut widths: Vec<f32> = (0..frags.len())
        .map(|i| {
            let (mut lo, mut hi) = (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN));
            for v in frags.rest_vertices(i) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
            (hi - lo).max_element()
        })
        .filter(|w| w.is_finite())
        .collect();
    if widths.is_empty() {
        return 0.0;
    }
    let at = (widths.len() - 1) * 95 / 100;
    let (_, &mut p95, wider) = widths.select_nth_unstable_by(at, f32::total_cmp);
    let widest = wider.iter().copied().fold(p95, f32::max);
    widest.min(4.0 * p95) * 1.0625
}

/// Static size of one chunk. Keep in sync with `struct ChunkInfo`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
#[repr(C)]
pub struct ChunkInfo {
    /// Blocks of 8 fragments in the chunk (padding lanes included).
    pub blocks: u32,
    /// Contact workgroups (64 blocks each).
    pub groups: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

/// The ball's constants. Keep in sync with `struct BallParams` in shaders/shared/ball_contact.wesl.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct BallParams {
    /// `v` (xyz).
    pub velocity: [f32; 4],
    /// `v / |v|` (xyz), 0 when `v = 0`.
    pub vhat: [f32; 4],
    /// `R`.
    pub radius: f32,
    /// `|v|`.
    pub speed: f32,
    /// `k`.
    pub k: f32,
    /// `ε_c`.
    pub duration: f32,
    /// `a_0`.
    pub a0: f32,
    /// `b_0`.
    pub b0: f32,
    /// `c_0`.
    pub c0: f32,
    /// `p_0`.
    pub p0: f32,
}

impl BallParams {
    /// The constants of `ball`, with `|v|` and `v̂` computed as `Ball::spawn_strength` does.
    pub fn of(ball: &Ball) -> Self {
        let speed = ball.velocity.length();
        let vhat = if speed == 0.0 {
            glam::Vec3::ZERO
        } else {
            ball.velocity / speed
        };
        let v = ball.velocity;
        Self {
            velocity: [v.x, v.y, v.z, 0.0],
            vhat: [vhat.x, vhat.y, vhat.z, 0.0],
            radius: ball.radius,
            speed,
            k: ball.k,
            duration: ball.duration,
            a0: ball.abc[0],
            b0: ball.abc[1],
            c0: ball.abc[2],
            p0: ball.expansion,
        }
    }
}

/// [`Ball::spawn_strength`] `l = |v̂·n̂_i|^k · |v|` of every fragment lane (padding
/// included), 0 where the ball spawns no bomb. It only depends on the rest normal, so it is computed once here, with the host's correctly rounded-ish `powf`:
/// GPU `pow` is not, and an ulp in a spawned bomb's `p` flips front-arrival ties.
pub fn spawn_strengths(frags: &exploder_sim::Fragments, ball: &Ball) -> Vec<f32> {
    let mut out = vec![0.0f32; frags.rest.len() * LANES as usize];
    for (i, slot) in out.iter_mut().enumerate().take(frags.len()) {
        *slot = ball.spawn_strength(frags.rest_normal(i)).unwrap_or(0.0);
    }
    out
}

/// The §5 constants of a simulation (docs/model.md §5.4–5.5), a uniform of the rigid kernels.
/// Keep in sync with `struct PhysicsParams` in shaders/shared/physics.wesl.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct PhysicsParams {
    /// `g` (xyz) and `|g|` (w, [`Physics::gravity_magnitude`]).
    pub gravity: [f32; 4],
    /// `k_d`.
    pub drag: f32,
    /// `k_a`.
    pub angular_drag: f32,
    /// The step `h` (the ground contact's micro-bounce rule).
    pub h: f32,
    /// 1 with a ground plane.
    pub ground_on: u32,
    /// `y_g`.
    pub ground_height: f32,
    /// `e`.
    pub restitution: f32,
    /// `μ`.
    pub friction: f32,
    /// 1 where `rigid_window` applies the ground contact after each of its steps (over
    /// host plans, the ball off); 0 where the `ground_contact` pass follows instead.
    pub window_ground: u32,
    /// `ω_cap` (docs/model.md §5.6, [`Physics::spin_cap`]), computed on the host for both engines.
    pub spin_cap: f32,
    /// `cos` of half the step's turn limit `ω_cap·h` ([`TurnLimit`]).
    pub turn_cos: f32,
    /// `sin` of half the step's turn limit.
    pub turn_sin: f32,
    /// Pads the uniform to 16 bytes.
    pub pad: f32,
}

impl PhysicsParams {
    /// The constants of `physics` with step `h`; `window_ground` as the field says.
    pub fn of(physics: &Physics, h: f32, window_ground: bool) -> Self {
        let [gx, gy, gz] = physics.gravity;
        let ground = physics.ground;
        let turn = TurnLimit::of(physics, h);
        Self {
            gravity: [gx, gy, gz, physics.gravity_magnitude()],
            drag: physics.drag,
            angular_drag: physics.angular_drag,
            h,
            ground_on: u32::from(ground.is_some()),
            ground_height: ground.map_or(0.0, |g| g.height),
            restitution: ground.map_or(0.0, |g| g.restitution),
            friction: ground.map_or(0.0, |g| g.friction),
            window_ground: u32::from(window_ground),
            spin_cap: physics.spin_cap(h),
            turn_cos: turn.cos,
            turn_sin: turn.sin,
            pad: 0.0,
        }
    }
}

/// Step numbers up to here are exact in f32, so `f32(s)·h` on the GPU is the host's
/// `s as f32 * h`.
pub const EXACT_STEPS: u64 = 1 << 24;

/// Bytes of one `RestBlock` (9 × 8 f32).
pub const REST_BLOCK_BYTES: u64 = 9 * 8 * 4;
/// Bytes of one `StateBlock` (6 × 8 f32).
pub const STATE_BLOCK_BYTES: u64 = 6 * 8 * 4;
/// Bytes of one `SpinBlock` (8 × 8 f32).
pub const SPIN_BLOCK_BYTES: u64 = 8 * 8 * 4;
/// Bytes of one `BodyBlock` (7 × 8 f32).
pub const BODY_BLOCK_BYTES: u64 = 7 * 8 * 4;
/// Bytes of one `Bomb` (9 f32).
pub const BOMB_BYTES: u64 = 9 * 4;
/// Fragments per block (`exploder_sim::fragments::LANES`).
pub const LANES: u32 = exploder_sim::fragments::LANES as u32;
/// Threads per workgroup of `rk4_step`, `ball_contact_count` and `ball_contact_scatter`.
pub const WORKGROUP: u32 = 64;

const _: () = {
    assert!(size_of::<StepParams>() == 48);
    assert!(size_of::<CullHeader>() == 64);
    assert!(size_of::<CullParams>() == 32);
    assert!(std::mem::offset_of!(CullHeader, mode) == 28);
    assert!(std::mem::offset_of!(CullHeader, capacity) == 52);
    assert!(size_of::<BallParams>() == 64);
    assert!(size_of::<PhysicsParams>() == 64);
    assert!(size_of::<exploder_sim::fragments::SpinBlock>() as u64 == SPIN_BLOCK_BYTES);
    assert!(size_of::<exploder_sim::fragments::BodyBlock>() as u64 == BODY_BLOCK_BYTES);
    assert!(size_of::<exploder_sim::Bomb>() as u64 == BOMB_BYTES);
    assert!(size_of::<exploder_sim::fragments::RestBlock>() as u64 == REST_BLOCK_BYTES);
    assert!(size_of::<exploder_sim::fragments::StateBlock>() as u64 == STATE_BLOCK_BYTES);
};
