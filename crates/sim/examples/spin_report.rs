//! How well a rigid scene's spin is resolved and whether its debris stays down, on the
//! CPU engine: `cargo run --release -p exploder-sim --example spin_report -- SCENE
//! [AT_SECONDS] [CEILING_SECONDS]`.
//!
//! - At `AT_SECONDS` (default 0.5): how many fragments turn more than 0.5 and 1 rad in
//!   one step, and the largest turn (past π a turn cannot be told from its alias).
//! - From `CEILING_SECONDS` (default 1.0) to the scene's end: how many fragments rise
//!   more than 0.1 above their ballistic ceiling `y + max(u_y, 0)²/(2|g|)` taken then,
//!   and the worst rise.
use std::path::Path;

use exploder_sim::{Fragments, LoadedScene};

fn turns(a: &Fragments, b: &Fragments) -> Vec<f64> {
    let q = |f: &Fragments, i: usize| {
        glam::DQuat::from_array(f.orientation(i).to_array().map(f64::from)).normalize()
    };
    (0..a.len())
        .map(|i| q(a, i).angle_between(q(b, i)))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = args
        .get(1)
        .ok_or("usage: spin_report SCENE [AT] [CEILING]")?;
    let at: f32 = args.get(2).map_or(Ok(0.5), |s| s.parse())?;
    let from: f32 = args.get(3).map_or(Ok(1.0), |s| s.parse())?;
    let loaded = LoadedScene::load(Path::new(scene))?;
    let mut sim = loaded.build()?.simulation;
    let g = f64::from(sim.physics().gravity_magnitude());
    let step = |t: f32| loaded.scene.steps_until(t);
    sim.run_steps(step(at));
    let before = sim.fragments.clone();
    sim.step();
    let t = turns(&before, &sim.fragments);
    let over = |x: f64| t.iter().filter(|&&v| v > x).count();
    println!(
        "t = {at} s: {} fragments; {} turn > 0.5 rad/step, {} > 1 rad/step, largest {:.3} rad/step",
        t.len(),
        over(0.5),
        over(1.0),
        t.iter().fold(0.0f64, |a, &b| a.max(b))
    );
    sim.run_steps(step(from).saturating_sub(sim.steps()));
    let f = &sim.fragments;
    let ceiling: Vec<f64> = (0..f.len())
        .map(|i| {
            let uy = f64::from(f.velocity(i).y).max(0.0);
            f64::from(f.centroid(i).y) + uy * uy / (2.0 * g)
        })
        .collect();
    let mut rise = vec![f64::NEG_INFINITY; ceiling.len()];
    while sim.steps() < step(loaded.scene.simulation.duration) {
        sim.step();
        for (i, r) in rise.iter_mut().enumerate() {
            *r = r.max(f64::from(sim.fragments.centroid(i).y) - ceiling[i]);
        }
    }
    let (worst, who) =
        rise.iter().enumerate().fold(
            (f64::NEG_INFINITY, 0),
            |a, (i, &r)| if r > a.0 { (r, i) } else { a },
        );
    println!(
        "from t = {from} s to {} s: {} fragments rise > 0.1 above their ballistic ceiling; worst {worst:.3} (fragment {who})",
        sim.time(),
        rise.iter().filter(|&&r| r > 0.1).count()
    );
    Ok(())
}
