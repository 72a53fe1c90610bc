// The bomb record shared by the kernels (SPEC §2). WGSL has no #include: the host
// prepends this file to accel.wgsl, rk4_step.wgsl and ball_contact.wgsl.

// Keep in sync with `exploder_sim::Bomb` (crates/sim/src/bomb.rs): nine f32, 36 bytes,
// in this order.
struct Bomb {
    ox: f32,
    oy: f32,
    oz: f32,
    start: f32,
    duration: f32,
    a: f32,
    b: f32,
    c: f32,
    expansion: f32,
}

// `p = +inf` is tested on the bits: shader compilers may assume floats are finite.
fn is_inf(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) == 0x7f800000u;
}
