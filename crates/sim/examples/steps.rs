//! Fragment-steps per second of the CPU reference on the synthetic benchmark scene:
//! `cargo run --release -p exploder-sim --example steps -- [FRAGMENTS]` (default 1M,
//! 2 active bombs, 10 timed steps; `RAYON_NUM_THREADS=1` for one core).
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mut sim = exploder_sim::synthetic::bench_simulation(n, 2);
    sim.step();
    let t = std::time::Instant::now();
    sim.run_steps(10);
    let dt = t.elapsed().as_secs_f64();
    println!("{:.1} M fragment-steps/s", n as f64 * 10.0 / dt / 1e6);
}
