// The §5 constants of a simulation (gravity, drag, ground), a uniform the rigid
// kernels read before any branch.

// Keep in sync with `PhysicsParams` in crates/gpu/src/layout.rs.
struct PhysicsParams {
    // `g` (xyz) and `|g|` (w).
    gravity: vec4<f32>,
    drag: f32,
    angular_drag: f32,
    // The step `h` (the ground contact's micro-bounce rule).
    h: f32,
    // 1 with a ground plane.
    ground_on: u32,
    ground_height: f32,
    restitution: f32,
    friction: f32,
    // 1 where `rigid_window` applies the ground contact after each of its steps (host
    // plans: the ball is off); 0 where the `ground_contact` pass follows (GPU plans).
    window_ground: u32,
    // `ω_cap = min(ω_max, (π/4)/h)` (docs/model.md §5.6), from the host.
    spin_cap: f32,
    // cos and sin of half the step's turn limit `ω_cap·h`, from the host.
    turn_cos: f32,
    turn_sin: f32,
}

@group(0) @binding(11) var<uniform> physics: PhysicsParams;
